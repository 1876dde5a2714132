// gl_util_test.h: the one GL backend the GL tests share (a context per test
// would cost more than most tests), scenes, and the GL-versus-CPU measure.
#pragma once

#include "gl/gl_backend.h"
#include "test_util.h"

#include <nlohmann/json.hpp>

namespace pond::test {

inline gl_backend& shared_gl() {
    static std::unique_ptr<backend> b = make_gl_backend();
    return dynamic_cast<gl_backend&>(*b);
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
