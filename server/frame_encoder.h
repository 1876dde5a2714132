// frame_encoder.h: a rendered frame into the binary frame message of
// proto/ws (JSON metadata + PNG) for one look: a view at a size, and for the
// scene view a camera. The render thread calls it once per look that some
// viewer of a pond wants; pond.cpp keeps the simulation and the schedule.
#pragma once

#include "core/backend.h"
#include "io/image.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace pond {

using shared_msg = std::shared_ptr<const std::string>;

// `s` is the scene the frame was rendered from (the scene view needs its
// geometry); `size` is the frame side (caustics, height: resized from the
// grid when it differs; scene: width, 0 for 512 x 384). `meta` is the frame's
// metadata, to which the look's fields are added. Render thread only (the
// scene view may run a GL pass on b).
shared_msg encode_frame(backend& b, const frame& f, const scene& s, view v, int size, const camera_desc& cam,
                        const nlohmann::json& meta);

} // namespace pond
