// heightfield.cpp: impulses and their wall images (MODEL.md section 2), with
// the per-source 1e-7 m rule: a source is left out over the whole pond, and
// over the cells behind its front, wherever its bound is under the tolerance.
#include "heightfield.h"
#include "stop.h"

#include "heightfield_simd.h"
#include "optics.h"
#include "parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>

namespace pond {

int effective_reflection_order(const scene& s) {
    return s.effects.reflections ? s.waves.reflection_order : 0;
}

double source_bound(double gain, double front, double d_far, double alpha) {
    return std::fabs(gain) * std::exp(-alpha * std::max(0.0, front - d_far));
}

namespace {

// Calls fn(x, y) for every image of `im` with |a| + |b| <= k.
template <class Fn> void for_each_image(const impulse& im, double W, int k, Fn fn) {
    for (int a = -k; a <= k; ++a) {
        int rest = k - std::abs(a);
        for (int b = -rest; b <= rest; ++b)
            fn(a * W + ((a & 1) == 0 ? im.x : W - im.x), b * W + ((b & 1) == 0 ? im.y : W - im.y));
    }
}

// The nearest and the farthest point of the pond [0, W]^2 from (x, y).
double nearest(double x, double y, double W) {
    return std::hypot(std::max({0.0, -x, x - W}), std::max({0.0, -y, y - W}));
}
double farthest(double x, double y, double W) {
    return std::hypot(std::max(x, W - x), std::max(y, W - y));
}

} // namespace

bool impulse_dead(const scene& s, const impulse& im, double t) {
    const waves_desc& w = s.waves;
    double tau = t - im.t;
    if (!(tau >= 0)) return false;
    double gain = im.strength * w.amplitude * std::exp(-w.beta * tau), front = w.speed * tau;
    bool dead = true;
    for_each_image(im, s.width, effective_reflection_order(s), [&](double x, double y) {
        dead = dead && source_bound(gain, front, farthest(x, y, s.width), w.alpha) < impulse_death_threshold;
    });
    return dead;
}

wave_sources collect_wave_sources(const scene& s) {
    wave_sources out;
    const waves_desc& w = s.waves;
    const double W = s.width;
    const int k = effective_reflection_order(s);
    for (const impulse& im : s.impulses) {
        double tau = s.time - im.t; // double precision on the host
        if (tau < 0) continue;      // not created yet
        double gain = im.strength * w.amplitude * std::exp(-w.beta * tau);
        double front = w.speed * tau;
        double phase = std::fmod(w.omega * tau, 2 * pi);
        // Behind the front the wave has decayed below the tolerance nearer than this.
        double inner = w.alpha > 0 && std::fabs(gain) > impulse_death_threshold
                           ? front - std::log(std::fabs(gain) / impulse_death_threshold) / w.alpha
                           : -1.0;
        bool alive = false;
        int skipped = 0, reaching = 0, left_out = 0;
        std::size_t first = out.sources.size();
        for_each_image(im, W, k, [&](double xa, double yb) {
            bool above = source_bound(gain, front, farthest(xa, yb, W), w.alpha) >= impulse_death_threshold;
            alive = alive || above; // a far image's front may still arrive
            if (nearest(xa, yb, W) > front) {
                ++skipped;
                return;
            }
            ++reaching;
            if (!above) {
                ++left_out;
                return;
            }
            out.sources.push_back({xa, yb, front, gain, phase, inner});
        });
        if (!alive) { // every source is below the tolerance: none was kept
            out.sources.resize(first);
            ++out.dead_impulses;
            continue;
        }
        ++out.live_impulses;
        out.skipped_images += skipped;
        out.reaching += reaching;
        out.left_out += left_out;
        double kept = static_cast<double>(out.sources.size() - first);
        out.height_bound += kept * std::fabs(gain);
        out.slope_bound += kept * std::fabs(gain) * (w.alpha + w.wavenumber);
    }
    return out;
}

double source_height(const wave_source& src, double d, const waves_desc& w) {
    if (d > src.front) return 0.0;
    return src.gain * std::exp(-w.alpha * (src.front - d)) * std::sin(w.wavenumber * d - src.phase);
}

namespace {

// The cells of one row that one source adds to: d <= front, and not nearer
// than its inner radius; at most two runs [lo, hi]. Every evaluator uses these
// runs, so both precisions (and the GL pass, which tests the same d^2 in
// double) sum the same terms.
struct row_runs {
    int count = 0;
    int lo[2] = {0, 0}, hi[2] = {0, 0};
};

// [lo, hi] within [0, n-1] where in(i) holds, `in` being true on one interval
// around the estimate [lo, hi] (a disc meets a row in one run of cells).
template <class In> void settle(int& lo, int& hi, int n, In in) {
    lo = std::clamp(lo, 0, n);
    hi = std::clamp(hi, -1, n - 1);
    while (lo > 0 && in(lo - 1)) --lo;
    while (lo <= hi && !in(lo)) ++lo;
    while (hi < n - 1 && hi >= lo - 1 && in(hi + 1)) ++hi;
    while (hi >= lo && !in(hi)) --hi;
}

row_runs runs_of(const wave_source& sc, double y, double delta, int n) {
    row_runs r;
    const double dy = y - sc.y, dy2 = dy * dy, f2 = sc.front * sc.front;
    if (dy2 > f2) return r;
    auto d2 = [&](int i) {
        double dx = (i + 0.5) * delta - sc.x;
        return dx * dx + dy2;
    };
    auto index = [&](double x) { return std::clamp(x / delta - 0.5, -2.0, n + 1.0); };
    double half = std::sqrt(f2 - dy2);
    int lo = static_cast<int>(std::ceil(index(sc.x - half))), hi = static_cast<int>(std::floor(index(sc.x + half)));
    settle(lo, hi, n, [&](int i) { return d2(i) <= f2; });
    if (lo > hi) return r;
    const double in2 = sc.inner > 0 ? sc.inner * sc.inner : -1;
    if (dy2 >= in2) {
        r.count = 1;
        r.lo[0] = lo;
        r.hi[0] = hi;
        return r;
    }
    double ih = std::sqrt(in2 - dy2);
    int ilo = static_cast<int>(std::ceil(index(sc.x - ih))), ihi = static_cast<int>(std::floor(index(sc.x + ih)));
    settle(ilo, ihi, n, [&](int i) { return d2(i) < in2; }); // left out: strictly under the bound
    if (ilo > ihi) ilo = hi + 1, ihi = hi; // nothing left out on this row
    if (lo < ilo) r.lo[r.count] = lo, r.hi[r.count++] = std::min(hi, ilo - 1);
    if (ihi < hi) r.lo[r.count] = std::max(lo, ihi + 1), r.hi[r.count++] = hi;
    return r;
}

} // namespace

field compute_heightfield(const scene& s, const wave_sources& src, heightfield_precision p,
                          heightfield_work* work) {
    const int n = s.grid;
    const double delta = s.width / n;
    field h(n, 0.0f);
    if (work) *work = {static_cast<double>(src.reaching) * n * n, 0};
    if (src.sources.empty()) return h;
    const waves_desc& w = s.waves;
    std::atomic<long long> evaluated{0};
    // Float32 holds a term to ~6e-8 of (K d + alpha f) |gain|, the size of the
    // arguments it rounds; a source where that could pass ~3e-8 m, or whose
    // phase K f outruns the sin reduction's exact range, is summed in double
    // even on the float32 path (never with the default waves: there it is < 0.06).
    auto needs_double = [&](const wave_source& sc) {
        double f = sc.front;
        return p == heightfield_precision::float64 || (w.wavenumber + w.alpha) * f * std::fabs(sc.gain) > 0.5 ||
               w.wavenumber * f > 2e4;
    };
    // What depends on the source alone, once for all rows.
    std::vector<char> in_double(src.sources.size());
    std::vector<detail::row_term> terms_of(src.sources.size());
    bool any_double = false;
    for (std::size_t q = 0; q < src.sources.size(); ++q) {
        const wave_source& sc = src.sources[q];
        any_double |= (in_double[q] = needs_double(sc));
        double sxc = sc.x / delta - 0.5;
        double sxi = std::floor(sxc);
        terms_of[q] = {static_cast<int>(sxi), static_cast<float>(sxc - sxi), 0,
                       static_cast<float>(w.alpha * delta), static_cast<float>(-w.alpha * sc.front),
                       static_cast<float>(w.wavenumber * delta), static_cast<float>(-sc.phase),
                       static_cast<float>(sc.gain)};
    }
    const bool any_float = p == heightfield_precision::float32;
    parallel_for(n, [&](int j0, int j1) {
        long long terms = 0;
        std::vector<double> acc(any_double ? n : 0);
        std::vector<float> accf(any_float ? n + 16 : 0);
        for (int j = j0; j < j1; ++j, check_stop()) {
            double y = (j + 0.5) * delta;
            std::fill(acc.begin(), acc.end(), 0.0);
            std::fill(accf.begin(), accf.end(), 0.0f);
            for (std::size_t q = 0; q < src.sources.size(); ++q) {
                // A row of a large pond with thousands of sources can take a
                // while (in a Debug build, most of a second): check there too.
                if ((q & 255) == 255) check_stop();
                const wave_source& sc = src.sources[q];
                row_runs r = runs_of(sc, y, delta, n);
                if (r.count == 0) continue;
                detail::row_term t = terms_of[q];
                double dyc = (y - sc.y) / delta;
                t.dyc2 = static_cast<float>(dyc * dyc);
                for (int k = 0; k < r.count; ++k) {
                    terms += r.hi[k] - r.lo[k] + 1;
                    if (!in_double[q]) {
                        detail::add_source_terms(accf.data(), r.lo[k], r.hi[k], t);
                        continue;
                    }
                    for (int i = r.lo[k]; i <= r.hi[k]; ++i) {
                        double dx = (i + 0.5) * delta - sc.x, dy = y - sc.y;
                        double d = std::sqrt(dx * dx + dy * dy);
                        // exp(-alpha (f - d)) = exp(-alpha f) exp(alpha d) would overflow for
                        // large alpha f; evaluate the difference directly.
                        acc[i] += sc.gain * std::exp(-w.alpha * (sc.front - d)) *
                                  std::sin(w.wavenumber * d - sc.phase);
                    }
                }
            }
            float* row = h.row(j);
            for (int i = 0; i < n; ++i)
                row[i] = static_cast<float>((any_float ? accf[i] : 0.0f) + (any_double ? acc[i] : 0.0));
        }
        evaluated += terms;
    });
    if (work) work->evaluated = static_cast<double>(evaluated.load());
    return h;
}

double heightfield_terms(const scene& s, const wave_sources& src) {
    const int n = s.grid;
    const double delta = s.width / n;
    std::atomic<long long> terms{0};
    parallel_for(n, [&](int j0, int j1) {
        long long mine = 0;
        for (int j = j0; j < j1; ++j, check_stop())
            for (const wave_source& sc : src.sources) {
                row_runs r = runs_of(sc, (j + 0.5) * delta, delta, n);
                for (int k = 0; k < r.count; ++k) mine += r.hi[k] - r.lo[k] + 1;
            }
        terms += mine;
    });
    return static_cast<double>(terms.load());
}

const char* heightfield_simd() { return detail::simd_path(); }

} // namespace pond
