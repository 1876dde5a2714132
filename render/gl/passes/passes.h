// passes.h: the GL passes of one frame and the GPU resources they share. Each
// pass is one unit, passes/<name>.cpp beside passes/<name>.glsl, and computes
// exactly the CPU pass of the same name in render/core (MODEL.md).
#pragma once

#include "../gl_util.h"
#include "core/heightfield.h"
#include "core/methods.h"
#include "core/plan.h"

#include <cstdint>
#include <vector>

namespace pond::gl {

// What every pass of a frame reads: the scene, the plan and the host-side
// quantities both backends derive the same way.
struct frame_inputs {
    const scene& s;
    const render_plan& plan;
    const wave_sources& src;
    flat_surface fl;
    int n = 0;
    double delta = 0;
    // method_inputs for the shared host helpers (kernels, taps, tables): st
    // is empty and h is empty unless the heightfield was given (the GL
    // backend holds them on the GPU).
    method_inputs host;
};

struct gl_resources {
    program_cache programs;
    texture h;        // R32F, the surface
    texture pattern;  // R32F, Ls
    texture surface;  // RGBA32F: Lt, F
    texture terms;    // RGBA32F: paper's f_x, f_y, f_z (paper8's decoded 8-bit ones)
    texture h8;       // R32F: paper8's stored h (decoded 8-bit levels)
    buffer sources;   // wave sources, two vec4 each
    buffer e;         // float[n*n]: E, row-major like field
    buffer scratch;   // float[n*n]: the deposit before the blur, the blur's middle
    buffer taps;      // float kernel taps
    buffer tables8;   // paper8's lookup tables and its 256 levels k / 255
    buffer reduce;    // small reductions (the exact window's displacement)
    buffer exact_items; // exact: work items (cell, a band of its cone box), uvec4 each
    std::vector<int> exact_chunks; // exact: the first item of each dispatch, then the count
    bool exact_gather = false; // exact: this frame gathers (exact_uses_gather) instead of depositing
    buffer rgb;       // packed RGB8 of the tone-mapped frame
    buffer tone_table; // the tone map's ramp table, for table_exposure / table_gamma
    double table_exposure = -1, table_gamma = -1;
    // POND_GL_HALF=1: the surface and paper's terms in RGBA16F instead of
    // RGBA32F (an experiment: see docs/gl.md, "float16 targets"). paper8's
    // terms stay RGBA32F (its decoded 8-bit levels k / 255 need 24 bits to be
    // the CPU's floats), and so do h and E (SSBO floats).
    bool half_targets = false;
};

// Heightfield from wave sources (MODEL.md 2) into r.h.
void run_heightfield(gl_resources& r, const frame_inputs& in);
// Surface terms (MODEL.md 3) from r.h (and r.pattern) into r.surface.
void run_surface(gl_resources& r, const frame_inputs& in);
// Splat: the bilinear deposit into r.e (or r.scratch when a blur follows),
// then the separable Gaussian blur into r.e.
void run_splat_deposit(gl_resources& r, const frame_inputs& in, bool blur_follows);
void run_splat_blur(gl_resources& r, const frame_inputs& in);
// Exact: the window of exact_window_for() (stats only) and every cell's cone
// box (exact_cell_boxes(), as work items in r.exact_items), from the surface
// terms read back; in thin water the footprint normalisation of F (in place
// in r.surface); then each cell's deposit over its box into r.e (float
// atomics), in dispatches of bounded size.
// A small window is gathered per floor point instead (cheaper on llvmpipe,
// whose float atomics cost ~7 gathered pairs each): where the gather's loop
// per invocation stays under gather_loop_limit and its window holds at most
// gather_vs_deposit times a cell's box (exact.cpp).
bool exact_uses_gather(const exact_window& w, int n, double delta);
exact_window exact_window_gl(gl_resources& r, const frame_inputs& in);
void run_exact_normalise(gl_resources& r, const frame_inputs& in, const exact_window& w);
void run_exact(gl_resources& r, const frame_inputs& in, const exact_window& w);
// Paper: the per-cell terms, then three K x K convolutions in one pass into r.e.
void run_paper(gl_resources& r, const frame_inputs& in);
// The convolution alone, of `terms` (RGBA32F); t8: paper8's 8-bit E store.
void run_paper_convolve(gl_resources& r, const frame_inputs& in, const paper_kernel& k,
                        const texture& terms, const paper8_tables* t8);
// Paper8: the 8-bit fields (h into r.h8, passes 1-5 into r.terms), then the
// convolution into an 8-bit E; one pass of the plan, "paper8".
void run_paper8(gl_resources& r, const frame_inputs& in, const paper8_tables& t);
// Tone map r.e (or `e` when given) into packed RGB8 in r.rgb.
struct tonemap_params {
    double e_flat = 1, exposure = 1, gamma = 2.2;
    double lo = 0, span = 1; // v -> (v - lo) / span (stretch: from the frame's p1, p99)
};
void run_tonemap(gl_resources& r, int n, const tonemap_params& p, const buffer& e);

} // namespace pond::gl
