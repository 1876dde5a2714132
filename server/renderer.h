// renderer.h: the render lanes. Each lane is a thread that owns its own
// backend (a GL context is bound to the thread that made it):
//   - the live lane (one thread, normal priority) steps every pond whose
//     frames are cheap (live_pond::lane::live), the ponds that used the least
//     of it over the last second first;
//   - the background lane (limits.rest_threads threads at a low CPU
//     priority, nice 10, with a CPU pool of their own, giving way to the live
//     lane while it renders) runs the REST renders, and
//     its first thread also steps the ponds whose frames cost more than
//     limits.live_slice_ms (live_pond::lane::background).
// So neither a heavy REST render nor a heavy pond takes time from a cheap
// pond's viewers (docs/server.md "Fair shares and bounded work"). Both lanes
// use the same kind of backend (GL when the live lane has GL), except on a
// software GL (llvmpipe), where the background lane uses the CPU backend:
// llvmpipe's threads are shared by every context and keep their priority.
#pragma once

#include "core/backend.h"
#include "pond_registry.h"
#include "server.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace pond {

class renderer {
  public:
    // A REST job: it renders with `b`, under a stop switch of its own that
    // follows `server_stop` (set at the end of the SIGTERM grace).
    using job = std::function<void(backend& b, const render_stop& server_stop)>;

    renderer(std::string which, const server_limits& lim);
    ~renderer();
    void attach(pond_registry* ponds) { ponds_ = ponds; }
    // Starts the lanes; `on_failure` runs (on the live lane's thread) if no backend can be made.
    void start(std::function<void(const std::string&)> on_failure);
    // Finishes the queued jobs, then stops the lanes.
    void stop();
    void wake();
    // Queues a REST job for the background lane; false when the queue is full or stopping.
    bool submit(job j);

    // Stops every render in flight and every one still to start (each ends
    // with render_stopped at its next check): the end of the SIGTERM grace.
    void stop_renders(const std::string& why) { server_stop_.request(why); }

    bool ready() const { return ready_.load(); }
    std::string backend_name() const;
    // The backend the background lane renders REST with ("cpu" on a software GL).
    std::string rest_backend_name() const;
    std::string renderer_name() const;
    std::string note() const;

  private:
    void run_live(std::function<void(const std::string&)> on_failure);
    void run_background(int index);
    void fall_back_to_cpu(std::unique_ptr<backend>& b);
    // Steps the ponds of one lane; lowers next_wake. Returns (rendered, failed).
    std::pair<int, int> step_ponds(backend& b, live_pond::lane lane, steady_clock::time_point& next_wake);
    // Background lane, thread 0: renders one refinement that a still pond
    // asks for (live_pond::take_refinement), when no REST render waits.
    // True when it rendered one (there may be more).
    bool refine_one(backend& b);

    const std::string which_;
    const server_limits lim_;
    pond_registry* ponds_ = nullptr;
    std::thread live_;
    std::vector<std::thread> background_;
    mutable std::mutex mu_;
    std::condition_variable live_cv_, background_cv_;
    std::deque<job> jobs_; // REST renders, for the background lane
    bool stopping_ = false;
    bool live_kicked_ = false, background_kicked_ = false;
    std::atomic<bool> ready_{false};
    render_stop server_stop_;
    // Every refinement follows this switch (it follows server_stop_): stop()
    // sets it, since a refinement is no job to finish before exiting.
    render_stop refine_stop_{&server_stop_};
    std::unique_ptr<backend> refine_cpu_; // thread 0: reference beside a GL backend (GL has no reference)
    std::string backend_name_, renderer_name_, note_;
    bool live_on_cpu_ = true; // the live backend's on_cpu(): a software GL's REST goes to the CPU backend
    int gl_failures_ = 0; // live renders failed since the last one that worked (live lane)
    static constexpr int gl_failures_before_fallback = 3;
};

} // namespace pond
