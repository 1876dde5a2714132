// gl_util_test.h: the one GL backend the GL tests share (a context per test
// would cost more than most tests), scenes, and the GL-versus-CPU measure.
#pragma once

#include "gl/gl_backend.h"
#include "test_util.h"

#include <nlohmann/json.hpp>

#include <cstdlib>
#include <memory>

namespace pond::test {

inline backend& shared_gl() {
    static std::unique_ptr<backend> b = make_gl_backend();
    return *b;
}

// A GL backend made with the environment variable `name` set to `value`;
// the variable is unset again, also when the backend throws.
inline std::unique_ptr<backend> gl_backend_with(const char* name, const char* value) {
    ::setenv(name, value, 1);
    try {
        std::unique_ptr<backend> b = make_gl_backend();
        ::unsetenv(name);
        return b;
    } catch (...) {
        ::unsetenv(name);
        throw;
    }
}

inline frame render_with(backend& b, const scene& s, const field* heightfield = nullptr,
                         const field* pattern = nullptr) {
    render_request rq;
    rq.s = s;
    rq.heightfield = heightfield;
    rq.pattern = pattern;
    return b.render(rq);
}

inline scene scene_from(const nlohmann::json& j) { return parse_scene(j); }

} // namespace pond::test
