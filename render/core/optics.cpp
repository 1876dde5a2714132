// optics.cpp: normals, Snell, Fresnel and the flux entering the water
// (MODEL.md section 3).
#include "optics.h"
#include "stop.h"

#include "parallel.h"

#include <algorithm>
#include <cmath>

namespace pond {

vec3 light_direction(const light_desc& l) {
    double e = radians(l.elevation), phi = radians(l.azimuth);
    return {-std::cos(e) * std::cos(phi), -std::cos(e) * std::sin(phi), -std::sin(e)};
}

double fresnel_transmission(double cos_i, double n1, double n2) {
    double eta = n1 / n2;
    double k = 1.0 - eta * eta * (1.0 - cos_i * cos_i);
    if (k < 0) return 0.0;
    double cos_t = std::sqrt(k);
    double rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    double rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    return 1.0 - 0.5 * (rs * rs + rp * rp);
}

refraction refract(const vec3& li, const vec3& nn, double n1, double n2, bool fresnel) {
    refraction r;
    r.cos_i = -(li[0] * nn[0] + li[1] * nn[1] + li[2] * nn[2]);
    if (!(r.cos_i > 0)) return r; // unlit or back-facing
    double eta = n1 / n2;
    double k = 1.0 - eta * eta * (1.0 - r.cos_i * r.cos_i);
    if (k < 0) return r; // total internal reflection: nothing enters
    r.cos_t = std::sqrt(k);
    double m = eta * r.cos_i - r.cos_t;
    r.lt = {eta * li[0] + m * nn[0], eta * li[1] + m * nn[1], eta * li[2] + m * nn[2]};
    // Renormalise against rounding; the formula is unit length exactly.
    double len = std::sqrt(r.lt[0] * r.lt[0] + r.lt[1] * r.lt[1] + r.lt[2] * r.lt[2]);
    for (double& c : r.lt) c /= len;
    if (!(r.lt[2] < 0)) return refraction{}; // grazing: does not travel down
    r.transmission = fresnel ? fresnel_transmission(r.cos_i, n1, n2) : 1.0;
    r.enters = r.transmission > 0;
    return r;
}

flat_surface flat(const scene& s) {
    flat_surface f;
    vec3 li = light_direction(s.light);
    f.r = refract(li, {0, 0, 1}, s.air_ior, s.water_ior, s.effects.fresnel);
    f.e_flat = f.r.enters ? s.light.irradiance * std::sin(radians(s.light.elevation)) * f.r.transmission
                          : 0.0;
    double delta = s.width / s.grid;
    f.path = std::max(s.depth, 0.5 * delta) / std::fabs(f.r.lt[2]);
    return f;
}

void gradient(const field& h, double delta, int i, int j, double& gx, double& gy) {
    const int n = h.n;
    if (n < 2) {
        gx = gy = 0;
        return;
    }
    if (i == 0) gx = (h.at(1, j) - h.at(0, j)) / delta;
    else if (i == n - 1) gx = (h.at(n - 1, j) - h.at(n - 2, j)) / delta;
    else gx = (h.at(i + 1, j) - h.at(i - 1, j)) / (2 * delta);
    if (j == 0) gy = (h.at(i, 1) - h.at(i, 0)) / delta;
    else if (j == n - 1) gy = (h.at(i, n - 1) - h.at(i, n - 2)) / delta;
    else gy = (h.at(i, j + 1) - h.at(i, j - 1)) / (2 * delta);
}

cell_terms surface_cell(const scene& s, const vec3& li, const field& h, const field& pattern,
                        int i, int j) {
    double delta = s.width / s.grid;
    double gx, gy;
    gradient(h, delta, i, j, gx, gy);
    double len = std::sqrt(1.0 + gx * gx + gy * gy);
    vec3 nn{-gx / len, -gy / len, 1.0 / len};
    refraction r = refract(li, nn, s.air_ior, s.water_ior, s.effects.fresnel);
    cell_terms c;
    c.lt = r.lt;
    if (r.enters) {
        double ls = pattern.empty() ? 1.0 : pattern.at(i, j);
        // -Li . n = cos_i |n|: the tilted patch above dx dy intercepts that much beam.
        c.flux = s.light.irradiance * ls * r.cos_i * len * r.transmission;
    }
    return c;
}

surface_terms compute_surface(const scene& s, const field& h, const field& pattern) {
    const int n = h.n;
    surface_terms st = surface_terms::of_size(n);
    vec3 li = light_direction(s.light);
    parallel_for(n, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j, check_stop())
            for (int i = 0; i < n; ++i) {
                cell_terms c = surface_cell(s, li, h, pattern, i, j);
                st.flux.at(i, j) = static_cast<float>(c.flux);
                st.ltx.at(i, j) = static_cast<float>(c.lt[0]);
                st.lty.at(i, j) = static_cast<float>(c.lt[1]);
                st.ltz.at(i, j) = static_cast<float>(c.lt[2]);
            }
    });
    return st;
}

} // namespace pond
