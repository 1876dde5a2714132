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
    // Nearer than this the source's bound is under the tolerance (the wave
    // behind its front has decayed as exp(-alpha (f - d))): it is left out
    // there (MODEL.md section 2, per source over a set of cells). <= 0: none.
    double inner;
};

struct wave_sources {
    std::vector<wave_source> sources; // the ones evaluated
    int live_impulses = 0;  // impulses some source of which is still above the tolerance
    int dead_impulses = 0;  // dropped: every source's whole-pond bound is below 1e-7 m
    int skipped_images = 0; // images whose nearest pond point is beyond f(tau)
    int reaching = 0;       // sources of live impulses that reach the pond (before the bound)
    int left_out = 0;       // of those, left out over the whole pond by the bound
    double height_bound = 0; // sum of |gain|: an a-priori bound on |h|
    double slope_bound = 0;  // a-priori bound on |dh/dx|, |dh/dy|
};

inline constexpr double impulse_death_threshold = 1e-7; // m: the model's tolerance per source

// MODEL.md section 2's bound on one source over a set of points whose
// farthest point from the source is d_far (the first form: 0 when the set
// lies beyond the front is not taken here).
double source_bound(double gain, double front, double d_far, double alpha);

// Whether an impulse is dead at scene time t: the first form of the bound,
// over the whole pond, is below the tolerance for every one of its sources
// (it never grows again). Not dead before it starts.
bool impulse_dead(const scene& s, const impulse& im, double t);

// What the heightfield pass did, for the benchmark and the frame's stats.
struct heightfield_work {
    double source_cells = 0; // reaching sources x cells: the work before the bound
    double evaluated = 0;    // source x cell terms actually summed
};

// How the terms are summed: float32 in SIMD lanes (what the CPU has, chosen
// at run time), or double, the scalar path that reference and exact keep.
enum class heightfield_precision { float32, float64 };

// Live sources of a scene at its time, reflection order from
// waves.reflection_order (0 when effects.reflections is off).
wave_sources collect_wave_sources(const scene& s);
int effective_reflection_order(const scene& s);

// The height contributed by one source at distance d (double precision).
double source_height(const wave_source& src, double d, const waves_desc& w);

// Evaluates the heightfield on the N x N grid. Both precisions sum the same
// terms (the same cells of the same sources): they differ only by rounding.
field compute_heightfield(const scene& s, const wave_sources& src,
                          heightfield_precision p = heightfield_precision::float64,
                          heightfield_work* work = nullptr);

// The source x cell terms compute_heightfield sums (for a backend that
// cannot count them as it goes: the GL pass leaves out the same cells).
double heightfield_terms(const scene& s, const wave_sources& src);

// Which SIMD path the float32 evaluator takes on this CPU ("avx512", "avx2", "generic").
const char* heightfield_simd();

} // namespace pond
