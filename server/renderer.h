// renderer.h: the one render thread. It owns the backend (a GL context is
// bound to the thread that made it) and renders every watched pond at its
// frame rate. REST render jobs run on a pool of CPU backends when the
// server's backend is the CPU (the same bytes as `pond render --backend cpu`,
// and a 2048^2 render does not stop the live ponds); with GL they run on the
// render thread between pond rounds, one job per round.
#pragma once

#include "core/backend.h"
#include "pond_registry.h"
#include "server.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace pond {

class renderer {
  public:
    using job = std::function<void(backend&)>;

    renderer(std::string which, const server_limits& lim);
    ~renderer();
    void attach(pond_registry* ponds) { ponds_ = ponds; }
    // Starts the thread; `on_failure` runs (on that thread) if no backend can be made.
    void start(std::function<void(const std::string&)> on_failure);
    // Finishes the queued jobs, then stops the thread.
    void stop();
    void wake();
    // Queues a job for the render thread; false when the queue is full or stopping.
    bool submit(job j);

    bool ready() const { return ready_.load(); }
    std::string backend_name() const;
    std::string renderer_name() const;
    std::string note() const;

  private:
    void run(std::function<void(const std::string&)> on_failure);
    void fall_back_to_cpu(std::unique_ptr<backend>& b);
    void run_rest_worker(int index);

    const std::string which_;
    const server_limits lim_;
    pond_registry* ponds_ = nullptr;
    std::thread thread_;
    mutable std::mutex mu_;
    std::condition_variable cv_;
    std::deque<job> jobs_;      // for the render thread (GL)
    std::deque<job> rest_jobs_; // for the CPU pool
    std::condition_variable rest_cv_;
    std::vector<std::thread> rest_workers_;
    bool use_pool_ = false;
    bool stopping_ = false;
    bool kicked_ = false;
    std::atomic<bool> ready_{false};
    std::string backend_name_, renderer_name_, note_;
    int gl_failures_ = 0; // pond renders failed since the last one that worked (render thread)
    static constexpr int gl_failures_before_fallback = 3;
};

} // namespace pond
