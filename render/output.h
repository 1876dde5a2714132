// output.h: a frame's view to bytes, the one encoder that the CLI and the
// server share, so that a REST render and `pond render` of the same scene are
// the same bytes. It joins the renderer (core/backend.h: frames, core/view.h:
// views) to the encoders (io/image.h), which know no renderer.
#pragma once

#include "core/backend.h"
#include "io/image.h"

#include <string>

namespace pond {

// caustics: E (png: tone-mapped; png-index: its ramp indices, an 8-bit grey
// PNG that ramp_palette_for() colours into png's pixels; png16: round(v 16384); npy: W/m^2).
// height: h (png: grey-blue ramp over +-max|h|; png-index: as for caustics;
// png16: round((h/max|h| + 1) 32767.5); npy: m).
// scene: needs the scene and a camera: render_scene_view() (scene_view.h)
// then encode_image(); encode_view throws io_error for it.
std::string encode_view(const frame& f, view v, format fmt, const display_desc& d = {});

// A caustics or height view as ramp indices (core/tonemap.h), n x n, rows top
// to bottom: png's pixels are ramp_palette_for(v, d)[index].
std::vector<std::uint8_t> ramp_index_view(const frame& f, view v, const display_desc& d = {});
const ramp_palette& ramp_palette_for(view v, const display_desc& d = {});
// A palette as 768 bytes, R G B of index 0 first (the hello's `ramps`, REST's X-Pond-Ramp).
std::string palette_bytes(const ramp_palette& p);

// A scene view image to bytes: png only (an 8-bit colour image); png16 and
// npy throw io_error naming the format.
std::string encode_image(const rgb8_image& img, format fmt);

// Checks that a view can be written in a format: the scene view only as png.
// Returns an empty string when it can, else the reason ("format: ...").
std::string view_format_error(view v, format fmt);

} // namespace pond
