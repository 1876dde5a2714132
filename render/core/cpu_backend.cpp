// cpu_backend.cpp: the CPU backend: the plan's passes, as the CPU methods
// (methods.h) compute them, run and timed by the frame driver.
#include "backend.h"
#include "frame_driver.h"
#include "methods.h"
#include "optics.h"
#include "parallel.h"
#include "pattern.h"

#include <chrono>
#include <optional>
#include <stdexcept>

namespace pond {

namespace {

// The passes of one frame and what they hand each other.
class cpu_passes final : public frame_passes {
  public:
    void begin(frame_job& j) override {
        fl_ = flat(j.s);
        j.f.e_flat = fl_.e_flat;
        pattern_ = field();
        st_ = surface_terms();
        flux_ = field();
        window_.reset();
        if (!j.f.plan.has("heightfield")) j.f.h = field(j.s.grid, 0.0f); // a flat pond
        times_.clear();
    }

    void run(const std::string& pass, frame_job& j) override {
        const scene& s = j.s;
        frame& f = j.f;
        if (pass == "heightfield") {
            if (j.rq.heightfield) {
                f.h = *j.rq.heightfield;
                return;
            }
            // The accuracy methods keep the double sum (their error against
            // the reference is ~1e-7: a float heightfield would show in it);
            // the live methods take the float32 lanes (docs/core.md).
            const bool accurate = s.meth == method::reference || s.meth == method::exact;
            heightfield_work work;
            f.h = compute_heightfield(s, j.src,
                                      accurate ? heightfield_precision::float64 : heightfield_precision::float32,
                                      &work);
            f.stats["heightfield"] = {{"source_cells", work.source_cells},
                                      {"evaluated", work.evaluated},
                                      {"precision", accurate ? "float64" : "float32"},
                                      {"simd", accurate ? "none" : heightfield_simd()}};
        } else if (pass == "pattern") {
            pattern_ = j.rq.pattern ? resample_pattern(*j.rq.pattern, s.grid) : make_pattern(s);
        } else if (pass == "surface") {
            st_ = compute_surface(s, f.h, pattern_);
        } else if (pass == "reference") {
            f.e = run_reference(inputs(j));
        } else if (pass == "exact.normalise" || pass == "exact") {
            const method_inputs in = inputs(j);
            if (!window_) window_ = exact_window_for(in);
            if (pass == "exact.normalise") {
                flux_ = exact_normalised_flux(in, *window_);
                return;
            }
            f.e = run_exact(in, *window_, flux_.empty() ? nullptr : &flux_);
            f.stats["exact_window"] = {{"radius_cells", window_->radius},
                                       {"lobe_radius_m", window_->lobe_radius},
                                       {"max_displacement_m", window_->max_displacement}};
        } else if (pass == "splat.deposit") {
            f.e = splat_deposit(inputs(j), j.rq.splat_subsample);
        } else if (pass == "splat.blur") {
            gaussian_blur(f.e, f.plan.blur_sigma_cells);
        } else if (pass == "paper.convolve") {
            f.e = run_paper(inputs(j));
        } else if (pass == "paper8") {
            f.e = run_paper8(inputs(j), j.src);
        } else {
            throw std::logic_error("cpu: the plan's pass '" + pass + "' has no CPU implementation");
        }
    }

    void start(const std::string& pass) override {
        pass_ = pass;
        start_ = std::chrono::steady_clock::now();
    }
    void stop() override {
        const auto end = std::chrono::steady_clock::now();
        times_.push_back({pass_, std::chrono::duration<double, std::milli>(end - start_).count()});
    }
    std::vector<pass_time> times() override { return std::move(times_); }

  private:
    method_inputs inputs(const frame_job& j) const {
        const render_plan& p = j.f.plan;
        return {j.s, j.f.h, st_, pattern_, fl_, p.lobe, j.s.width / j.s.grid, p.absorption,
                p.normalise_footprints};
    }

    flat_surface fl_{};
    field pattern_, flux_;
    surface_terms st_;
    std::optional<exact_window> window_;
    std::string pass_;
    std::chrono::steady_clock::time_point start_;
    std::vector<pass_time> times_;
};

class cpu_backend final : public backend {
  public:
    std::string name() const override { return "cpu"; }
    std::string renderer() const override {
        return "CPU (" + std::to_string(worker_count()) + " threads, float32 / double)";
    }
    frame render(const render_request& rq) override {
        return driver_.render(rq, passes_, "|subsample=" + std::to_string(rq.splat_subsample));
    }

  private:
    frame_driver driver_;
    cpu_passes passes_;
};

} // namespace

std::unique_ptr<backend> make_cpu_backend() { return std::make_unique<cpu_backend>(); }

} // namespace pond
