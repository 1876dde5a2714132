// methods.h: the five ways of MODEL.md section 5 to evaluate the floor
// irradiance E, on the CPU. reference is double precision; exact, splat and
// paper are float32; paper8 emulates the seed's 8-bit hardware. The host-side
// pieces a GPU backend needs to compute the same thing (the exact window
// rule, the paper's kernels, paper8's bounds and lookup tables) are here too,
// so both backends share one definition.
#pragma once

#include "field.h"
#include "heightfield.h"
#include "lobe.h"
#include "optics.h"
#include "scene.h"

#include <array>
#include <vector>

namespace pond {

struct method_inputs {
    const scene& s;
    const field& h;
    const surface_terms& st;
    const field& pattern; // Ls (empty = 1)
    flat_surface fl;
    lobe_params lobe;
    double delta; // W / N
    bool absorption; // epsilon > 0 and the effect on
    bool normalise_footprints = false; // thin water (plan.h, thin_column_cells)
};

// --- reference and exact -------------------------------------------------
field run_reference(const method_inputs& in);

// The exact method's gather window, in cells: the lobe's footprint for
// neglected mass `exact_neglected_mass`, plus the largest landing
// displacement of this frame relative to the flat landing point, plus one.
inline constexpr double exact_neglected_mass = 1e-5;
struct exact_window {
    int radius = 0;            // cells either side of the flat landing point
    int offset_x = 0, offset_y = 0; // flat landing offset, whole cells
    double lobe_radius = 0;    // m
    double max_displacement = 0; // m
};
exact_window exact_window_for(const method_inputs& in);
// The lobe footprint radius alone, in metres (unbounded lobes give the pond width).
double lobe_footprint_radius(const scene& s, const flat_surface& fl, const lobe_params& lobe,
                             double neglected_mass, double column);
// The floor points a lit cell's lobe cone reaches (all but
// exact_neglected_mass of its light), as a box of floor indices q0..q1 (x),
// k0..k1 (y); unbounded (the whole floor) when the cone reaches the horizon.
// Both exact passes of both backends sum each cell over this box.
struct exact_cell_box {
    int q0 = 0, q1 = -1, k0 = 0, k1 = -1; // empty for an unlit cell
    bool bounded = false;
};
// Every cell's box, row-major like field (unlit cells: empty).
std::vector<exact_cell_box> exact_cell_boxes(const method_inputs& in);
// Thin water: F scaled per cell by min(1, 1 / (the cell's footprint weight
// summed over the floor points of the pond)), so no cell sends out more than
// enters it. The exact method's "exact.normalise" pass.
field exact_normalised_flux(const method_inputs& in, const exact_window& w);
// The gather over window `w` (from exact_window_for). `flux` replaces
// in.st.flux (the normalised flux in thin water).
field run_exact(const method_inputs& in, const exact_window& w, const field* flux = nullptr);

// --- splat ---------------------------------------------------------------
// E before the blur. `subsample` > 1 sends subsample^2 rays per cell, from
// sub-cell points with h, F and Lt interpolated bilinearly between cell
// centres (the accuracy sweep of docs/accuracy.md; the plan's splat uses 1).
field splat_deposit(const method_inputs& in, int subsample = 1);
double splat_blur_sigma(const method_inputs& in); // m; 0 when scattering is off
// Separable truncated Gaussian (radius ceil(4 sigma), clipped to the pond),
// light blurred past a wall is lost.
void gaussian_blur(field& e, double sigma_cells);
std::vector<float> gaussian_taps(double sigma_cells, int max_radius);

// --- paper ---------------------------------------------------------------
// The seed's approximation: three K x K kernels g_x, g_y, g_z centred on the
// flat landing offset; the powers are relative to their flat values.
struct paper_kernel {
    int k = 7;
    int offset_x = 0, offset_y = 0;   // centre tap, whole cells
    double n = 0;                     // lobe exponent 2 a_eff
    std::vector<float> gx, gy, gz;    // k*k taps, row-major [dv][du]
    vec3 e_hat{0, 0, -1};
};
paper_kernel make_paper_kernel(const method_inputs& in);
field run_paper(const method_inputs& in);
// E = max(0, sum_j f_j (*) g_j): pass 6, shared by paper and paper8.
field paper_convolve(const field& fx, const field& fy, const field& fz, const paper_kernel& k);

// --- paper8 --------------------------------------------------------------
// 8-bit fixed point: each intermediate field is stored as round(255 (alpha f +
// beta)) with scale and bias from the field's known (a-priori) bounds; lookup
// tables have 256 entries read by nearest value.
struct paper8_tables {
    double h_bound = 0, g_bound = 0, f_bound = 0, e_bound = 0;
    std::array<float, 256> inv_len{};   // 1/|n| against u = |g|^2 / (1 + |g|^2)
    std::array<float, 256> transmission{}; // T(cos_i)
    std::array<float, 256> refract{};   // eta cos_i - cos_t
    std::array<float, 256> power{};     // (Lt.e)^(n-1), Lt.e in [0, 1]
};
paper8_tables make_paper8_tables(const method_inputs& in, const wave_sources& src);
field run_paper8(const method_inputs& in, const wave_sources& src);

// 8-bit helpers shared with the GL twin.
inline float quantise8(float unit) {
    float c = unit < 0.f ? 0.f : (unit > 1.f ? 1.f : unit);
    return static_cast<float>(static_cast<int>(c * 255.f + 0.5f)) / 255.f;
}
inline int lut_index(float unit) {
    float c = unit < 0.f ? 0.f : (unit > 1.f ? 1.f : unit);
    return static_cast<int>(c * 255.f + 0.5f);
}

} // namespace pond
