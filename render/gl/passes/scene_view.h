// scene_view.h: the scene view's GL pass (scene_view.glsl), kept out of
// passes.h so that the view's edits stay in its own files.
#pragma once

#include "core/view.h"
#include "passes.h"

namespace pond::gl {

// h: R32F N x N; floor_rgb: packed RGB8 N x N (run_tonemap's r.rgb), copied
// into floor (RGBA8) on the GPU; out: RGBA8 per pixel, v.width x v.height,
// rows top to bottom; first: the first pass's image (one ray a pixel);
// list: the pixels the second pass traces again (a count, then indices).
void run_scene_view(gl_resources& r, const view_setup& v, const texture& h, const buffer& floor_rgb,
                    texture& floor, buffer& first, buffer& list, buffer& out);

} // namespace pond::gl
