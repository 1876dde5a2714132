// router.cpp: handle_request, the one entry of the handlers (handlers.h):
// the target's path and query, each path's methods, the health and metrics
// endpoints, and the checks a /ws upgrade must pass before the session
// hands the connection over.
#include "handlers.h"

#include "log.h"
#include "metrics.h"
#include "responses.h"
#include "session_util.h"

#include <boost/beast/websocket/rfc6455.hpp>

namespace pond {
namespace {

void readiness(const handler_context& cx, const http_request& req, const responder& r) {
    auto& state = cx.state;
    bool ok = state.render->ready() && !state.stopping;
    nlohmann::json j = {{"ready", ok},
                        {"backend", state.render->backend_name()},
                        {"renderer", state.render->renderer_name()}};
    if (!state.render->note().empty()) j["note"] = state.render->note();
    if (state.stopping) j["reason"] = "stopping";
    else if (!ok) j["reason"] = "the backend is starting";
    r.send(json_response(req, ok ? http::status::ok : http::status::service_unavailable, j));
}

} // namespace

std::optional<upgrade_grant> handle_request(const handler_context& cx, const http_request& req, const responder& r) {
    std::string_view target(req.target().data(), req.target().size());
    auto qm = target.find('?');
    std::string_view raw_path = target.substr(0, qm);
    std::string_view raw_query = qm == std::string_view::npos ? std::string_view{} : target.substr(qm + 1);
    std::vector<query_param> query;
    if (!parse_query(raw_query, query)) {
        r.send(error_response(req, http::status::bad_request, "bad_request",
                              "query: malformed percent escape or not UTF-8", "query"));
        return std::nullopt;
    }
    auto allow = [&](std::initializer_list<http::verb> verbs, const char* header) {
        return method_allowed(req, raw_path, verbs, header, r);
    };

    if (raw_path == "/ws") return check_upgrade(cx, req, r);
    if (raw_path == "/livez") {
        if (allow({http::verb::get, http::verb::head}, "GET, HEAD"))
            r.send(json_response(req, http::status::ok, {{"status", "ok"}}));
    } else if (raw_path == "/readyz") {
        if (allow({http::verb::get, http::verb::head}, "GET, HEAD")) readiness(cx, req, r);
    } else if (raw_path == "/metrics") {
        if (!allow({http::verb::get, http::verb::head}, "GET, HEAD") || !authorized(cx, req, query, r))
            return std::nullopt;
        http_response res{http::status::ok, req.version()};
        res.set(http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
        res.keep_alive(req.keep_alive());
        res.body() = server_metrics().text(cx.state.render->backend_name());
        r.send(std::move(res));
    } else if (raw_path == "/api/v1/render") {
        if (allow({http::verb::get, http::verb::head, http::verb::post}, "GET, HEAD, POST") &&
            authorized(cx, req, query, r))
            handle_render(cx, req, query, r);
    } else if (raw_path.starts_with("/api/v1/ponds")) {
        handle_ponds(cx, req, raw_path, query, r);
    } else if (raw_path.starts_with("/api/")) {
        r.send(error_response(req, http::status::not_found, "not_found", "path: no such endpoint", "path"));
    } else if (allow({http::verb::get, http::verb::head}, "GET, HEAD")) {
        handle_static(cx, req, raw_path, r);
    }
    return std::nullopt;
}

std::optional<upgrade_grant> check_upgrade(const handler_context& cx, const http_request& req, const responder& r) {
    auto& state = cx.state;
    const auto& cfg = state.cfg;
    auto refuse = [&](http::status st, const std::string& code, const std::string& message, const std::string& field) {
        r.send(error_response(req, st, code, message, field));
        return std::nullopt;
    };
    if (!boost::beast::websocket::is_upgrade(req))
        return refuse(http::status::bad_request, "upgrade_required", "/ws: a WebSocket upgrade is required", "");
    if (state.stopping) return refuse(http::status::service_unavailable, "stopping", "server: stopping", "");
    auto origin = req[http::field::origin];
    auto host = req[http::field::host];
    if (!origin_allowed(cfg, std::string_view(origin.data(), origin.size()), std::string_view(host.data(), host.size()))) {
        std::string o = clip_utf8(std::string_view(origin.data(), origin.size()), 100);
        log_line("websocket from " + cx.peer + " refused: Origin " + o + " not allowed");
        return refuse(http::status::forbidden, "forbidden_origin", "Origin: '" + o + "' is not allowed", "Origin");
    }
    std::string_view target(req.target().data(), req.target().size());
    auto qm = target.find('?');
    std::vector<query_param> query;
    if (qm != std::string_view::npos && !parse_query(target.substr(qm + 1), query))
        return refuse(http::status::bad_request, "bad_request", "query: malformed percent escape or not UTF-8", "query");
    upgrade_grant g;
    if (auto* p = find_param(query, "pond")) g.pond = p->value;
    if (auto* t = find_param(query, "token")) g.token = t->value;
    try {
        check_pond_name(g.pond);
    } catch (const proto_error& e) {
        return refuse(http::status::bad_request, e.code(), e.what(), e.field());
    }
    if (!cfg.token.empty() && !g.token.empty() && !token_ok(cfg.token, g.token))
        return refuse(http::status::unauthorized, "unauthorized", "token: wrong", "token");
    if (++state.viewers > cfg.limits.max_viewers) {
        --state.viewers;
        return refuse(http::status::service_unavailable, "too_many_viewers",
                      "server: " + std::to_string(cfg.limits.max_viewers) + " viewers already", "");
    }
    return g;
}

} // namespace pond
