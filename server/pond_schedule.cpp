// pond_schedule.cpp: how a live pond shares its render lane (see pond.h and
// docs/server.md "Fair shares and bounded work"): what its frames cost, its
// share of the lane, the lane it belongs in and why its fps is lower than
// asked; and the watchdog that resends a frame a viewer is owed.
#include "pond.h"

#include "log.h"
#include "metrics.h"

#include <algorithm>

namespace pond {

using seconds_d = std::chrono::duration<double>;

void live_pond::account(steady_clock::time_point now, double render_ms, double encode_ms, bool rendered) {
    if (fps_window_start_ == steady_clock::time_point{}) fps_window_start_ = now;
    fps_window_frames_ += rendered;
    window_cost_s_ += (render_ms + encode_ms) / 1e3;
    double win = seconds_d(now - fps_window_start_).count();
    if (win >= 1.0) {
        render_fps_ = fps_window_frames_ / win;
        share_ = std::min(1.0, window_cost_s_ / win); // a frame longer than the window is charged to it whole
        fps_window_start_ = now;
        fps_window_frames_ = 0;
        window_cost_s_ = 0;
    }
    if (!rendered) return;
    // A pond's first frame pays what is paid once (shader compiles, pools,
    // caches): it does not count toward the lane the pond belongs in.
    if (frames_costed_++ == 0) return;
    auto smooth = [](double old, double now_ms) { return old > 0 ? 0.5 * old + 0.5 * now_ms : now_ms; };
    cost_ms_ = smooth(cost_ms_.load(), render_ms + encode_ms); // the lane's time: the yield rule's measure
    // The lane is chosen by the render alone: what grows with the pond's
    // pebbles, grid and method. Encoding grows with what its viewers ask (a
    // 1024-pixel look of a 64² pond costs tens of ms): a big screen, or a
    // viewer that never reads, must not send a light pond to the background.
    const double avg = smooth(render_cost_ms_.load(), render_ms);
    render_cost_ms_ = avg;
    lane want = lane_.load();
    if (want == lane::live && avg > lim_.live_slice_ms) want = lane::background;
    else if (want == lane::background && avg < lim_.live_slice_ms / 2) want = lane::live;
    if (want == lane_.load()) return;
    log_line("renderer: pond " + name_ + ": frames take " + std::to_string(static_cast<int>(avg)) +
             " ms to render; now in the " + (want == lane::live ? "live" : "background") + " lane");
    // The last frame stays: a backend's render() leaves E and h on the host,
    // so the other lane's backend can encode any look of it. Its serial goes:
    // a GL backend reads a frame whose serial matches its own latest from the
    // GPU, and the other lane's GL backend counts serials of its own.
    if (last_frame_ && last_frame_->serial != 0) {
        auto copy = std::make_shared<frame>(*last_frame_);
        copy->serial = 0;
        last_frame_ = std::move(copy);
    }
    lane_.store(want, std::memory_order_release);
    wake_();
}

nlohmann::json live_pond::schedule_json() const {
    lane l = lane_.load();
    int asked = fps_asked_.load();
    double fps = render_fps_.load(), cost = cost_ms_.load();
    std::string why;
    if (!moving_.load()) why = "";
    else if (l == lane::background)
        why = "its frames take " + std::to_string(static_cast<int>(render_cost_ms_.load())) +
              " ms to render, more than the live slice of " + std::to_string(static_cast<int>(lim_.live_slice_ms)) +
              " ms: they render in the background lane";
    else if (asked > 0 && fps < 0.9 * asked && cost * asked > 1000)
        why = "its frames cost " + std::to_string(static_cast<int>(cost)) + " ms: at most " +
              std::to_string(static_cast<int>(1000 / std::max(cost, 1e-3))) + " fps";
    else if (asked > 0 && fps > 0 && fps < 0.9 * asked)
        why = "the live lane is shared with other ponds";
    return {{"lane", l == lane::live ? "live" : "background"},
            {"share", share_.load()},
            {"fps_asked", asked},
            {"fps", fps},
            {"cost_ms", cost},
            {"why_lower", why}};
}

void live_pond::watch_locked(steady_clock::time_point now, steady_clock::time_point& next_wake,
                        std::vector<std::shared_ptr<viewer_sink>>& held) {
    // Owed a frame: a newer one exists, or a change waits to be rendered, or
    // the water moves (frames are due at the viewer's fps).
    bool pond_moves = version_ != rendered_version_ || !last_flat_;
    for (auto& [id, v] : viewers_) {
        if (v.prefs.paused || !(v.last_frame < frame_no_ || pond_moves)) {
            v.handed = now; // up to date: the time owed counts from here
            continue;
        }
        if (v.stalled) continue; // reported once a stall
        // A few of its frame intervals, and a few of the pond's render times
        // (a costly frame comes later), and never under 2 s.
        double limit = std::max({4.0 / v.prefs.fps, 4e-3 * render_ms_.load(), 2.0});
        if (seconds_d(now - v.handed).count() <= limit) continue;
        auto sink = v.sink.lock();
        if (!sink) continue;
        bool slow = !sink->wants_frame(); // its slot is full: the client reads slowly, not our bug
        held.push_back(std::move(sink));
        if (slow) continue;
        v.stalled = true;
        ++server_metrics().viewer_stalls;
        log_line("warning: pond " + name_ + ": viewer " + std::to_string(id) + " has had no frame for " +
                 std::to_string(seconds_d(now - v.handed).count()) + " s (frame " + std::to_string(frame_no_) +
                 ", it has " + std::to_string(v.last_frame) + (pond_moves ? ", the pond moves" : "") +
                 "): a stall, counted in pond_viewer_stalls_total; sending it the current frame again");
        v.last_frame = 0; // hand it the current frame at the next step
        v.next_send = {};
        next_wake = now;
    }
}

} // namespace pond
