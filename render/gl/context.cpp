// context.cpp: EGL display and context creation for the GL backend (context.h).
#include "context.h"

#include "gl_util.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace pond::gl {

namespace {

struct egl_ext {
    PFNEGLQUERYDEVICESEXTPROC query_devices = nullptr;
    PFNEGLQUERYDEVICESTRINGEXTPROC query_device_string = nullptr;
    PFNEGLGETPLATFORMDISPLAYEXTPROC get_platform_display = nullptr;
};

bool has_word(const char* list, const char* word) {
    if (!list) return false;
    std::size_t len = std::strlen(word);
    for (const char* p = list; (p = std::strstr(p, word)); p += len)
        if ((p == list || p[-1] == ' ') && (p[len] == ' ' || p[len] == '\0')) return true;
    return false;
}

egl_ext load_ext() {
    egl_ext e;
    const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (has_word(client, "EGL_EXT_platform_base"))
        e.get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
            eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (has_word(client, "EGL_EXT_device_enumeration")) {
        e.query_devices =
            reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
        e.query_device_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(
            eglGetProcAddress("eglQueryDeviceStringEXT"));
    }
    return e;
}

std::vector<EGLDeviceEXT> devices(const egl_ext& e) {
    if (!e.query_devices) return {};
    EGLint n = 0;
    if (!e.query_devices(0, nullptr, &n) || n <= 0) return {};
    std::vector<EGLDeviceEXT> d(static_cast<std::size_t>(n));
    e.query_devices(n, d.data(), &n);
    d.resize(static_cast<std::size_t>(n));
    return d;
}

bool device_is_software(const egl_ext& e, EGLDeviceEXT d) {
    return has_word(e.query_device_string(d, EGL_EXTENSIONS), "EGL_MESA_device_software");
}

std::string hex(EGLint v) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%04x", static_cast<unsigned>(v));
    return b;
}

} // namespace

std::vector<std::string> egl_devices() {
    egl_ext e = load_ext();
    std::vector<std::string> out;
    auto d = devices(e);
    for (std::size_t i = 0; i < d.size(); ++i) {
        const char* ext = e.query_device_string(d[i], EGL_EXTENSIONS);
        const char* node = has_word(ext, "EGL_EXT_device_drm")
                               ? e.query_device_string(d[i], EGL_DRM_DEVICE_FILE_EXT)
                               : nullptr;
        out.push_back(std::to_string(i) + ": " +
                      (device_is_software(e, d[i]) ? "software" : "hardware") +
                      (node ? std::string(" ") + node : std::string()) + " [" +
                      (ext ? ext : "") + "]");
    }
    return out;
}

egl_context::egl_context() {
    const char* fail = std::getenv("POND_GL_FAIL");
    if (fail && std::strcmp(fail, "1") == 0)
        throw std::runtime_error("gl: POND_GL_FAIL=1 forbids a GL context (fault switch)");

    egl_ext e = load_ext();
    std::string tried; // every attempt and why it failed, for the error message

    // Candidates in order: the chosen or first hardware EGL device, then surfaceless.
    struct candidate {
        EGLenum platform;
        void* native;
        std::string label;
        bool software;
    };
    std::vector<candidate> cands;
    auto devs = devices(e);
    if (e.get_platform_display && !devs.empty()) {
        const char* pick = std::getenv("POND_EGL_DEVICE");
        if (pick && *pick) {
            char* end = nullptr;
            long k = std::strtol(pick, &end, 10);
            if (*end || k < 0 || k >= static_cast<long>(devs.size()))
                throw std::runtime_error("gl: POND_EGL_DEVICE=" + std::string(pick) +
                                         " names no EGL device (there are " +
                                         std::to_string(devs.size()) + ")");
            cands.push_back({EGL_PLATFORM_DEVICE_EXT, devs[static_cast<std::size_t>(k)],
                             "device " + std::to_string(k),
                             device_is_software(e, devs[static_cast<std::size_t>(k)])});
        } else {
            for (std::size_t i = 0; i < devs.size(); ++i)
                if (!device_is_software(e, devs[i]))
                    cands.push_back({EGL_PLATFORM_DEVICE_EXT, devs[i],
                                     "device " + std::to_string(i), false});
        }
    } else {
        tried += "EGL_EXT_platform_device: not offered; ";
    }
    if (e.get_platform_display)
        cands.push_back({EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, "surfaceless", true});

    for (const candidate& c : cands) {
        EGLDisplay dpy = e.get_platform_display(c.platform, c.native, nullptr);
        if (dpy == EGL_NO_DISPLAY) {
            tried += c.label + ": no display (" + hex(eglGetError()) + "); ";
            continue;
        }
        EGLint major = 0, minor = 0;
        if (!eglInitialize(dpy, &major, &minor)) {
            tried += c.label + ": eglInitialize failed (" + hex(eglGetError()) + "); ";
            continue;
        }
        const char* dext = eglQueryString(dpy, EGL_EXTENSIONS);
        if (!has_word(dext, "EGL_KHR_surfaceless_context") ||
            !has_word(dext, "EGL_KHR_no_config_context") || !eglBindAPI(EGL_OPENGL_API)) {
            tried += c.label + ": no surfaceless, configless desktop GL; ";
            eglTerminate(dpy);
            continue;
        }
        const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 3,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
        EGLContext ctx = eglCreateContext(dpy, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attrs);
        if (ctx == EGL_NO_CONTEXT) {
            tried += c.label + ": no GL 4.3 core context (" + hex(eglGetError()) + "); ";
            eglTerminate(dpy);
            continue;
        }
        if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
            tried += c.label + ": eglMakeCurrent failed (" + hex(eglGetError()) + "); ";
            eglDestroyContext(dpy, ctx);
            eglTerminate(dpy);
            continue;
        }
        display_ = dpy;
        context_ = ctx;
        platform_ = c.label;
        renderer_ = gl_string(GL_RENDERER) + ", OpenGL " + gl_string(GL_VERSION);
        // The software device and llvmpipe behind surfaceless are CPU rasterisers.
        software_ = c.software || renderer_.find("llvmpipe") != std::string::npos ||
                    renderer_.find("softpipe") != std::string::npos;
        return;
    }
    if (cands.empty()) tried += "no EGL platform extension to make a display with; ";
    throw std::runtime_error("gl: no OpenGL context could be made: " +
                             tried.substr(0, tried.size() - 2));
}

egl_context::~egl_context() {
    if (!display_) return;
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    // eglTerminate would tear down a display other contexts in this process may share.
}

void egl_context::make_current() {
    if (eglGetCurrentContext() == context_) return;
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
        throw std::runtime_error("gl: the context is current on another thread (" +
                                 hex(eglGetError()) +
                                 "); use the backend on the thread that made it");
}

} // namespace pond::gl
