// responses.h: the answers every handler builds: JSON, errors in the REST
// error shape (proto/openapi.yaml Error: code, message, field), 405 with
// Allow, and the checks that answer for themselves when they refuse.
#pragma once

#include "handlers.h"

#include <initializer_list>

namespace pond {

http_response json_response(const http_request& req, http::status st, const nlohmann::json& j);
// Counts the error (pond_errors_total{code}); 401 carries WWW-Authenticate,
// 429 and 503 Retry-After: 1.
http_response error_response(unsigned version, bool keep_alive, http::status st, const std::string& code,
                             const std::string& message, const std::string& field);
http_response error_response(const http_request& req, http::status st, const std::string& code,
                             const std::string& message, const std::string& field);
// A proto_error as an answer: its code's status (status_of), message and field.
http_response error_response(const http_request& req, const proto_error& e);
// 429 for rate_limited and pond_full, 404 for not_found, else 400.
http::status status_of(const std::string& code);

// True when req's method is one of `verbs`; else answers 405 naming them
// (`allow_header`, e.g. "GET, HEAD") and returns false.
bool method_allowed(const http_request& req, std::string_view path, std::initializer_list<http::verb> verbs,
                    const char* allow_header, const responder& r);
// True when no token is configured or req carries it (Authorization: Bearer,
// or ?token=); else answers 401 and returns false (access.cpp).
bool authorized(const handler_context& cx, const http_request& req, const std::vector<query_param>& query,
                const responder& r);
// A browser's Origin is let in when it is listed (or "*" is), or names the
// same host:port the request was sent to; no Origin (not a browser) is.
bool origin_allowed(const server_config& cfg, std::string_view origin, std::string_view host);

} // namespace pond
