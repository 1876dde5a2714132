// plan.cpp: the passes a scene needs, and nothing it does not (MODEL.md section 6).
#include "plan.h"

#include "methods.h"
#include "optics.h"

#include <algorithm>

#include <cmath>

namespace pond {

bool render_plan::has(std::string_view pass) const {
    for (const pass_desc& p : passes)
        if (p.name == pass) return true;
    return false;
}

nlohmann::json render_plan::to_json() const {
    nlohmann::json jp = nlohmann::json::array();
    for (const pass_desc& p : passes) jp.push_back({{"name", p.name}, {"variant", p.variant}});
    auto finite_or_null = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(); };
    return {
        {"method", std::string(pond::to_string(meth))},
        {"accuracy", std::string(pond::to_string(accuracy))},
        {"grid", grid},
        {"flat", flat},
        {"heightfield_given", heightfield_given},
        {"effects",
         {{"fresnel", fresnel},
          {"scattering", scattering},
          {"absorption", absorption},
          {"light_pattern", light_pattern},
          {"reflection_order", reflection_order}}},
        {"normalise_footprints", normalise_footprints},
        {"live_impulses", live_impulses},
        {"wave_sources", sources},
        {"wave_sources_left_out", sources_left_out},
        {"lobe",
         {{"a", finite_or_null(lobe.a)},
          {"a_eff", lobe.a_eff},
          {"a_res", lobe.a_res},
          {"clamped", lobe.clamped},
          {"sigma_floor_m", lobe.sigma_floor}}},
        {"passes", jp},
    };
}

double exact_pair_estimate(const scene& s) {
    const double delta = s.width / s.grid;
    const double column = std::max(s.depth, 0.5 * delta);
    const double r = lobe_footprint_radius(s, flat(s), lobe_for(s), exact_neglected_mass, column) / delta;
    const double side = std::min(2 * r + 1, static_cast<double>(s.grid));
    return static_cast<double>(s.grid) * s.grid * side * side;
}

method method_for(const scene& s, accuracy_level a) {
    switch (a) {
    case accuracy_level::none: return s.meth;
    case accuracy_level::fast: return method::splat;
    case accuracy_level::exact: return method::exact;
    case accuracy_level::balanced:
        return exact_pair_estimate(s) <= balanced_pair_budget ? method::exact : method::splat;
    }
    return s.meth;
}

render_plan make_plan(const scene& s, const wave_sources& src, bool heightfield_given,
                      double height_bound) {
    render_plan p;
    p.meth = s.meth;
    p.accuracy = s.accuracy;
    p.grid = s.grid;
    p.heightfield_given = heightfield_given;
    p.live_impulses = src.live_impulses;
    p.sources = static_cast<int>(src.sources.size());
    p.sources_left_out = src.left_out;
    p.flat = !heightfield_given && src.sources.empty();
    // A switch that is on but changes nothing is off in the plan.
    p.fresnel = s.effects.fresnel && s.air_ior != s.water_ior;
    p.scattering = s.effects.scattering;
    p.absorption = s.effects.absorption && s.extinction > 0;
    p.light_pattern = s.effects.light_pattern && s.light.pattern != "none";
    p.reflection_order = effective_reflection_order(s);
    p.lobe = lobe_for(s);
    double bound = height_bound >= 0 ? height_bound : src.height_bound;
    p.normalise_footprints = s.depth - bound < thin_column_cells * s.width / s.grid;

    std::string surface = p.fresnel ? "fresnel" : "nofresnel";
    if (p.light_pattern) surface += "+pattern";
    std::string absorb = p.absorption ? "absorption" : "noabsorption";

    if (heightfield_given) p.passes.push_back({"heightfield", "input"});
    else if (!p.flat)
        p.passes.push_back({"heightfield", "order=" + std::to_string(p.reflection_order)});
    if (p.light_pattern) p.passes.push_back({"pattern", s.light.pattern});
    // paper8 derives its own 8-bit surface terms from the stored heightfield.
    if (s.meth != method::paper8) p.passes.push_back({"surface", surface});
    switch (s.meth) {
    case method::reference: p.passes.push_back({"reference", absorb}); break;
    case method::exact:
        if (p.normalise_footprints) p.passes.push_back({"exact.normalise", "thin"});
        p.passes.push_back({"exact", absorb});
        break;
    case method::splat: {
        p.passes.push_back({"splat.deposit", absorb});
        double delta = s.width / s.grid;
        p.blur_sigma_cells = p.scattering ? p.lobe.sigma_floor / delta : 0.0;
        if (p.blur_sigma_cells >= splat_min_blur_sigma_cells)
            p.passes.push_back({"splat.blur", "sigma=" + std::to_string(p.blur_sigma_cells)});
        break;
    }
    case method::paper:
        p.passes.push_back({"paper.convolve", "k=" + std::to_string(s.kernel) + "+" + absorb});
        break;
    case method::paper8:
        p.passes.push_back({"paper8", "8bit+k=" + std::to_string(s.kernel) + "+" + absorb});
        break;
    }
    return p;
}

} // namespace pond
