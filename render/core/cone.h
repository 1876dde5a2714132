// cone.h: where a cone of directions lands on the floor. Shared by the
// reference (per-cell footprints) and the exact method (its window rule).
#pragma once

#include "optics.h"

#include <array>
#include <cmath>

namespace pond {

// Floor hit of direction d from a point at height `column` above the floor.
inline void floor_hit(const vec3& d, double column, double& x, double& y) {
    double t = column / -d[2];
    x = t * d[0];
    y = t * d[1];
}

inline constexpr int max_cone_samples = 64;

// cos and sin of 2 pi k / samples, k < samples <= max_cone_samples.
inline const std::array<double, 2 * max_cone_samples>& cone_ring(int samples) {
    thread_local int made = 0;
    thread_local std::array<double, 2 * max_cone_samples> ring{};
    if (made != samples) {
        for (int k = 0; k < samples; ++k) {
            ring[2 * k] = std::cos(2 * pi * k / samples);
            ring[2 * k + 1] = std::sin(2 * pi * k / samples);
        }
        made = samples;
    }
    return ring;
}

// Calls f(direction) for `samples` (at most max_cone_samples) directions on the boundary of the cone of
// half-angle `half` (radians) about the unit `axis`. Returns false without
// calling f when some direction of the cone does not point downward (the
// footprint is unbounded).
template <class F> bool for_cone_boundary(const vec3& axis, double half, int samples, F&& f) {
    double below = std::asin(std::min(1.0, std::max(-1.0, -axis[2]))); // axis angle below horizon
    if (half >= below - 1e-9) return false;
    vec3 u = std::fabs(axis[2]) < 0.9 ? vec3{axis[1], -axis[0], 0} : vec3{0, axis[2], -axis[1]};
    double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double& c : u) c /= ul;
    vec3 v{axis[1] * u[2] - axis[2] * u[1], axis[2] * u[0] - axis[0] * u[2],
           axis[0] * u[1] - axis[1] * u[0]};
    double ch = std::cos(half), sh = std::sin(half);
    const std::array<double, 2 * max_cone_samples>& ring = cone_ring(samples);
    for (int k = 0; k < samples; ++k) {
        double cp = ring[2 * k], sp = ring[2 * k + 1];
        vec3 d{ch * axis[0] + sh * (cp * u[0] + sp * v[0]), ch * axis[1] + sh * (cp * u[1] + sp * v[1]),
               ch * axis[2] + sh * (cp * u[2] + sp * v[2])};
        f(d);
    }
    return true;
}

// Sampling a convex conic boundary with 64 points under-reaches by at most
// 1 / cos(pi / 64) - 1 < 0.13 %; this pad covers it.
inline constexpr int cone_samples = 64;
inline constexpr double cone_pad = 1.01;

} // namespace pond
