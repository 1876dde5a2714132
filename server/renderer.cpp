// renderer.cpp: the render thread loop (see renderer.h).
#include "renderer.h"

#include "log.h"
#include "metrics.h"
#include "select.h"

namespace pond {

renderer::renderer(std::string which, const server_limits& lim) : which_(std::move(which)), lim_(lim) {}

renderer::~renderer() { stop(); }

void renderer::start(std::function<void(const std::string&)> on_failure) {
    thread_ = std::thread([this, f = std::move(on_failure)] { run(f); });
}

void renderer::stop() {
    {
        std::lock_guard lk(mu_);
        stopping_ = true;
    }
    cv_.notify_all();
    rest_cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    for (auto& t : rest_workers_) t.join();
    rest_workers_.clear();
}

void renderer::wake() {
    {
        std::lock_guard lk(mu_);
        kicked_ = true;
    }
    cv_.notify_one();
}

bool renderer::submit(job j) {
    {
        std::lock_guard lk(mu_);
        auto& q = use_pool_ ? rest_jobs_ : jobs_;
        if (stopping_ || !ready_ || static_cast<int>(q.size()) >= lim_.rest_queue) return false;
        q.push_back(std::move(j));
    }
    (use_pool_ ? rest_cv_ : cv_).notify_one();
    return true;
}

void renderer::run_rest_worker(int index) {
    std::unique_ptr<backend> b = make_cpu_backend();
    log_line("REST worker " + std::to_string(index) + ": backend " + b->name());
    for (;;) {
        job j;
        {
            std::unique_lock lk(mu_);
            rest_cv_.wait(lk, [this] { return stopping_ || !rest_jobs_.empty(); });
            if (rest_jobs_.empty()) return; // stopping, and every queued render is done
            j = std::move(rest_jobs_.front());
            rest_jobs_.pop_front();
        }
        j(*b);
    }
}

std::string renderer::backend_name() const {
    std::lock_guard lk(mu_);
    return backend_name_;
}
std::string renderer::renderer_name() const {
    std::lock_guard lk(mu_);
    return renderer_name_;
}
std::string renderer::note() const {
    std::lock_guard lk(mu_);
    return note_;
}

// A GL backend that keeps failing while it runs (a lost context, a driver
// fault) is replaced by the CPU backend, which cannot lose a context: the
// ponds go on streaming, /readyz and the log say why.
void renderer::fall_back_to_cpu(std::unique_ptr<backend>& b) {
    const std::string why = "GL failed " + std::to_string(gl_failures_) +
                            " renders in a row; using the CPU backend";
    log_line("renderer: " + why);
    server_metrics().error("gl_fallback");
    b.reset(); // the GL context dies on the thread that made it
    b = make_cpu_backend();
    gl_failures_ = 0;
    std::lock_guard lk(mu_);
    backend_name_ = b->name();
    renderer_name_ = b->renderer();
    note_ = why;
}

void renderer::run(std::function<void(const std::string&)> on_failure) {
    std::unique_ptr<backend> b;
    try {
        backend_choice c = make_backend(which_);
        b = std::move(c.chosen);
        std::lock_guard lk(mu_);
        backend_name_ = b->name();
        renderer_name_ = b->renderer();
        note_ = c.note;
    } catch (const std::exception& e) {
        log_line(std::string("error: no renderer: ") + e.what());
        on_failure(e.what());
        return;
    }
    if (backend_name() == "cpu") {
        std::lock_guard lk(mu_);
        use_pool_ = true;
        for (int i = 0; i < std::max(1, lim_.rest_threads); ++i)
            rest_workers_.emplace_back([this, i] { run_rest_worker(i); });
    }
    ready_ = true;
    log_line("renderer: backend " + backend_name() + " (" + renderer_name() + ")" +
             (note().empty() ? "" : "; " + note()));

    auto next_sweep = steady_clock::now();
    for (;;) {
        job j;
        {
            std::lock_guard lk(mu_);
            if (!jobs_.empty()) {
                j = std::move(jobs_.front());
                jobs_.pop_front();
            } else if (stopping_) {
                break;
            }
        }
        if (j) j(*b); // one REST job per round, then the ponds

        auto now = steady_clock::now();
        auto next_wake = now + std::chrono::seconds(1);
        if (ponds_) {
            int failed = 0, rendered = 0;
            for (auto& p : ponds_->all()) {
                // Each pond reads the clock when its turn comes: the ponds before
                // it took time to render, and an impulse added meanwhile must not
                // lie in the future of this pond's frame.
                live_pond::step_result r = p->step(*b, steady_clock::now(), next_wake);
                failed += r == live_pond::step_result::failed;
                rendered += r == live_pond::step_result::rendered;
            }
            if (rendered) gl_failures_ = 0;
            gl_failures_ += failed;
            if (gl_failures_ >= gl_failures_before_fallback && b->name() == "gl") fall_back_to_cpu(b);
            if (now >= next_sweep) {
                ponds_->sweep(now);
                next_sweep = now + std::chrono::seconds(1);
            }
        }
        std::unique_lock lk(mu_);
        if (!jobs_.empty() || stopping_) continue;
        cv_.wait_until(lk, std::min(next_wake, next_sweep), [this] { return kicked_ || stopping_ || !jobs_.empty(); });
        kicked_ = false;
    }
    ready_ = false;
    b.reset(); // the GL context dies on the thread that made it
}

} // namespace pond
