// exact.cpp: the sum of MODEL.md section 4 in float32, gathered per floor
// point over a square window of cells. The window covers every direction of
// the lobe but a neglected mass of 1e-5, about the frame's most tilted
// refracted ray, from the lowest and the highest water column.
#include "cone.h"
#include "methods.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <mutex>

namespace pond {

namespace {

// integral_0^u1 exp(-a (1 - u^2)) du / integral_0^1 (same): the lobe's mass
// at angles beyond acos(u1).
double mass_beyond(double a, double u1) {
    constexpr int m = 8192;
    auto integral = [&](double upper) {
        double hs = upper / m, sum = std::exp(-a) + std::exp(-a * (1 - upper * upper));
        for (int k = 1; k < m; ++k) {
            double u = k * hs;
            sum += (k % 2 ? 4.0 : 2.0) * std::exp(-a * (1 - u * u));
        }
        return sum * hs / 3;
    };
    return integral(u1) / integral(1.0);
}

// Half-angle beyond which the lobe's mass is below `mass`.
double lobe_half_angle(double a, double mass) {
    if (a >= 200) {
        // mass(theta) ~ exp(-a sin^2 theta) / cos theta for a narrow lobe.
        double u = 1;
        double s2 = 0;
        for (int it = 0; it < 4; ++it) {
            s2 = std::log(1.0 / (mass * u)) / a;
            if (s2 >= 1) return pi / 2;
            u = std::sqrt(1 - s2);
        }
        return std::asin(std::sqrt(s2));
    }
    static std::mutex m;
    static double last_a = -1, last_mass = -1, last_half = 0;
    {
        std::lock_guard lk(m);
        if (a == last_a && mass == last_mass) return last_half;
    }
    if (mass_beyond(a, 1e-6) >= mass) return pi / 2; // the lobe reaches the horizon
    double lo = 1e-6, hi = 1.0; // mass_beyond(lo) < mass <= mass_beyond(hi) = 1
    for (int it = 0; it < 50; ++it) {
        double mid = 0.5 * (lo + hi);
        (mass_beyond(a, mid) < mass ? lo : hi) = mid;
    }
    double half = std::acos(lo);
    std::lock_guard lk(m);
    last_a = a, last_mass = mass, last_half = half;
    return half;
}

// Largest distance from (ox, oy) of a floor hit of the cone, from columns lo and hi.
double cone_reach(const vec3& axis, double half, double lo, double hi, double ox, double oy,
                  bool& bounded) {
    double reach = 0;
    bounded = for_cone_boundary(axis, half, cone_samples, [&](const vec3& d) {
        for (double column : {lo, hi}) {
            double x, y;
            floor_hit(d, column, x, y);
            reach = std::max(reach, std::hypot(x - ox, y - oy));
        }
    });
    return reach * cone_pad;
}

} // namespace

double lobe_footprint_radius(const scene& s, const flat_surface& fl, const lobe_params& lobe,
                             double neglected_mass, double column) {
    double half = lobe_half_angle(lobe.a_eff, neglected_mass);
    double cx, cy;
    floor_hit(fl.r.lt, column, cx, cy);
    bool bounded;
    double r = cone_reach(fl.r.lt, half, column, column, cx, cy, bounded);
    return bounded ? r : s.width * std::sqrt(2.0);
}

exact_window exact_window_for(const method_inputs& in) {
    const scene& s = in.s;
    const int n = s.grid;
    const double delta = in.delta, D = s.depth;
    exact_window w;
    const vec3 e = in.fl.r.lt;
    const double column = std::max(D, 0.5 * delta);
    double ox, oy;
    floor_hit(e, column, ox, oy);
    w.offset_x = static_cast<int>(std::lround(ox / delta));
    w.offset_y = static_cast<int>(std::lround(oy / delta));

    // The frame's extremes: columns, and the largest tilt of Lt away from e.
    double hmin = 0, hmax = 0, min_dot = 1, max_disp = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double hv = in.h.at(i, j);
            hmin = std::min(hmin, hv), hmax = std::max(hmax, hv);
            if (in.st.flux.at(i, j) <= 0) continue;
            vec3 lt{in.st.ltx.at(i, j), in.st.lty.at(i, j), in.st.ltz.at(i, j)};
            min_dot = std::min(min_dot, lt[0] * e[0] + lt[1] * e[1] + lt[2] * e[2]);
            double c = std::max(D + hv, 0.5 * delta), x, y;
            floor_hit(lt, c, x, y);
            max_disp = std::max(max_disp, std::hypot(x - ox, y - oy));
        }
    double tilt = std::acos(std::clamp(min_dot, -1.0, 1.0));
    double half = lobe_half_angle(in.lobe.a_eff, exact_neglected_mass);
    w.lobe_radius = lobe_footprint_radius(s, in.fl, in.lobe, exact_neglected_mass, column);
    w.max_displacement = max_disp;

    bool bounded = false;
    double reach = 0;
    if (half + tilt < pi / 2)
        reach = cone_reach(e, half + tilt, std::max(D + hmin, 0.5 * delta),
                           std::max(D + hmax, 0.5 * delta), w.offset_x * delta, w.offset_y * delta,
                           bounded);
    if (!bounded) w.radius = n;
    else w.radius = std::min(n, static_cast<int>(std::ceil(reach / delta)) + 1);
    return w;
}

namespace {

// The per-pair geometry both exact passes evaluate, in float32.
struct exact_kernel {
    float delta, D, half_cell, a, inv_z;
    // Lobe and solid-angle weight of the light from cell (i, j) that reaches a
    // floor point offset (px, py) from it; column and r^2 are returned.
    float weight(float px, float py, float h, float lx, float ly, float lz, float& r2) const {
        const float column = std::max(D + h, half_cell);
        const float pz = -column;
        r2 = px * px + py * py + pz * pz;
        const float dot = lx * px + ly * py + lz * pz;
        if (dot <= 0) return 0;
        const float cx = ly * pz - lz * py;
        const float cy = lz * px - lx * pz;
        const float cz = lx * py - ly * px;
        const float expo = a * (cx * cx + cy * cy + cz * cz) / r2;
        if (expo > 87.0f) return 0;
        const float rinv = 1.0f / std::sqrt(r2);
        return std::exp(-expo) * inv_z * column * rinv * rinv * rinv;
    }
};

exact_kernel kernel_of(const method_inputs& in) {
    exact_kernel k;
    k.delta = static_cast<float>(in.delta);
    k.D = static_cast<float>(in.s.depth);
    k.half_cell = 0.5f * k.delta;
    k.a = static_cast<float>(in.lobe.a_eff);
    k.inv_z = static_cast<float>(1.0 / in.lobe.z);
    return k;
}

} // namespace

field exact_normalised_flux(const method_inputs& in, const exact_window& win) {
    const int n = in.s.grid;
    const exact_kernel kk = kernel_of(in);
    const float area = kk.delta * kk.delta;
    const int R = win.radius;
    field flux = in.st.flux;
    parallel_for(n, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < n; ++i) {
                if (flux.at(i, j) <= 0) continue;
                const float xs = (i + 0.5f) * kk.delta, ys = (j + 0.5f) * kk.delta;
                const float h = in.h.at(i, j), lx = in.st.ltx.at(i, j), ly = in.st.lty.at(i, j),
                            lz = in.st.ltz.at(i, j);
                float total = 0, r2;
                const int q0 = std::max(0, i + win.offset_x - R), q1 = std::min(n - 1, i + win.offset_x + R);
                const int k0 = std::max(0, j + win.offset_y - R), k1 = std::min(n - 1, j + win.offset_y + R);
                for (int k = k0; k <= k1; ++k)
                    for (int q = q0; q <= q1; ++q)
                        total += kk.weight((q + 0.5f) * kk.delta - xs, (k + 0.5f) * kk.delta - ys, h, lx, ly, lz, r2);
                total *= area;
                if (total > 1) flux.at(i, j) /= total;
            }
    });
    return flux;
}

field run_exact(const method_inputs& in, const exact_window& win, const field* flux_in) {
    const scene& s = in.s;
    const int n = s.grid;
    const exact_kernel kk = kernel_of(in);
    const float delta = kk.delta;
    const float eps = in.absorption ? static_cast<float>(s.extinction) : 0.0f;
    const float area = delta * delta;
    const int R = win.radius;
    const field& flux = flux_in ? *flux_in : in.st.flux;
    field e(n);
    parallel_for(n, [&](int j0, int j1) {
        for (int jq = j0; jq < j1; ++jq) {
            const float y0 = (jq + 0.5f) * delta;
            const int js0 = std::max(0, jq - win.offset_y - R);
            const int js1 = std::min(n - 1, jq - win.offset_y + R);
            for (int iq = 0; iq < n; ++iq) {
                const float x0 = (iq + 0.5f) * delta;
                const int is0 = std::max(0, iq - win.offset_x - R);
                const int is1 = std::min(n - 1, iq - win.offset_x + R);
                float acc = 0;
                for (int j = js0; j <= js1; ++j) {
                    const float py = y0 - (j + 0.5f) * delta;
                    const float* F = flux.row(j);
                    const float* H = in.h.row(j);
                    const float* LX = in.st.ltx.row(j);
                    const float* LY = in.st.lty.row(j);
                    const float* LZ = in.st.ltz.row(j);
                    for (int i = is0; i <= is1; ++i) {
                        if (F[i] <= 0) continue;
                        float r2;
                        float w = kk.weight(x0 - (i + 0.5f) * delta, py, H[i], LX[i], LY[i], LZ[i], r2);
                        if (w == 0) continue;
                        if (eps > 0) w *= std::exp(-eps * std::sqrt(r2));
                        acc += F[i] * w;
                    }
                }
                e.at(iq, jq) = acc * area;
            }
        }
    });
    return e;
}

} // namespace pond
