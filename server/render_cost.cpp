// render_cost.cpp: a frame's work before it is rendered (see render_cost.h).
#include "render_cost.h"

#include "core/heightfield.h"
#include "core/plan.h"

#include <cstdio>

namespace pond {
namespace {

std::string sci(double v) { return shown_number(v, 2); }

} // namespace

render_cost estimate_render_cost(const scene& s, bool heightfield_given) {
    render_cost c;
    if (!heightfield_given) {
        wave_sources src = collect_wave_sources(s);
        c.impulses = src.live_impulses;
        c.sources = static_cast<int>(src.sources.size());
        c.source_cells = static_cast<double>(c.sources) * s.grid * s.grid;
    }
    if (s.meth == method::exact || s.meth == method::reference) c.pairs = exact_pair_estimate(s);
    return c;
}

std::optional<proto_error> cost_refusal(const scene& s, const render_cost& c, const cost_limits& lim,
                                        const std::string& who, const std::string& prefix) {
    if (c.source_cells > lim.max_source_cells) {
        // More pebbles than one source at this grid: the pebbles are what to cut.
        const char* f = c.sources > 1 ? "impulses" : "grid";
        return proto_error("too_much_work", prefix + f,
                           prefix + f + ": " + std::to_string(c.impulses) + " live impulses make " +
                               std::to_string(c.sources) + " wave sources; at grid " + std::to_string(s.grid) +
                               " that is " + sci(c.source_cells) + " source-cells, and " + who + " allow at most " +
                               sci(lim.max_source_cells) + " (fewer impulses, a smaller grid or a later time)");
    }
    if (c.pairs > lim.max_pairs)
        return proto_error("too_much_work", prefix + "method",
                           prefix + "method: " + std::string(to_string(s.meth)) + " at grid " +
                               std::to_string(s.grid) + " sums " + sci(c.pairs) + " cell-floor pairs, and " + who +
                               " allow at most " + sci(lim.max_pairs) + " (splat, or a smaller grid)");
    return std::nullopt;
}

} // namespace pond
