// pond_refine.cpp: refined when still (see pond.h and docs/live.md): what
// a still pond asks the background lane for, what stops it, what admits it,
// and how its frame becomes the pond's current one.
#include "pond.h"

#include "render_cost.h"

#include "log.h"
#include "metrics.h"

#include <cstdio>

namespace pond {

using seconds_d = std::chrono::duration<double>;

// A refinement is a background render like a REST one, admitted by the same
// limit: "" within it, else why not (a refinement may cost seconds: exact at
// 512 squared sums 3.1e8 pairs in 0.2 s on still water, 1024 squared 4.8e9).
std::string live_pond::refinement_refusal(const scene& s) const {
    if (!s.refine) return "";
    scene still = s;
    still.impulses.clear();
    still.meth = *s.refine;
    still.accuracy = accuracy_level::none;
    const render_cost c = estimate_render_cost(still, false);
    if (c.pairs <= lim_.rest_max_pairs) return "";
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%s at grid %d sums %.2g cell-floor pairs, and a refinement may sum at most %.2g "
                  "(limits.rest_max_pairs; none, or a smaller grid)",
                  std::string(to_string(*s.refine)).c_str(), still.grid, c.pairs, lim_.rest_max_pairs);
    return buf;
}

void live_pond::stop_refinement_locked(const char* why) {
    if (refine_stop_) refine_stop_->request("pond " + name_ + ": " + why);
    refined_frame_.reset();
}

std::optional<live_pond::refinement> live_pond::take_refinement(const render_stop* also) {
    std::lock_guard lk(mu_);
    if (refine_asked_ != version_ || refine_taken_ || refine_settled_ == version_ || viewers_.empty())
        return std::nullopt;
    refine_taken_ = true;
    refinement r;
    r.s = refine_scene_;
    r.version = refine_asked_;
    r.stop = std::make_shared<render_stop>(also);
    r.stop->set_deadline(steady_clock::now() + std::chrono::duration_cast<steady_clock::duration>(
                                                   seconds_d(lim_.rest_deadline_s)),
                         "pond " + name_ + ": refinement past limits.rest_deadline_s");
    refine_stop_ = r.stop;
    return r;
}

void live_pond::refinement_done(const refinement& r, std::shared_ptr<frame> f, const std::string& backend_name) {
    {
        std::lock_guard lk(mu_);
        if (refine_stop_ == r.stop) refine_stop_.reset();
        if (r.version != version_ || !f) {
            ++server_metrics().refinements_stopped;
            // Stopped because the water moved: the new version asks its own
            // when it is still. Because the last viewer left: taken again
            // once one joins. Failed, or past its deadline: not again.
            if (r.version == version_) {
                if (viewers_.empty()) refine_taken_ = false;
                else refine_settled_ = r.version;
            }
            return;
        }
        refine_settled_ = r.version;
        f->serial = 0; // rendered by another lane's backend: its fields are on the host
        refined_frame_ = std::move(f);
        refined_version_ = r.version;
        refined_backend_ = backend_name;
    }
    wake_();
}

bool live_pond::install_refined_locked() {
    if (!refined_frame_) return false;
    std::shared_ptr<frame> f = std::move(refined_frame_);
    if (refined_version_ != version_ || version_ != rendered_version_) return false;
    nlohmann::json passes = nlohmann::json::array();
    for (auto& p : f->times) passes.push_back({{"name", p.name}, {"ms", p.ms}});
    last_meta_ = {{"type", "frame"},
                  {"time", refine_scene_.time},
                  {"method", std::string(to_string(f->plan.meth))},
                  {"passes", passes},
                  {"render_ms", f->total_ms()},
                  {"plan", f->plan.to_json()},
                  {"impulses", nlohmann::json::array()},
                  {"refined", true},
                  {"refined_on", refined_backend_}};
    last_scene_ = refine_scene_;
    last_frame_ = std::move(f);
    cache_.clear();
    ++frame_no_;
    last_meta_["frame"] = frame_no_;
    ++server_metrics().refinements_sent;
    return true;
}

} // namespace pond
