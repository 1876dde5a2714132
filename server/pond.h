// pond.h: a live pond is one named, shared simulation (scene, impulses,
// clock) and the viewers watching it (pond_registry.h keeps them by name).
// Networking-free: a viewer is reached only through viewer_sink, which must
// never block.
#pragma once

#include "core/backend.h"
#include "io/image.h"
#include "protocol.h"
#include "server.h"

#include <nlohmann/json.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

namespace pond {

using shared_msg = std::shared_ptr<const std::string>;
using steady_clock = std::chrono::steady_clock;

// A viewer connection as the pond sees it. Both calls are thread-safe and
// return at once (the connection posts to its own strand).
class viewer_sink {
  public:
    virtual ~viewer_sink() = default;
    virtual void deliver_frame(shared_msg msg, std::uint64_t frame_no) = 0; // latest frame wins
    virtual void deliver_text(shared_msg msg) = 0;
    // False while the viewer's slot still holds an unsent frame: the pond then
    // skips it (and does not encode for it) and calls frame_skipped().
    virtual bool wants_frame() const = 0;
    virtual void frame_skipped() = 0;
};

struct viewer_prefs {
    view v = view::caustics;
    int size = 0; // 0: the pond's grid (scene view: 0 is 512 x 384, else size x 3/4 size)
    std::optional<camera_desc> camera; // the scene view's; unset: the pond scene's camera
    int fps = 30;
    bool paused = false;
    frame_encoding encoding = frame_encoding::rgb; // caustics and height (the scene view is rgb)
};

// One pond being simulated and streamed (the registry owns it; sessions hold it
// while they watch it).
class live_pond {
  public:
    live_pond(std::string name, const server_limits& lim, std::function<void()> wake);
    const std::string& name() const { return name_; }

    // Adds the viewer and returns the pond's hello fields {pond, scene} as of
    // that instant, under the one lock that impulses and scene changes take:
    // each of them is then either in that scene or reaches the viewer as a
    // message after it, never both and never neither. (Sending the hello
    // first and joining after lost what landed in between: issue 12.)
    nlohmann::json join(std::uint64_t viewer, std::weak_ptr<viewer_sink> sink, const viewer_prefs& p);
    void update_viewer(std::uint64_t viewer, const viewer_prefs& p);
    void leave(std::uint64_t viewer);
    int viewer_count() const;

    // The server's hello fields of this pond: {pond, scene, limits}.
    nlohmann::json hello_json() const;
    // Adds an impulse at the current pond time; returns the broadcast message
    // {type:"impulse", id, tag?, x, y, t, strength, viewer} after sending it
    // to every viewer. Throws proto_error (pond_full).
    nlohmann::json add_impulse(const impulse_request& r, std::uint64_t viewer);
    // Applies a partial scene (network parse options), broadcasts {type:"scene"}.
    // Throws proto_error with field "scene.<path>".
    nlohmann::json apply_patch(const nlohmann::json& patch, std::uint64_t viewer);
    nlohmann::json summary(bool with_scene) const; // REST /api/v1/ponds
    double render_ms() const { return render_ms_.load(); }
    double render_fps() const { return render_fps_.load(); }

    // Which lane of the renderer steps this pond (renderer.h): the live lane
    // while a frame takes at most limits.live_slice_ms to render,
    // the background lane once it costs more, back below half of that. Only
    // the lane that steps the pond moves it, at the end of a step.
    enum class lane { live, background };
    lane current_lane() const { return lane_.load(std::memory_order_acquire); }
    // The fraction of its lane's time this pond's frames took, over about the
    // last second: the live lane steps the ponds that used the least first.
    double share() const { return share_.load(); }
    // For `stats`: lane, share, the fps asked and rendered, a frame's cost,
    // and why the fps is lower than asked ("" when it is not).
    nlohmann::json schedule_json() const;

    // Render thread only: renders when due and hands the frame to the viewers
    // that should get it. Lowers `next_wake` to when it next needs the thread.
    // Says whether it rendered, had nothing due, or the backend failed the render.
    enum class step_result { idle, rendered, failed };
    // `stop`: the render's switch (the server's, set at the end of the SIGTERM grace).
    // may_render false: hand out frames already made, render nothing (the
    // lane holds this pond back for a cheaper one that is due sooner).
    step_result step(backend& b, steady_clock::time_point now, steady_clock::time_point& next_wake,
                     const render_stop* stop = nullptr, bool may_render = true);
    // Its lane's thread only: when its next frame is due as of its last step
    // (time_point::max() when still or unwatched), and a frame's cost.
    steady_clock::time_point render_due() const { return render_due_; }
    double cost_ms() const { return cost_ms_.load(); }
    // Its lane's thread only: the yield rule's memory. A pond yields at most
    // once for a frame: held back for one cheaper pond's frame, it renders
    // next, however soon that pond is due again.
    bool has_yielded() const { return yielded_due_ == render_due_; }
    void note_yield() { yielded_due_ = render_due_; }
    // For the registry's sweep: when the last viewer left (nullopt: has viewers).
    std::optional<steady_clock::time_point> empty_since() const;

    // Refined when still (docs/live.md): once the pond is still (no live
    // source, no change pending) and its last frame came from another method
    // than its scene's `refine`, it asks for one more frame of that method.
    // The background lane renders it (renderer::refine_ponds) under the fair
    // policy of every background render; a click or a scene change stops it.
    // The pond's lane then sends it to every viewer as the current frame,
    // with "refined": true in its metadata.
    struct refinement {
        scene s;                            // the still scene, with the refine method
        std::uint64_t version = 0;          // the pond's version it refines
        std::shared_ptr<render_stop> stop;  // requested by a click or a scene change
    };
    // Any thread but the pond's lane usually calls these two; both lock.
    // The refinement the pond waits for, handed out once; its stop follows
    // `also` (the server's) and has limits.rest_deadline_s.
    std::optional<refinement> take_refinement(const render_stop* also);
    // Its result: the frame, or nullptr when it was stopped or failed (a
    // refinement that failed is not asked again until the pond moves).
    void refinement_done(const refinement& r, std::shared_ptr<frame> f, const std::string& backend_name);

  private:
    struct viewer_entry {
        std::weak_ptr<viewer_sink> sink;
        viewer_prefs prefs;
        steady_clock::time_point next_send{}; // when its next frame is due (its own fps)
        std::uint64_t last_frame = 0;       // frame number last handed over
        std::uint64_t impulse_epoch = 0;    // newest impulse it has seen in a frame
        std::uint64_t skipped_frame = 0;    // frame number last counted as dropped for it
        steady_clock::time_point handed{};  // when it last got a frame (or joined)
        bool stalled = false;               // the watchdog has reported it; cleared by the next frame
    };
    // The watchdog (docs/server.md): a viewer owed a frame for longer than a
    // few of its frame intervals, with room in its slot, is logged, counted
    // (pond_viewer_stalls_total) and sent the current frame again.
    void watch_locked(steady_clock::time_point now, steady_clock::time_point& next_wake,
                      std::vector<std::shared_ptr<viewer_sink>>& held);
    double pond_time_locked(steady_clock::time_point now) const;
    // Hands `msg` to every viewer while mu_ is held: a viewer joins either
    // before (and gets it) or after (and its hello holds the change), and two
    // broadcasts reach every viewer in the order they were made. Returns the
    // sessions it reached, for the caller to drop after releasing mu_ (the
    // last reference to a session runs its destructor, which leaves the pond).
    std::vector<std::shared_ptr<viewer_sink>> broadcast_locked(const shared_msg& msg);
    void prune_locked(double t);

    const std::string name_;
    const server_limits lim_;
    std::function<void()> wake_;

    mutable std::mutex mu_;
    scene scene_;
    std::vector<std::uint64_t> ids_; // parallel to scene_.impulses
    std::uint64_t next_id_ = 1;
    steady_clock::time_point epoch_;
    double time0_ = 0;
    std::uint64_t version_ = 1, rendered_version_ = 0;
    std::uint64_t impulse_epoch_ = 0;
    std::map<std::uint64_t, viewer_entry> viewers_;
    std::optional<steady_clock::time_point> empty_since_;
    steady_clock::time_point next_due_{};
    steady_clock::time_point last_render_{};
    std::uint64_t frame_no_ = 0;
    bool resend_ = false;
    // Refinement (under mu_): the version that asks for one (0: none), whether
    // the background lane has taken it, the version whose refinement is over
    // (rendered, failed or not needed), its stop switch while it runs, and the
    // refined frame waiting for the lane to send it.
    std::uint64_t refine_asked_ = 0, refine_settled_ = 0;
    bool refine_taken_ = false;
    scene refine_scene_;
    std::shared_ptr<render_stop> refine_stop_;
    std::shared_ptr<frame> refined_frame_;
    std::uint64_t refined_version_ = 0;
    std::string refined_backend_;
    void stop_refinement_locked(const char* why);
    std::string refinement_refusal(const scene& s) const;
    // Its lane's thread: makes the refined frame the current one (true: there was one).
    bool install_refined_locked();

    // Render thread only (no lock): the last frame and its encodings.
    std::shared_ptr<const frame> last_frame_;
    nlohmann::json last_meta_;
    bool last_flat_ = false; // the last frame was flat and its scene held no impulse, not even one yet to start
    std::uint64_t frame_impulse_epoch_ = 0;
    scene last_scene_; // the scene of last_frame_ (the scene view needs its geometry)
    using look = std::tuple<int, int, std::string, int>; // view, size, camera (scene view only), encoding
    std::map<look, shared_msg> cache_; // -> message of frame_no_
    std::string backend_name_;

    std::atomic<double> render_ms_{0};
    std::atomic<double> render_fps_{0};
    std::atomic<double> share_{0};
    std::atomic<double> cost_ms_{0};  // a frame's render + encode, smoothed
    std::atomic<double> render_cost_ms_{0}; // its render alone, smoothed: what chooses the lane
    std::atomic<int> fps_asked_{0};
    std::atomic<lane> lane_{lane::live};
    std::atomic<bool> moving_{true}; // not a still pond: it renders at its fps
    steady_clock::time_point render_due_ = steady_clock::time_point::max(); // its lane's thread only
    steady_clock::time_point yielded_due_{}; // the render_due_ it last yielded at; its lane's thread only
    steady_clock::time_point fps_window_start_{};
    int fps_window_frames_ = 0;
    double window_cost_s_ = 0; // render + encode seconds in the current window
    std::uint64_t frames_costed_ = 0;
    // Render thread only: folds one step's cost into share_, cost_ms_ and the lane.
    void account(steady_clock::time_point now, double render_ms, double encode_ms, bool rendered);
};

} // namespace pond
