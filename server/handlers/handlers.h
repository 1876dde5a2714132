// handlers.h: what an HTTP request gets, without a socket. The session
// (http_session.h) reads a request, hands it to handle_request() with a
// responder, and writes what comes back; everything between (routing, the
// token and Origin checks, the REST render, the ponds API, static files)
// is a free function here, testable with no network at all
// (tests/server/handlers_test.cpp). The shape of Beast's http_server_async
// example: handle_request needs no socket.
//
// Files: router.cpp (paths, methods, health, metrics, the /ws checks),
// access.cpp (token, Origin), render_api.cpp (POST/GET /api/v1/render),
// render_args.cpp (its arguments: no Beast, so the fuzzer links it),
// ponds_api.cpp (/api/v1/ponds), static_files.cpp (the web client),
// responses.cpp (JSON and error answers).
#pragma once

#include "server_state.h"

#include <boost/beast/http.hpp>

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pond {

namespace http = boost::beast::http;
using http_request = http::request<http::string_body>;
using http_response = http::response<http::string_body>;

// How a handler answers. `send` runs on the session's executor (a handler
// called by the session may call it at once); from any other thread (the
// render thread) a handler first hops with `post`, which also keeps the
// server's io_context running until the answer is written, so a shutdown
// finishes renders in flight.
struct responder {
    std::function<void(http_response&&)> send;
    std::function<void(std::function<void()>)> post;
};

struct handler_context {
    server_state& state;
    std::string peer; // "address:port" of the client
};

// What a /ws request that passed its checks is let in as: the session
// upgrades the connection to a websocket_session for this pond. A viewer
// slot (state.viewers) is already taken for it.
struct upgrade_grant {
    std::string pond = "default";
    std::string token; // as the client sent it (the hello may still bring one)
};

// Answers `req` through `r` (now, or later for a render), or returns the
// grant for a WebSocket upgrade without answering. May throw only on an
// internal error (the session answers 500 and keeps serving).
std::optional<upgrade_grant> handle_request(const handler_context& cx, const http_request& req, const responder& r);

// The handlers handle_request routes to; `query` is the target's parsed query.
void handle_render(const handler_context& cx, const http_request& req, const std::vector<query_param>& query,
                   const responder& r);
void handle_ponds(const handler_context& cx, const http_request& req, std::string_view raw_path,
                  const std::vector<query_param>& query, const responder& r);
void handle_static(const handler_context& cx, const http_request& req, std::string_view raw_path,
                   const responder& r);
std::optional<upgrade_grant> check_upgrade(const handler_context& cx, const http_request& req, const responder& r);

} // namespace pond
