// scene.h: everything that defines one frame of the pond (MODEL.md), parsed
// from JSON and validated field by field. Defaults live here and only here.
//
// Usage:
//   pond::scene s = pond::parse_scene(json);          // throws scene_error
//   pond::scene s2 = pond::apply_scene_patch(s, j);   // a partial update
//   nlohmann::json j = pond::to_json(s);               // round trip
#pragma once

#include "field.h"

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pond {

enum class method { reference, exact, splat, paper, paper8 };
// Accuracy as a request: the renderer picks the method (plan.h, method_for).
enum class accuracy_level { none, fast, balanced, exact };
std::string_view to_string(accuracy_level a);
inline constexpr method all_methods[] = {method::reference, method::exact, method::splat,
                                         method::paper, method::paper8};
std::string_view to_string(method m);
bool parse_method(std::string_view s, method& out);

// A user error in a scene: `path` names the field (`water.scattering`,
// `impulses[3].x`), `reason` says what is wrong with it.
class scene_error : public std::runtime_error {
  public:
    scene_error(std::string path, std::string reason)
        : std::runtime_error(path.empty() ? reason : path + ": " + reason), path_(std::move(path)),
          reason_(std::move(reason)) {}
    const std::string& path() const { return path_; }
    const std::string& reason() const { return reason_; }

  private:
    std::string path_;
    std::string reason_;
};

struct light_desc {
    double elevation = 90.0; // degrees above the horizon, (0, 90]
    double azimuth = 0.0;    // degrees from +x toward +y
    double irradiance = 1.0; // E0, W/m^2 on a plane normal to the beam
    std::string pattern = "none"; // none | spot | leaves | (CLI only) a .npy path
};

struct impulse {
    double x = 0.5, y = 0.5; // metres, inside the pond
    double t = 0.0;          // creation time, s
    double strength = 1.0;   // s (may be negative)
};

struct waves_desc {
    double amplitude = 0.004; // A, m
    double alpha = 8.0;       // damping behind the wavefront, 1/m
    double beta = 1.0;        // damping in time, 1/s
    double wavenumber = 60.0; // K, rad/m
    double omega = 30.0;      // rad/s
    double speed = 0.6;       // c, m/s
    int reflection_order = 1; // k: images with |a| + |b| <= k
};

struct effects_desc {
    bool fresnel = true;
    bool scattering = true;
    bool absorption = true;
    bool reflections = true;
    bool light_pattern = true;
};

// The camera of the `scene` view (render/core/view.h): an orbit about the
// pond's centre. It changes no caustic: only how the pool is looked at.
struct camera_desc {
    double yaw = -60.0;    // degrees: the camera's azimuth about the centre, from +x toward +y
    double pitch = 35.0;   // degrees above the water plane, [2, 90]; 90 looks straight down
    double distance = 1.8; // from the pond's centre, in pond widths W
    double fov = 45.0;     // vertical field of view, degrees
    bool cutaway = false;  // the seed's Fig. 2: near walls and deck removed, the water's side shown
    bool light_arrow = false; // the seed's Fig. 2: the light's direction as an arrow above the pool
};

// The pebbles a scene gets when it names no impulses: the "default pond".
std::vector<impulse> default_impulses();

struct scene {
    int grid = 256;     // N
    double width = 1.0; // W, m
    double depth = 0.3; // D, m
    double time = 1.2;  // t, s
    method meth = method::splat;
    accuracy_level accuracy = accuracy_level::none; // set: meth was chosen from it
    int kernel = 7;     // the paper's K (odd)
    light_desc light;
    double air_ior = 1.0;
    double water_ior = 1.333;
    double scattering = 1000.0; // a
    double extinction = 0.0;    // epsilon, 1/m
    effects_desc effects;
    waves_desc waves;
    std::vector<impulse> impulses = default_impulses();
    camera_desc camera;
    // Live ponds only: the method of the one frame a pond renders once it is
    // still (docs/live.md "Refined when still"); nullopt: none. exact or
    // reference. A single render ignores it.
    std::optional<method> refine = method::exact;
};

// Limits of the validator (also published in proto/scene.schema.json).
struct scene_limits {
    static constexpr int max_grid = 4096;
    static constexpr int max_kernel = 63;
    static constexpr int max_reflection_order = 16;
    static constexpr std::size_t max_impulses = 16384;
};

struct parse_options {
    // A light pattern may name a .npy file only where the caller trusts the
    // author of the scene (the CLI). A network client never names a file.
    bool allow_pattern_files = false;
};

// Parses a whole scene: every key optional, defaults as above; unknown keys,
// wrong types, NaN/inf and out-of-range values throw scene_error.
scene parse_scene(const nlohmann::json& j, const parse_options& opt = {});
// Applies a partial update (the same keys, any subset) on top of `base`.
scene apply_scene_patch(const scene& base, const nlohmann::json& patch,
                        const parse_options& opt = {});
// Re-checks cross-field rules (impulses inside the pond, ...) on a built scene.
void validate_scene(const scene& s, const parse_options& opt = {});
nlohmann::json to_json(const scene& s);
// The camera alone: parse a (partial) camera object on top of `base`; errors
// name the path under `prefix` ("camera.pitch").
camera_desc parse_camera(const nlohmann::json& j, const camera_desc& base = {},
                         const std::string& prefix = "camera");
nlohmann::json to_json(const camera_desc& c);

// Sets one value by dotted path from text, as the CLI's --set does
// (`water.scattering=300`, `effects.fresnel=false`, `method=exact`).
void set_scene_value(nlohmann::json& j, std::string_view assignment);

} // namespace pond
