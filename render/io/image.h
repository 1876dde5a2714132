// image.h: the encoders over fields and RGB8 images: 8-bit RGB, 8-bit grey
// (a ramp's index image) and 16-bit grey PNG, float32 .npy (MODEL.md section 7), reading both back, a resize,
// and atomic files. It knows no renderer: a frame's view to bytes is
// render/output.h, the tone ramps are core/tonemap.h.
#pragma once

#include "../core/field.h"

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pond {

class io_error : public std::runtime_error {
    using std::runtime_error::runtime_error;
};

// round(E / E_flat * 16384), clamped to [0, 65535] (E_flat <= 0 counts as 1).
std::vector<std::uint16_t> grey16_from(const field& e, double e_flat);
// round((h / scale + 1) 32767.5), clamped to [0, 65535]: +-scale to the ends.
std::vector<std::uint16_t> grey16_signed(const field& h, double scale);

// Bilinear resize of an n x n RGB8 image to size x size (pixel centres aligned).
std::vector<std::uint8_t> resize_rgb8(const std::vector<std::uint8_t>& rgb, int n, int size);
// The same over one 8-bit channel (a ramp's index image: positions on the ramp).
std::vector<std::uint8_t> resize_grey8(const std::vector<std::uint8_t>& grey, int n, int size);

// How a PNG is deflated. The defaults were chosen by measurement
// (docs/frames.md, `frame_bench`): the fewest bytes at no more than +0.5 ms
// of encode over the fastest setting, per kind of image.
enum class png_filter { none, sub, up, average, paeth, adaptive }; // adaptive: per row, least sum of |bytes|
struct png_settings {
    int level = 1;        // zlib 0..9
    int strategy = 3;     // Z_DEFAULT_STRATEGY 0, Z_FILTERED 1, Z_HUFFMAN_ONLY 2, Z_RLE 3
    png_filter filter = png_filter::up;
};
png_settings png_rgb8_defaults();  // colour images: the scene view, RGB frames
png_settings png_grey8_defaults(); // ramp index images
std::string_view to_string(png_filter f);

std::string encode_png_rgb8(int width, int height, const std::uint8_t* rgb);
std::string encode_png_rgb8(int width, int height, const std::uint8_t* rgb, const png_settings& s);
std::string encode_png_grey8(int width, int height, const std::uint8_t* grey);
std::string encode_png_grey8(int width, int height, const std::uint8_t* grey, const png_settings& s);
std::string encode_png_grey16(int width, int height, const std::uint16_t* grey);
struct png_image {
    int width = 0, height = 0, channels = 0, bit_depth = 0;
    std::vector<std::uint16_t> samples; // row-major, channels interleaved
};
png_image decode_png(std::string_view bytes);

// Output formats: 8-bit tone-mapped PNG, its ramp index as an 8-bit grey PNG,
// 16-bit grey PNG, float32 .npy.
enum class format { png, png_index, png16, npy };
bool parse_format(std::string_view s, format& out); // "png" | "png-index" | "png16" | "npy"
std::string_view to_string(format f);
std::string_view content_type(format f); // image/png or application/x-npy

// .npy float32 (<f4), shape (N, N), C order.
std::string encode_npy(const field& f);
field decode_npy(std::string_view bytes); // accepts <f4 and <f8; square 2D only
void write_file_atomic(const std::string& path, std::string_view bytes);
std::string read_file(const std::string& path, std::size_t max_bytes = 1u << 30);

} // namespace pond
