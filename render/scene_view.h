// scene_view.h: the scene view (core/view.h) of a frame, rendered by the
// backend that rendered the frame (backend::render_scene_view: GL's
// scene_view pass, or the CPU tracer). The one call the CLI and the server use.
#pragma once

#include "core/backend.h"

namespace pond {

// f: a frame of scene s rendered by b (with E and h on the host, or b's
// latest GL frame). Throws std::runtime_error (std::invalid_argument when f
// carries no E and h to view).
inline rgb8_image render_scene_view(backend& b, const frame& f, const scene& s, const camera_desc& c,
                                    view_size size, const display_desc& d = {}) {
    return b.render_scene_view(f, s, c, size, d);
}

} // namespace pond
