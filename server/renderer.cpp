// renderer.cpp: the live and background render lanes (see renderer.h).
#include "renderer.h"

#include "log.h"
#include "metrics.h"
#include "select.h"

#include "core/parallel.h"

#include <algorithm>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace pond {
namespace {

// The calling thread, and every thread it makes from now on (its CPU pool),
// at a low CPU priority: nice 10, a CFS weight of 110 against 1024, so that
// beside other programs the background still gets about a tenth of a busy
// machine. Against the live lane it does more: it gives way (parallel.h,
// foreground_scope). A priority alone was not enough on an EEVDF kernel
// (Linux 6.6 on): a waking thread does not preempt a running one of lower
// weight before that one's slice is out, and a live frame wakes threads many
// times (pool hand-offs, llvmpipe's tiles). Beside a 1024² pond in the
// background lane a calm 256² viewer kept 65-86% of its fps at nice 10,
// 65-77% at nice 19; SCHED_IDLE gave 89-101% but starved the background
// beside any busy program (a sanitized CI run: a background pond sent no
// frame for 30 s while other tests ran). Raising the nice value needs no
// privilege. Linux only; elsewhere a no-op.
constexpr int background_nice = 10;
void lower_this_thread_priority() {
#ifdef __linux__
    setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), background_nice);
#endif
}

} // namespace

renderer::renderer(std::string which, const server_limits& lim) : which_(std::move(which)), lim_(lim) {}

renderer::~renderer() { stop(); }

void renderer::start(std::function<void(const std::string&)> on_failure) {
    live_ = std::thread([this, f = std::move(on_failure)] { run_live(f); });
}

void renderer::stop() {
    {
        std::lock_guard lk(mu_);
        stopping_ = true;
    }
    refine_stop_.request("server: stopping");
    live_cv_.notify_all();
    background_cv_.notify_all();
    if (live_.joinable()) live_.join();
    for (auto& t : background_) t.join();
    background_.clear();
}

void renderer::wake() {
    {
        std::lock_guard lk(mu_);
        live_kicked_ = background_kicked_ = true;
    }
    live_cv_.notify_one();
    background_cv_.notify_one();
}

bool renderer::submit(job j) {
    {
        std::lock_guard lk(mu_);
        if (stopping_ || !ready_ || static_cast<int>(jobs_.size()) >= lim_.rest_queue) return false;
        jobs_.push_back(std::move(j));
    }
    background_cv_.notify_one();
    return true;
}

std::string renderer::backend_name() const {
    std::lock_guard lk(mu_);
    return backend_name_;
}
std::string renderer::rest_backend_name() const {
    std::lock_guard lk(mu_);
    return backend_name_ == "gl" && live_on_cpu_ ? "cpu" : backend_name_;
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
// ponds go on streaming, /readyz and the log say why. The background lane
// follows (it makes the live lane's kind of backend before its next job).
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
    live_on_cpu_ = b->on_cpu();
    note_ = why;
}

std::pair<int, int> renderer::step_ponds(backend& b, live_pond::lane lane, steady_clock::time_point& next_wake) {
    if (!ponds_) return {0, 0};
    std::vector<std::shared_ptr<live_pond>> mine;
    for (auto& p : ponds_->all())
        if (p->current_lane() == lane) mine.push_back(std::move(p));
    // Least served first: when several ponds are due at once, the one that
    // used the least of the lane over the last second goes first, so a cheap
    // pond waits for at most one frame of a costly one.
    std::stable_sort(mine.begin(), mine.end(), [](auto& a, auto& c) { return a->share() < c->share(); });
    int rendered = 0, failed = 0;
    for (std::size_t k = 0; k < mine.size(); ++k) {
        auto& p = mine[k];
        // Each pond reads the clock when its turn comes: the ponds before it
        // took time to render, and an impulse added meanwhile must not lie in
        // the future of this pond's frame.
        auto now = steady_clock::now();
        // A frame is not preempted: a pond that has used more than an equal
        // part of the lane does not start one that would still be running
        // when a pond served less than it (earlier in the order) is due. It
        // renders in the gaps; the other keeps its fps. It yields once a
        // frame, and a pond within its equal part never: a pond that is
        // always due (a flood asking 60 fps, a new pond whose share reads 0
        // until it is first measured) would otherwise hold the others back
        // for a second (a calm viewer got no frame for 1.0 s when a flood
        // began).
        bool may_render = true;
        const double equal_part = 1.0 / static_cast<double>(mine.size());
        if (p->share() > equal_part && !p->has_yielded()) {
            auto horizon = now + std::chrono::duration_cast<steady_clock::duration>(
                                     std::chrono::duration<double, std::milli>(p->cost_ms()));
            for (std::size_t q = 0; q < k && may_render; ++q) {
                auto due = mine[q]->render_due();
                if (due > now && due < horizon) {
                    may_render = false;
                    next_wake = std::min(next_wake, due);
                }
            }
            if (!may_render) p->note_yield();
        }
        live_pond::step_result r = p->step(b, now, next_wake, &server_stop_, may_render);
        failed += r == live_pond::step_result::failed;
        rendered += r == live_pond::step_result::rendered;
    }
    return {rendered, failed};
}

bool renderer::refine_one(backend& b) {
    if (!ponds_) return false;
    {
        std::lock_guard lk(mu_);
        if (stopping_ || !jobs_.empty()) return false; // REST renders first
    }
    for (auto& p : ponds_->all()) {
        std::optional<live_pond::refinement> r = p->take_refinement(&refine_stop_);
        if (!r) continue;
        backend* with = &b;
        if (r->s.meth == method::reference && b.name() != "cpu") { // GL renders no reference
            if (!refine_cpu_) refine_cpu_ = make_cpu_backend();
            with = refine_cpu_.get();
        }
        std::shared_ptr<frame> f;
        try {
            render_request rq;
            rq.s = r->s;
            rq.stop = r->stop.get();
            f = std::make_shared<frame>(with->render(rq));
        } catch (const render_stopped& e) {
            log_line("renderer: pond " + p->name() + ": refinement stopped: " + e.what());
        } catch (const std::exception& e) {
            log_line("error: pond " + p->name() + ": refinement failed: " + e.what());
            server_metrics().error("render_failed");
        }
        p->refinement_done(*r, std::move(f), with->name());
        return true;
    }
    return false;
}

void renderer::run_live(std::function<void(const std::string&)> on_failure) {
    std::unique_ptr<backend> b;
    try {
        backend_choice c = make_backend(which_);
        b = std::move(c.chosen);
        std::lock_guard lk(mu_);
        backend_name_ = b->name();
        renderer_name_ = b->renderer();
        live_on_cpu_ = b->on_cpu();
        note_ = c.note;
    } catch (const std::exception& e) {
        log_line(std::string("error: no renderer: ") + e.what());
        on_failure(e.what());
        return;
    }
    for (int i = 0; i < std::max(1, lim_.rest_threads); ++i) background_.emplace_back([this, i] { run_background(i); });
    // The line first: whoever sees /readyz say ready finds it in the log.
    log_line("renderer: backend " + backend_name() + " (" + renderer_name() + ")" +
             (note().empty() ? "" : "; " + note()));
    ready_ = true;

    auto next_sweep = steady_clock::now();
    for (;;) {
        {
            std::lock_guard lk(mu_);
            if (stopping_) break;
        }
        auto now = steady_clock::now();
        auto next_wake = now + std::chrono::seconds(1);
        std::pair<int, int> stepped;
        {
            foreground_scope fg; // the background lane waits while the live lane renders
            stepped = step_ponds(*b, live_pond::lane::live, next_wake);
        }
        auto [rendered, failed] = stepped;
        if (rendered) gl_failures_ = 0;
        gl_failures_ += failed;
        if (gl_failures_ >= gl_failures_before_fallback && b->name() == "gl") fall_back_to_cpu(b);
        if (ponds_ && now >= next_sweep) {
            ponds_->sweep(now);
            next_sweep = now + std::chrono::seconds(1);
        }
        std::unique_lock lk(mu_);
        if (stopping_) break;
        live_cv_.wait_until(lk, std::min(next_wake, next_sweep), [this] { return live_kicked_ || stopping_; });
        live_kicked_ = false;
    }
    ready_ = false;
    b.reset(); // the GL context dies on the thread that made it
}

void renderer::run_background(int index) {
    lower_this_thread_priority();
    use_background_pool();
    std::unique_ptr<backend> b;
    auto ensure_backend = [&] {
        std::string want = rest_backend_name();
        // A software GL (llvmpipe) runs its shaders on threads that every
        // context of the process shares, at their normal priority: GL work
        // from this lane would compete with the live lane's as an equal. The
        // CPU backend does the same work on this lane's own pool, at its low
        // priority (docs/server.md "Fair shares and bounded work").
        if (b && b->name() == want) return;
        b.reset();
        try {
            b = make_backend(want).chosen;
        } catch (const std::exception& e) {
            log_line("renderer: background lane " + std::to_string(index) + ": no " + want + " backend (" + e.what() +
                     "); using the CPU backend");
            b = make_cpu_backend();
        }
        log_line("renderer: background lane " + std::to_string(index) + ": backend " + b->name());
    };
    ensure_backend();
    for (;;) {
        job j;
        auto next_wake = steady_clock::now() + std::chrono::seconds(1);
        {
            std::lock_guard lk(mu_);
            if (!jobs_.empty()) {
                j = std::move(jobs_.front());
                jobs_.pop_front();
            } else if (stopping_) {
                break; // stopping, and every queued render is done
            }
        }
        if (j) {
            ensure_backend();
            j(*b, server_stop_);
        }
        // The first background thread also steps the ponds whose frames are
        // too costly for the live lane (one pond, one lane: never two threads).
        bool refined = false;
        if (index == 0) {
            step_ponds(*b, live_pond::lane::background, next_wake);
            refined = refine_one(*b);
        }
        std::unique_lock lk(mu_);
        if (!jobs_.empty() || stopping_ || refined) continue;
        background_cv_.wait_until(lk, next_wake, [this] { return background_kicked_ || stopping_ || !jobs_.empty(); });
        background_kicked_ = false;
    }
    if (index == 0) refine_cpu_.reset();
    b.reset();
}

} // namespace pond
