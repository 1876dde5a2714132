// reference.cpp: the sum of MODEL.md section 4 in double precision, over
// every (cell, floor point) pair whose lobe weight is at least 1e-12 of its
// peak. Each cell scatters into the floor points of its own footprint.
#include "cone.h"
#include "stop.h"
#include "methods.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace pond {

namespace {
constexpr double reference_cut = 27.631021115928547; // -ln(1e-12)
}

field run_reference(const method_inputs& in) {
    const scene& s = in.s;
    const int n = s.grid;
    const double delta = in.delta, W = s.width, D = s.depth;
    const double a = in.lobe.a_eff, inv_z = 1.0 / in.lobe.z;
    const double eps = in.absorption ? s.extinction : 0.0;
    const vec3 li = light_direction(s.light);
    const double sin2_max = reference_cut / a;
    const double half = sin2_max >= 1 ? pi / 2 : std::asin(std::sqrt(sin2_max));

    const int chunks = std::min(n, worker_count());
    std::vector<field_d> acc(chunks);
    // F and Lt are evaluated again here, in double, from h.
    parallel_for(chunks, [&](int c0, int c1) {
        for (int c = c0; c < c1; ++c) {
            field_d& out = acc[c];
            out = field_d(n, 0.0);
            int j_begin = static_cast<int>(static_cast<long long>(n) * c / chunks);
            int j_end = static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks);
            for (int j = j_begin; j < j_end; ++j, check_stop())
                for (int i = 0; i < n; ++i) {
                    cell_terms ct = surface_cell(s, li, in.h, in.pattern, i, j);
                    double flux = ct.flux;
                    if (flux <= 0) continue;
                    const vec3& lt = ct.lt;
                    double xs = (i + 0.5) * delta, ys = (j + 0.5) * delta;
                    double column = std::max(D + in.h.at(i, j), 0.5 * delta);
                    // Footprint bounding box on the floor.
                    double x0 = -W, x1 = 2 * W, y0 = -W, y1 = 2 * W;
                    double cx, cy;
                    floor_hit(lt, column, cx, cy);
                    double bx0 = cx, bx1 = cx, by0 = cy, by1 = cy;
                    bool bounded = half < pi / 2 &&
                                   for_cone_boundary(lt, half, cone_samples, [&](const vec3& d) {
                                       double hx, hy;
                                       floor_hit(d, column, hx, hy);
                                       bx0 = std::min(bx0, hx), bx1 = std::max(bx1, hx);
                                       by0 = std::min(by0, hy), by1 = std::max(by1, hy);
                                   });
                    if (bounded) {
                        double px = (bx1 - bx0) * (cone_pad - 1) + delta;
                        double py = (by1 - by0) * (cone_pad - 1) + delta;
                        x0 = xs + bx0 - px, x1 = xs + bx1 + px;
                        y0 = ys + by0 - py, y1 = ys + by1 + py;
                    }
                    int i0 = std::max(0, static_cast<int>(std::floor(x0 / delta - 0.5)));
                    int i1 = std::min(n - 1, static_cast<int>(std::ceil(x1 / delta - 0.5)));
                    int k0 = std::max(0, static_cast<int>(std::floor(y0 / delta - 0.5)));
                    int k1 = std::min(n - 1, static_cast<int>(std::ceil(y1 / delta - 0.5)));
                    const double pz = -column;
                    // The fraction of the cell's light that lands on floor point (q, k),
                    // before absorption; r is returned for the absorption term.
                    auto weight = [&](int q, int k, double& r) {
                        double px = (q + 0.5) * delta - xs, py = (k + 0.5) * delta - ys;
                        double r2 = px * px + py * py + pz * pz;
                        r = std::sqrt(r2);
                        double dot = lt[0] * px + lt[1] * py + lt[2] * pz;
                        if (dot <= 0) return 0.0;
                        // sin^2 via the cross product: accurate for narrow lobes.
                        double cx_ = lt[1] * pz - lt[2] * py;
                        double cy_ = lt[2] * px - lt[0] * pz;
                        double cz_ = lt[0] * py - lt[1] * px;
                        double expo = a * (cx_ * cx_ + cy_ * cy_ + cz_ * cz_) / r2;
                        if (expo > reference_cut) return 0.0;
                        return std::exp(-expo) * inv_z * (column / r) / r2 * delta * delta;
                    };
                    double scale = 1.0;
                    if (in.normalise_footprints) {
                        double total = 0, r;
                        for (int k = k0; k <= k1; ++k)
                            for (int q = i0; q <= i1; ++q) total += weight(q, k, r);
                        if (total > 1) scale = 1 / total;
                    }
                    for (int k = k0; k <= k1; ++k) {
                        double* row = out.row(k);
                        for (int q = i0; q <= i1; ++q) {
                            double r, w = weight(q, k, r);
                            if (w == 0) continue;
                            double atten = eps > 0 ? std::exp(-eps * r) : 1.0;
                            row[q] += flux * scale * w * atten;
                        }
                    }
                }
        }
    });
    field e(n);
    for (std::size_t k = 0; k < e.size(); ++k) {
        double sum = 0;
        for (const field_d& a_ : acc) sum += a_.v[k];
        e.v[k] = static_cast<float>(sum);
    }
    return e;
}

} // namespace pond
