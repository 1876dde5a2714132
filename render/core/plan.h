// plan.h: the render plan of MODEL.md section 6. From a scene it lists the
// passes a frame needs, each with the variant it runs, and leaves out every
// pass that is off or has no effect. Backends run exactly these passes and
// time each under its name.
#pragma once

#include "heightfield.h"
#include "lobe.h"
#include "scene.h"

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace pond {

struct pass_desc {
    std::string name;    // "heightfield", "surface", "splat.deposit", ...
    std::string variant; // the shader/kernel variant, e.g. "fresnel+pattern"
};

struct render_plan {
    method meth = method::splat;
    accuracy_level accuracy = accuracy_level::none; // what was asked, if not a method
    int grid = 0;
    bool flat = false;          // no live impulse and no heightfield given: E is reused
    bool heightfield_given = false;
    // What the frame really computes (a switch that is on but has no effect is off here).
    bool fresnel = false, scattering = false, absorption = false, light_pattern = false;
    int reflection_order = 0;
    int live_impulses = 0, sources = 0; // sources: the ones evaluated
    int sources_left_out = 0;           // reach the pond, but under 1e-7 m over all of it (MODEL.md section 2)
    lobe_params lobe;
    double blur_sigma_cells = 0; // splat only
    bool normalise_footprints = false; // thin water: see thin_column_cells
    std::vector<pass_desc> passes;

    bool has(std::string_view pass) const;
    nlohmann::json to_json() const;
};

// `height_bound` bounds |h| (from the wave sources, or from a given field).
// The method an accuracy request gets, from docs/accuracy.md's measurements:
// fast -> splat (the fastest method within a few per cent RMS of the
// reference everywhere we measured; paper is slower on the CPU and loses most
// of the contrast); exact -> exact; balanced -> exact when its pair count is
// at most balanced_pair_budget (about 0.1 s on two cores), else splat.
method method_for(const scene& s, accuracy_level a);
inline constexpr double balanced_pair_budget = 2e7;
// (cells) x (floor points in one lobe's footprint) that exact sums.
double exact_pair_estimate(const scene& s);

render_plan make_plan(const scene& s, const wave_sources& src, bool heightfield_given,
                      double height_bound = -1);

// Where the water column can be thinner than this many cells, the point-sampled
// sum of section 4 over-counts (the kernel |P_z| / r^3 is narrower than a cell):
// reference and exact then scale each cell's footprint so that it never sends
// more light to the floor than enters it (invariant 3).
inline constexpr double thin_column_cells = 2.0;

// The splat blur is skipped below this width (its weight at one cell is < 4e-6).
inline constexpr double splat_min_blur_sigma_cells = 0.2;

} // namespace pond
