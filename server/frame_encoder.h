// frame_encoder.h: a rendered frame into the binary frame message of
// proto/ws (JSON metadata + PNG) for one look: a view at a size in an
// encoding (rgb, or ramp8: the tone ramp's index, docs/frames.md), and for the
// scene view a camera. The render thread calls it once per look that some
// viewer of a pond wants; pond.cpp keeps the simulation and the schedule.
#pragma once

#include "core/backend.h"
#include "io/image.h"
#include "protocol.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace pond {

using shared_msg = std::shared_ptr<const std::string>;

// `s` is the scene the frame was rendered from (the scene view needs its
// geometry); `size` is the frame side (caustics, height: resized from the
// grid when it differs; scene: width, 0 for 512 x 384). `meta` is the frame's
// metadata, to which the look's fields are added. `enc` applies to the
// caustics and height views: an rgb frame's pixels are always the ramp8
// frame's indices through its ramp, at every size. Render thread only (the
// scene view may run a GL pass on b).
shared_msg encode_frame(backend& b, const frame& f, const scene& s, view v, int size, const camera_desc& cam,
                        frame_encoding enc, const nlohmann::json& meta);

// The hello's `ramps` (sent to a ramp8 viewer): {"caustics": B, "height": B},
// each B the base64 of 256 RGB triplets, the colour of index 0 first.
nlohmann::json ramps_json();

} // namespace pond
