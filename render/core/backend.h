// backend.h: the one interface every renderer implements (CPU here, GL in
// render/gl), and everything a front end asks of one: a frame (the floor
// irradiance E, the heightfield, the plan it ran and the time of each pass),
// the same frame tone-mapped to RGB8, and the scene view of a frame. No
// caller needs to know which backend it holds; render/select.h makes one.
#pragma once

#include "field.h"
#include "plan.h"
#include "scene.h"
#include "stop.h"
#include "tonemap.h"
#include "view.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pond {

struct pass_time {
    std::string name;
    double ms = 0;
};

struct frame {
    field e;           // W/m^2 on the floor (MODEL.md section 4)
    field h;           // m, the surface
    render_plan plan;
    std::vector<pass_time> times;
    double e_flat = 0; // display normalisation (MODEL.md section 7)
    bool reused = false; // a flat pond's cached E
    nlohmann::json stats; // method-specific facts (exact window, paper8 bounds)
    std::uint64_t serial = 0; // the GL backend's frame number (its E and h may still be on the GPU)
    double total_ms() const;
};

struct render_request {
    scene s;
    const field* heightfield = nullptr; // replaces the wave model; its size sets grid
    const field* pattern = nullptr;     // Ls from a file (CLI); else s.light.pattern
    int splat_subsample = 1;            // CPU splat: rays per cell side (an accuracy sweep)
    const render_stop* stop = nullptr;  // when set and stopped, render throws render_stopped (stop.h)
};

class backend {
  public:
    virtual ~backend() = default;
    virtual std::string name() const = 0;     // "cpu" or "gl"
    virtual std::string renderer() const = 0; // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    // Whether its work runs on the CPU's cores (the CPU backend, a software
    // GL such as llvmpipe) rather than on a device of its own.
    virtual bool on_cpu() const { return true; }
    virtual frame render(const render_request& rq) = 0;

    // The frame tone-mapped as tonemap_caustics(f.e, f.e_flat, d) does it, as
    // RGB8 (rows top to bottom): a viewer's frame, no PNG. The default renders
    // and tone maps on the host, timed as the pass "tonemap"; GL tone maps on
    // the GPU and returns a frame whose e and h are empty (unless d.stretch).
    virtual frame render_rgb8(const render_request& rq, const display_desc& d,
                              std::vector<std::uint8_t>& rgb);

    // The scene view (view.h) of f, a frame of scene s that this backend
    // rendered. The default is the CPU tracer (render_scene_view_cpu); GL runs
    // its scene_view pass on the frame still on the GPU. Throws
    // std::invalid_argument when f carries no E and h to view.
    virtual rgb8_image render_scene_view(const frame& f, const scene& s, const camera_desc& c,
                                         view_size size, const display_desc& d);
};

std::unique_ptr<backend> make_cpu_backend();

// The scene view on the CPU: the floor textured with f's caustics view
// (tonemap_caustics with d), traced from camera c; the oracle of GL's pass.
rgb8_image render_scene_view_cpu(const frame& f, const scene& s, const camera_desc& c, view_size size,
                                 const display_desc& d = {});

} // namespace pond
