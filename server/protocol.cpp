// protocol.cpp: validation of protocol v1 client messages and the small
// encoders the server replies with (see protocol.h).
#include "protocol.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace pond {
namespace {

std::string fmt_num(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    // Prefer the short form when it round-trips.
    char shortbuf[64];
    std::snprintf(shortbuf, sizeof shortbuf, "%g", v);
    return std::strtod(shortbuf, nullptr) == v ? shortbuf : buf;
}

std::string shown(const nlohmann::json& v) { return shown_json(v); }

std::string dump_safe(const nlohmann::json& j) {
    return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

[[noreturn]] void bad(const std::string& field, const std::string& why) {
    throw proto_error("bad_request", field, field + ": " + why);
}

double number_in(const nlohmann::json& j, const std::string& key, double lo, double hi) {
    const auto& v = j.at(key);
    if (!v.is_number()) bad(key, "must be a number, got " + shown(v));
    double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
        bad(key, "must be in [" + fmt_num(lo) + ", " + fmt_num(hi) + "], got " + fmt_num(x));
    return x;
}

int int_in(const nlohmann::json& j, const std::string& key, int lo, int hi) {
    const auto& v = j.at(key);
    if (!v.is_number_integer() && !(v.is_number_float() && std::floor(v.get<double>()) == v.get<double>()))
        bad(key, "must be an integer, got " + shown(v));
    double x = v.get<double>();
    if (x < lo || x > hi)
        bad(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + fmt_num(x));
    return static_cast<int>(x);
}

void only_keys(const nlohmann::json& j, std::initializer_list<std::string_view> a,
               std::initializer_list<std::string_view> b = {}) {
    for (auto& [k, v] : j.items()) {
        bool ok = false;
        for (auto x : a) ok = ok || k == x;
        for (auto x : b) ok = ok || k == x;
        if (!ok) bad(k, "unknown field");
        (void)v;
    }
}

view_request parse_view_fields(const nlohmann::json& j, int max_fps) {
    view_request r;
    if (j.contains("view")) {
        const auto& v = j.at("view");
        if (v == "caustics") r.v = view::caustics;
        else if (v == "height") r.v = view::height;
        else if (v == "scene") r.v = view::scene;
        else bad("view", "must be \"caustics\", \"height\" or \"scene\", got " + shown(v));
    }
    if (j.contains("camera")) {
        try {
            r.camera = parse_camera(j.at("camera"));
        } catch (const scene_error& e) {
            bad(e.path(), e.reason());
        }
    }
    if (j.contains("size")) r.size = int_in(j, "size", min_live_frame_side, max_live_frame_side);
    if (j.contains("fps")) r.fps = int_in(j, "fps", 1, max_fps);
    return r;
}

} // namespace

std::string_view to_string(frame_encoding e) { return e == frame_encoding::ramp8 ? "ramp8" : "rgb"; }

bool json_too_deep(std::string_view text, int max_depth) {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (char c : text) {
        if (in_string) {
            if (escaped) escaped = false;
            else if (c == '\\') escaped = true;
            else if (c == '"') in_string = false;
        } else if (c == '"') {
            in_string = true;
        } else if (c == '[' || c == '{') {
            if (++depth > max_depth) return true;
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
    return false;
}

nlohmann::json parse_client_json(std::string_view text, const std::string& what, const std::string& field) {
    if (json_too_deep(text))
        throw proto_error("bad_json", field,
                          what + ": JSON nested deeper than " + std::to_string(max_json_depth) + " levels");
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) throw proto_error("bad_json", field, what + ": not valid JSON");
    return j;
}

bool valid_utf8(std::string_view s) {
    std::size_t i = 0;
    while (i < s.size()) {
        auto c = static_cast<unsigned char>(s[i]);
        if (c < 0x80) {
            ++i;
            continue;
        }
        int n;
        std::uint32_t cp;
        if ((c & 0xE0) == 0xC0) n = 1, cp = c & 0x1F;
        else if ((c & 0xF0) == 0xE0) n = 2, cp = c & 0x0F;
        else if ((c & 0xF8) == 0xF0) n = 3, cp = c & 0x07;
        else return false;
        if (i + static_cast<std::size_t>(n) >= s.size()) return false; // truncated sequence
        for (int k = 1; k <= n; ++k) {
            auto d = static_cast<unsigned char>(s[i + k]);
            if ((d & 0xC0) != 0x80) return false;
            cp = cp << 6 | (d & 0x3F);
        }
        static constexpr std::uint32_t min_cp[] = {0, 0x80, 0x800, 0x10000};
        if (cp < min_cp[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
        i += static_cast<std::size_t>(n) + 1;
    }
    return true;
}

std::string clip_utf8(std::string_view s, std::size_t max) {
    if (s.size() <= max) return std::string(s);
    std::size_t n = max >= 3 ? max - 3 : 0;
    // Back off continuation bytes (10xxxxxx) so that the cut falls before a lead byte.
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    return std::string(s.substr(0, n)) + "...";
}

std::string shown_json(const nlohmann::json& v) {
    if (v.is_array()) return v.empty() ? "an empty array" : "an array of " + std::to_string(v.size());
    if (v.is_object()) return v.empty() ? "an empty object" : "an object of " + std::to_string(v.size()) + " fields";
    if (v.is_string()) {
        // Quote a clipped copy: the cut keeps whole characters, and bytes
        // that are not UTF-8 become U+FFFD instead of throwing.
        std::string s = dump_safe(nlohmann::json(clip_utf8(v.get_ref<const std::string&>(), 38)));
        return s;
    }
    if (v.is_number_float() && !std::isfinite(v.get<double>()))
        return std::isnan(v.get<double>()) ? "NaN" : (v.get<double>() > 0 ? "Infinity" : "-Infinity");
    return clip_utf8(dump_safe(v), 40);
}

impulse_request parse_impulse_fields(const nlohmann::json& j,
                                     std::initializer_list<std::string_view> allowed) {
    only_keys(j, {"x", "y", "strength", "tag"}, allowed);
    impulse_request r;
    if (!j.contains("x")) bad("x", "is required");
    if (!j.contains("y")) bad("y", "is required");
    r.x = number_in(j, "x", 0, 1);
    r.y = number_in(j, "y", 0, 1);
    if (j.contains("strength")) r.strength = number_in(j, "strength", -10, 10);
    if (j.contains("tag")) {
        const auto& t = j.at("tag");
        if (!t.is_number_integer()) bad("tag", "must be an integer, got " + shown(t));
        r.tag = t.get<std::int64_t>();
    }
    return r;
}

client_message parse_client_message(std::string_view text, int max_fps) {
    if (json_too_deep(text))
        throw proto_error("bad_json", "",
                          "message: JSON nested deeper than " + std::to_string(max_json_depth) + " levels");
    nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) throw proto_error("bad_json", "", "message is not valid JSON");
    if (!j.is_object()) throw proto_error("bad_request", "", "message must be a JSON object");
    if (!j.contains("type")) bad("type", "is required");
    const auto& t = j.at("type");
    if (!t.is_string()) bad("type", "must be a string, got " + shown(t));
    std::string type = t.get<std::string>();
    client_message m;
    if (type == "hello") {
        m.type = client_type::hello;
        only_keys(j, {"type", "version", "token", "view", "size", "fps", "camera", "encoding"});
        if (!j.contains("version")) bad("version", "is required");
        if (j.at("version") != protocol_version)
            throw proto_error("unsupported_version", "version",
                              "version: this server speaks version 1, got " + shown(j.at("version")));
        if (j.contains("token")) {
            if (!j.at("token").is_string()) bad("token", "must be a string");
            m.token = j.at("token").get<std::string>();
        }
        if (j.contains("encoding")) {
            const auto& e = j.at("encoding");
            if (e == "rgb") m.encoding = frame_encoding::rgb;
            else if (e == "ramp8") m.encoding = frame_encoding::ramp8;
            else bad("encoding", "must be \"rgb\" or \"ramp8\", got " + shown(e));
        }
        m.view = parse_view_fields(j, max_fps);
    } else if (type == "impulse") {
        m.type = client_type::impulse;
        m.imp = parse_impulse_fields(j, {"type"});
    } else if (type == "scene") {
        m.type = client_type::scene;
        only_keys(j, {"type", "scene"});
        if (!j.contains("scene")) bad("scene", "is required");
        if (!j.at("scene").is_object()) bad("scene", "must be an object, got " + shown(j.at("scene")));
        m.scene_patch = j.at("scene");
    } else if (type == "view") {
        m.type = client_type::view;
        only_keys(j, {"type", "view", "size", "fps", "camera"});
        m.view = parse_view_fields(j, max_fps);
    } else if (type == "ack") {
        m.type = client_type::ack;
        only_keys(j, {"type", "frame"});
        if (!j.contains("frame")) bad("frame", "is required");
        const auto& f = j.at("frame");
        if (!f.is_number_unsigned() && !(f.is_number_integer() && f.get<std::int64_t>() >= 0))
            bad("frame", "must be a non-negative integer, got " + shown(f));
        m.frame = f.get<std::uint64_t>();
    } else if (type == "pause" || type == "resume") {
        m.type = type == "pause" ? client_type::pause : client_type::resume;
        only_keys(j, {"type"});
    } else {
        bad("type", "must be one of hello, impulse, scene, view, ack, pause, resume; got " + shown(t));
    }
    return m;
}

std::string ws_error_json(const std::string& code, const std::string& message,
                          const std::string& field) {
    nlohmann::json j = {{"type", "error"}, {"code", code}, {"message", message}, {"field", field}};
    return dump_safe(j);
}

std::string rest_error_json(const std::string& code, const std::string& message,
                            const std::string& field) {
    nlohmann::json j = {{"error", {{"code", code}, {"message", message}, {"field", field}}}};
    return dump_safe(j);
}

std::string pack_frame(const nlohmann::json& meta, std::string_view png) {
    std::string m = meta.dump();
    std::string out;
    out.reserve(4 + m.size() + png.size());
    auto n = static_cast<std::uint32_t>(m.size());
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xff));
    out += m;
    out.append(png.data(), png.size());
    return out;
}

std::string base64_encode(std::string_view in) {
    static constexpr char digits[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((in.size() + 2) / 3 * 4);
    for (std::size_t k = 0; k < in.size(); k += 3) {
        const std::size_t n = std::min<std::size_t>(3, in.size() - k);
        std::uint32_t v = 0;
        for (std::size_t i = 0; i < 3; ++i)
            v = v << 8 | (i < n ? static_cast<unsigned char>(in[k + i]) : 0u);
        for (std::size_t i = 0; i < 4; ++i) out += i <= n ? digits[(v >> (18 - 6 * i)) & 63] : '=';
    }
    return out;
}

std::string base64_decode(std::string_view in) {
    auto val = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+' || c == '-') return 62;
        if (c == '/' || c == '_') return 63;
        return -1;
    };
    std::string out;
    out.reserve(in.size() * 3 / 4);
    std::uint32_t acc = 0;
    int bits = 0;
    bool padding = false;
    for (char c : in) {
        if (c == '=') { padding = true; continue; }
        if (c == '\n' || c == '\r' || c == ' ') continue;
        int v = val(c);
        if (v < 0 || padding)
            throw proto_error("bad_request", "heightfield", "heightfield: not valid base64");
        acc = (acc << 6) | static_cast<std::uint32_t>(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(static_cast<char>((acc >> bits) & 0xff));
        }
    }
    return out;
}

field parse_heightfield(const nlohmann::json& j, int max_grid) {
    field f;
    if (j.is_string()) {
        std::string bytes = base64_decode(j.get<std::string>());
        try {
            f = decode_npy(bytes);
        } catch (const std::exception& e) {
            throw proto_error("bad_request", "heightfield", std::string("heightfield: ") + e.what());
        }
    } else if (j.is_array()) {
        int n = static_cast<int>(j.size());
        if (n < 1 || n > max_grid)
            bad("heightfield", "must have 1.." + std::to_string(max_grid) + " rows, got " + std::to_string(n));
        f = field(n);
        for (int r = 0; r < n; ++r) {
            const auto& row = j[static_cast<std::size_t>(r)];
            std::string rf = "heightfield[" + std::to_string(r) + "]";
            if (!row.is_array() || static_cast<int>(row.size()) != n)
                bad(rf, "must be an array of " + std::to_string(n) + " numbers (the field is square)");
            for (int c = 0; c < n; ++c) {
                const auto& v = row[static_cast<std::size_t>(c)];
                if (!v.is_number()) bad(rf + "[" + std::to_string(c) + "]", "must be a number, got " + shown(v));
                f.at(c, r) = v.get<float>();
            }
        }
    } else {
        bad("heightfield", "must be a base64 .npy string or an N x N array of numbers");
    }
    if (f.n < 1 || f.n > max_grid)
        bad("heightfield", "grid must be 1.." + std::to_string(max_grid) + ", got " + std::to_string(f.n));
    for (float v : f.v)
        if (!std::isfinite(v)) bad("heightfield", "must be finite everywhere");
    return f;
}

std::string shown_number(double v, int significant) {
    char b[48];
    std::snprintf(b, sizeof b, "%.*g", significant, v);
    return b;
}

std::string ascii_lower(std::string_view s) {
    std::string o(s);
    for (auto& c : o) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return o;
}

bool percent_decode(std::string_view in, std::string& out, bool plus_is_space) {
    out.clear();
    out.reserve(in.size());
    auto hex = [](char c) -> int {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    };
    for (std::size_t i = 0; i < in.size(); ++i) {
        char c = in[i];
        if (c == '%') {
            if (i + 2 >= in.size()) return false;
            int a = hex(in[i + 1]), b = hex(in[i + 2]);
            if (a < 0 || b < 0) return false;
            out.push_back(static_cast<char>(a * 16 + b));
            i += 2;
        } else if (c == '+' && plus_is_space) {
            out.push_back(' ');
        } else {
            out.push_back(c);
        }
    }
    return true;
}

bool parse_query(std::string_view q, std::vector<query_param>& out) {
    while (!q.empty()) {
        auto amp = q.find('&');
        std::string_view item = q.substr(0, amp);
        q = amp == std::string_view::npos ? std::string_view{} : q.substr(amp + 1);
        if (item.empty()) continue;
        auto eq = item.find('=');
        query_param p;
        if (!percent_decode(item.substr(0, eq), p.key, true)) return false;
        if (eq != std::string_view::npos && !percent_decode(item.substr(eq + 1), p.value, true)) return false;
        if (!valid_utf8(p.key) || !valid_utf8(p.value)) return false;
        out.push_back(std::move(p));
    }
    return true;
}

const query_param* find_param(const std::vector<query_param>& q, std::string_view key) {
    for (auto& p : q)
        if (p.key == key) return &p;
    return nullptr;
}

std::string static_path_error(const std::string& raw_path, std::string& path) {
    if (!percent_decode(raw_path, path, false) || path.empty() || path[0] != '/' ||
        path.find('\0') != std::string::npos || path.find('\\') != std::string::npos)
        return "path: not a valid file path";
    for (std::size_t i = 0; i < path.size();) {
        auto j = path.find('/', i);
        std::string seg = path.substr(i, j == std::string::npos ? std::string::npos : j - i);
        if (seg == ".." || (!seg.empty() && seg[0] == '.' && seg != ".")) return "path: '..' and hidden files are not served";
        if (j == std::string::npos) break;
        i = j + 1;
    }
    return "";
}

} // namespace pond
