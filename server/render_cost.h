// render_cost.h: what a frame will cost, estimated before it is rendered,
// so that a request whose work is absurd is refused at once (a REST render
// against limits.rest_max_*, a live pond's scene against limits.live_max_*)
// instead of taking a render lane for minutes. The estimate is the work the
// passes do, counted as the plan counts it:
//   - the heightfield: wave sources evaluated (MODEL.md section 2, after the
//     per-source rule) x grid cells; none with a given heightfield;
//   - exact: cells x floor points in one lobe's footprint
//     (exact_pair_estimate); reference: the same pairs, as its footprint is
//     at least exact's (it is bounded more tightly by the deadline).
// docs/server.md "Fair shares and bounded work" has the figures behind the
// default limits.
#pragma once

#include "core/scene.h"
#include "protocol.h"
#include "server.h"

#include <optional>
#include <string>

namespace pond {

struct render_cost {
    int impulses = 0;        // live impulses (some source above the tolerance)
    int sources = 0;         // wave sources evaluated
    double source_cells = 0; // sources x cells
    double pairs = 0;        // exact and reference: cell x floor-point pairs; 0 otherwise
};

render_cost estimate_render_cost(const scene& s, bool heightfield_given);

struct cost_limits {
    double max_source_cells;
    double max_pairs;
};

// Empty within the limits; else the refusal (code too_much_work, field
// "impulses", "grid" or "method", the limit in the message). `who` names
// the caller's limit in the message ("REST renders", "a live pond"), `prefix`
// its field's ("" or "scene.").
std::optional<proto_error> cost_refusal(const scene& s, const render_cost& c, const cost_limits& lim,
                                        const std::string& who, const std::string& prefix = "");

} // namespace pond
