// render_args.cpp: a REST render's arguments (see render_args.h). The order
// of the checks is the order of the answers a client sees: the body, then
// format, view and size, then the scene, then the grid limit.
#include "render_args.h"

#include "output.h"

namespace pond {
namespace {

// Takes the string member `key` out of the scene object (it is not a scene field).
void take_string(nlohmann::json& j, const char* key, const char* expected, std::string& out) {
    if (!j.contains(key)) return;
    auto& v = j[key];
    if (!v.is_string()) throw proto_error("bad_request", key, std::string(key) + ": must be " + expected);
    out = v.get<std::string>();
    j.erase(key);
}

} // namespace

render_args parse_render_args(const render_inputs& in, const server_limits& lim) {
    std::string format_s, view_s = "caustics", size_s;
    if (in.accept.find("application/x-npy") != std::string_view::npos) format_s = "npy";
    nlohmann::json scene_json = nlohmann::json::object();
    render_args a;
    if (in.post) {
        scene_json = parse_client_json(in.body, "body", "body");
        if (!scene_json.is_object()) throw proto_error("bad_request", "body", "body: must be a JSON object (a scene)");
        take_string(scene_json, "format", "a string", format_s);
        take_string(scene_json, "view", "a string", view_s);
        take_string(scene_json, "size", "a string \"WxH\"", size_s); // the scene view's
        if (scene_json.contains("heightfield")) {
            a.heightfield = parse_heightfield(scene_json["heightfield"], lim.rest_max_grid);
            scene_json.erase("heightfield");
        }
    } else if (in.query) {
        static const std::pair<const char*, const char*> aliases[] = {
            {"elevation", "light.elevation"}, {"azimuth", "light.azimuth"},
            {"irradiance", "light.irradiance"}, {"pattern", "light.pattern"},
            {"scattering", "water.scattering"}, {"extinction", "water.extinction"},
            {"ior", "water.ior"}};
        for (auto& p : *in.query) {
            if (p.key == "token") continue;
            if (p.key == "format" || p.key == "view" || p.key == "size") {
                (p.key == "format" ? format_s : p.key == "view" ? view_s : size_s) = p.value;
                continue;
            }
            std::string key = p.key;
            for (auto& [alias, full] : aliases)
                if (key == alias) key = full;
            try {
                set_scene_value(scene_json, key + "=" + p.value);
            } catch (const scene_error& e) {
                throw proto_error("bad_request", p.key, p.key + ": " + e.reason());
            } catch (const std::exception& e) {
                throw proto_error("bad_request", p.key, p.key + ": " + e.what());
            }
        }
    }
    if (format_s.empty()) format_s = "png";
    if (!parse_format(format_s, a.fmt))
        throw proto_error("bad_request", "format",
                          "format: must be png, png-index, png16 or npy, got '" + clip_utf8(format_s, 40) + "'");
    if (!parse_view(view_s, a.v))
        throw proto_error("bad_request", "view",
                          "view: must be caustics, height or scene, got '" + clip_utf8(view_s, 40) + "'");
    if (std::string e = view_format_error(a.v, a.fmt); !e.empty()) throw proto_error("bad_request", "format", e);
    if (!size_s.empty()) {
        auto parsed = parse_view_size(size_s);
        if (!parsed) throw proto_error("bad_request", "size", view_size_error("size", clip_utf8(size_s, 40)));
        a.size = *parsed;
    }
    try {
        a.s = parse_scene(scene_json, parse_options{});
    } catch (const scene_error& e) {
        throw proto_error("bad_request", e.path(), e.what());
    }
    if (!a.heightfield && a.s.grid > lim.rest_max_grid)
        throw proto_error("bad_request", "grid",
                          "grid: REST renders allow at most " + std::to_string(lim.rest_max_grid) + ", got " +
                              std::to_string(a.s.grid));
    return a;
}

} // namespace pond
