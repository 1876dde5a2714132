// http_session.cpp: the REST API, health, metrics, static files and the
// WebSocket upgrade (see http_session.h and proto/openapi.yaml).
#include "http_session.h"

#include "output.h"
#include "scene_view.h"

#include "log.h"
#include "metrics.h"
#include "session_util.h"
#include "websocket_session.h"

#include <boost/asio/dispatch.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/websocket.hpp>

#include <cctype>
#include <filesystem>
#include <fstream>

namespace pond {

namespace http = beast::http;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;

namespace {

constexpr std::size_t max_static_file = 64u << 20;

std::string lower(std::string_view s) {
    std::string o(s);
    for (auto& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return o;
}

std::string mime_type(const std::string& path) {
    auto dot = path.rfind('.');
    std::string ext = dot == std::string::npos ? "" : lower(path.substr(dot + 1));
    static const std::pair<const char*, const char*> table[] = {
        {"html", "text/html; charset=utf-8"}, {"htm", "text/html; charset=utf-8"},
        {"js", "text/javascript; charset=utf-8"}, {"mjs", "text/javascript; charset=utf-8"},
        {"css", "text/css; charset=utf-8"}, {"json", "application/json"}, {"map", "application/json"},
        {"txt", "text/plain; charset=utf-8"}, {"md", "text/markdown; charset=utf-8"},
        {"png", "image/png"}, {"jpg", "image/jpeg"}, {"jpeg", "image/jpeg"}, {"gif", "image/gif"},
        {"svg", "image/svg+xml"}, {"ico", "image/vnd.microsoft.icon"}, {"webp", "image/webp"},
        {"wasm", "application/wasm"}, {"woff", "font/woff"}, {"woff2", "font/woff2"},
        {"npy", "application/x-npy"}, {"yaml", "application/yaml"}};
    for (auto& [e, m] : table)
        if (ext == e) return m;
    return "application/octet-stream";
}

// The authority of an Origin ("http://host:port/..." -> "host:port"), default ports dropped.
std::string origin_authority(std::string_view origin) {
    auto p = origin.find("://");
    if (p == std::string_view::npos) return {};
    std::string scheme = lower(origin.substr(0, p));
    std::string a = lower(origin.substr(p + 3));
    a = a.substr(0, a.find('/'));
    if (scheme == "http" && a.size() > 3 && a.ends_with(":80")) a.resize(a.size() - 3);
    if (scheme == "https" && a.size() > 4 && a.ends_with(":443")) a.resize(a.size() - 4);
    return a;
}

bool origin_allowed(const server_config& cfg, std::string_view origin, std::string_view host) {
    if (origin.empty()) return true; // not a browser: no Origin header at all
    for (auto& a : cfg.allowed_origins)
        if (a == "*" || a == origin) return true;
    std::string h = lower(host);
    if (h.ends_with(":80")) h.resize(h.size() - 3);
    std::string o = origin_authority(origin);
    return !o.empty() && o == h;
}

http::status status_of(const std::string& code) {
    if (code == "rate_limited" || code == "pond_full") return http::status::too_many_requests;
    if (code == "not_found") return http::status::not_found;
    return http::status::bad_request;
}

struct rest_result {
    frame f;
    rgb8_image image; // the scene view
    std::string backend, error;
    double render_ms = 0;
};

} // namespace

std::chrono::steady_clock::duration http_session::io_timeout() const {
    return std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(state_->cfg.limits.http_timeout_s));
}

http_session::http_session(tcp::socket&& socket, std::shared_ptr<server_state> state)
    : stream_(std::move(socket)), state_(std::move(state)) {
    beast::error_code ec;
    auto ep = stream_.socket().remote_endpoint(ec);
    peer_ = ec ? "?" : ep.address().to_string() + ":" + std::to_string(ep.port());
}

http_session::~http_session() { state_->remove_session(session_id_); }

void http_session::run() {
    session_id_ = state_->add_session(weak_from_this());
    net::dispatch(stream_.get_executor(), beast::bind_front_handler(&http_session::do_read, shared_from_this()));
}

void http_session::shutdown() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
        self->stopping_ = true;
        if (!self->busy_) self->stream_.cancel(); // an idle keep-alive read ends now
    });
}

void http_session::do_read() {
    if (stopping_) return do_close();
    parser_.emplace();
    parser_->body_limit(state_->cfg.limits.rest_max_body);
    parser_->header_limit(16 * 1024);
    stream_.expires_after(io_timeout());
    http::async_read(stream_, buffer_, *parser_, beast::bind_front_handler(&http_session::on_read, shared_from_this()));
}

void http_session::on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream) return do_close();
    if (ec == http::error::body_limit || ec == http::error::header_limit) {
        request req;
        req.version(11);
        req.keep_alive(false);
        stopping_ = true;
        busy_ = true;
        linger_ = true;
        bool body = ec == http::error::body_limit;
        return send_error(req, body ? http::status::payload_too_large : http::status::request_header_fields_too_large,
                          "too_large",
                          body ? "body: larger than the limit of " + std::to_string(state_->cfg.limits.rest_max_body) +
                                     " bytes"
                               : "headers: larger than 16 KiB",
                          body ? "body" : "headers");
    }
    if (ec) {
        if (!quiet(ec)) {
            request req;
            req.version(11);
            req.keep_alive(false);
            stopping_ = true;
            busy_ = true;
            return send_error(req, http::status::bad_request, "bad_http", "request: " + ec.message(), "");
        }
        return do_close();
    }
    busy_ = true;
    handle(parser_->release());
}

void http_session::send(response&& res) {
    server_metrics().rest_response(static_cast<int>(res.result_int()));
    res.set(http::field::server, "pond");
    if (stopping_) res.keep_alive(false);
    res.prepare_payload();
    res_ = std::make_shared<response>(std::move(res));
    stream_.expires_after(io_timeout());
    http::async_write(stream_, *res_,
                      beast::bind_front_handler(&http_session::on_write, shared_from_this(), res_->need_eof()));
}

void http_session::on_write(bool close, beast::error_code ec, std::size_t) {
    busy_ = false;
    res_.reset();
    if (ec) {
        if (!quiet(ec)) log_line("http " + peer_ + ": write failed: " + ec.message());
        return;
    }
    if (close || stopping_) return do_close();
    do_read();
}

void http_session::do_close() {
    beast::error_code ec;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ec);
    if (!linger_ || ec) return;
    // Closing with unread data would reset the connection and could destroy the
    // error response in flight; read what the client still sends, for a while.
    drain_.resize(64 * 1024);
    stream_.expires_after(std::chrono::seconds(2));
    stream_.async_read_some(net::buffer(drain_), beast::bind_front_handler(&http_session::on_drain, shared_from_this()));
}

void http_session::on_drain(beast::error_code ec, std::size_t) {
    if (ec) return; // eof, timeout or reset: done
    stream_.async_read_some(net::buffer(drain_), beast::bind_front_handler(&http_session::on_drain, shared_from_this()));
}

void http_session::send_json(const request& req, http::status st, const nlohmann::json& j) {
    response res{st, req.version()};
    res.set(http::field::content_type, "application/json");
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(req.keep_alive());
    res.body() = j.dump();
    send(std::move(res));
}

void http_session::send_error(const request& req, http::status st, const std::string& code,
                              const std::string& message, const std::string& field) {
    server_metrics().error(code);
    response res{st, req.version()};
    res.set(http::field::content_type, "application/json");
    res.keep_alive(req.keep_alive());
    if (st == http::status::unauthorized) res.set(http::field::www_authenticate, "Bearer");
    if (st == http::status::service_unavailable || st == http::status::too_many_requests)
        res.set(http::field::retry_after, "1");
    res.body() = rest_error_json(code, message, field);
    send(std::move(res));
}

void http_session::handle(request&& req) {
    // Defence in depth: whatever a request makes throw, it gets a 500 and the
    // server keeps serving (an exception leaving an Asio handler ends the
    // network thread's run(); see also run_server).
    unsigned version = req.version();
    try {
        route(std::move(req));
    } catch (const std::exception& e) {
        log_line("error: http " + peer_ + ": internal error: " + clip_utf8(e.what(), 200));
        if (res_ || !stream_.socket().is_open()) return; // answered (or upgraded) already
        request like;
        like.version(version);
        like.keep_alive(false);
        stopping_ = true;
        send_error(like, http::status::internal_server_error, "internal_error",
                   "server: internal error while answering this request", "");
    }
}

void http_session::route(request&& req) {
    std::string_view target(req.target().data(), req.target().size());
    auto qm = target.find('?');
    std::string_view raw_path = target.substr(0, qm);
    std::string_view raw_query = qm == std::string_view::npos ? std::string_view{} : target.substr(qm + 1);
    std::vector<query_param> query;
    if (!parse_query(raw_query, query))
        return send_error(req, http::status::bad_request, "bad_request", "query: malformed percent escape or not UTF-8", "query");
    const auto method = req.method();
    const auto& cfg = state_->cfg;

    auto allow = [&](std::initializer_list<http::verb> verbs, const char* allow_header) {
        for (auto v : verbs)
            if (v == method) return true;
        response res{http::status::method_not_allowed, req.version()};
        res.set(http::field::content_type, "application/json");
        res.set(http::field::allow, allow_header);
        res.keep_alive(req.keep_alive());
        res.body() = rest_error_json("method_not_allowed",
                                     std::string(raw_path) + ": allows " + allow_header + ", not " +
                                         std::string(req.method_string()),
                                     "method");
        server_metrics().error("method_not_allowed");
        send(std::move(res));
        return false;
    };
    auto authorized = [&] {
        if (cfg.token.empty()) return true;
        auto h = req[http::field::authorization];
        std::string_view hv(h.data(), h.size());
        if (hv.size() > 7 && lower(hv.substr(0, 7)) == "bearer " && token_ok(cfg.token, hv.substr(7))) return true;
        if (auto* t = find_param(query, "token"); t && token_ok(cfg.token, t->value)) return true;
        send_error(req, http::status::unauthorized, "unauthorized",
                   "Authorization: a Bearer token is required", "Authorization");
        return false;
    };

    if (raw_path == "/ws") return upgrade(std::move(req));
    if (raw_path == "/livez") {
        if (!allow({http::verb::get, http::verb::head}, "GET, HEAD")) return;
        return send_json(req, http::status::ok, {{"status", "ok"}});
    }
    if (raw_path == "/readyz") {
        if (!allow({http::verb::get, http::verb::head}, "GET, HEAD")) return;
        bool ok = state_->render->ready() && !state_->stopping;
        nlohmann::json j = {{"ready", ok},
                            {"backend", state_->render->backend_name()},
                            {"renderer", state_->render->renderer_name()}};
        if (!state_->render->note().empty()) j["note"] = state_->render->note();
        if (state_->stopping) j["reason"] = "stopping";
        else if (!ok) j["reason"] = "the backend is starting";
        return send_json(req, ok ? http::status::ok : http::status::service_unavailable, j);
    }
    if (raw_path == "/metrics") {
        if (!allow({http::verb::get}, "GET") || !authorized()) return;
        response res{http::status::ok, req.version()};
        res.set(http::field::content_type, "text/plain; version=0.0.4; charset=utf-8");
        res.keep_alive(req.keep_alive());
        res.body() = server_metrics().text(state_->render->backend_name());
        return send(std::move(res));
    }
    if (raw_path == "/api/v1/render") {
        if (!allow({http::verb::get, http::verb::post}, "GET, POST") || !authorized()) return;
        std::string format_s, view_s = "caustics", size_s;
        auto accept = req[http::field::accept];
        std::string_view acc(accept.data(), accept.size());
        if (acc.find("application/x-npy") != std::string_view::npos) format_s = "npy";
        nlohmann::json scene_json = nlohmann::json::object();
        std::optional<field> hf;
        if (method == http::verb::post) {
            try {
                scene_json = parse_client_json(req.body(), "body", "body");
            } catch (const proto_error& e) {
                return send_error(req, http::status::bad_request, e.code(), e.what(), e.field());
            }
            if (!scene_json.is_object())
                return send_error(req, http::status::bad_request, "bad_request", "body: must be a JSON object (a scene)", "body");
            if (scene_json.contains("format")) {
                auto& f = scene_json["format"];
                if (!f.is_string())
                    return send_error(req, http::status::bad_request, "bad_request", "format: must be a string", "format");
                format_s = f.get<std::string>();
                scene_json.erase("format");
            }
            if (scene_json.contains("view")) {
                auto& v = scene_json["view"];
                if (!v.is_string())
                    return send_error(req, http::status::bad_request, "bad_request", "view: must be a string", "view");
                view_s = v.get<std::string>();
                scene_json.erase("view");
            }
            if (scene_json.contains("size")) { // the scene view's "WxH"
                auto& z = scene_json["size"];
                if (!z.is_string())
                    return send_error(req, http::status::bad_request, "bad_request", "size: must be a string \"WxH\"", "size");
                size_s = z.get<std::string>();
                scene_json.erase("size");
            }
            if (scene_json.contains("heightfield")) {
                try {
                    hf = parse_heightfield(scene_json["heightfield"], cfg.limits.rest_max_grid);
                } catch (const proto_error& e) {
                    return send_error(req, status_of(e.code()), e.code(), e.what(), e.field());
                }
                scene_json.erase("heightfield");
            }
        } else {
            static const std::pair<const char*, const char*> aliases[] = {
                {"elevation", "light.elevation"}, {"azimuth", "light.azimuth"},
                {"irradiance", "light.irradiance"}, {"pattern", "light.pattern"},
                {"scattering", "water.scattering"}, {"extinction", "water.extinction"},
                {"ior", "water.ior"}};
            for (auto& p : query) {
                if (p.key == "token") continue;
                if (p.key == "format") {
                    format_s = p.value;
                    continue;
                }
                if (p.key == "view") {
                    view_s = p.value;
                    continue;
                }
                if (p.key == "size") {
                    size_s = p.value;
                    continue;
                }
                std::string key = p.key;
                for (auto& [a, full] : aliases)
                    if (key == a) key = full;
                try {
                    set_scene_value(scene_json, key + "=" + p.value);
                } catch (const scene_error& e) {
                    return send_error(req, http::status::bad_request, "bad_request", p.key + ": " + e.reason(), p.key);
                } catch (const std::exception& e) {
                    return send_error(req, http::status::bad_request, "bad_request", p.key + ": " + e.what(), p.key);
                }
            }
        }
        if (format_s.empty()) format_s = "png";
        format fmt;
        if (!parse_format(format_s, fmt))
            return send_error(req, http::status::bad_request, "bad_request",
                              "format: must be png, png16 or npy, got '" + clip_utf8(format_s, 40) + "'", "format");
        view v;
        if (!parse_view(view_s, v))
            return send_error(req, http::status::bad_request, "bad_request",
                              "view: must be caustics, height or scene, got '" + clip_utf8(view_s, 40) + "'", "view");
        if (std::string e = view_format_error(v, fmt); !e.empty())
            return send_error(req, http::status::bad_request, "bad_request", e, "format");
        view_size vs;
        if (!size_s.empty()) {
            auto parsed = parse_view_size(size_s);
            if (!parsed)
                return send_error(req, http::status::bad_request, "bad_request",
                                  view_size_error("size", clip_utf8(size_s, 40)), "size");
            vs = *parsed;
        }
        return rest_render(req, std::move(scene_json), fmt, v, std::move(hf), vs);
    }
    if (raw_path.starts_with("/api/v1/ponds")) {
        std::string rest(raw_path.substr(13));
        if (rest.empty() || rest == "/") {
            if (!allow({http::verb::get}, "GET") || !authorized()) return;
            nlohmann::json list = nlohmann::json::array();
            for (auto& p : state_->ponds->all()) list.push_back(p->summary(false));
            return send_json(req, http::status::ok, {{"ponds", list}});
        }
        if (rest[0] != '/') return send_error(req, http::status::not_found, "not_found", "path: no such resource", "path");
        rest = rest.substr(1);
        bool impulses = false;
        if (rest.ends_with("/impulses")) {
            impulses = true;
            rest.resize(rest.size() - 9);
        }
        std::string name;
        if (!percent_decode(rest, name, false))
            return send_error(req, http::status::bad_request, "bad_request", "pond: malformed percent escape", "pond");
        try {
            check_pond_name(name);
        } catch (const proto_error& e) {
            return send_error(req, http::status::bad_request, e.code(), e.what(), e.field());
        }
        if (!impulses) {
            if (!allow({http::verb::get}, "GET") || !authorized()) return;
            auto p = state_->ponds->find(name);
            if (!p) return send_error(req, http::status::not_found, "not_found", "pond: no pond named '" + name + "'", "pond");
            return send_json(req, http::status::ok, p->summary(true));
        }
        if (!allow({http::verb::post}, "POST") || !authorized()) return;
        std::string ip = peer_.substr(0, peer_.rfind(':'));
        if (!state_->take_rest_impulse(ip))
            return send_error(req, http::status::too_many_requests, "rate_limited",
                              "impulse: more than " + std::to_string(static_cast<int>(cfg.limits.impulse_rate)) +
                                  " impulses per second",
                              "");
        nlohmann::json j;
        try {
            j = parse_client_json(req.body(), "body", "body");
        } catch (const proto_error& e) {
            return send_error(req, http::status::bad_request, e.code(), e.what(), e.field());
        }
        if (!j.is_object())
            return send_error(req, http::status::bad_request, "bad_json", "body: must be a JSON object", "body");
        auto p = state_->ponds->find(name);
        if (!p) return send_error(req, http::status::not_found, "not_found", "pond: no pond named '" + name + "'", "pond");
        try {
            auto r = parse_impulse_fields(j);
            return send_json(req, http::status::created, p->add_impulse(r, 0));
        } catch (const proto_error& e) {
            return send_error(req, status_of(e.code()), e.code(), e.what(), e.field());
        }
    }
    if (raw_path.starts_with("/api/")) return send_error(req, http::status::not_found, "not_found", "path: no such endpoint", "path");
    if (!allow({http::verb::get, http::verb::head}, "GET, HEAD")) return;
    serve_static(req, std::string(raw_path));
}

void http_session::rest_render(const request& req, nlohmann::json scene_json, format fmt, view v,
                               std::optional<field> heightfield, view_size vs) {
    const auto& lim = state_->cfg.limits;
    scene s;
    try {
        s = parse_scene(scene_json, parse_options{});
    } catch (const scene_error& e) {
        return send_error(req, http::status::bad_request, "bad_request", e.what(), e.path());
    }
    if (!heightfield && s.grid > lim.rest_max_grid)
        return send_error(req, http::status::bad_request, "bad_request",
                          "grid: REST renders allow at most " + std::to_string(lim.rest_max_grid) + ", got " +
                              std::to_string(s.grid),
                          "grid");
    if (!state_->render->ready())
        return send_error(req, http::status::service_unavailable, "not_ready", "renderer: the backend is not up yet", "");
    // The tracked executor keeps io_context::run alive until the answer is posted back,
    // so a shutdown finishes in-flight renders.
    auto work = net::prefer(stream_.get_executor(), net::execution::outstanding_work.tracked);
    auto hf = std::make_shared<std::optional<field>>(std::move(heightfield));
    unsigned version = req.version();
    bool keep_alive = req.keep_alive();
    bool queued = state_->render->submit([self = shared_from_this(), s = std::move(s), hf, work, fmt, v, vs, version,
                                          keep_alive](backend& b) {
        auto r = std::make_shared<rest_result>();
        auto t0 = std::chrono::steady_clock::now();
        try {
            render_request rq;
            rq.s = s;
            if (*hf) rq.heightfield = &**hf;
            r->f = b.render(rq);
            if (v == view::scene) r->image = render_scene_view(b, r->f, s, s.camera, vs);
            r->backend = b.name();
        } catch (const std::exception& e) {
            r->error = e.what();
        }
        r->render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        net::post(work, [self, r, fmt, v, version, keep_alive, t0] {
            request like;
            like.version(version);
            like.keep_alive(keep_alive);
            if (!r->error.empty()) {
                log_line("error: REST render failed: " + r->error);
                return self->send_error(like, http::status::internal_server_error, "render_failed",
                                        "render: " + r->error, "");
            }
            const frame& f = r->f;
            int n = f.e.n;
            response res{http::status::ok, version};
            try {
                // What `pond render` writes for the same scene.
                res.body() = v == view::scene ? encode_image(r->image, fmt) : encode_view(f, v, fmt);
                res.set(http::field::content_type, std::string(content_type(fmt)));
            } catch (const std::exception& e) {
                return self->send_error(like, http::status::internal_server_error, "encode_failed",
                                        std::string("encode: ") + e.what(), "");
            }
            std::string passes;
            for (auto& p : f.times) {
                char b[64];
                std::snprintf(b, sizeof b, "%.3f", p.ms);
                passes += (passes.empty() ? "" : ", ") + p.name + "=" + b;
            }
            double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            server_metrics().rest_render(total_ms);
            res.set("X-Pond-Method", std::string(to_string(f.plan.meth)));
            res.set("X-Pond-Backend", r->backend);
            res.set("X-Pond-Grid", std::to_string(n));
            res.set("X-Pond-Format", std::string(to_string(fmt)));
            res.set("X-Pond-View", std::string(to_string(v)));
            res.set("X-Pond-Render-Ms", std::to_string(r->render_ms));
            res.set("X-Pond-Passes", passes);
            res.set(http::field::cache_control, "no-store");
            res.keep_alive(keep_alive);
            self->send(std::move(res));
        });
    });
    if (!queued)
        return send_error(req, http::status::service_unavailable, "busy",
                          "renderer: " + std::to_string(lim.rest_queue) + " renders are already waiting", "");
}

void http_session::serve_static(const request& req, const std::string& raw_path) {
    if (state_->web_dir.empty())
        return send_error(req, http::status::not_found, "not_found", "path: no web client is configured (--web DIR)", "path");
    std::string path;
    if (std::string e = static_path_error(raw_path, path); !e.empty())
        return send_error(req, http::status::bad_request, "bad_request", e, "path");
    if (path.back() == '/') path += "index.html";
    std::error_code ec;
    fs::path full = fs::weakly_canonical(fs::path(state_->web_dir) / path.substr(1), ec);
    if (!ec && fs::is_directory(full, ec)) full /= "index.html";
    std::string fs_str = full.string();
    if (ec || fs_str.compare(0, state_->web_dir.size() + 1, state_->web_dir + "/") != 0)
        return send_error(req, http::status::not_found, "not_found", "path: no such file", "path");
    std::ifstream in(full, std::ios::binary);
    auto size = fs::file_size(full, ec);
    if (!in || ec || !fs::is_regular_file(full, ec))
        return send_error(req, http::status::not_found, "not_found", "path: no such file", "path");
    if (size > max_static_file)
        return send_error(req, http::status::not_found, "not_found", "path: file too large to serve", "path");
    response res{http::status::ok, req.version()};
    res.set(http::field::content_type, mime_type(fs_str));
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.keep_alive(req.keep_alive());
    std::string body(size, '\0');
    in.read(body.data(), static_cast<std::streamsize>(size));
    if (req.method() == http::verb::head) {
        res.content_length(size);
        server_metrics().rest_response(200);
        res.set(http::field::server, "pond");
        res_ = std::make_shared<response>(std::move(res));
        stream_.expires_after(io_timeout());
        return http::async_write(stream_, *res_,
                                 beast::bind_front_handler(&http_session::on_write, shared_from_this(), res_->need_eof()));
    }
    res.body() = std::move(body);
    send(std::move(res));
}

void http_session::upgrade(request&& req) {
    const auto& cfg = state_->cfg;
    if (!websocket::is_upgrade(req))
        return send_error(req, http::status::bad_request, "upgrade_required", "/ws: a WebSocket upgrade is required", "");
    if (state_->stopping)
        return send_error(req, http::status::service_unavailable, "stopping", "server: stopping", "");
    auto origin = req[http::field::origin];
    auto host = req[http::field::host];
    if (!origin_allowed(cfg, std::string_view(origin.data(), origin.size()), std::string_view(host.data(), host.size()))) {
        std::string o = clip_utf8(std::string_view(origin.data(), origin.size()), 100);
        log_line("websocket from " + peer_ + " refused: Origin " + o + " not allowed");
        return send_error(req, http::status::forbidden, "forbidden_origin", "Origin: '" + o + "' is not allowed",
                          "Origin");
    }
    std::string_view target(req.target().data(), req.target().size());
    auto qm = target.find('?');
    std::vector<query_param> query;
    if (qm != std::string_view::npos && !parse_query(target.substr(qm + 1), query))
        return send_error(req, http::status::bad_request, "bad_request", "query: malformed percent escape or not UTF-8", "query");
    std::string pond_name = "default", token;
    if (auto* p = find_param(query, "pond")) pond_name = p->value;
    if (auto* t = find_param(query, "token")) token = t->value;
    try {
        check_pond_name(pond_name);
    } catch (const proto_error& e) {
        return send_error(req, http::status::bad_request, e.code(), e.what(), e.field());
    }
    if (!cfg.token.empty() && !token.empty() && !token_ok(cfg.token, token))
        return send_error(req, http::status::unauthorized, "unauthorized", "token: wrong", "token");
    if (++state_->viewers > cfg.limits.max_viewers) {
        --state_->viewers;
        return send_error(req, http::status::service_unavailable, "too_many_viewers",
                          "server: " + std::to_string(cfg.limits.max_viewers) + " viewers already", "");
    }
    stream_.expires_never(); // the websocket stream sets its own timeouts
    std::make_shared<websocket_session>(stream_.release_socket(), state_, pond_name, token, peer_)->run(std::move(req));
}

} // namespace pond
