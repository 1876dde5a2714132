// test_util.h: scenes and error measures shared by the core tests.
#pragma once

#include "core/backend.h"
#include "core/scene.h"

#include <cmath>

namespace pond::test {

// The default scene on a grid x grid floor, rendered by method m.
inline scene scene_of(method m, int grid) {
    scene s;
    s.grid = grid;
    s.meth = m;
    return s;
}

inline frame render_cpu(const scene& s, const field* heightfield = nullptr) {
    auto b = make_cpu_backend();
    render_request rq;
    rq.s = s;
    rq.heightfield = heightfield;
    return b->render(rq);
}

// sqrt(mean((a - b)^2)) / sqrt(mean(b^2))
inline double relative_rms(const field& a, const field& b) {
    double num = 0, den = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
        double d = static_cast<double>(a.v[k]) - b.v[k];
        num += d * d;
        den += static_cast<double>(b.v[k]) * b.v[k];
    }
    return std::sqrt(num / den);
}

inline double sum(const field& f) {
    double s = 0;
    for (float x : f.v) s += x;
    return s;
}

inline bool all_finite_nonnegative(const field& f) {
    for (float x : f.v)
        if (!std::isfinite(x) || x < 0) return false;
    return true;
}

inline scene flat_scene(method m, int grid = 64) {
    scene s;
    s.grid = grid;
    s.meth = m;
    s.impulses.clear();
    return s;
}

} // namespace pond::test
