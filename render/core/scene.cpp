// scene.cpp: JSON <-> scene, with a validator whose every message names the
// field path and the reason. The same rules are published in
// proto/scene.schema.json (tests/core/schema_test holds the two together).
// Over 400 lines: every field's rule and message is here, in one place.
#include "scene.h"

#include "pattern.h"
#include "plan.h"

#include <cmath>
#include <nlohmann/json.hpp>

namespace pond {

using nlohmann::json;

std::string_view to_string(method m) {
    switch (m) {
    case method::reference: return "reference";
    case method::exact: return "exact";
    case method::splat: return "splat";
    case method::paper: return "paper";
    case method::paper8: return "paper8";
    }
    return "?";
}

std::string_view to_string(accuracy_level a) {
    switch (a) {
    case accuracy_level::none: return "none";
    case accuracy_level::fast: return "fast";
    case accuracy_level::balanced: return "balanced";
    case accuracy_level::exact: return "exact";
    }
    return "?";
}

bool parse_method(std::string_view s, method& out) {
    for (method m : all_methods)
        if (to_string(m) == s) {
            out = m;
            return true;
        }
    return false;
}

std::vector<impulse> default_impulses() {
    // Three pebbles: two rings crossing and a late, inverted drop near the middle.
    return {{0.32, 0.40, 0.0, 1.0}, {0.68, 0.62, 0.35, 1.0}, {0.52, 0.30, 0.8, -0.8}};
}

namespace {

std::string type_name(const json& v) {
    if (v.is_string()) return "string";
    if (v.is_boolean()) return "boolean";
    if (v.is_number()) return "number";
    if (v.is_null()) return "null";
    if (v.is_array()) return "array";
    return "object";
}

// A value quoted in an error message. Arrays and objects are named, not
// dumped (a deeply nested one would recurse once a level); strings are cut on
// a UTF-8 character boundary, and bytes that are not UTF-8 become U+FFFD
// (the strict dump() throws type_error 316 on them).
std::string shown(const json& v) {
    if (v.is_number_float() && !std::isfinite(v.get<double>()))
        return std::isnan(v.get<double>()) ? "NaN" : (v.get<double>() > 0 ? "Infinity" : "-Infinity");
    if (v.is_array()) return v.empty() ? "an empty array" : "an array of " + std::to_string(v.size());
    if (v.is_object()) return v.empty() ? "an empty object" : "an object of " + std::to_string(v.size()) + " fields";
    auto clip = [](const std::string& s, std::size_t max) {
        if (s.size() <= max) return s;
        std::size_t n = max - 3;
        while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
        return s.substr(0, n) + "...";
    };
    if (v.is_string())
        return json(clip(v.get_ref<const std::string&>(), 38)).dump(-1, ' ', false, json::error_handler_t::replace);
    return clip(v.dump(-1, ' ', false, json::error_handler_t::replace), 40);
}

std::string join(const std::string& prefix, const std::string& key) {
    return prefix.empty() ? key : key.empty() ? prefix : prefix + "." + key;
}

// An interval [lo, hi], either end open.
struct range {
    double lo, hi;
    bool lo_open = false, hi_open = false;
    bool contains(double x) const {
        return (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
    }
    std::string text() const {
        auto num = [](double x) {
            json j = x;
            if (x == std::floor(x) && std::fabs(x) < 1e15) j = static_cast<long long>(x);
            return j.dump();
        };
        if (hi == INFINITY) return lo_open ? "> " + num(lo) : ">= " + num(lo);
        return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
    }
};

double number(const json& v, const std::string& path, range r) {
    if (!v.is_number()) throw scene_error(path, "must be a number, got " + type_name(v));
    double x = v.get<double>();
    if (!std::isfinite(x)) throw scene_error(path, "must be finite, got " + shown(v));
    if (!r.contains(x)) {
        std::string rule = r.text();
        throw scene_error(path, (rule[0] == '>' ? "must be " : "must be in ") + rule + ", got " + shown(v));
    }
    return x;
}

int integer(const json& v, const std::string& path, int lo, int hi) {
    if (!v.is_number()) throw scene_error(path, "must be an integer, got " + type_name(v));
    double x = v.get<double>();
    if (!std::isfinite(x) || x != std::floor(x))
        throw scene_error(path, "must be an integer, got " + shown(v));
    if (x < lo || x > hi)
        throw scene_error(path, "must be an integer in [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "], got " + shown(v));
    return static_cast<int>(x);
}

bool boolean(const json& v, const std::string& path) {
    if (!v.is_boolean()) throw scene_error(path, "must be a boolean, got " + type_name(v));
    return v.get<bool>();
}

const json& object(const json& v, const std::string& path) {
    if (!v.is_object()) throw scene_error(path, "must be an object, got " + type_name(v));
    return v;
}

[[noreturn]] void unknown(const std::string& path) { throw scene_error(path, "unknown key"); }

constexpr range positive{0, INFINITY, true, true};

void apply_light(light_desc& l, const json& j, const std::string& p, const parse_options& opt) {
    for (auto& [k, v] : object(j, p).items()) {
        std::string path = join(p, k);
        if (k == "elevation") l.elevation = number(v, path, {0, 90, true});
        else if (k == "azimuth") l.azimuth = number(v, path, {-360, 360});
        else if (k == "irradiance") l.irradiance = number(v, path, {0, 1e6});
        else if (k == "pattern") {
            if (v.is_null()) {
                l.pattern = "none";
                continue;
            }
            if (!v.is_string()) throw scene_error(path, "must be a string, got " + type_name(v));
            std::string name = v.get<std::string>();
            bool file = name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0;
            if (file && !opt.allow_pattern_files)
                throw scene_error(path, "files are not accepted here; use one of none, spot, leaves");
            if (!file && !is_builtin_pattern(name))
                throw scene_error(path, "must be one of none, spot, leaves (or a .npy file on the "
                                        "command line), got " + shown(v));
            l.pattern = name;
        } else unknown(path);
    }
}

void apply_waves(waves_desc& w, const json& j, const std::string& p) {
    for (auto& [k, v] : object(j, p).items()) {
        std::string path = join(p, k);
        if (k == "amplitude") w.amplitude = number(v, path, {0, 1});
        else if (k == "alpha") w.alpha = number(v, path, {0, 1e4});
        else if (k == "beta") w.beta = number(v, path, {0, 1e3});
        else if (k == "wavenumber") w.wavenumber = number(v, path, {0, 1e5, true});
        else if (k == "omega") w.omega = number(v, path, {0, 1e5});
        else if (k == "speed") w.speed = number(v, path, {0, 1e3, true});
        else if (k == "reflection_order")
            w.reflection_order = integer(v, path, 0, scene_limits::max_reflection_order);
        else unknown(path);
    }
}

void apply_effects(effects_desc& e, const json& j, const std::string& p) {
    for (auto& [k, v] : object(j, p).items()) {
        std::string path = join(p, k);
        if (k == "fresnel") e.fresnel = boolean(v, path);
        else if (k == "scattering") e.scattering = boolean(v, path);
        else if (k == "absorption") e.absorption = boolean(v, path);
        else if (k == "reflections") e.reflections = boolean(v, path);
        else if (k == "light_pattern") e.light_pattern = boolean(v, path);
        else unknown(path);
    }
}

void apply_camera(camera_desc& c, const json& j, const std::string& p) {
    for (auto& [k, v] : object(j, p).items()) {
        std::string path = join(p, k);
        if (k == "yaw") c.yaw = number(v, path, {-360, 360});
        else if (k == "pitch") c.pitch = number(v, path, {2, 90});
        else if (k == "distance") c.distance = number(v, path, {0.3, 20});
        else if (k == "fov") c.fov = number(v, path, {5, 120});
        else if (k == "cutaway") c.cutaway = boolean(v, path);
        else if (k == "light_arrow") c.light_arrow = boolean(v, path);
        else unknown(path);
    }
}

// The rules of one impulse's numbers (x and y are checked against the
// pond's width in validate_scene()).
constexpr range impulse_xy{-INFINITY, INFINITY}, impulse_t{0, 1e9}, impulse_strength{-100, 100};

// One impulse; an error's path is relative to it ("x", "t"): the caller
// names the impulse, and makes that path only for an error.
impulse parse_impulse(const json& o) {
    impulse im;
    bool has_x = false, has_y = false;
    for (auto& [k, x] : object(o, "").items()) {
        if (k == "x") im.x = number(x, k, impulse_xy), has_x = true;
        else if (k == "y") im.y = number(x, k, impulse_xy), has_y = true;
        else if (k == "t") im.t = number(x, k, impulse_t);
        else if (k == "strength") im.strength = number(x, k, impulse_strength);
        else unknown(k);
    }
    if (!has_x) throw scene_error("x", "is required");
    if (!has_y) throw scene_error("y", "is required");
    return im;
}

std::string impulse_path(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

std::vector<impulse> parse_impulses(const json& v, const std::string& path) {
    if (!v.is_array()) throw scene_error(path, "must be an array, got " + type_name(v));
    if (v.size() > scene_limits::max_impulses)
        throw scene_error(path, "at most " + std::to_string(scene_limits::max_impulses) +
                                    " impulses, got " + std::to_string(v.size()));
    std::vector<impulse> out;
    out.reserve(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) {
        try {
            out.push_back(parse_impulse(v[i]));
        } catch (const scene_error& e) {
            throw scene_error(join(impulse_path(path, i), e.path()), e.reason());
        }
    }
    return out;
}

void apply(scene& s, const json& j, const parse_options& opt) {
    if (object(j, "").contains("method") && j.contains("accuracy"))
        throw scene_error("accuracy", "give either method or accuracy, not both");
    for (auto& [k, v] : j.items()) {
        if (k == "grid") s.grid = integer(v, k, 1, scene_limits::max_grid);
        else if (k == "width") s.width = number(v, k, {0, 1000, true});
        else if (k == "depth") s.depth = number(v, k, {1e-4, 100});
        else if (k == "time") s.time = number(v, k, {0, 1e9});
        else if (k == "method") {
            if (!v.is_string()) throw scene_error(k, "must be a string, got " + type_name(v));
            if (!parse_method(v.get<std::string>(), s.meth))
                throw scene_error(k, "must be one of reference, exact, splat, paper, paper8, got " +
                                         shown(v));
            s.accuracy = accuracy_level::none;
        } else if (k == "accuracy") {
            std::string a = v.is_string() ? v.get<std::string>() : "";
            if (a == "fast") s.accuracy = accuracy_level::fast;
            else if (a == "balanced") s.accuracy = accuracy_level::balanced;
            else if (a == "exact") s.accuracy = accuracy_level::exact;
            else if (!v.is_string()) throw scene_error(k, "must be a string, got " + type_name(v));
            else throw scene_error(k, "must be one of fast, balanced, exact, got " + shown(v));
        } else if (k == "refine") {
            std::string r = v.is_string() ? v.get<std::string>() : "";
            if (r == "none") s.refine.reset();
            else if (r == "exact") s.refine = method::exact;
            else if (r == "reference") s.refine = method::reference;
            else if (!v.is_string()) throw scene_error(k, "must be a string, got " + type_name(v));
            else throw scene_error(k, "must be one of exact, reference, none, got " + shown(v));
        } else if (k == "kernel") {
            s.kernel = integer(v, k, 1, scene_limits::max_kernel);
            if (s.kernel % 2 == 0) throw scene_error(k, "must be odd, got " + shown(v));
        } else if (k == "light") apply_light(s.light, v, k, opt);
        else if (k == "air") {
            for (auto& [k2, v2] : object(v, k).items()) {
                if (k2 == "ior") s.air_ior = number(v2, "air.ior", {1, 4});
                else unknown("air." + k2);
            }
        } else if (k == "water") {
            for (auto& [k2, v2] : object(v, k).items()) {
                std::string path = "water." + k2;
                if (k2 == "ior") s.water_ior = number(v2, path, {1, 4});
                else if (k2 == "scattering") s.scattering = number(v2, path, positive);
                else if (k2 == "extinction") s.extinction = number(v2, path, {0, 1e4});
                else unknown(path);
            }
        } else if (k == "effects") apply_effects(s.effects, v, k);
        else if (k == "waves") apply_waves(s.waves, v, k);
        else if (k == "impulses") s.impulses = parse_impulses(v, k);
        else if (k == "camera") apply_camera(s.camera, v, k);
        else unknown(k);
    }
}

} // namespace

void validate_scene(const scene& s, const parse_options& opt) {
    // Re-run every per-field rule through the JSON form, then the cross-field
    // ones. The impulses are checked here by the same rules without a JSON
    // copy of each (the error, when there is one, is parse_impulses' own).
    scene head = s;
    head.impulses.clear();
    scene check;
    apply(check, to_json(head), opt);
    if (s.impulses.size() > scene_limits::max_impulses)
        throw scene_error("impulses", "at most " + std::to_string(scene_limits::max_impulses) + " impulses, got " +
                                          std::to_string(s.impulses.size()));
    auto ok = [](double x, range r) { return std::isfinite(x) && r.contains(x); };
    for (std::size_t i = 0; i < s.impulses.size(); ++i) {
        const impulse& im = s.impulses[i];
        if (ok(im.x, impulse_xy) && ok(im.y, impulse_xy) && ok(im.t, impulse_t) && ok(im.strength, impulse_strength))
            continue;
        try {
            parse_impulse({{"x", im.x}, {"y", im.y}, {"t", im.t}, {"strength", im.strength}}); // throws its error
        } catch (const scene_error& e) {
            throw scene_error(join(impulse_path("impulses", i), e.path()), e.reason());
        }
    }
    const range inside{0, s.width};
    for (std::size_t i = 0; i < s.impulses.size(); ++i) {
        const impulse& im = s.impulses[i];
        std::string ip = impulse_path("impulses", i);
        if (!inside.contains(im.x))
            throw scene_error(ip + ".x", "must be inside the pond, in " + inside.text() + ", got " +
                                             shown(json(im.x)));
        if (!inside.contains(im.y))
            throw scene_error(ip + ".y", "must be inside the pond, in " + inside.text() + ", got " +
                                             shown(json(im.y)));
    }
}

scene apply_scene_patch(const scene& base, const json& patch, const parse_options& opt) {
    scene s = base;
    apply(s, patch, opt);
    validate_scene(s, opt);
    if (s.accuracy != accuracy_level::none) s.meth = method_for(s, s.accuracy);
    return s;
}

scene parse_scene(const json& j, const parse_options& opt) {
    return apply_scene_patch(scene{}, j, opt);
}

json to_json(const scene& s) {
    json imp = json::array();
    for (const impulse& i : s.impulses)
        imp.push_back({{"x", i.x}, {"y", i.y}, {"t", i.t}, {"strength", i.strength}});
    json out = {
        {"grid", s.grid},
        {"width", s.width},
        {"depth", s.depth},
        {"time", s.time},
        {"method", std::string(to_string(s.meth))},
        {"kernel", s.kernel},
        {"light",
         {{"elevation", s.light.elevation},
          {"azimuth", s.light.azimuth},
          {"irradiance", s.light.irradiance},
          {"pattern", s.light.pattern}}},
        {"air", {{"ior", s.air_ior}}},
        {"water", {{"ior", s.water_ior}, {"scattering", s.scattering}, {"extinction", s.extinction}}},
        {"effects",
         {{"fresnel", s.effects.fresnel},
          {"scattering", s.effects.scattering},
          {"absorption", s.effects.absorption},
          {"reflections", s.effects.reflections},
          {"light_pattern", s.effects.light_pattern}}},
        {"waves",
         {{"amplitude", s.waves.amplitude},
          {"alpha", s.waves.alpha},
          {"beta", s.waves.beta},
          {"wavenumber", s.waves.wavenumber},
          {"omega", s.waves.omega},
          {"speed", s.waves.speed},
          {"reflection_order", s.waves.reflection_order}}},
        {"impulses", imp},
        {"camera", to_json(s.camera)},
        {"refine", s.refine ? std::string(to_string(*s.refine)) : std::string("none")},
    };
    // A scene that asked for an accuracy keeps asking for it; the frame's plan
    // says which method that chose.
    if (s.accuracy != accuracy_level::none) {
        out.erase("method");
        out["accuracy"] = std::string(to_string(s.accuracy));
    }
    return out;
}

camera_desc parse_camera(const json& j, const camera_desc& base, const std::string& prefix) {
    camera_desc c = base;
    apply_camera(c, j, prefix);
    return c;
}

json to_json(const camera_desc& c) {
    return {{"yaw", c.yaw}, {"pitch", c.pitch}, {"distance", c.distance}, {"fov", c.fov},
            {"cutaway", c.cutaway},
            {"light_arrow", c.light_arrow}};
}

void set_scene_value(json& j, std::string_view assignment) {
    auto eq = assignment.find('=');
    if (eq == std::string_view::npos || eq == 0)
        throw scene_error("", "--set takes key.path=value, got '" + std::string(assignment) + "'");
    std::string key(assignment.substr(0, eq));
    std::string text(assignment.substr(eq + 1));
    json value = json::parse(text, nullptr, false);
    if (value.is_discarded()) value = text; // a bare word is a string
    json* node = &j;
    std::size_t start = 0;
    while (true) {
        auto dot = key.find('.', start);
        std::string part = key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
        if (part.empty()) throw scene_error(key, "empty path component");
        if (!node->is_object()) *node = json::object();
        if (dot == std::string::npos) {
            (*node)[part] = value;
            return;
        }
        node = &(*node)[part];
        start = dot + 1;
    }
}

} // namespace pond
