// lobe.cpp: the scattering lobe's normalisation, never through exp(+a).
#include "lobe.h"

#include "optics.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pond {

namespace {
// integral_0^1 exp(-a (1 - u^2)) du by composite Simpson; accurate for a < 200,
// where the integrand's width near u = 1 (about 1/(2a)) spans many intervals.
double lobe_integral_numeric(double a) {
    constexpr int m = 8192; // even
    const double hstep = 1.0 / m;
    double sum = std::exp(-a) + 1.0;
    for (int k = 1; k < m; ++k) {
        double u = k * hstep;
        sum += (k % 2 ? 4.0 : 2.0) * std::exp(-a * (1.0 - u * u));
    }
    return sum * hstep / 3.0;
}
} // namespace

double lobe_norm(double a) {
    if (a <= 0) return 2 * pi;
    if (a >= 200) {
        // Asymptotic Dawson: Z = pi/a (1 + 1/(2a) + 3/(4a^2) + 15/(8a^3) + ...)
        double ia = 1.0 / a;
        return pi * ia * (1 + ia * (0.5 + ia * (0.75 + ia * 1.875)));
    }
    return 2 * pi * lobe_integral_numeric(a);
}

double dawson(double x) {
    if (x == 0) return 0;
    double ax = std::fabs(x);
    // F(x) = x integral_0^1 exp(-x^2 (1 - u^2)) du = x Z(x^2) / (2 pi)
    double f = ax * lobe_norm(ax * ax) / (2 * pi);
    return x < 0 ? -f : f;
}

lobe_params lobe_for(const scene& s) {
    lobe_params p;
    flat_surface fl = flat(s);
    double delta = s.width / s.grid;
    p.scattering = s.effects.scattering;
    p.a = p.scattering ? s.scattering : std::numeric_limits<double>::infinity();
    double sigma_min = min_sigma_cells * delta;
    p.a_res = fl.path * fl.path / (2 * sigma_min * sigma_min);
    p.a_eff = std::min(p.a, p.a_res);
    p.clamped = p.a_eff < p.a;
    p.z = lobe_norm(p.a_eff);
    p.sigma_floor = p.scattering ? fl.path / std::sqrt(2 * p.a) : 0.0;
    return p;
}

} // namespace pond
