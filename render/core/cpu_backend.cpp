// cpu_backend.cpp: the CPU backend. Runs the plan's passes in order, times
// each, and keeps a flat pond's frame until something that matters changes.
#include "backend.h"
#include "methods.h"
#include "optics.h"
#include "parallel.h"
#include "pattern.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <thread>

namespace pond {

double frame::total_ms() const {
    double t = 0;
    for (const pass_time& p : times) t += p.ms;
    return t;
}

namespace {

class pass_timer {
  public:
    pass_timer(std::vector<pass_time>& out, std::string name)
        : out_(out), name_(std::move(name)), start_(std::chrono::steady_clock::now()) {}
    ~pass_timer() {
        auto end = std::chrono::steady_clock::now();
        out_.push_back({name_, std::chrono::duration<double, std::milli>(end - start_).count()});
    }

  private:
    std::vector<pass_time>& out_;
    std::string name_;
    std::chrono::steady_clock::time_point start_;
};

// What a flat frame depends on: the scene without its clock and impulses.
std::string flat_key(const scene& s) {
    scene k = s;
    k.time = 0;
    k.impulses.clear();
    k.camera = {}; // the scene view's camera changes no caustic
    return to_json(k).dump();
}

class cpu_backend final : public backend {
  public:
    std::string name() const override { return "cpu"; }
    std::string renderer() const override {
        return "CPU (" + std::to_string(worker_count()) + " threads, float32 / double)";
    }

    frame render(const render_request& rq) override {
        scene s = rq.s;
        if (rq.heightfield) s.grid = rq.heightfield->n;
        if (s.grid < 1) throw std::invalid_argument("grid: must be >= 1");
        wave_sources src;
        if (!rq.heightfield) src = collect_wave_sources(s);
        frame f;
        double bound = -1;
        if (rq.heightfield)
            for (float x : rq.heightfield->v) bound = std::max(bound, static_cast<double>(std::fabs(x)));
        f.plan = make_plan(s, src, rq.heightfield != nullptr, bound);
        if (rq.pattern) f.plan.light_pattern = s.effects.light_pattern;

        std::string key;
        if (f.plan.flat && !rq.pattern) {
            key = flat_key(s) + "|subsample=" + std::to_string(rq.splat_subsample);
            if (cache_ && cache_key_ == key) {
                frame out = *cache_;
                out.plan = f.plan;
                out.reused = true;
                out.times.clear();
                return out;
            }
        }

        const double delta = s.width / s.grid;
        {
            if (rq.heightfield) {
                pass_timer t(f.times, "heightfield");
                f.h = *rq.heightfield;
            } else if (!f.plan.flat) {
                // The accuracy methods keep the double sum (their error against
                // the reference is ~1e-7: a float heightfield would show in it);
                // the live methods take the float32 lanes (docs/core.md).
                bool accurate = s.meth == method::reference || s.meth == method::exact;
                heightfield_work work;
                {
                    pass_timer t(f.times, "heightfield");
                    f.h = compute_heightfield(s, src,
                                              accurate ? heightfield_precision::float64
                                                       : heightfield_precision::float32,
                                              &work);
                }
                f.stats["heightfield"] = {{"source_cells", work.source_cells},
                                          {"evaluated", work.evaluated},
                                          {"precision", accurate ? "float64" : "float32"},
                                          {"simd", accurate ? "none" : heightfield_simd()}};
            } else {
                f.h = field(s.grid, 0.0f);
            }
        }
        field pattern;
        if (f.plan.light_pattern) {
            pass_timer t(f.times, "pattern");
            pattern = rq.pattern ? resample_pattern(*rq.pattern, s.grid) : make_pattern(s);
        }
        surface_terms st;
        if (f.plan.has("surface")) {
            pass_timer t(f.times, "surface");
            st = compute_surface(s, f.h, pattern);
        }
        method_inputs in{s, f.h, st, pattern, flat(s), f.plan.lobe, delta, f.plan.absorption,
                         f.plan.normalise_footprints};
        f.e_flat = in.fl.e_flat;
        switch (s.meth) {
        case method::reference: {
            pass_timer t(f.times, "reference");
            f.e = run_reference(in);
            break;
        }
        case method::exact: {
            exact_window w = exact_window_for(in);
            field flux;
            if (f.plan.has("exact.normalise")) {
                pass_timer t(f.times, "exact.normalise");
                flux = exact_normalised_flux(in, w);
            }
            {
                pass_timer t(f.times, "exact");
                f.e = run_exact(in, w, flux.empty() ? nullptr : &flux);
            }
            f.stats["exact_window"] = {{"radius_cells", w.radius},
                                       {"lobe_radius_m", w.lobe_radius},
                                       {"max_displacement_m", w.max_displacement}};
            break;
        }
        case method::splat: {
            {
                pass_timer t(f.times, "splat.deposit");
                f.e = splat_deposit(in, rq.splat_subsample);
            }
            if (f.plan.has("splat.blur")) {
                pass_timer t(f.times, "splat.blur");
                gaussian_blur(f.e, f.plan.blur_sigma_cells);
            }
            break;
        }
        case method::paper: {
            pass_timer t(f.times, "paper.convolve");
            f.e = run_paper(in);
            break;
        }
        case method::paper8: {
            pass_timer t(f.times, "paper8");
            f.e = run_paper8(in, src);
            break;
        }
        }
        if (!key.empty()) {
            cache_ = f;
            cache_key_ = key;
        }
        return f;
    }

  private:
    std::optional<frame> cache_;
    std::string cache_key_;
};

} // namespace

std::unique_ptr<backend> make_cpu_backend() { return std::make_unique<cpu_backend>(); }

} // namespace pond
