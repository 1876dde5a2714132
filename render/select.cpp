// select.cpp: see select.h.
#include "select.h"

#include <stdexcept>

#ifdef POND_HAVE_GL
#include "gl/gl_backend.h"
#endif

namespace pond {

bool gl_available_in_build() {
#ifdef POND_HAVE_GL
    return true;
#else
    return false;
#endif
}

std::vector<std::string> list_devices() {
#ifdef POND_HAVE_GL
    return list_egl_devices();
#else
    throw std::runtime_error("this build has no GL backend");
#endif
}

backend_choice make_backend(std::string_view which) {
    backend_choice out;
    if (which == "cpu") {
        out.chosen = make_cpu_backend();
        return out;
    }
    if (which != "gl" && which != "auto")
        throw std::runtime_error("backend: must be one of gl, cpu, auto; got '" +
                                 std::string(which) + "'");
#ifdef POND_HAVE_GL
    try {
        out.chosen = make_gl_backend();
        return out;
    } catch (const std::exception& e) {
        if (which == "gl") throw;
        out.note = std::string("no GL context, using the CPU backend: ") + e.what();
    }
#else
    if (which == "gl") throw std::runtime_error("backend: this build has no GL backend");
    out.note = "this build has no GL backend, using the CPU backend";
#endif
    out.chosen = make_cpu_backend();
    return out;
}

} // namespace pond
