// gl_backend.h: the OpenGL backend. It renders every method but `reference`
// with compute passes on an EGL context that needs no window (a GPU through
// EGL_EXT_platform_device, else Mesa's surfaceless llvmpipe), runs exactly the
// passes of make_plan() under the frame driver (core/frame_driver.h), and
// times each under the plan's name. Front ends reach it only through the
// backend interface (core/backend.h) from render/select.h; this header is for
// render/select.cpp and the GL backend's own tests.
//
// Usage (on the thread that will render; the context is bound to it):
//   std::unique_ptr<pond::backend> b = pond::make_gl_backend(); // throws std::runtime_error
//   pond::frame f = b->render(rq);             // E read back as floats
//   std::vector<std::uint8_t> rgb;
//   b->render_rgb8(rq, display, rgb);          // tone-mapped on the GPU
//
// Environment: POND_EGL_DEVICE=N picks EGL device N (see list_egl_devices());
// POND_GL_FAIL=1 makes make_gl_backend throw, POND_GL_FAIL_AFTER=N makes every
// render after the first N throw, as a lost context would (fault switches for tests).
#pragma once

#include "core/backend.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace pond {

class gl_backend : public backend {
  public:
    gl_backend(); // throws std::runtime_error when no context can be made
    ~gl_backend() override;

    std::string name() const override { return "gl"; }
    std::string renderer() const override; // GL_RENDERER, OpenGL GL_VERSION
    bool on_cpu() const override;          // a software device or llvmpipe
    frame render(const render_request& rq) override;

    // The frame tone-mapped on the GPU exactly as tonemap_caustics() does it
    // (the same core/tonemap.h table), read back as RGB8 (rows top to bottom).
    // The returned frame carries plan, times and stats; its e and h are empty
    // (unless d.stretch, which needs E on the host for its percentiles).
    frame render_rgb8(const render_request& rq, const display_desc& d,
                      std::vector<std::uint8_t>& rgb) override;

    // The scene_view pass over f's E and h, read on the GPU when f is this
    // backend's latest frame, uploaded from f otherwise.
    rgb8_image render_scene_view(const frame& f, const scene& s, const camera_desc& c, view_size size,
                                 const display_desc& d) override;

  private:
    struct impl;
    std::unique_ptr<impl> impl_;
};

std::unique_ptr<backend> make_gl_backend();
// One line per EGL device: "N: hardware|software [DRM node] [extensions]".
std::vector<std::string> list_egl_devices();

} // namespace pond
