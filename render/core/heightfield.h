// heightfield.h: the surface z = h(x, y) of MODEL.md section 2, the sum of
// every live impulse and its wall images, pruned as the model says.
#pragma once

#include "field.h"
#include "scene.h"

#include <vector>

namespace pond {

// One wave source ready for evaluation: an impulse or one of its images,
// with everything that depends only on time folded in (computed in double on
// the host, so a GPU gets a small phase, never omega * t for a large t).
struct wave_source {
    double x, y;     // position (may lie outside the pond for an image)
    double front;    // f(tau) = c tau, m
    double gain;     // s A exp(-beta tau), m
    double phase;    // omega tau mod 2 pi, rad
};

struct wave_sources {
    std::vector<wave_source> sources;
    int live_impulses = 0;  // impulses still above the death threshold
    int dead_impulses = 0;  // dropped: |s| A exp(-beta tau) < 1e-7 m
    int skipped_images = 0; // images whose nearest pond point is beyond f(tau)
    double height_bound = 0; // sum of |gain|: an a-priori bound on |h|
    double slope_bound = 0;  // a-priori bound on |dh/dx|, |dh/dy|
};

inline constexpr double impulse_death_threshold = 1e-7; // m

// Live sources of a scene at its time, reflection order from
// waves.reflection_order (0 when effects.reflections is off).
wave_sources collect_wave_sources(const scene& s);
int effective_reflection_order(const scene& s);

// The height contributed by one source at distance d (double precision).
double source_height(const wave_source& src, double d, const waves_desc& w);

// Evaluates the heightfield on the N x N grid.
field compute_heightfield(const scene& s, const wave_sources& src);

} // namespace pond
