// pond.cpp: the shared simulation of one pond and its render step on the
// render thread (see pond.h).
#include "pond.h"

#include "frame_encoder.h"
#include "render_cost.h"

#include "core/heightfield.h"
#include "log.h"
#include "metrics.h"

#include <algorithm>
#include <cmath>

namespace pond {
namespace {

using seconds_d = std::chrono::duration<double>;

scene calm_scene() {
    scene s = parse_scene(nlohmann::json::object());
    s.impulses.clear();
    s.time = 0;
    return s;
}

} // namespace

live_pond::live_pond(std::string name, const server_limits& lim, std::function<void()> wake)
    : name_(std::move(name)), lim_(lim), wake_(std::move(wake)), scene_(calm_scene()),
      epoch_(steady_clock::now()), empty_since_(steady_clock::now()) {}

double live_pond::pond_time_locked(steady_clock::time_point now) const {
    return time0_ + seconds_d(now - epoch_).count();
}

void live_pond::prune_locked(double t) {
    // The renderer's rule (MODEL.md section 2): an impulse leaves the pond once
    // every one of its sources is under 1e-7 m over all of it, about 5 s after
    // a pebble with the default waves; then, with nothing else, the pond is still.
    std::size_t k = 0;
    for (std::size_t i = 0; i < scene_.impulses.size(); ++i) {
        const impulse& im = scene_.impulses[i];
        if (impulse_dead(scene_, im, t)) continue;
        scene_.impulses[k] = im;
        ids_[k] = ids_[i];
        ++k;
    }
    scene_.impulses.resize(k);
    ids_.resize(k);
}

nlohmann::json live_pond::join(std::uint64_t viewer, std::weak_ptr<viewer_sink> sink, const viewer_prefs& p) {
    nlohmann::json hello;
    {
        std::lock_guard lk(mu_);
        viewer_entry e;
        e.sink = std::move(sink);
        e.prefs = p;
        e.handed = steady_clock::now();
        viewers_[viewer] = std::move(e);
        empty_since_.reset();
        scene s = scene_;
        s.time = pond_time_locked(steady_clock::now());
        hello = {{"pond", name_}, {"scene", to_json(s)}};
    }
    wake_();
    return hello;
}

void live_pond::update_viewer(std::uint64_t viewer, const viewer_prefs& p) {
    {
        std::lock_guard lk(mu_);
        auto it = viewers_.find(viewer);
        if (it == viewers_.end()) return;
        bool new_look = it->second.prefs.v != p.v || it->second.prefs.size != p.size ||
                        (p.camera && (!it->second.prefs.camera ||
                                      to_json(*p.camera) != to_json(*it->second.prefs.camera)));
        it->second.prefs = p;
        if (new_look || !p.paused) it->second.last_frame = 0; // send the current frame again
    }
    wake_();
}

void live_pond::leave(std::uint64_t viewer) {
    std::lock_guard lk(mu_);
    viewers_.erase(viewer);
    if (viewers_.empty()) {
        empty_since_ = steady_clock::now();
        stop_refinement_locked("its last viewer left"); // asked again when one joins
    }
}

int live_pond::viewer_count() const {
    std::lock_guard lk(mu_);
    return static_cast<int>(viewers_.size());
}

std::optional<steady_clock::time_point> live_pond::empty_since() const {
    std::lock_guard lk(mu_);
    return empty_since_;
}

std::vector<std::shared_ptr<viewer_sink>> live_pond::broadcast_locked(const shared_msg& msg) {
    // deliver_text only posts to the viewer's strand: it never blocks and
    // never calls back into the pond, so it may run under mu_.
    std::vector<std::shared_ptr<viewer_sink>> reached;
    for (auto& [id, v] : viewers_)
        if (auto s = v.sink.lock()) {
            s->deliver_text(msg);
            reached.push_back(std::move(s));
        }
    return reached;
}

nlohmann::json live_pond::add_impulse(const impulse_request& r, std::uint64_t viewer) {
    nlohmann::json msg;
    std::vector<std::shared_ptr<viewer_sink>> reached; // dropped after the lock
    {
        std::lock_guard lk(mu_);
        auto now = steady_clock::now();
        double t = pond_time_locked(now);
        if (static_cast<int>(ids_.size()) >= lim_.max_pond_impulses) prune_locked(t);
        if (static_cast<int>(ids_.size()) >= lim_.max_pond_impulses)
            throw proto_error("pond_full", "",
                              "pond: has " + std::to_string(ids_.size()) +
                                  " live impulses, the limit is " + std::to_string(lim_.max_pond_impulses));
        impulse im;
        im.x = r.x * scene_.width;
        im.y = r.y * scene_.width;
        im.t = t;
        im.strength = r.strength;
        scene_.impulses.push_back(im);
        std::uint64_t id = next_id_++;
        ids_.push_back(id);
        ++version_;
        impulse_epoch_ = id;
        stop_refinement_locked("the water moves again");
        // Render as soon as the frame rate cap allows: this is click-to-frame latency.
        auto earliest = last_render_ + std::chrono::duration_cast<steady_clock::duration>(
                                           seconds_d(1.0 / lim_.max_fps));
        next_due_ = std::min(next_due_, std::max(now, earliest));
        msg = {{"type", "impulse"}, {"id", id}, {"x", r.x}, {"y", r.y}, {"t", t},
               {"strength", r.strength}, {"viewer", viewer}};
        if (r.tag) msg["tag"] = *r.tag;
        reached = broadcast_locked(std::make_shared<const std::string>(msg.dump()));
    }
    wake_();
    return msg;
}

nlohmann::json live_pond::apply_patch(const nlohmann::json& patch, std::uint64_t viewer) {
    nlohmann::json msg;
    std::vector<std::shared_ptr<viewer_sink>> reached; // dropped after the lock
    {
        std::lock_guard lk(mu_);
        auto now = steady_clock::now();
        scene base = scene_;
        base.time = pond_time_locked(now);
        scene next;
        try {
            next = apply_scene_patch(base, patch, parse_options{});
        } catch (const scene_error& e) {
            std::string f = e.path().empty() ? "scene" : "scene." + e.path();
            throw proto_error("bad_request", f, f + ": " + e.reason());
        }
        if (next.grid > lim_.live_max_grid)
            throw proto_error("bad_request", "scene.grid",
                              "scene.grid: a live pond allows at most " + std::to_string(lim_.live_max_grid) +
                                  ", got " + std::to_string(next.grid));
        if (static_cast<int>(next.impulses.size()) > lim_.max_pond_impulses)
            throw proto_error("bad_request", "scene.impulses",
                              "scene.impulses: a live pond allows at most " +
                                  std::to_string(lim_.max_pond_impulses) + ", got " +
                                  std::to_string(next.impulses.size()));
        if (auto refusal = cost_refusal(next, estimate_render_cost(next, false),
                                        {lim_.live_max_source_cells, lim_.live_max_pairs}, "live ponds", "scene."))
            throw *refusal;
        if (patch.contains("refine"))
            if (std::string why = refinement_refusal(next); !why.empty())
                throw proto_error("too_much_work", "scene.refine", "scene.refine: " + why);
        if (patch.contains("time")) {
            time0_ = next.time;
            epoch_ = now;
        }
        if (patch.contains("impulses")) {
            ids_.clear();
            for (std::size_t i = 0; i < next.impulses.size(); ++i) ids_.push_back(next_id_++);
            impulse_epoch_ = next_id_ - 1;
        }
        scene_ = std::move(next);
        ++version_;
        stop_refinement_locked("the water moves again");
        next_due_ = now;
        scene shown = scene_;
        shown.time = pond_time_locked(now);
        msg = {{"type", "scene"}, {"scene", to_json(shown)}, {"by", viewer}};
        reached = broadcast_locked(std::make_shared<const std::string>(msg.dump()));
    }
    wake_();
    return msg;
}

nlohmann::json live_pond::summary(bool with_scene) const {
    std::lock_guard lk(mu_);
    auto now = steady_clock::now();
    nlohmann::json ids = nlohmann::json::array();
    for (auto id : ids_) ids.push_back(id);
    nlohmann::json j = {{"name", name_},
                        {"viewers", viewers_.size()},
                        {"frame", frame_no_},
                        {"time", pond_time_locked(now)},
                        {"impulses", ids},
                        {"fps", render_fps_.load()},
                        {"render_ms", render_ms_.load()},
                        {"schedule", schedule_json()}};
    if (with_scene) {
        scene s = scene_;
        s.time = pond_time_locked(now);
        j["scene"] = to_json(s);
    }
    return j;
}

live_pond::step_result live_pond::step(backend& b, steady_clock::time_point now, steady_clock::time_point& next_wake,
                                       const render_stop* stop, bool may_render) {
    // Sessions locked while mu_ is held are dropped only after it is released
    // (declared before lk): a session's destructor leaves the pond.
    std::vector<std::shared_ptr<viewer_sink>> held;
    std::unique_lock lk(mu_);
    int max_fps = 0;
    for (auto it = viewers_.begin(); it != viewers_.end();) {
        if (it->second.sink.expired()) {
            it = viewers_.erase(it);
            continue;
        }
        if (!it->second.prefs.paused) max_fps = std::max(max_fps, it->second.prefs.fps);
        ++it;
    }
    if (viewers_.empty() && !empty_since_) empty_since_ = now;
    fps_asked_ = max_fps;
    if (max_fps == 0) return step_result::idle; // nobody is watching
    auto period = std::chrono::duration_cast<steady_clock::duration>(seconds_d(1.0 / max_fps));
    install_refined_locked();

    bool changed = version_ != rendered_version_;
    bool still = last_frame_ && last_flat_ && !changed; // a flat pond where nothing changed
    bool rendered = false;
    render_due_ = still ? steady_clock::time_point::max() : next_due_;
    if (!still && may_render && now >= next_due_) {
        double t = pond_time_locked(now);
        prune_locked(t);
        scene snap = scene_;
        snap.time = t;
        // An impulse that starts after t leaves this frame flat, yet the pond is
        // not still: it must be rendered again when the impulse begins.
        bool no_impulses = snap.impulses.empty();
        std::vector<std::uint64_t> ids = ids_;
        std::uint64_t ver = version_, epoch = impulse_epoch_;
        last_render_ = now;
        next_due_ = next_due_ + period < now ? now + period : next_due_ + period;
        lk.unlock();

        frame f;
        try {
            render_request rq;
            rq.s = std::move(snap);
            rq.stop = stop;
            f = b.render(rq);
            last_scene_ = rq.s;
        } catch (const std::exception& e) {
            log_line("error: pond " + name_ + ": render failed: " + e.what());
            server_metrics().error("render_failed");
            lk.lock();
            for (auto& [id, v] : viewers_) v.handed = now; // a failing render is an error, not a stall
            next_due_ = now + std::chrono::seconds(1);
            next_wake = std::min(next_wake, next_due_);
            return step_result::failed;
        }
        double total = f.total_ms();
        server_metrics().frame_rendered(total, f.times);
        render_ms_ = total;
        nlohmann::json passes = nlohmann::json::array();
        for (auto& p : f.times) passes.push_back({{"name", p.name}, {"ms", p.ms}});
        last_flat_ = f.plan.flat && no_impulses;
        last_meta_ = {{"type", "frame"},
                      {"time", t},
                      {"method", std::string(to_string(f.plan.meth))},
                      {"passes", passes},
                      {"render_ms", total},
                      {"plan", f.plan.to_json()},
                      {"impulses", ids},
                      {"refined", false}};
        last_frame_ = std::make_shared<const frame>(std::move(f));
        cache_.clear();
        frame_impulse_epoch_ = epoch;
        lk.lock();
        ++frame_no_;
        last_meta_["frame"] = frame_no_;
        rendered_version_ = ver;
        rendered = true;
    }
    if (!last_frame_) return step_result::idle;

    // Hand the frame to every viewer that has not got it and may have it now.
    std::map<look, std::pair<camera_desc, std::vector<std::shared_ptr<viewer_sink>>>> groups;
    for (auto& [id, v] : viewers_) {
        if (v.prefs.paused || v.last_frame >= frame_no_) continue;
        bool fresh = v.impulse_epoch < frame_impulse_epoch_; // a frame with a new impulse goes at once
        // Each viewer keeps its own schedule at its fps (a late wake-up does
        // not push every later frame back); 2 ms of slack absorbs jitter.
        auto period = std::chrono::duration_cast<steady_clock::duration>(seconds_d(1.0 / v.prefs.fps));
        auto slack = std::chrono::milliseconds(2);
        if (!fresh && now + slack < v.next_send) {
            next_wake = std::min(next_wake, v.next_send - slack);
            continue;
        }
        auto sink = v.sink.lock();
        if (!sink) continue;
        if (!sink->wants_frame()) { // a slow viewer: it gets the next frame it can take
            if (v.skipped_frame != frame_no_) { // count each frame once, however often step() runs
                v.skipped_frame = frame_no_;
                sink->frame_skipped();
            }
            held.push_back(std::move(sink));
            continue;
        }
        int size = v.prefs.size ? v.prefs.size : v.prefs.v == view::scene ? 0 : last_frame_->e.n;
        camera_desc cam = v.prefs.camera ? *v.prefs.camera : last_scene_.camera;
        std::string cam_key = v.prefs.v == view::scene ? to_json(cam).dump() : std::string();
        auto enc = v.prefs.v == view::scene ? frame_encoding::rgb : v.prefs.encoding;
        auto& g = groups[{static_cast<int>(v.prefs.v), size, cam_key, static_cast<int>(enc)}];
        g.first = cam;
        g.second.push_back(std::move(sink));
        v.last_frame = frame_no_;
        v.handed = now;
        v.stalled = false;
        // On schedule: one period on; late by more than a period, or sent
        // early for a fresh impulse: one period from now at the latest.
        v.next_send = v.next_send + period < now ? now + period : std::min(v.next_send + period, now + period);
        v.impulse_epoch = frame_impulse_epoch_;
    }
    moving_ = !(last_flat_ && version_ == rendered_version_);
    render_due_ = moving_ ? next_due_ : steady_clock::time_point::max();
    // Still, and its frame not of the refine method: ask the background lane for one.
    bool ask_refinement = false;
    if (!moving_ && refine_settled_ != version_ && refine_asked_ != version_) {
        std::string too_costly;
        if (!scene_.refine || last_frame_->plan.meth == *scene_.refine ||
            !(too_costly = refinement_refusal(scene_)).empty()) {
            refine_settled_ = version_; // nothing to refine, or too costly to
            if (!too_costly.empty()) log_line("renderer: pond " + name_ + ": no refinement: " + too_costly);
        } else {
            refine_asked_ = version_;
            refine_taken_ = false;
            refine_scene_ = last_scene_;
            refine_scene_.meth = *scene_.refine;
            refine_scene_.accuracy = accuracy_level::none;
            ask_refinement = true;
        }
    }
    // A pond held back (may_render false) is woken by the pond it yields to.
    if (moving_ && may_render) next_wake = std::min(next_wake, next_due_);
    watch_locked(now, next_wake, held);
    std::uint64_t frame_no = frame_no_;
    lk.unlock();
    if (ask_refinement) wake_();

    auto encode_start = steady_clock::now();
    for (auto& [key, group] : groups) {
        auto& msg = cache_[key];
        if (!msg) {
            try {
                msg = encode_frame(b, *last_frame_, last_scene_, static_cast<view>(std::get<0>(key)),
                                   std::get<1>(key), group.first,
                                   static_cast<frame_encoding>(std::get<3>(key)), last_meta_);
            } catch (const std::exception& e) {
                log_line("error: pond " + name_ + ": encode failed: " + e.what());
                server_metrics().error("encode_failed");
                cache_.erase(key);
                continue;
            }
        }
        for (auto& s : group.second) s->deliver_frame(msg, frame_no);
    }
    double encode_ms = groups.empty() ? 0 : seconds_d(steady_clock::now() - encode_start).count() * 1e3;
    account(now, rendered ? render_ms_.load() : 0, encode_ms, rendered);
    return rendered ? step_result::rendered : step_result::idle;
}

} // namespace pond
