// view.h: the `scene` view, a perspective look into the pool (issue 9; the
// seed's Fig. 2). Per pixel the eye ray meets the heightfield (a march over
// the slab |z| <= max|h|, then a secant refinement), refracts by Snell into
// the water and ends on the floor (textured with the caustics view of the
// frame) or a wall; the sky it reflects is mixed in by Fresnel. The deck (a
// white coping, then paving) surrounds the pool; `cutaway` removes the walls
// on the camera's side and the deck, so that the water's side shows.
//
// This is the CPU tracer, the oracle of the GL pass (render/gl/passes/
// scene_view.glsl follows it line by line). Pure C++, no GL.
//
// Usage:
//   view_setup v = make_view_setup(s, s.camera, f.h, {512, 384});
//   std::vector<float> rgb = trace_view(v, f.h, floor_rgb);  // floor_rgb: N x N RGB8
//   rgb8_image img = to_rgb8(rgb, v.width, v.height);
#pragma once

#include "field.h"
#include "scene.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pond {

// The views of a frame: its caustics (E), its heightfield (h), and the scene
// view traced here (render/output.h encodes each).
enum class view { caustics, height, scene };
bool parse_view(std::string_view s, view& out); // "caustics" | "height" | "scene"
std::string_view to_string(view v);

struct view_size {
    int width = 512, height = 384;
};
inline constexpr int min_view_side = 16, max_view_side = 2048;
// "WxH" with each side in [min_view_side, max_view_side]; nullopt otherwise
// (the caller names its field in the message: view_size_error).
std::optional<view_size> parse_view_size(const std::string& text);
std::string view_size_error(const std::string& field, const std::string& got);

// Everything the tracer needs besides the two fields; the GL pass takes the
// same numbers as uniforms.
struct view_setup {
    int width = 0, height = 0;
    std::array<double, 3> eye{}, forward{}, right{}, up{}; // world, metres; unit vectors
    double tan_half_fov = 0, aspect = 1;
    double width_m = 1, depth = 0.3, delta = 1; // W, D, cell size
    int n = 1;
    double h_bound = 0;     // max |h|: the surface lies in |z| <= h_bound
    double rim_height = 0;  // the deck's height above the mean water level
    double rim_width = 0;   // the white coping's width
    bool cutaway = false;
    std::array<bool, 4> wall{}; // x = 0, x = W, y = 0, y = W: drawn (cutaway drops the near ones)
    double n1 = 1, n2 = 1.333;
    bool fresnel = true;
    double extinction = 0;  // 1/m along the eye's path under water (0: absorption off)
    std::array<double, 3> sun{}; // toward the light, -Li
    bool light_arrow = false;    // the seed's Fig. 2: the light's direction as an arrow
    std::array<double, 3> arrow_tip{}; // its tip, above the pool's centre; it runs from there toward the light
    int max_steps = 96;     // the surface march's step cap
};

// The camera orbits the pond's centre (W/2, W/2, -min(D, W)/4) at `distance`
// pond widths; the eye never goes below the deck.
view_setup make_view_setup(const scene& s, const camera_desc& c, const field& h, view_size size);

// Display RGB per pixel (3 floats, nominally [0, 1]), rows top to bottom.
// floor_rgb: the floor's texture, N x N RGB8 (the caustics view of the frame).
// One ray a pixel, then a second pass: a pixel that stands out of its eight
// neighbours by more than resolve_levels is traced again at resolve_offsets
// and the five averaged (no isolated pixel where three surfaces meet in one).
std::vector<float> trace_view(const view_setup& v, const field& h, const std::uint8_t* floor_rgb);
inline constexpr int resolve_levels = 8;
inline constexpr std::array<std::array<float, 2>, 4> resolve_offsets{
    {{0.1875f, -0.5625f}, {0.5625f, 0.1875f}, {-0.1875f, 0.5625f}, {-0.5625f, -0.1875f}}}; // a rotated grid
                                                                                          // 1.5 pixels wide
// Whether pixel (i, j) of an RGB8 image (width x height x 3) is more than
// resolve_levels (any channel) outside the range of its eight neighbours;
// never on the image's border.
bool stands_out(const std::uint8_t* levels, int width, int height, int i, int j);
// One pixel (column i, row j), its first ray only: the tests' probe.
std::array<float, 3> trace_pixel(const view_setup& v, const field& h, const std::uint8_t* floor_rgb,
                                 int i, int j);
// The eye ray through pixel (i, j), unit length.
std::array<double, 3> eye_ray(const view_setup& v, double i, double j);

rgb8_image to_rgb8(const std::vector<float>& rgb, int width, int height);

} // namespace pond
