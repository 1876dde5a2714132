// frame_driver.cpp: see frame_driver.h.
#include "frame_driver.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace pond {

namespace {
// What a flat frame depends on: the scene without its clock and impulses.
std::string flat_key(const scene& s) {
    scene k = s;
    k.time = 0;
    k.impulses.clear();
    k.camera = {}; // the scene view's camera changes no caustic
    return to_json(k).dump();
}
} // namespace

std::vector<std::string> passes_to_run(const render_plan& plan) {
    std::vector<std::string> out;
    bool pattern = !plan.light_pattern || plan.has("pattern");
    for (const pass_desc& p : plan.passes) {
        if (!pattern && p.name != "heightfield") out.emplace_back("pattern"), pattern = true;
        out.push_back(p.name);
    }
    return out;
}

frame frame_driver::render(const render_request& rq, frame_passes& p, const std::string& key_extra) {
    stop_scope stopping(rq.stop); // the passes' check_stop() calls see this render's switch
    check_stop();
    frame_job j{rq, rq.s, {}, {}};
    if (rq.heightfield) j.s.grid = rq.heightfield->n;
    if (j.s.grid < 1) throw std::invalid_argument("grid: must be >= 1");
    p.check(j.s);
    if (!rq.heightfield) j.src = collect_wave_sources(j.s);
    double bound = -1; // |h| bound of a given heightfield; else the sources'
    if (rq.heightfield)
        for (float x : rq.heightfield->v) bound = std::max(bound, static_cast<double>(std::fabs(x)));
    j.f.plan = make_plan(j.s, j.src, rq.heightfield != nullptr, bound);
    if (rq.pattern) j.f.plan.light_pattern = j.s.effects.light_pattern;

    std::string key;
    if (j.f.plan.flat && !rq.pattern) {
        key = flat_key(j.s) + key_extra;
        if (flat_ && flat_key_ == key) {
            frame out = *flat_;
            out.plan = j.f.plan;
            out.reused = true;
            out.times.clear();
            return out;
        }
    }
    j.kept = !key.empty();
    p.begin(j);
    for (const std::string& pass : passes_to_run(j.f.plan)) {
        check_stop();
        p.start(pass);
        try {
            p.run(pass, j);
        } catch (...) { // a stopped render (or a failed pass): the pass clock is closed all the same
            p.stop();
            throw;
        }
        p.stop();
    }
    p.end(j);
    for (pass_time& t : p.times()) j.f.times.push_back(std::move(t));
    if (j.kept) {
        flat_ = j.f;
        flat_key_ = key;
    }
    return std::move(j.f);
}

} // namespace pond
