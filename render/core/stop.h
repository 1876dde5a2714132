// stop.h: a render's stop switch. Whoever asked for a render may stop it
// (the server: a REST render past limits.rest_deadline_s, every render at
// the end of the SIGTERM grace); the render then ends at its next check
// with render_stopped, and frees what it held as the exception unwinds.
//
// The checks: the frame driver's, before each pass; check_stop() in the
// passes' row loops (CPU: in the loop's increment, `++j, check_stop()`)
// and between bounded GPU jobs (GL exact). A row costs microseconds to
// milliseconds, so a stop takes effect within a few milliseconds, whatever
// the frame costs in all. Without a switch a check is one thread-local read.
//
// Usage:
//   render_stop stop;                       // shared with whoever may stop it
//   stop.set_deadline(now + 30s);           // optional
//   rq.stop = &stop;  b.render(rq);         // throws render_stopped once stopped
//   stop.request("server: stopping");       // from any thread
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <string>

namespace pond {

class render_stopped : public std::runtime_error {
    using std::runtime_error::runtime_error;
};

class render_stop {
  public:
    using clock = std::chrono::steady_clock;
    // `also`: a second switch this one follows (the server's own, at SIGTERM).
    explicit render_stop(const render_stop* also = nullptr) : also_(also) {}
    void request(const std::string& why) {
        {
            std::lock_guard lk(mu_);
            if (why_.empty()) why_ = why;
        }
        requested_.store(true, std::memory_order_release);
    }
    void set_deadline(clock::time_point t, const std::string& why) {
        deadline_ = t;
        deadline_why_ = why;
        has_deadline_ = true;
    }
    bool requested() const {
        return requested_.load(std::memory_order_acquire) || (has_deadline_ && clock::now() >= deadline_) ||
               (also_ && also_->requested());
    }
    std::string why() const {
        if (requested_.load(std::memory_order_acquire)) {
            std::lock_guard lk(mu_);
            return why_;
        }
        if (has_deadline_ && clock::now() >= deadline_) return deadline_why_;
        return also_ ? also_->why() : std::string();
    }
    // Throws render_stopped(why()) once stopped.
    void check() const {
        if (requested()) throw render_stopped(why());
    }

  private:
    const render_stop* also_;
    std::atomic<bool> requested_{false};
    mutable std::mutex mu_;
    std::string why_;
    bool has_deadline_ = false; // set before the render starts, read by it
    clock::time_point deadline_{};
    std::string deadline_why_;
};

// The stop switch of the render running on this thread (the frame driver
// sets it for the frame; parallel_for hands it to its workers).
const render_stop* current_stop();
void set_current_stop(const render_stop* s);
void give_way(); // parallel.h: a background thread waits here while the foreground renders
// check() of the current render's switch, if it has one; a background
// render also gives way to the foreground here.
inline void check_stop() {
    give_way();
    if (const render_stop* s = current_stop()) s->check();
}

// Sets the thread's current stop switch for a scope.
class stop_scope {
  public:
    explicit stop_scope(const render_stop* s) : prev_(current_stop()) { set_current_stop(s); }
    ~stop_scope() { set_current_stop(prev_); }
    stop_scope(const stop_scope&) = delete;
    stop_scope& operator=(const stop_scope&) = delete;

  private:
    const render_stop* prev_;
};

} // namespace pond
