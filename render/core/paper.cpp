// paper.cpp: the seed's approximation (MODEL.md section 5): D - h ~ D, the
// lobe replaced by (Lt.P)(Lt.e)^(n-1)(P.e)^(n-1), and the integral as three
// K x K convolutions of F Lt_j (Lt.e)^(n-1) with kernels g_j.
#include "methods.h"
#include "stop.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace pond {

namespace {
// The paper's lobe exponent n = 2a; below 1 the power would grow away from
// the axis, so it is held at 1 (a broad lobe is then a cosine lobe).
double paper_exponent(const lobe_params& lobe) { return std::max(1.0, 2.0 * lobe.a_eff); }
} // namespace

paper_kernel make_paper_kernel(const method_inputs& in) {
    const scene& s = in.s;
    paper_kernel k;
    k.k = s.kernel;
    k.e_hat = in.fl.r.lt;
    k.n = paper_exponent(in.lobe);
    const double delta = in.delta;
    const double column = std::max(s.depth, 0.5 * delta);
    const vec3& e = k.e_hat;
    double ox = column * e[0] / -e[2], oy = column * e[1] / -e[2];
    k.offset_x = static_cast<int>(std::lround(ox / delta));
    k.offset_y = static_cast<int>(std::lround(oy / delta));
    const int half = k.k / 2, taps = k.k * k.k;
    const double eps = in.absorption ? s.extinction : 0.0;
    std::vector<double> logp(taps, -INFINITY), geo(taps, 0), pe(taps, 0), atten(taps, 1);
    std::vector<vec3> dir(taps);
    double max_log = -INFINITY;
    for (int dv = -half; dv <= half; ++dv)
        for (int du = -half; du <= half; ++du) {
            int t = (dv + half) * k.k + (du + half);
            double u = (k.offset_x + du) * delta, v = (k.offset_y + dv) * delta;
            double r = std::sqrt(u * u + v * v + column * column);
            vec3 p{u / r, v / r, -column / r};
            dir[t] = p;
            pe[t] = p[0] * e[0] + p[1] * e[1] + p[2] * e[2];
            geo[t] = (column / r) / (r * r) * delta * delta;
            atten[t] = std::exp(-eps * r);
            if (pe[t] > 0) {
                logp[t] = (k.n - 1) * std::log(pe[t]);
                max_log = std::max(max_log, logp[t]);
            }
        }
    // Powers relative to the largest tap (it sits at the flat landing point),
    // so (P.e)^(n-1) never underflows as a whole.
    double c = 0;
    std::vector<double> rel(taps, 0);
    for (int t = 0; t < taps; ++t) {
        if (pe[t] > 0) rel[t] = std::exp(logp[t] - max_log);
        c += pe[t] > 0 ? pe[t] * rel[t] * geo[t] : 0;
    }
    k.gx.assign(taps, 0), k.gy.assign(taps, 0), k.gz.assign(taps, 0);
    if (!(c > 0)) return k;
    for (int t = 0; t < taps; ++t) {
        double g = rel[t] * geo[t] * atten[t] / c;
        k.gx[t] = static_cast<float>(dir[t][0] * g);
        k.gy[t] = static_cast<float>(dir[t][1] * g);
        k.gz[t] = static_cast<float>(dir[t][2] * g);
    }
    return k;
}

namespace {
// E = sum_j f_j (*) g_j, clamped at 0 (the approximation's Lt.P may go negative).
field convolve3(const field& fx, const field& fy, const field& fz, const paper_kernel& k) {
    const int n = fx.n, half = k.k / 2;
    field e(n);
    parallel_for(n, [&](int j0, int j1) {
        for (int jq = j0; jq < j1; ++jq, check_stop())
            for (int iq = 0; iq < n; ++iq) {
                float acc = 0;
                for (int dv = -half; dv <= half; ++dv) {
                    int j = jq - k.offset_y - dv;
                    if (j < 0 || j >= n) continue;
                    for (int du = -half; du <= half; ++du) {
                        int i = iq - k.offset_x - du;
                        if (i < 0 || i >= n) continue;
                        int t = (dv + half) * k.k + (du + half);
                        acc += fx.at(i, j) * k.gx[t] + fy.at(i, j) * k.gy[t] + fz.at(i, j) * k.gz[t];
                    }
                }
                e.at(iq, jq) = std::max(acc, 0.0f);
            }
    });
    return e;
}
} // namespace

field run_paper(const method_inputs& in) {
    const int n = in.s.grid;
    const paper_kernel k = make_paper_kernel(in);
    const float ex = static_cast<float>(k.e_hat[0]), ey = static_cast<float>(k.e_hat[1]),
                ez = static_cast<float>(k.e_hat[2]);
    const float nm1 = static_cast<float>(k.n - 1);
    field fx(n), fy(n), fz(n);
    parallel_for(n, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j, check_stop())
            for (int i = 0; i < n; ++i) {
                float f = in.st.flux.at(i, j);
                float lx = in.st.ltx.at(i, j), ly = in.st.lty.at(i, j), lz = in.st.ltz.at(i, j);
                float le = lx * ex + ly * ey + lz * ez;
                float w = (f > 0 && le > 0) ? f * std::exp(nm1 * std::log(le)) : 0.0f;
                fx.at(i, j) = w * lx;
                fy.at(i, j) = w * ly;
                fz.at(i, j) = w * lz;
            }
    });
    return convolve3(fx, fy, fz, k);
}

// Shared with paper8.cpp.
field paper_convolve(const field& fx, const field& fy, const field& fz, const paper_kernel& k) {
    return convolve3(fx, fy, fz, k);
}

} // namespace pond
