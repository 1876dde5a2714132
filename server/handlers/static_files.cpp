// static_files.cpp: the web client's files under --web DIR: GET and HEAD,
// the path guard (protocol.h static_path_error), a canonical path that must
// stay under the root, and a content type by extension.
#include "handlers.h"

#include "metrics.h"
#include "responses.h"

#include <filesystem>
#include <fstream>

namespace pond {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t max_static_file = 64u << 20;

std::string mime_type(const std::string& path) {
    auto dot = path.rfind('.');
    std::string ext = dot == std::string::npos ? "" : ascii_lower(path.substr(dot + 1));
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

} // namespace

void handle_static(const handler_context& cx, const http_request& req, std::string_view raw_path,
                   const responder& r) {
    const std::string& root = cx.state.web_dir;
    auto not_found = [&](const char* why) {
        r.send(error_response(req, http::status::not_found, "not_found", why, "path"));
    };
    if (root.empty()) return not_found("path: no web client is configured (--web DIR)");
    std::string path;
    if (std::string e = static_path_error(std::string(raw_path), path); !e.empty())
        return r.send(error_response(req, http::status::bad_request, "bad_request", e, "path"));
    if (path.back() == '/') path += "index.html";
    std::error_code ec;
    fs::path full = fs::weakly_canonical(fs::path(root) / path.substr(1), ec);
    if (!ec && fs::is_directory(full, ec)) full /= "index.html";
    std::string fs_str = full.string();
    if (ec || fs_str.compare(0, root.size() + 1, root + "/") != 0) return not_found("path: no such file");
    std::ifstream in(full, std::ios::binary);
    auto size = fs::file_size(full, ec);
    if (!in || ec || !fs::is_regular_file(full, ec)) return not_found("path: no such file");
    if (size > max_static_file) return not_found("path: file too large to serve");
    http_response res{http::status::ok, req.version()};
    res.set(http::field::content_type, mime_type(fs_str));
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.keep_alive(req.keep_alive());
    if (req.method() == http::verb::head) {
        res.content_length(size); // the file's length, the file not read: the session sends no body
        return r.send(std::move(res));
    }
    std::string body(size, '\0');
    in.read(body.data(), static_cast<std::streamsize>(size));
    res.body() = std::move(body);
    r.send(std::move(res));
}

} // namespace pond
