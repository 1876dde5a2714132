// splat.cpp: forward splatting. Each cell's refracted ray lands at
// S + t Lt; its flux is deposited bilinearly on the floor grid, then a
// separable Gaussian of sigma = t0 / sqrt(2a) stands in for the lobe.
#include "methods.h"
#include "stop.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace pond {

double splat_blur_sigma(const method_inputs& in) {
    return in.lobe.scattering ? in.lobe.sigma_floor : 0.0;
}

namespace {

// Adds one ray's flux at its landing point, bilinearly (light off the floor is lost).
inline void deposit(field& out, float lx, float ly, float f, float inv_delta) {
    const int n = out.n;
    // Continuous floor index; sample k sits at (k + 1/2) delta.
    float fx = lx * inv_delta - 0.5f, fy = ly * inv_delta - 0.5f;
    if (!(fx > -1.0f && fx < n && fy > -1.0f && fy < n)) return;
    int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
    float wx = fx - ix, wy = fy - iy;
    const float w[4] = {(1 - wx) * (1 - wy), wx * (1 - wy), (1 - wx) * wy, wx * wy};
    const int di[4] = {0, 1, 0, 1}, dj[4] = {0, 0, 1, 1};
    for (int k = 0; k < 4; ++k) {
        int qi = ix + di[k], qj = iy + dj[k];
        if (qi < 0 || qi >= n || qj < 0 || qj >= n) continue;
        out.at(qi, qj) += f * w[k];
    }
}

// Bilinear sample of a cell-centred field at continuous cell coordinates.
inline float sample(const field& a, float u, float v) {
    const int n = a.n;
    u = std::clamp(u, 0.0f, static_cast<float>(n - 1));
    v = std::clamp(v, 0.0f, static_cast<float>(n - 1));
    int i = std::min(static_cast<int>(u), n - 2 < 0 ? 0 : n - 2), j = std::min(static_cast<int>(v), n - 2 < 0 ? 0 : n - 2);
    if (n == 1) return a.at(0, 0);
    float fu = u - i, fv = v - j;
    return (1 - fv) * ((1 - fu) * a.at(i, j) + fu * a.at(i + 1, j)) + fv * ((1 - fu) * a.at(i, j + 1) + fu * a.at(i + 1, j + 1));
}

} // namespace

field splat_deposit(const method_inputs& in, int subsample) {
    const scene& s = in.s;
    const int n = s.grid;
    const float delta = static_cast<float>(in.delta), inv_delta = 1.0f / delta;
    const float D = static_cast<float>(s.depth), half_cell = 0.5f * delta;
    const float eps = in.absorption ? static_cast<float>(s.extinction) : 0.0f;
    const int sub = std::max(1, subsample);
    return sum_of_row_chunks(n, [&](field& out, int j_begin, int j_end) {
        for (int j = j_begin; j < j_end; ++j, check_stop())
            for (int i = 0; i < n; ++i) {
                if (sub == 1) {
                    float f = in.st.flux.at(i, j);
                    if (f <= 0) continue;
                    float column = std::max(D + in.h.at(i, j), half_cell);
                    float t = column / -in.st.ltz.at(i, j);
                    if (eps > 0) f *= std::exp(-eps * t);
                    // E = deposit / delta^2 with deposit = F delta^2: the areas cancel.
                    deposit(out, (i + 0.5f) * delta + t * in.st.ltx.at(i, j),
                            (j + 0.5f) * delta + t * in.st.lty.at(i, j), f, inv_delta);
                    continue;
                }
                for (int b = 0; b < sub; ++b)
                    for (int a = 0; a < sub; ++a) {
                        // Sub-cell point in cell coordinates (cell centres at integers).
                        float u = i - 0.5f + (a + 0.5f) / sub, v = j - 0.5f + (b + 0.5f) / sub;
                        float f = sample(in.st.flux, u, v) / static_cast<float>(sub * sub);
                        if (f <= 0) continue;
                        float lx = sample(in.st.ltx, u, v), ly = sample(in.st.lty, u, v), lz = sample(in.st.ltz, u, v);
                        float len = std::sqrt(lx * lx + ly * ly + lz * lz);
                        if (!(lz < 0) || !(len > 0)) continue;
                        lx /= len, ly /= len, lz /= len;
                        float column = std::max(D + sample(in.h, u, v), half_cell);
                        float t = column / -lz;
                        if (eps > 0) f *= std::exp(-eps * t);
                        deposit(out, (u + 0.5f) * delta + t * lx, (v + 0.5f) * delta + t * ly, f, inv_delta);
                    }
            }
    });
}

std::vector<float> gaussian_taps(double sigma_cells, int max_radius) {
    int r = std::min(max_radius, static_cast<int>(std::ceil(4 * sigma_cells)));
    r = std::max(r, 0);
    std::vector<double> w(static_cast<std::size_t>(2 * r + 1));
    double sum = 0;
    for (int k = -r; k <= r; ++k) {
        double x = k / sigma_cells;
        w[static_cast<std::size_t>(k + r)] = std::exp(-0.5 * x * x);
        sum += w[static_cast<std::size_t>(k + r)];
    }
    std::vector<float> out(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) out[k] = static_cast<float>(w[k] / sum);
    return out;
}

void gaussian_blur(field& e, double sigma_cells) {
    const int n = e.n;
    if (n == 0 || !(sigma_cells > 0)) return;
    const std::vector<float> taps = gaussian_taps(sigma_cells, n - 1);
    const int r = static_cast<int>(taps.size() / 2);
    field tmp(n);
    // Rows, then columns; beyond the walls is dark (light blurred there is lost).
    parallel_for(n, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j, check_stop()) {
            const float* src = e.row(j);
            float* dst = tmp.row(j);
            for (int i = 0; i < n; ++i) {
                int k0 = std::max(-r, -i), k1 = std::min(r, n - 1 - i);
                float acc = 0;
                for (int k = k0; k <= k1; ++k) acc += taps[static_cast<std::size_t>(k + r)] * src[i + k];
                dst[i] = acc;
            }
        }
    });
    parallel_for(n, [&](int j0, int j1) {
        std::vector<float> acc(static_cast<std::size_t>(n));
        for (int j = j0; j < j1; ++j) {
            std::fill(acc.begin(), acc.end(), 0.0f);
            int k0 = std::max(-r, -j), k1 = std::min(r, n - 1 - j);
            for (int k = k0; k <= k1; ++k) {
                const float w = taps[static_cast<std::size_t>(k + r)];
                const float* src = tmp.row(j + k);
                for (int i = 0; i < n; ++i) acc[static_cast<std::size_t>(i)] += w * src[i];
            }
            std::copy(acc.begin(), acc.end(), e.row(j));
        }
    });
}

} // namespace pond
