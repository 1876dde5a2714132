// heightfield.cpp: impulses and their wall images (MODEL.md section 2).
#include "heightfield.h"

#include "optics.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace pond {

int effective_reflection_order(const scene& s) {
    return s.effects.reflections ? s.waves.reflection_order : 0;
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
        if (!(std::fabs(gain) >= impulse_death_threshold)) {
            ++out.dead_impulses;
            continue;
        }
        ++out.live_impulses;
        double front = w.speed * tau;
        double phase = std::fmod(w.omega * tau, 2 * pi);
        for (int a = -k; a <= k; ++a) {
            int rest = k - std::abs(a);
            for (int b = -rest; b <= rest; ++b) {
                double xa = a * W + ((a & 1) == 0 ? im.x : W - im.x);
                double yb = b * W + ((b & 1) == 0 ? im.y : W - im.y);
                double dx = std::max({0.0, -xa, xa - W});
                double dy = std::max({0.0, -yb, yb - W});
                if (std::hypot(dx, dy) > front) {
                    ++out.skipped_images;
                    continue;
                }
                out.sources.push_back({xa, yb, front, gain, phase});
                out.height_bound += std::fabs(gain);
                out.slope_bound += std::fabs(gain) * (w.alpha + w.wavenumber);
            }
        }
    }
    return out;
}

double source_height(const wave_source& src, double d, const waves_desc& w) {
    if (d > src.front) return 0.0;
    return src.gain * std::exp(-w.alpha * (src.front - d)) * std::sin(w.wavenumber * d - src.phase);
}

field compute_heightfield(const scene& s, const wave_sources& src) {
    const int n = s.grid;
    const double delta = s.width / n;
    field h(n, 0.0f);
    if (src.sources.empty()) return h;
    const waves_desc& w = s.waves;
    parallel_for(n, [&](int j0, int j1) {
        std::vector<double> acc(n);
        for (int j = j0; j < j1; ++j) {
            std::fill(acc.begin(), acc.end(), 0.0);
            double y = (j + 0.5) * delta;
            for (const wave_source& sc : src.sources) {
                double dy = y - sc.y;
                if (std::fabs(dy) > sc.front) continue;
                double half = std::sqrt(sc.front * sc.front - dy * dy);
                int i0 = std::max(0, static_cast<int>(std::floor((sc.x - half) / delta - 0.5)));
                int i1 = std::min(n - 1, static_cast<int>(std::ceil((sc.x + half) / delta - 0.5)));
                for (int i = i0; i <= i1; ++i) {
                    double dx = (i + 0.5) * delta - sc.x;
                    double d = std::sqrt(dx * dx + dy * dy);
                    if (d > sc.front) continue;
                    // exp(-alpha (f - d)) = exp(-alpha f) exp(alpha d) would overflow for
                    // large alpha f; evaluate the difference directly.
                    acc[i] += sc.gain * std::exp(-w.alpha * (sc.front - d)) *
                              std::sin(w.wavenumber * d - sc.phase);
                }
            }
            float* row = h.row(j);
            for (int i = 0; i < n; ++i) row[i] = static_cast<float>(acc[i]);
        }
    });
    return h;
}

} // namespace pond
