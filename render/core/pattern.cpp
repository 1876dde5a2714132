// pattern.cpp: procedural light patterns Ls(x, y) in [0, 1] (the seed's Fig. 3).
#include "pattern.h"

#include <algorithm>
#include <cmath>

namespace pond {

bool is_builtin_pattern(std::string_view name) {
    return name == "none" || name == "spot" || name == "leaves";
}

namespace {
double smoothstep(double e0, double e1, double x) {
    double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

// A soft spotlight: full light in a disc at the middle, falling to 0.15 at the rim.
double spot(double u, double v) {
    double r = std::hypot(u - 0.5, v - 0.5);
    return 0.15 + 0.85 * (1.0 - smoothstep(0.18, 0.42, r));
}

// Dappled shade under leaves: a sum of a few fixed sinusoids at irrational
// ratios, thresholded softly, so the pattern is deterministic and smooth.
double leaves(double u, double v) {
    constexpr double tau = 6.283185307179586;
    double f = std::sin(tau * (3.1 * u + 1.7 * v)) + std::sin(tau * (-2.3 * u + 3.7 * v + 0.3)) +
               std::sin(tau * (5.3 * u - 0.9 * v + 0.7)) + 0.6 * std::sin(tau * (7.9 * u + 6.1 * v));
    return 0.2 + 0.8 * smoothstep(-0.4, 0.9, f);
}
} // namespace

field make_pattern(const scene& s) {
    if (!s.effects.light_pattern || s.light.pattern == "none" || !is_builtin_pattern(s.light.pattern))
        return {};
    const int n = s.grid;
    field p(n);
    bool is_spot = s.light.pattern == "spot";
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double u = (i + 0.5) / n, v = (j + 0.5) / n;
            p.at(i, j) = static_cast<float>(is_spot ? spot(u, v) : leaves(u, v));
        }
    return p;
}

field resample_pattern(const field& src, int n) {
    field p(n);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            int si = std::min(src.n - 1, static_cast<int>((i + 0.5) * src.n / n));
            int sj = std::min(src.n - 1, static_cast<int>((j + 0.5) * src.n / n));
            float x = src.at(si, sj);
            p.at(i, j) = std::isfinite(x) ? std::clamp(x, 0.0f, 1.0f) : 0.0f;
        }
    return p;
}

} // namespace pond
