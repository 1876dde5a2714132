// exact.cpp: the sum of MODEL.md section 4 in float32, by cell over each
// cell's cone box (the floor points its lobe reaches, all but a neglected
// mass of 1e-5). exact_window_for() is the square window about the flat
// landing offset that holds every box (reported in the frame's stats): it
// covers every direction of the lobe about the frame's most tilted refracted
// ray, from the lowest and the highest water column.
#include "cone.h"
#include "stop.h"
#include "methods.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

namespace {

// The frame's extremes that bound every footprint.
struct frame_extremes {
    double hmin = 0, hmax = 0;
    double ox = 0, oy = 0;       // flat landing offset, m
    double max_disp = 0;         // m, from the flat landing point
    std::vector<float> tilt;     // angle of Lt from e-hat per cell (-1 where unlit)
};

frame_extremes extremes_of(const method_inputs& in) {
    const int n = in.s.grid;
    const double delta = in.delta, D = in.s.depth;
    const vec3 e = in.fl.r.lt;
    frame_extremes x;
    floor_hit(e, std::max(D, 0.5 * delta), x.ox, x.oy);
    x.tilt.assign(static_cast<std::size_t>(n) * n, -1.0f);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double hv = in.h.at(i, j);
            x.hmin = std::min(x.hmin, hv), x.hmax = std::max(x.hmax, hv);
            if (in.st.flux.at(i, j) <= 0) continue;
            vec3 lt{in.st.ltx.at(i, j), in.st.lty.at(i, j), in.st.ltz.at(i, j)};
            double dot = lt[0] * e[0] + lt[1] * e[1] + lt[2] * e[2];
            x.tilt[static_cast<std::size_t>(j) * n + i] = static_cast<float>(std::acos(std::clamp(dot, -1.0, 1.0)));
            double c = std::max(D + hv, 0.5 * delta), hx, hy;
            floor_hit(lt, c, hx, hy);
            x.max_disp = std::max(x.max_disp, std::hypot(hx - x.ox, hy - x.oy));
        }
    return x;
}

// Window radius (cells) covering every cell whose Lt is within `tilt` of e-hat.
int window_radius(const method_inputs& in, const frame_extremes& x, int offset_x, int offset_y,
                  double half, double tilt) {
    const int n = in.s.grid;
    const double delta = in.delta, D = in.s.depth;
    if (half + tilt >= pi / 2) return n;
    bool bounded = false;
    double reach = cone_reach(in.fl.r.lt, half + tilt, std::max(D + x.hmin, 0.5 * delta),
                              std::max(D + x.hmax, 0.5 * delta), offset_x * delta, offset_y * delta, bounded);
    if (!bounded) return n;
    return std::min(n, static_cast<int>(std::ceil(reach / delta)) + 1);
}

} // namespace

exact_window exact_window_for(const method_inputs& in) {
    const double delta = in.delta;
    const double column = std::max(in.s.depth, 0.5 * delta);
    exact_window w;
    frame_extremes x = extremes_of(in);
    w.offset_x = static_cast<int>(std::lround(x.ox / delta));
    w.offset_y = static_cast<int>(std::lround(x.oy / delta));
    double tilt = 0;
    for (float t : x.tilt) tilt = std::max(tilt, static_cast<double>(t));
    double half = lobe_half_angle(in.lobe.a_eff, exact_neglected_mass);
    w.lobe_radius = lobe_footprint_radius(in.s, in.fl, in.lobe, exact_neglected_mass, column);
    w.max_displacement = x.max_disp;
    w.radius = window_radius(in, x, w.offset_x, w.offset_y, half, tilt);
    return w;
}

namespace {

// exp(-x) for x >= 0 (held at exp(-87) ~ 1.6e-38 beyond 87, where the exponent
// bits would underflow), branch-free so loops over it vectorise: 2^t with
// t = -x log2(e) split into a whole part (the exponent bits) and a part in
// [-1/2, 1/2] (a degree-6 polynomial). Relative error below 2e-7.
inline float exp_neg(float x) {
    float t = -std::min(x, 87.0f) * 1.44269504f;
    // Round to nearest by truncation of t - 1/2 (t <= 0): no libm call, so loops vectorise.
    std::int32_t ki = static_cast<std::int32_t>(t - 0.5f);
    float f = (t - static_cast<float>(ki)) * 0.693147181f;
    float p = 1.0f + f * (1.0f + f * (0.5f + f * (0.166666672f + f * (0.0416666679f +
              f * (0.00833333377f + f * 0.00138888892f)))));
    std::int32_t bits = (ki + 127) << 23;
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return p * scale;
}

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
        const float cx = ly * pz - lz * py;
        const float cy = lz * px - lx * pz;
        const float cz = lx * py - ly * px;
        const float expo = a * (cx * cx + cy * cy + cz * cz) / r2;
        const float rinv = 1.0f / std::sqrt(r2);
        // Branch-free: selects, so the loops over it vectorise.
        const float w = exp_neg(expo) * inv_z * column * rinv * rinv * rinv;
        return ((dot > 0) & (expo <= 87.0f)) ? w : 0.0f;
    }
    // The same value, testing before evaluating: for loops where most pairs are 0.
    float weight_if_any(float px, float py, float h, float lx, float ly, float lz, float& r2) const {
        const float column = std::max(D + h, half_cell);
        const float pz = -column;
        r2 = px * px + py * py + pz * pz;
        if (lx * px + ly * py + lz * pz <= 0) return 0;
        const float cx = ly * pz - lz * py, cy = lz * px - lx * pz, cz = lx * py - ly * px;
        const float expo = a * (cx * cx + cy * cy + cz * cz) / r2;
        if (expo > 87.0f) return 0;
        const float rinv = 1.0f / std::sqrt(r2);
        return exp_neg(expo) * inv_z * column * rinv * rinv * rinv;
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

namespace {

// The floor points a cell's lobe cone reaches (all but 1e-5 of its mass), as
// a box of floor indices; unbounded when the cone reaches the horizon (then
// the box is the whole floor and most of its pairs weigh nothing).
using cone_box = exact_cell_box;

cone_box cell_cone_box(const method_inputs& in, int i, int j, double half) {
    const int n = in.s.grid;
    const vec3 lt{in.st.ltx.at(i, j), in.st.lty.at(i, j), in.st.ltz.at(i, j)};
    const double column = std::max(static_cast<double>(in.s.depth) + in.h.at(i, j), 0.5 * in.delta);
    const double xs = (i + 0.5) * in.delta, ys = (j + 0.5) * in.delta;
    double cx, cy;
    floor_hit(lt, column, cx, cy);
    double bx0 = cx, bx1 = cx, by0 = cy, by1 = cy;
    cone_box b{0, n - 1, 0, n - 1, false};
    b.bounded = for_cone_boundary(lt, half, cone_samples, [&](const vec3& d) {
        double hx, hy;
        floor_hit(d, column, hx, hy);
        bx0 = std::min(bx0, hx), bx1 = std::max(bx1, hx);
        by0 = std::min(by0, hy), by1 = std::max(by1, hy);
    });
    if (b.bounded) {
        const double pad = std::max(bx1 - bx0, by1 - by0) * (cone_pad - 1) + in.delta;
        b.q0 = std::max(0, static_cast<int>(std::floor((xs + bx0 - pad) / in.delta - 0.5)));
        b.q1 = std::min(n - 1, static_cast<int>(std::ceil((xs + bx1 + pad) / in.delta - 0.5)));
        b.k0 = std::max(0, static_cast<int>(std::floor((ys + by0 - pad) / in.delta - 0.5)));
        b.k1 = std::min(n - 1, static_cast<int>(std::ceil((ys + by1 + pad) / in.delta - 0.5)));
    }
    return b;
}

} // namespace

std::vector<exact_cell_box> exact_cell_boxes(const method_inputs& in) {
    const int n = in.s.grid;
    const double half = lobe_half_angle(in.lobe.a_eff, exact_neglected_mass);
    std::vector<exact_cell_box> boxes(static_cast<std::size_t>(n) * static_cast<std::size_t>(n));
    parallel_for(n, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j, check_stop())
            for (int i = 0; i < n; ++i)
                if (in.st.flux.at(i, j) > 0)
                    boxes[static_cast<std::size_t>(j) * n + i] = cell_cone_box(in, i, j, half);
    });
    return boxes;
}

// Thin water: a cell whose lobe weights, summed over the floor points it
// reaches, exceed 1 is scaled down to deliver exactly its flux. The sum runs
// over the same per-cell cone box as run_exact's, so it normalises exactly
// the pairs that are deposited (and costs what the deposit costs, not the
// gather window's (2R + 1)^2 for every cell).
field exact_normalised_flux(const method_inputs& in, const exact_window& win) {
    (void)win;
    const int n = in.s.grid;
    const exact_kernel kk = kernel_of(in);
    const float area = kk.delta * kk.delta;
    const double half = lobe_half_angle(in.lobe.a_eff, exact_neglected_mass);
    field flux = in.st.flux;
    parallel_for(n, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j, check_stop())
            for (int i = 0; i < n; ++i) {
                if (flux.at(i, j) <= 0) continue;
                const float xs = (i + 0.5f) * kk.delta, ys = (j + 0.5f) * kk.delta;
                const float h = in.h.at(i, j), lx = in.st.ltx.at(i, j), ly = in.st.lty.at(i, j),
                            lz = in.st.ltz.at(i, j);
                const cone_box b = cell_cone_box(in, i, j, half);
                float total = 0, r2;
                for (int k = b.k0; k <= b.k1; ++k) {
                    const float py = (k + 0.5f) * kk.delta - ys;
                    if (b.bounded)
                        for (int q = b.q0; q <= b.q1; ++q)
                            total += kk.weight((q + 0.5f) * kk.delta - xs, py, h, lx, ly, lz, r2);
                    else
                        for (int q = b.q0; q <= b.q1; ++q)
                            total += kk.weight_if_any((q + 0.5f) * kk.delta - xs, py, h, lx, ly, lz, r2);
                }
                total *= area;
                if (total > 1) flux.at(i, j) /= total;
            }
    });
    return flux;
}

namespace {

// Still water (a flat pond, the frame a still live pond refines to:
// docs/live.md): every lit cell has the same column and refracted direction,
// so a pair's weight depends only on the offset from the cell to the floor
// point. The weights are then one table over the middle cell's cone box, and
// the sum a convolution of the flux with it: the same pairs (a box differs
// from the middle cell's only where the pond's edge clips it) and the same
// weights to float rounding, at one multiply-add a pair instead of the
// kernel's thirty operations and an exp.
struct offset_table {
    int dq0 = 0, dq1 = -1, dk0 = 0, dk1 = -1;
    std::vector<float> w; // at (dk - dk0) * (dq1 - dq0 + 1) + (dq - dq0)
};

bool uniform_water(const method_inputs& in) {
    const int n = in.s.grid;
    const float h0 = in.h.at(0, 0);
    bool lit = false;
    float lx = 0, ly = 0, lz = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            if (in.h.at(i, j) != h0) return false;
            if (in.st.flux.at(i, j) <= 0) continue;
            const float x = in.st.ltx.at(i, j), y = in.st.lty.at(i, j), z = in.st.ltz.at(i, j);
            if (!lit) lx = x, ly = y, lz = z, lit = true;
            else if (x != lx || y != ly || z != lz) return false;
        }
    return lit;
}

// Empty (dq1 < dq0) when the middle cell's cone is unbounded or not lit.
offset_table offset_table_of(const method_inputs& in, const exact_kernel& kk, float eps, double half) {
    const int n = in.s.grid, m = n / 2;
    offset_table t;
    if (in.st.flux.at(m, m) <= 0) return t;
    // Unclipped: the middle cell's box, from a cell far enough inside the pond.
    const cone_box b = cell_cone_box(in, m, m, half);
    if (!b.bounded || b.q0 == 0 || b.k0 == 0 || b.q1 == n - 1 || b.k1 == n - 1) return t;
    t.dq0 = b.q0 - m, t.dq1 = b.q1 - m, t.dk0 = b.k0 - m, t.dk1 = b.k1 - m;
    const float h = in.h.at(m, m), lx = in.st.ltx.at(m, m), ly = in.st.lty.at(m, m), lz = in.st.ltz.at(m, m);
    const float xs = (m + 0.5f) * kk.delta, ys = (m + 0.5f) * kk.delta;
    t.w.reserve(static_cast<std::size_t>(t.dk1 - t.dk0 + 1) * (t.dq1 - t.dq0 + 1));
    for (int dk = t.dk0; dk <= t.dk1; ++dk)
        for (int dq = t.dq0; dq <= t.dq1; ++dq) {
            float r2;
            float w = kk.weight((m + dq + 0.5f) * kk.delta - xs, (m + dk + 0.5f) * kk.delta - ys, h, lx, ly, lz, r2);
            t.w.push_back(eps > 0 ? w * exp_neg(eps * std::sqrt(r2)) : w);
        }
    return t;
}

field run_exact_uniform(const method_inputs& in, const offset_table& t, const field& flux) {
    const int n = in.s.grid;
    const float area = static_cast<float>(in.delta * in.delta);
    const int width = t.dq1 - t.dq0 + 1;
    return sum_of_row_chunks(n, [&](field& out, int j_begin, int j_end) {
        for (int j = j_begin; j < j_end; ++j, check_stop())
            for (int i = 0; i < n; ++i) {
                const float fa = flux.at(i, j) * area;
                if (!(fa > 0)) continue;
                const int q0 = std::max(0, i + t.dq0), q1 = std::min(n - 1, i + t.dq1);
                const int k0 = std::max(0, j + t.dk0), k1 = std::min(n - 1, j + t.dk1);
                if (q1 < q0 || k1 < k0) continue; // its light lands beyond a wall
                const int count = q1 - q0 + 1;
                for (int kq = k0; kq <= k1; ++kq) {
                    float* row = out.row(kq) + q0;
                    const float* w = t.w.data() + static_cast<std::ptrdiff_t>(kq - j - t.dk0) * width + (q0 - i - t.dq0);
                    for (int c = 0; c < count; ++c) row[c] += fa * w[c];
                }
            }
    });
}

} // namespace

// The CPU sums the same pairs as the gather over exact_window_for()'s window
// would, but by cell: each cell adds its light to the floor points inside its
// own lobe's cone (all but 1e-5 of its mass), so a few steep cells at a
// wavefront (the impulse model has a step there, whose finite-difference slope
// grows with N) do not widen the loop for every floor point. The GL pass
// deposits over the same boxes (exact_cell_boxes), with float atomics.
field run_exact(const method_inputs& in, const exact_window& win, const field* flux_in) {
    (void)win;
    const scene& s = in.s;
    const int n = s.grid;
    const exact_kernel kk = kernel_of(in);
    const float delta = kk.delta;
    const float eps = in.absorption ? static_cast<float>(s.extinction) : 0.0f;
    const float area = delta * delta;
    const field& flux = flux_in ? *flux_in : in.st.flux;
    const double half = lobe_half_angle(in.lobe.a_eff, exact_neglected_mass);
    if (uniform_water(in))
        if (offset_table t = offset_table_of(in, kk, eps, half); t.dq1 >= t.dq0)
            return run_exact_uniform(in, t, flux);

    return sum_of_row_chunks(n, [&](field& out, int j_begin, int j_end) {
        for (int j = j_begin; j < j_end; ++j, check_stop())
            for (int i = 0; i < n; ++i) {
                const float f = flux.at(i, j);
                if (f <= 0) continue;
                const float h = in.h.at(i, j);
                const float lx = in.st.ltx.at(i, j), ly = in.st.lty.at(i, j), lz = in.st.ltz.at(i, j);
                const cone_box b = cell_cone_box(in, i, j, half);
                const bool bounded = b.bounded;
                const int q0 = b.q0, q1 = b.q1, k0 = b.k0, k1 = b.k1;
                const float fa = f * area;
                const float xsf = (i + 0.5f) * delta, ysf = (j + 0.5f) * delta;
                for (int kq = k0; kq <= k1; ++kq) {
                    const float py = (kq + 0.5f) * delta - ysf;
                    float* row = out.row(kq);
                    if (!bounded) {
                        // A cone reaching the horizon covers the whole pond, most of it
                        // at zero weight: test before evaluating.
                        for (int q = q0; q <= q1; ++q) {
                            float r2;
                            float w = kk.weight_if_any((q + 0.5f) * delta - xsf, py, h, lx, ly, lz, r2);
                            if (w > 0) row[q] += fa * w * (eps > 0 ? exp_neg(eps * std::sqrt(r2)) : 1.0f);
                        }
                    } else if (eps > 0)
                        for (int q = q0; q <= q1; ++q) {
                            float r2;
                            float w = kk.weight((q + 0.5f) * delta - xsf, py, h, lx, ly, lz, r2);
                            row[q] += fa * w * exp_neg(eps * std::sqrt(r2));
                        }
                    else
                        for (int q = q0; q <= q1; ++q) {
                            float r2;
                            row[q] += fa * kk.weight((q + 0.5f) * delta - xsf, py, h, lx, ly, lz, r2);
                        }
                }
            }
    });
}

} // namespace pond
