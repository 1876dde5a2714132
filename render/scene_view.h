// scene_view.h: the scene view (core/view.h) of a frame, rendered by the
// backend that rendered the frame: the GL backend's scene_view pass, or the
// CPU tracer for every other backend. The one call the CLI and the server use.
#pragma once

#include "core/backend.h"
#include "core/view.h"
#include "io/image.h"

namespace pond {

// f: a frame of scene s rendered by b (with E and h on the host, or b's
// latest GL frame). Throws std::runtime_error / io_error.
rgb8_image render_scene_view(backend& b, const frame& f, const scene& s, const camera_desc& c,
                             view_size size, const display_desc& d = {});

} // namespace pond
