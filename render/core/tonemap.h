// tonemap.h: what a frame looks like on a display (MODEL.md section 7):
// v = E / E_flat onto a water-tinted 8-bit ramp, the heightfield onto a
// grey-blue ramp. The one tone ramp table: the CPU (tonemap_caustics) and the
// GL tone map pass (render/gl/passes/tonemap.cpp uploads tone_ramp()) index
// the same 4096 entries, so their RGB8 is the same bytes. Pure C++.
//
// Each ramp has 256 colours (ramp_palette), and a pixel's colour is always
// palette[index], index = round(255 x) of its position x in [0, 1] on the
// ramp: so a frame is also exactly its 8-bit index image plus the palette
// (the live "ramp8" encoding and REST png-index, docs/frames.md).
#pragma once

#include "field.h"

#include <array>
#include <cstdint>
#include <vector>

namespace pond {

// Display parameters of the 8-bit ramp.
struct display_desc {
    double exposure = 1.0;
    double gamma = 2.2;
    bool stretch = false; // auto contrast: map the frame's [p1, p99] of v onto the ramp
};

// The ramp as a table over s = sqrt(v / v_max): dense where the curve is
// steep (near v = 0), one evaluation of exp and pow per entry, not per pixel.
// A pixel of v takes entry round(s (tone_table_size - 1)), s clamped to [0, 1].
inline constexpr int tone_table_size = 4096;
inline constexpr float tone_table_vmax = 16.0f; // 1 - 2^-16: the top of the ramp
using tone_table = std::array<std::array<std::uint8_t, 3>, tone_table_size>;
// The ramps' colours: entry i is the colour at x = i / 255.
inline constexpr int ramp_size = 256;
using ramp_palette = std::array<std::array<std::uint8_t, 3>, ramp_size>;
struct tone_tables {
    std::array<std::uint8_t, tone_table_size> index{}; // entry k -> ramp index
    ramp_palette palette{};                            // ramp index -> RGB8
    tone_table rgb{};                                  // palette[index[k]]
};
// The tables for (exposure, gamma); kept per thread for the last pair asked.
const tone_tables& tone_ramp_tables(double exposure, double gamma);
// Its rgb table: what tonemap_caustics and the GL pass look up.
inline const tone_table& tone_ramp(double exposure, double gamma) { return tone_ramp_tables(exposure, gamma).rgb; }
// The height view's palette (fixed: grey-blue).
const ramp_palette& height_palette();

// v -> (v - lo) / span before the ramp: identity, or with d.stretch the
// frame's [p1, p99] of v mapped to [0, 2] (the shape of a low-contrast caustic).
struct tone_window {
    float lo = 0, span = 1;
};
tone_window tone_window_for(const field& e, double e_flat, const display_desc& d);
// The display normalisation: E_flat, or 1 where there is none.
inline double display_norm(double e_flat) { return e_flat > 0 ? e_flat : 1.0; }

// v = E / E_flat -> RGB8 on the ramp (rows top to bottom, j = 0 first).
std::vector<std::uint8_t> tonemap_caustics(const field& e, double e_flat, const display_desc& d);
// The same pixels as ramp indices: tonemap_caustics = palette[index] with
// tone_ramp_tables(d.exposure, d.gamma).palette.
std::vector<std::uint8_t> tone_index_caustics(const field& e, double e_flat, const display_desc& d);
// The heightfield on a grey-blue ramp, +-scale metres mapped to the ends.
std::vector<std::uint8_t> tonemap_height(const field& h, double scale);
// The same as indices into height_palette().
std::vector<std::uint8_t> tone_index_height(const field& h, double scale);
// An index image to RGB8 through a palette.
std::vector<std::uint8_t> expand_ramp(const std::vector<std::uint8_t>& index, const ramp_palette& p);
// The height view's scale: max |h| over the finite samples (at least 1e-9 m),
// mapped to the ramp's ends by tonemap_height and to png16's ends (encode_view).
double height_scale(const field& h);

} // namespace pond
