// ponds_api.cpp: /api/v1/ponds (the list), /api/v1/ponds/NAME (one pond,
// with its scene) and POST /api/v1/ponds/NAME/impulses (a pebble, rate
// limited per client address). REST never creates a pond.
#include "handlers.h"

#include "responses.h"

namespace pond {

void handle_ponds(const handler_context& cx, const http_request& req, std::string_view raw_path,
                  const std::vector<query_param>& query, const responder& r) {
    auto& state = cx.state;
    std::string rest(raw_path.substr(std::string_view("/api/v1/ponds").size()));
    if (rest.empty() || rest == "/") {
        if (!method_allowed(req, raw_path, {http::verb::get, http::verb::head}, "GET, HEAD", r) || !authorized(cx, req, query, r)) return;
        nlohmann::json list = nlohmann::json::array();
        for (auto& p : state.ponds->all()) list.push_back(p->summary(false));
        return r.send(json_response(req, http::status::ok, {{"ponds", list}}));
    }
    if (rest[0] != '/')
        return r.send(error_response(req, http::status::not_found, "not_found", "path: no such resource", "path"));
    rest = rest.substr(1);
    bool impulses = false;
    if (rest.ends_with("/impulses")) {
        impulses = true;
        rest.resize(rest.size() - 9);
    }
    std::string name;
    if (!percent_decode(rest, name, false))
        return r.send(error_response(req, http::status::bad_request, "bad_request", "pond: malformed percent escape",
                                     "pond"));
    try {
        check_pond_name(name);
    } catch (const proto_error& e) {
        return r.send(error_response(req, http::status::bad_request, e.code(), e.what(), e.field()));
    }
    auto no_pond = [&] {
        r.send(error_response(req, http::status::not_found, "not_found", "pond: no pond named '" + name + "'", "pond"));
    };
    if (!impulses) {
        if (!method_allowed(req, raw_path, {http::verb::get, http::verb::head}, "GET, HEAD", r) || !authorized(cx, req, query, r)) return;
        auto p = state.ponds->find(name);
        if (!p) return no_pond();
        return r.send(json_response(req, http::status::ok, p->summary(true)));
    }
    if (!method_allowed(req, raw_path, {http::verb::post}, "POST", r) || !authorized(cx, req, query, r)) return;
    std::string ip = cx.peer.substr(0, cx.peer.rfind(':'));
    if (!state.take_rest_impulse(ip))
        return r.send(error_response(req, http::status::too_many_requests, "rate_limited",
                                     "impulse: more than " +
                                         std::to_string(static_cast<int>(state.cfg.limits.impulse_rate)) +
                                         " impulses per second",
                                     ""));
    nlohmann::json j;
    try {
        j = parse_client_json(req.body(), "body", "body");
    } catch (const proto_error& e) {
        return r.send(error_response(req, http::status::bad_request, e.code(), e.what(), e.field()));
    }
    if (!j.is_object())
        return r.send(error_response(req, http::status::bad_request, "bad_json", "body: must be a JSON object", "body"));
    auto p = state.ponds->find(name);
    if (!p) return no_pond();
    try {
        auto imp = parse_impulse_fields(j);
        return r.send(json_response(req, http::status::created, p->add_impulse(imp, 0)));
    } catch (const proto_error& e) {
        return r.send(error_response(req, e));
    }
}

} // namespace pond
