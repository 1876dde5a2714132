// renderer.h: the one render thread. It owns the backend (a GL context is
// bound to the thread that made it), renders every watched pond at its frame
// rate and runs REST render jobs in between, one job per round, so a burst
// of REST requests delays live frames by at most one render each.
#pragma once

#include "core/backend.h"
#include "pond.h"
#include "server.h"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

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

    const std::string which_;
    const server_limits lim_;
    pond_registry* ponds_ = nullptr;
    std::thread thread_;
    mutable std::mutex mu_;
    std::condition_variable cv_;
    std::deque<job> jobs_;
    bool stopping_ = false;
    bool kicked_ = false;
    std::atomic<bool> ready_{false};
    std::string backend_name_, renderer_name_, note_;
};

} // namespace pond
