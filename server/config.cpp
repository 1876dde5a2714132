// config.cpp: builds a server_config from defaults, a JSON file, POND_*
// environment variables and command-line flags, in that order.
#include "server.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string_view>

namespace pond {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& why) {
    throw std::runtime_error(where + ": " + why);
}

void parse_listen(server_config& c, const std::string& v, const std::string& where) {
    auto colon = v.rfind(':');
    if (colon == std::string::npos) fail(where, "must be HOST:PORT, got '" + v + "'");
    std::string host = v.substr(0, colon);
    std::string port = v.substr(colon + 1);
    if (host.size() >= 2 && host.front() == '[' && host.back() == ']')
        host = host.substr(1, host.size() - 2);
    if (host.empty()) fail(where, "host is empty in '" + v + "'");
    char* end = nullptr;
    long p = std::strtol(port.c_str(), &end, 10);
    if (port.empty() || *end != '\0' || p < 0 || p > 65535)
        fail(where, "port must be 0..65535, got '" + port + "'");
    c.host = host;
    c.port = static_cast<unsigned short>(p);
}

void check_backend(const std::string& b, const std::string& where) {
    if (b != "auto" && b != "gl" && b != "cpu")
        fail(where, "must be one of auto, gl, cpu; got '" + b + "'");
}

long parse_int(const std::string& v, const std::string& where, long lo, long hi) {
    char* end = nullptr;
    long x = std::strtol(v.c_str(), &end, 10);
    if (v.empty() || *end != '\0' || x < lo || x > hi)
        fail(where, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                        "], got '" + v + "'");
    return x;
}

std::vector<std::string> split_commas(const std::string& v) {
    std::vector<std::string> out;
    std::stringstream ss(v);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

template <class T> void read_num(const nlohmann::json& j, const char* key, T& out, double lo,
                                 double hi, const std::string& where) {
    if (!j.contains(key)) return;
    const auto& v = j.at(key);
    if (!v.is_number()) fail(where + "." + key, "must be a number");
    double x = v.get<double>();
    if (!(x >= lo && x <= hi))
        fail(where + "." + key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out = static_cast<T>(x);
}

std::string read_str(const nlohmann::json& j, const char* key, const std::string& where) {
    const auto& v = j.at(key);
    if (!v.is_string()) fail(where + "." + key, "must be a string");
    return v.get<std::string>();
}

void apply_file(server_config& c, const std::string& path) {
    std::ifstream in(path);
    if (!in) fail(path, "cannot open the config file");
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
        fail(path, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) fail(path, "must be a JSON object");
    for (auto& [k, v] : j.items()) {
        std::string w = path + ": " + k;
        if (k == "listen") parse_listen(c, read_str(j, "listen", path), w);
        else if (k == "backend") check_backend(c.backend = read_str(j, "backend", path), w);
        else if (k == "token") c.token = read_str(j, "token", path);
        else if (k == "no_auth") {
            if (!v.is_boolean()) fail(w, "must be true or false");
            c.no_auth = v.get<bool>();
        }
        else if (k == "web_dir") c.web_dir = read_str(j, "web_dir", path);
        else if (k == "threads") read_num(j, "threads", c.threads, 1, 64, path);
        else if (k == "allowed_origins") {
            if (!v.is_array()) fail(w, "must be an array of strings");
            c.allowed_origins.clear();
            for (auto& o : v) {
                if (!o.is_string()) fail(w, "must be an array of strings");
                c.allowed_origins.push_back(o.get<std::string>());
            }
        } else if (k == "limits") {
            if (!v.is_object()) fail(w, "must be an object");
            auto& l = c.limits;
            std::string lw = path + ": limits";
            for (auto& [lk, lv] : v.items()) {
                static const char* known[] = {"ws_max_message", "rest_max_body", "rest_max_grid",
                                              "live_max_grid", "max_viewers", "impulse_rate",
                                              "max_pond_impulses", "max_fps", "default_fps",
                                              "rest_queue", "rest_threads", "error_burst", "error_window_s",
                                              "pond_linger_s", "shutdown_grace_s", "http_timeout_s",
                                              "ws_idle_timeout_s", "rest_deadline_s", "rest_max_source_cells",
                                              "rest_max_pairs", "live_max_source_cells", "live_max_pairs",
                                              "live_slice_ms"};
                bool ok = false;
                for (auto* kk : known) ok = ok || lk == kk;
                if (!ok) fail(lw + "." + lk, "unknown key");
                (void)lv;
            }
            read_num(v, "ws_max_message", l.ws_max_message, 64, 1 << 20, lw);
            read_num(v, "rest_max_body", l.rest_max_body, 1024, 1 << 30, lw);
            read_num(v, "rest_max_grid", l.rest_max_grid, 1, 4096, lw);
            read_num(v, "live_max_grid", l.live_max_grid, 1, 4096, lw);
            read_num(v, "max_viewers", l.max_viewers, 1, 100000, lw);
            read_num(v, "impulse_rate", l.impulse_rate, 0.1, 1e6, lw);
            read_num(v, "max_pond_impulses", l.max_pond_impulses, 1, 16384, lw);
            read_num(v, "max_fps", l.max_fps, 1, 240, lw);
            read_num(v, "default_fps", l.default_fps, 1, 240, lw);
            read_num(v, "rest_queue", l.rest_queue, 1, 10000, lw);
            read_num(v, "rest_threads", l.rest_threads, 1, 64, lw);
            read_num(v, "error_burst", l.error_burst, 1, 100000, lw);
            read_num(v, "error_window_s", l.error_window_s, 0.1, 3600, lw);
            read_num(v, "pond_linger_s", l.pond_linger_s, 0, 86400, lw);
            read_num(v, "shutdown_grace_s", l.shutdown_grace_s, 0.1, 60, lw);
            read_num(v, "http_timeout_s", l.http_timeout_s, 0.1, 3600, lw);
            read_num(v, "ws_idle_timeout_s", l.ws_idle_timeout_s, 0.2, 86400, lw);
            read_num(v, "rest_deadline_s", l.rest_deadline_s, 0.1, 86400, lw);
            read_num(v, "rest_max_source_cells", l.rest_max_source_cells, 1, 1e15, lw);
            read_num(v, "rest_max_pairs", l.rest_max_pairs, 1, 1e15, lw);
            read_num(v, "live_max_source_cells", l.live_max_source_cells, 1, 1e15, lw);
            read_num(v, "live_max_pairs", l.live_max_pairs, 1, 1e15, lw);
            read_num(v, "live_slice_ms", l.live_slice_ms, 1, 1e6, lw);
        } else fail(w, "unknown key");
    }
}

const char* env(const char* name) {
    const char* v = std::getenv(name);
    return v && *v ? v : nullptr;
}

} // namespace

std::string server_usage() {
    return "usage: pond serve [--config FILE] [--listen HOST:PORT] [--backend auto|gl|cpu]\n"
           "                  [--token T | --no-auth] [--web DIR] [--allow-origin ORIGIN]...\n"
           "                  [--threads N] [--max-viewers N] [--fps N]\n"
           "  --config FILE     JSON file: {listen, backend, token, no_auth, web_dir, threads,\n"
           "                    allowed_origins: [..], limits: {..}} (docs/server.md)\n"
           "  --listen          address to bind, default 127.0.0.1:8080; port 0 picks one\n"
           "  --backend         renderer: auto (GL when a context can be made), gl, cpu\n"
           "  --token           shared token required on /api/*, /metrics and /ws; without\n"
           "                    one, a bind beyond loopback makes a random token and logs\n"
           "                    the URL that carries it\n"
           "  --no-auth         beyond loopback, no token: anyone who reaches the port may\n"
           "                    render and join any pond (logged as a warning)\n"
           "  --web             static web client served at /, default ./web\n"
           "  --allow-origin    WebSocket Origin allowed besides the same host ('*': any)\n"
           "environment: POND_CONFIG POND_LISTEN POND_BACKEND POND_TOKEN POND_NO_AUTH=1 POND_WEB_DIR\n"
           "             POND_ALLOWED_ORIGINS (comma separated) POND_THREADS POND_MAX_VIEWERS\n";
}

server_config load_server_config(int argc, char** argv) {
    server_config c;
    std::vector<std::string> args(argv, argv + argc);
    auto value = [&](std::size_t& i) -> std::string {
        if (i + 1 >= args.size()) fail(args[i], "needs a value");
        return args[++i];
    };

    // The file first (flag or environment), so everything else overrides it.
    std::string file;
    if (auto* v = env("POND_CONFIG")) file = v;
    for (std::size_t i = 0; i < args.size(); ++i)
        if (args[i] == "--config") file = value(i);
    if (!file.empty()) apply_file(c, file);

    if (auto* v = env("POND_LISTEN")) parse_listen(c, v, "POND_LISTEN");
    if (auto* v = env("POND_BACKEND")) check_backend(c.backend = v, "POND_BACKEND");
    if (auto* v = env("POND_TOKEN")) c.token = v;
    if (auto* v = env("POND_NO_AUTH")) {
        std::string b = v;
        if (b == "1" || b == "true") c.no_auth = true;
        else if (b == "0" || b == "false") c.no_auth = false;
        else fail("POND_NO_AUTH", "must be 1, true, 0 or false, got '" + b.substr(0, 40) + "'");
    }
    if (auto* v = env("POND_WEB_DIR")) c.web_dir = v;
    if (auto* v = env("POND_ALLOWED_ORIGINS")) c.allowed_origins = split_commas(v);
    if (auto* v = env("POND_THREADS")) c.threads = static_cast<int>(parse_int(v, "POND_THREADS", 1, 64));
    if (auto* v = env("POND_MAX_VIEWERS"))
        c.limits.max_viewers = static_cast<int>(parse_int(v, "POND_MAX_VIEWERS", 1, 100000));

    bool origins_from_flags = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& a = args[i];
        if (a == "--config") ++i;
        else if (a == "--listen") parse_listen(c, value(i), "--listen");
        else if (a == "--backend") check_backend(c.backend = value(i), "--backend");
        else if (a == "--token") c.token = value(i);
        else if (a == "--no-auth") c.no_auth = true;
        else if (a == "--web") c.web_dir = value(i);
        else if (a == "--threads") c.threads = static_cast<int>(parse_int(value(i), a, 1, 64));
        else if (a == "--max-viewers")
            c.limits.max_viewers = static_cast<int>(parse_int(value(i), a, 1, 100000));
        else if (a == "--fps")
            c.limits.default_fps = static_cast<int>(parse_int(value(i), a, 1, c.limits.max_fps));
        else if (a == "--allow-origin") {
            if (!origins_from_flags) c.allowed_origins.clear();
            origins_from_flags = true;
            c.allowed_origins.push_back(value(i));
        } else if (a == "-h" || a == "--help") c.show_help = true;
        else fail(a, "unknown option (pond serve --help)");
    }
    if (c.limits.default_fps > c.limits.max_fps) c.limits.default_fps = c.limits.max_fps;
    if (c.no_auth && !c.token.empty()) fail("--no-auth", "cannot go with a token (--token, POND_TOKEN or the file's token): give one or the other");
    return c;
}

} // namespace pond
