// paper8.cpp: the seed's hardware experiment. Every intermediate field of the
// paper method is stored as 8-bit unsigned normalised values of an adjusted
// function f~ = alpha f + beta, scale and bias from the field's a-priori
// bounds (seed section 3.2); lookup tables have 256 entries read by nearest
// value; values clamp to [0, 1] where the seed's pipeline clamps.
//
// The passes, as the seed orders them:
// A signed field in [-b, b] is stored as f~ = (127 + 127 f / b) / 255, so that
// zero has a code of its own.
//   store h       h~ from hb
//   pass 1        slopes by differences, g~ from gb; normal through the 1/|n|
//                 table indexed by |g|^2 / (1 + |g|^2); N~ from 1
//   pass 2        cos_i = -Li . N, clamped to [0, 1]
//   pass 3        G = Ls T(cos_i) (-Li . n) / f_bound   (T from its table)
//   pass 4        Lt = eta Li + r(cos_i) N        (r from its table), and
//                 Lt.e = eta Li.e + r(cos_i) N.e, then Lt_j (Lt.e)^(n-1)
//                 (the power from its table, indexed by Lt.e)
//   pass 5        f_j = G Lt_j (Lt.e)^(n-1), adjusted
//   pass 6        E = E0 f_bound sum_j f_j (*) g_j, stored as E / e_bound
#include "methods.h"
#include "stop.h"
#include "optics.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace pond {

namespace {
float q8(float unit) { return quantise8(unit); }
// Store a signed value in [-bound, bound] adjusted as f~ = (127 + 127 f / bound) / 255
// and read it back. The bias puts zero on a code (127), so a flat surface is exact.
float store_signed(float x, float bound) {
    float code = std::round(std::clamp(127.0f + 127.0f * x / bound, 0.0f, 254.0f));
    return (code - 127.0f) / 127.0f * bound;
}
} // namespace

paper8_tables make_paper8_tables(const method_inputs& in, const wave_sources& src) {
    const scene& s = in.s;
    paper8_tables t;
    if (!src.sources.empty()) {
        t.h_bound = src.height_bound;
        t.g_bound = src.slope_bound;
    } else {
        // A given heightfield: its bounds are known from the data.
        for (float x : in.h.v) t.h_bound = std::max(t.h_bound, static_cast<double>(std::fabs(x)));
        for (int j = 0; j < in.h.n; ++j)
            for (int i = 0; i < in.h.n; ++i) {
                double gx, gy;
                gradient(in.h, in.delta, i, j, gx, gy);
                t.g_bound = std::max({t.g_bound, std::fabs(gx), std::fabs(gy)});
            }
    }
    t.h_bound = std::max(t.h_bound, 1e-9);
    t.g_bound = std::max(t.g_bound, 1e-9);
    // F / E0 = Ls T (-Li . n) with n = (-gx, -gy, 1): at most sin e + sqrt(2) cos e gb.
    const double e = radians(s.light.elevation);
    t.f_bound = std::sin(e) + std::sqrt(2.0) * std::cos(e) * t.g_bound;
    t.e_bound = 2.0 * s.light.irradiance;
    const double eta = s.air_ior / s.water_ior;
    const double n = std::max(1.0, 2.0 * in.lobe.a_eff);
    for (int k = 0; k < 256; ++k) {
        double x = k / 255.0;
        // Indexed by u = |g|^2 / (1 + |g|^2), so the table spans every slope: 1/|n| = sqrt(1 - u).
        t.inv_len[k] = static_cast<float>(std::sqrt(1.0 - x));
        t.transmission[k] =
            static_cast<float>(s.effects.fresnel ? fresnel_transmission(x, s.air_ior, s.water_ior) : 1.0);
        double rad = 1.0 - eta * eta * (1.0 - x * x);
        if (rad < 0) t.transmission[k] = 0; // total internal reflection
        t.refract[k] = static_cast<float>(rad < 0 ? 0.0 : eta * x - std::sqrt(rad));
        t.power[k] = static_cast<float>(k == 0 ? 0.0 : std::exp((n - 1) * std::log(x)));
    }
    return t;
}

field run_paper8(const method_inputs& in, const wave_sources& src) {
    const scene& s = in.s;
    const int n = s.grid;
    const paper8_tables t = make_paper8_tables(in, src);
    const paper_kernel k = make_paper_kernel(in);
    const vec3 li3 = light_direction(s.light);
    const float li[3] = {static_cast<float>(li3[0]), static_cast<float>(li3[1]),
                         static_cast<float>(li3[2])};
    const float eta = static_cast<float>(s.air_ior / s.water_ior);
    const float e[3] = {static_cast<float>(k.e_hat[0]), static_cast<float>(k.e_hat[1]),
                        static_cast<float>(k.e_hat[2])};
    const float hb = static_cast<float>(t.h_bound), gb = static_cast<float>(t.g_bound);
    const float fb = static_cast<float>(t.f_bound);
    const float delta = static_cast<float>(in.delta);

    // Store h in 8 bits.
    field h8(n);
    for (std::size_t c = 0; c < h8.size(); ++c) h8.v[c] = store_signed(in.h.v[c], hb);

    field fx(n), fy(n), fz(n);
    parallel_for(n, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j, check_stop())
            for (int i = 0; i < n; ++i) {
                // Pass 1: derivatives (numpy convention) of the stored h, stored adjusted.
                double gxd, gyd;
                gradient(h8, delta, i, j, gxd, gyd);
                float gx = store_signed(static_cast<float>(gxd), gb);
                float gy = store_signed(static_cast<float>(gyd), gb);
                float g2 = gx * gx + gy * gy;
                float inv_len = t.inv_len[lut_index(g2 / (1 + g2))];
                float nx = store_signed(-gx * inv_len, 1.0f);
                float ny = store_signed(-gy * inv_len, 1.0f);
                float nz = q8(inv_len);
                // Pass 2: cos_i by the colour matrix, clamped.
                float ci = q8(-(li[0] * nx + li[1] * ny + li[2] * nz));
                int ci_k = lut_index(ci);
                // Pass 3: F / (E0 f_bound) = Ls T(cos_i) (-Li . n) / f_bound, unadjusted in
                // [0, 1]; -Li . n is a dot product of the stored slopes with constants.
                float ls = in.pattern.empty() ? 1.0f : q8(in.pattern.at(i, j));
                float lin = li[0] * gx + li[1] * gy - li[2];
                float g = ci > 0 ? q8(ls * t.transmission[ci_k] * lin / fb) : 0.0f;
                // Pass 4: Lt from the refraction table, then Lt_j (Lt.e)^(n-1). Lt.e is a
                // colour-matrix dot product of the stored N with e, plus a constant:
                // Lt.e = eta (Li.e) + r(cos_i) (N.e).
                float r = t.refract[ci_k];
                float lt[3] = {store_signed(eta * li[0] + r * nx, 1.0f),
                               store_signed(eta * li[1] + r * ny, 1.0f),
                               store_signed(eta * li[2] + r * nz, 1.0f)};
                float le = q8(eta * (li[0] * e[0] + li[1] * e[1] + li[2] * e[2]) +
                              r * (nx * e[0] + ny * e[1] + nz * e[2]));
                float pw = q8(t.power[lut_index(le)]);
                // Pass 5: the function to convolve, adjusted, in units of E0 f_bound.
                float base = g * pw;
                fx.at(i, j) = store_signed(base * lt[0], 1.0f);
                fy.at(i, j) = store_signed(base * lt[1], 1.0f);
                fz.at(i, j) = store_signed(base * lt[2], 1.0f);
            }
    });
    // Pass 6: the convolution, then the 8-bit frame buffer.
    field e8 = paper_convolve(fx, fy, fz, k);
    const float scale = static_cast<float>(s.light.irradiance) * fb;
    const float eb = static_cast<float>(t.e_bound);
    for (float& x : e8.v) x = q8(x * scale / eb) * eb;
    return e8;
}

} // namespace pond
