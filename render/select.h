// select.h: the one place that chooses a backend. "gl" makes an EGL context
// (NVIDIA through EGL's device platform, else Mesa's surfaceless llvmpipe);
// "cpu" is the pure C++ path; "auto" is GL when a context can be made. The
// only file outside render/gl that names the GL backend is select.cpp.
#pragma once

#include "core/backend.h"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace pond {

struct backend_choice {
    std::unique_ptr<backend> chosen;
    std::string note; // why auto fell back to the CPU, empty otherwise
};

// Throws std::runtime_error with the reason when "gl" is asked for and no
// context can be made, or when `which` is not gl|cpu|auto.
backend_choice make_backend(std::string_view which);
bool gl_available_in_build();
// The devices a GL backend could run on, one line per EGL device:
// "N: hardware|software [DRM node] [extensions]". Throws std::runtime_error
// ("this build has no GL backend") in a build without GL.
std::vector<std::string> list_devices();

} // namespace pond
