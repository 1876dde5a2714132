// backend.h: the one interface every renderer implements (CPU here, GL in
// render/gl). A backend turns a scene into a frame: the floor irradiance E,
// the heightfield, the plan it ran and the time of each pass.
#pragma once

#include "field.h"
#include "plan.h"
#include "scene.h"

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
};

class backend {
  public:
    virtual ~backend() = default;
    virtual std::string name() const = 0;     // "cpu" or "gl"
    virtual std::string renderer() const = 0; // e.g. "llvmpipe (LLVM 15.0.6, 256 bits)"
    virtual frame render(const render_request& rq) = 0;
};

std::unique_ptr<backend> make_cpu_backend();

} // namespace pond
