// frame_driver.h: the one frame driver that every backend runs its passes
// under. It does what a frame needs before and around its passes, the same for
// CPU and GL: the grid (that of a given heightfield), the |h| bound, the plan
// (make_plan), the flat pond's frame kept until something it depends on
// changes, and the time of each pass under the plan's name. A backend says how
// to run one pass (frame_passes) and how to time it.
//
// Usage, in a backend:
//   struct my_passes final : frame_passes { ... run("surface", j) ... };
//   frame f = driver_.render(rq, passes_);
#pragma once

#include "backend.h"

#include <optional>
#include <string>
#include <vector>

namespace pond {

// One frame in the making: what its passes read, and the frame they fill.
struct frame_job {
    const render_request& rq;
    scene s;          // rq.s, with the grid of a given heightfield
    wave_sources src; // none when a heightfield is given
    frame f;          // its plan made; the passes fill e, h, e_flat, stats
    bool kept = false; // a flat pond's frame: the driver keeps it for reuse
};

// A backend's passes, as the driver calls them: check, begin, then run once
// per pass (each between start and stop of the pass clock), then end.
class frame_passes {
  public:
    virtual ~frame_passes() = default;
    virtual void check(const scene&) {} // throws for what this backend cannot render
    virtual void begin(frame_job& j) = 0; // the frame's set-up, when it is not reused
    virtual void run(const std::string& pass, frame_job& j) = 0;
    virtual void end(frame_job&) {} // after the last pass (GL: read back)
    virtual void start(const std::string& pass) = 0;
    virtual void stop() = 0;
    virtual std::vector<pass_time> times() = 0; // every pass timed since begin, in order
};

class frame_driver {
  public:
    // key_extra: what else a flat frame of this backend depends on. A reused
    // frame has reused = true, the new plan and no times.
    frame render(const render_request& rq, frame_passes& p, const std::string& key_extra = {});

  private:
    std::optional<frame> flat_;
    std::string flat_key_;
};

// The passes a frame runs: the plan's, and a light pattern given as a field
// (render_request::pattern), which the plan does not list, before the first
// pass after the heightfield.
std::vector<std::string> passes_to_run(const render_plan& plan);

} // namespace pond
