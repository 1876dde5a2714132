// http_request.cpp: fuzz target for the HTTP request path. The bytes go
// through Beast's request_parser with the server's limits (http_session.cpp
// do_read: 1 MiB body, 16 KiB headers), then through what the handlers do
// with a parsed request, without a socket:
//   - the target split at '?', the query parser, percent_decode;
//   - /api/v1/render: the server's own parse_render_args (a POST body: JSON,
//     format, view, size, heightfield through parse_heightfield /
//     base64_decode / decode_npy, then parse_scene; or a GET query: aliases,
//     set_scene_value, parse_scene; then the grid limit);
//   - /api/v1/ponds/NAME[/impulses]: the name's percent_decode, a POST body
//     through parse_impulse_fields;
//   - anything else: the static file path guard (no "..", no hidden files).
// The query parser, the render arguments and the static path guard are the
// server's own (protocol.h, handlers/render_args.h); the ponds path's split
// is restated below (check_pond_name lives with the pond registry).
// Every refusal is serialised with rest_error_json, as send_error does.
// Invariants: only the exceptions the server catches are thrown; a static
// path that passes the guard stays inside the web root unless it starts
// with "//" (then only serve_static's prefix compare stops it); percent_decode and
// base64_decode invert their encoders.
#include "fuzz_check.h"

#include "core/scene.h"
#include "handlers/render_args.h"
#include "output.h"
#include "protocol.h"

#include <boost/beast/core/error.hpp>
#include <boost/beast/http.hpp>

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace http = boost::beast::http;

namespace {

using pond::parse_query; // the server's own query parser and static path guard (protocol.h)
using pond::query_param;

bool static_path_ok(const std::string& raw_path, std::string& path) {
    return pond::static_path_error(raw_path, path).empty();
}

std::string percent_encode(std::string_view s) {
    static const char* hex = "0123456789ABCDEF";
    std::string o;
    for (unsigned char c : s) o += '%', o += hex[c >> 4], o += hex[c & 15];
    return o;
}

std::string base64_encode(std::string_view s) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string o;
    std::size_t i = 0;
    for (; i + 2 < s.size(); i += 3) {
        unsigned v = (unsigned char)s[i] << 16 | (unsigned char)s[i + 1] << 8 | (unsigned char)s[i + 2];
        o += t[v >> 18], o += t[(v >> 12) & 63], o += t[(v >> 6) & 63], o += t[v & 63];
    }
    if (s.size() - i == 1) {
        unsigned v = (unsigned char)s[i] << 16;
        o += t[v >> 18], o += t[(v >> 12) & 63], o += "==";
    } else if (s.size() - i == 2) {
        unsigned v = (unsigned char)s[i] << 16 | (unsigned char)s[i + 1] << 8;
        o += t[v >> 18], o += t[(v >> 12) & 63], o += t[(v >> 6) & 63], o += '=';
    }
    return o;
}

// What send_error does with a message: the router answers every refusal so.
void refuse(const std::string& code, const std::string& message, const std::string& field) {
    // It serialises (bytes that are not UTF-8 become U+FFFD) into JSON that parses back.
    FUZZ_CHECK(!nlohmann::json::parse(pond::rest_error_json(code, message, field), nullptr, false).is_discarded());
}

// The router's body parse (parse_client_json: not JSON, or nested deeper than 64).
bool body_json(const std::string& body, nlohmann::json& j) {
    try {
        j = pond::parse_client_json(body, "body", "body");
        return true;
    } catch (const pond::proto_error& e) {
        FUZZ_CHECK(e.code() == "bad_json");
        refuse(e.code(), e.what(), e.field());
        return false;
    }
}

// /api/v1/render: the server's own argument parser (server/handlers/render_args.h).
void render(const http::request<http::string_body>& req, const std::vector<query_param>& query) {
    const pond::server_limits lim;
    auto accept = req[http::field::accept];
    pond::render_inputs in{req.method() == http::verb::post, req.body(),
                           std::string_view(accept.data(), accept.size()), &query};
    try {
        pond::render_args a = pond::parse_render_args(in, lim);
        FUZZ_CHECK(a.s.light.pattern == "none" || a.s.light.pattern == "spot" || a.s.light.pattern == "leaves");
        FUZZ_CHECK(pond::view_format_error(a.v, a.fmt).empty());
        if (a.heightfield) {
            const pond::field& hf = *a.heightfield;
            FUZZ_CHECK(hf.n >= 1 && hf.n <= lim.rest_max_grid && hf.size() == static_cast<std::size_t>(hf.n) * hf.n);
        } else {
            FUZZ_CHECK(a.s.grid >= 1 && a.s.grid <= lim.rest_max_grid);
        }
    } catch (const pond::proto_error& e) {
        refuse(e.code(), e.what(), e.field());
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    http::request_parser<http::string_body> parser;
    parser.body_limit(1u << 20);
    parser.header_limit(16 * 1024);
    parser.eager(true);
    boost::beast::error_code ec;
    std::size_t at = 0;
    while (at < size && !parser.is_done()) {
        std::size_t n = parser.put(boost::asio::const_buffer(data + at, size - at), ec);
        if (ec) return 0; // need_more at the end of the input, or a refused request
        if (n == 0) break;
        at += n;
    }
    if (!parser.is_done()) return 0;
    auto req = parser.release();

    std::string_view target(req.target().data(), req.target().size());
    auto qm = target.find('?');
    std::string raw_path(target.substr(0, qm));
    std::string_view raw_query = qm == std::string_view::npos ? std::string_view{} : target.substr(qm + 1);

    // percent_decode inverts an encoder (every byte escaped).
    std::string back;
    FUZZ_CHECK(pond::percent_decode(percent_encode(raw_path), back, false) && back == raw_path);
    // base64_decode inverts an encoder (the body as the bytes of a .npy).
    FUZZ_CHECK(pond::base64_decode(base64_encode(req.body())) == req.body());

    std::vector<query_param> query;
    if (!parse_query(raw_query, query)) return 0;

    if (raw_path == "/api/v1/render") {
        render(req, query);
        return 0;
    }
    if (raw_path.starts_with("/api/v1/ponds/")) {
        std::string rest = raw_path.substr(14);
        if (rest.ends_with("/impulses")) {
            rest.resize(rest.size() - 9);
            nlohmann::json j;
            if (body_json(req.body(), j) && j.is_object()) {
                try {
                    auto r = pond::parse_impulse_fields(j);
                    FUZZ_CHECK(r.x >= 0 && r.x <= 1 && r.y >= 0 && r.y <= 1);
                } catch (const pond::proto_error& e) {
                    refuse(e.code(), e.what(), e.field());
                }
            }
        }
        std::string name;
        (void)pond::percent_decode(rest, name, false);
        return 0;
    }
    if (raw_path.starts_with("/api/") || raw_path == "/ws") return 0;

    std::string path;
    if (!static_path_ok(raw_path, path)) return 0;
    // What passes the guard resolves inside the web root (lexically; the
    // server then also canonicalises and compares the prefix).
    namespace fs = std::filesystem;
    const fs::path root = "/srv/web";
    std::string full = (root / path.substr(1)).lexically_normal().string();
    if (full != "/srv/web" && !full.starts_with("/srv/web/")) {
        // The one way out: "//x" makes path.substr(1) absolute, and
        // fs::path's operator/ then drops the root. serve_static refuses it
        // only by its prefix compare after weakly_canonical; nothing else
        // may get here.
        FUZZ_CHECK(path.starts_with("//"));
    }
    return 0;
}
