// responses.cpp: JSON and error answers (see responses.h).
#include "responses.h"

#include "metrics.h"

namespace pond {

http_response json_response(const http_request& req, http::status st, const nlohmann::json& j) {
    http_response res{st, req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    res.body() = j.dump();
    return res;
}

http_response error_response(unsigned version, bool keep_alive, http::status st, const std::string& code,
                             const std::string& message, const std::string& field) {
    server_metrics().error(code);
    http_response res{st, version};
    res.set(http::field::content_type, "application/json");
    res.keep_alive(keep_alive);
    if (st == http::status::unauthorized) res.set(http::field::www_authenticate, "Bearer");
    if (st == http::status::service_unavailable || st == http::status::too_many_requests)
        res.set(http::field::retry_after, "1");
    res.body() = rest_error_json(code, message, field);
    return res;
}

http_response error_response(const http_request& req, http::status st, const std::string& code,
                             const std::string& message, const std::string& field) {
    return error_response(req.version(), req.keep_alive(), st, code, message, field);
}

http_response error_response(const http_request& req, const proto_error& e) {
    return error_response(req, status_of(e.code()), e.code(), e.what(), e.field());
}

http::status status_of(const std::string& code) {
    if (code == "rate_limited" || code == "pond_full") return http::status::too_many_requests;
    if (code == "not_found") return http::status::not_found;
    return http::status::bad_request;
}

bool method_allowed(const http_request& req, std::string_view path, std::initializer_list<http::verb> verbs,
                    const char* allow_header, const responder& r) {
    for (auto v : verbs)
        if (v == req.method()) return true;
    http_response res{http::status::method_not_allowed, req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::allow, allow_header);
    res.keep_alive(req.keep_alive());
    res.body() = rest_error_json("method_not_allowed",
                                 std::string(path) + ": allows " + allow_header + ", not " +
                                     std::string(req.method_string()),
                                 "method");
    server_metrics().error("method_not_allowed");
    r.send(std::move(res));
    return false;
}

} // namespace pond
