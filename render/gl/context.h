// context.h: a windowless EGL + desktop OpenGL 4.3 core context. It tries
// EGL_EXT_platform_device first (a hardware device unless POND_EGL_DEVICE=N
// names one), then Mesa's surfaceless platform (llvmpipe). The context is
// current on the thread that made it; GL calls belong to that thread.
#pragma once

#include <string>
#include <vector>

namespace pond::gl {

class egl_context {
  public:
    egl_context(); // throws std::runtime_error naming every attempt that failed
    ~egl_context();
    egl_context(const egl_context&) = delete;
    egl_context& operator=(const egl_context&) = delete;

    // Makes the context current on the calling thread (a no-op when it is);
    // throws if another thread holds it.
    void make_current();
    const std::string& renderer() const { return renderer_; } // GL_RENDERER + GL_VERSION
    const std::string& platform() const { return platform_; } // "device 0", "surfaceless"
    bool software() const { return software_; }

  private:
    void* display_ = nullptr;
    void* context_ = nullptr;
    std::string renderer_, platform_;
    bool software_ = false;
};

// One line per EGL device: index, hardware/software, DRM node and extensions.
std::vector<std::string> egl_devices();

} // namespace pond::gl
