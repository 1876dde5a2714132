// parallel.cpp: a small persistent thread pool behind parallel_for.
#include "parallel.h"

#include "stop.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <sched.h>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace pond {
namespace {

// Threads to use: POND_THREADS if set, else the CPUs this process may run on
// (sched_getaffinity, which a container's cpuset narrows), at least one.
unsigned thread_budget() {
    if (const char* env = std::getenv("POND_THREADS")) {
        long v = std::strtol(env, nullptr, 10);
        if (v >= 1 && v <= 256) return static_cast<unsigned>(v);
    }
    cpu_set_t set;
    if (sched_getaffinity(0, sizeof set, &set) == 0) return std::max(1, CPU_COUNT(&set));
    return std::max(1u, std::thread::hardware_concurrency());
}

thread_local bool background_thread = false;
thread_local bool this_thread_gives_way = false;
thread_local const render_stop* this_thread_stop = nullptr;

class pool {
  public:
    // gives_way: the background pool, whose workers give way to the foreground.
    explicit pool(bool gives_way = false) {
        unsigned hw = thread_budget();
        for (unsigned k = 1; k < hw; ++k)
            workers_.emplace_back([this, gives_way] {
                this_thread_gives_way = gives_way;
                loop();
            });
    }
    ~pool() {
        {
            std::lock_guard lk(m_);
            stop_ = true;
        }
        cv_.notify_all();
        for (auto& t : workers_) t.join();
    }
    int size() const { return static_cast<int>(workers_.size()) + 1; }

    void run(int n, const std::function<void(int, int)>& body) {
        int chunks = std::min(n, size());
        if (chunks <= 1 || busy_.exchange(true)) {
            // One chunk, or a nested/concurrent call: run inline.
            if (n > 0) body(0, n);
            return;
        }
        {
            std::lock_guard lk(m_);
            body_ = &body;
            stop_switch_ = current_stop(); // the workers check the caller's render
            error_ = nullptr;
            n_ = n;
            chunks_ = chunks;
            next_ = 1; // the caller takes chunk 0
            pending_ = chunks - 1;
            ++generation_;
        }
        cv_.notify_all();
        do_chunk(0);
        std::unique_lock lk(m_);
        done_cv_.wait(lk, [this] { return pending_ == 0; });
        body_ = nullptr;
        std::exception_ptr error = error_;
        error_ = nullptr;
        busy_ = false;
        lk.unlock();
        // A chunk that threw (a stopped render): every other chunk has ended,
        // and the first exception goes on in the caller.
        if (error) std::rethrow_exception(error);
    }

  private:
    void do_chunk(int c) {
        int begin = static_cast<int>(static_cast<long long>(n_) * c / chunks_);
        int end = static_cast<int>(static_cast<long long>(n_) * (c + 1) / chunks_);
        if (begin >= end) return;
        stop_scope scope(stop_switch_);
        try {
            (*body_)(begin, end);
        } catch (...) {
            std::lock_guard lk(error_m_);
            if (!error_) error_ = std::current_exception();
        }
    }
    void loop() {
        unsigned long seen = 0;
        std::unique_lock lk(m_);
        while (true) {
            cv_.wait(lk, [&] { return stop_ || (generation_ != seen && next_ < chunks_); });
            if (stop_) return;
            seen = generation_;
            while (next_ < chunks_) {
                int c = next_++;
                lk.unlock();
                do_chunk(c);
                lk.lock();
                if (--pending_ == 0) done_cv_.notify_one();
            }
        }
    }

    std::vector<std::thread> workers_;
    std::mutex m_;
    std::condition_variable cv_, done_cv_;
    const std::function<void(int, int)>* body_ = nullptr;
    const render_stop* stop_switch_ = nullptr;
    std::mutex error_m_;
    std::exception_ptr error_;
    int n_ = 0, chunks_ = 0, next_ = 0, pending_ = 0;
    unsigned long generation_ = 0;
    bool stop_ = false;
    std::atomic<bool> busy_{false};
};

pool& the_pool() {
    if (background_thread) {
        static pool background(true); // made by the first background thread: its workers share its priority
        return background;
    }
    static pool p;
    return p;
}

} // namespace

void parallel_for(int n, const std::function<void(int, int)>& body) { the_pool().run(n, body); }
int worker_count() { return the_pool().size(); }
void use_background_pool() { background_thread = this_thread_gives_way = true; }

// Giving way: while a foreground_scope lives, a background thread that comes
// to a check waits for it to end. So a live frame has the cores to itself
// within microseconds to a row's milliseconds, whatever the kernel's
// scheduler does with priorities, and the background still runs at its
// (low) priority beside other programs. A wait is at most 200 ms; after one
// that long the thread runs 20 ms without giving way, so that a foreground
// that never rests leaves the background about a tenth, not nothing.
namespace {
std::atomic<int> foreground_scopes{0};
std::mutex foreground_m;
std::condition_variable foreground_cv;
thread_local std::chrono::steady_clock::time_point free_until{};
} // namespace

foreground_scope::foreground_scope() { foreground_scopes.fetch_add(1, std::memory_order_acq_rel); }
foreground_scope::~foreground_scope() {
    if (foreground_scopes.fetch_sub(1, std::memory_order_acq_rel) == 1) {
        std::lock_guard lk(foreground_m);
        foreground_cv.notify_all();
    }
}

void give_way() {
    if (!this_thread_gives_way || foreground_scopes.load(std::memory_order_acquire) == 0) return;
    auto now = std::chrono::steady_clock::now();
    if (now < free_until) return;
    std::unique_lock lk(foreground_m);
    bool ended = foreground_cv.wait_for(lk, std::chrono::milliseconds(200), [] {
        return foreground_scopes.load(std::memory_order_acquire) == 0;
    });
    if (!ended) free_until = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
}
const render_stop* current_stop() { return this_thread_stop; }
void set_current_stop(const render_stop* s) { this_thread_stop = s; }

} // namespace pond
