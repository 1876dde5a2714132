// image.h: what leaves the renderer: tone-mapped 8-bit PNG, 16-bit grey PNG
// and float32 .npy (MODEL.md section 7), plus reading .npy back.
#pragma once

#include "../core/backend.h"
#include "../core/field.h"
#include "../core/view.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pond {

class io_error : public std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Display parameters of the 8-bit ramp.
struct display_desc {
    double exposure = 1.0;
    double gamma = 2.2;
    bool stretch = false; // auto contrast: map the frame's [p1, p99] of v onto the ramp
};

enum class view { caustics, height, scene };

// v = E / E_flat -> RGB8 on a water-tinted ramp (rows top to bottom, j = 0 first).
std::vector<std::uint8_t> tonemap_caustics(const field& e, double e_flat, const display_desc& d);
// The heightfield on a grey-blue ramp, +-scale metres mapped to the ends.
std::vector<std::uint8_t> tonemap_height(const field& h, double scale);
// round(v * 16384), clamped to [0, 65535].
std::vector<std::uint16_t> grey16_from(const field& e, double e_flat);

// The height view's scale: max |h| over the finite samples (at least 1e-9 m),
// mapped to the ramp's ends by tonemap_height and to png16's ends.
double height_scale(const field& h);
// Bilinear resize of an n x n RGB8 image to size x size (pixel centres aligned).
std::vector<std::uint8_t> resize_rgb8(const std::vector<std::uint8_t>& rgb, int n, int size);

std::string encode_png_rgb8(int width, int height, const std::uint8_t* rgb);
std::string encode_png_grey16(int width, int height, const std::uint16_t* grey);
struct png_image {
    int width = 0, height = 0, channels = 0, bit_depth = 0;
    std::vector<std::uint16_t> samples; // row-major, channels interleaved
};
png_image decode_png(std::string_view bytes);

// Output formats: 8-bit tone-mapped PNG, 16-bit grey PNG, float32 .npy.
enum class format { png, png16, npy };
bool parse_format(std::string_view s, format& out); // "png" | "png16" | "npy"
std::string_view to_string(format f);
std::string_view content_type(format f); // image/png or application/x-npy
bool parse_view(std::string_view s, view& out); // "caustics" | "height" | "scene"
std::string_view to_string(view v);

// The one encoder of a frame, used by the CLI and the server alike, so that a
// REST render and `pond render` of the same scene are the same bytes.
// caustics: E (png: tone-mapped; png16: round(v 16384); npy: W/m^2).
// height: h (png: grey-blue ramp over +-max|h|; png16: round((h/max|h| + 1) 32767.5); npy: m).
// scene: needs the scene and a camera: render_scene_view() then encode_image();
// encode_view throws io_error for it.
std::string encode_view(const frame& f, view v, format fmt, const display_desc& d = {});

// The scene view (core/view.h) on the CPU: the floor textured with f's
// caustics view (tonemap_caustics with d), traced from camera c. The GL
// backend has its own pass (render/scene_view.h picks one).
rgb8_image render_scene_view_cpu(const frame& f, const scene& s, const camera_desc& c, view_size size,
                                 const display_desc& d = {});
// A scene view image to bytes: png only (an 8-bit colour image); png16 and
// npy throw io_error naming the format.
std::string encode_image(const rgb8_image& img, format fmt);
// Checks that a view can be written in a format: the scene view only as png.
// Returns an empty string when it can, else the reason ("format: ...").
std::string view_format_error(view v, format fmt);

// .npy float32 (<f4), shape (N, N), C order.
std::string encode_npy(const field& f);
field decode_npy(std::string_view bytes); // accepts <f4 and <f8; square 2D only
void write_file_atomic(const std::string& path, std::string_view bytes);
std::string read_file(const std::string& path, std::size_t max_bytes = 1u << 30);

} // namespace pond
