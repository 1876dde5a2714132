// access.cpp: who may ask: the bearer token and the Origin rule (see
// responses.h; docs/server.md "Who may connect").
#include "responses.h"

#include "session_util.h"

namespace pond {
namespace {

// The authority of an Origin ("http://host:port/..." -> "host:port"), default ports dropped.
std::string origin_authority(std::string_view origin) {
    auto p = origin.find("://");
    if (p == std::string_view::npos) return {};
    std::string scheme = ascii_lower(origin.substr(0, p));
    std::string a = ascii_lower(origin.substr(p + 3));
    a = a.substr(0, a.find('/'));
    if (scheme == "http" && a.size() > 3 && a.ends_with(":80")) a.resize(a.size() - 3);
    if (scheme == "https" && a.size() > 4 && a.ends_with(":443")) a.resize(a.size() - 4);
    return a;
}

} // namespace

bool authorized(const handler_context& cx, const http_request& req, const std::vector<query_param>& query,
                const responder& r) {
    const std::string& token = cx.state.cfg.token;
    if (token.empty()) return true;
    auto h = req[http::field::authorization];
    std::string_view hv(h.data(), h.size());
    if (hv.size() > 7 && ascii_lower(hv.substr(0, 7)) == "bearer " && token_ok(token, hv.substr(7))) return true;
    if (auto* t = find_param(query, "token"); t && token_ok(token, t->value)) return true;
    r.send(error_response(req, http::status::unauthorized, "unauthorized",
                          "Authorization: a Bearer token is required", "Authorization"));
    return false;
}

bool origin_allowed(const server_config& cfg, std::string_view origin, std::string_view host) {
    if (origin.empty()) return true; // not a browser: no Origin header at all
    for (auto& a : cfg.allowed_origins)
        if (a == "*" || a == origin) return true;
    std::string h = ascii_lower(host);
    if (h.ends_with(":80")) h.resize(h.size() - 3);
    std::string o = origin_authority(origin);
    return !o.empty() && o == h;
}

} // namespace pond
