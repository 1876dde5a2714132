// optics.h: the surface terms of MODEL.md section 3 (normals, Snell, Fresnel,
// the flux F entering the water) and the flat-surface quantities every method
// and every display normalisation needs.
#pragma once

#include "field.h"
#include "scene.h"

#include <array>

namespace pond {

using vec3 = std::array<double, 3>;

inline constexpr double pi = 3.14159265358979323846;
inline double radians(double deg) { return deg * pi / 180.0; }

// Direction of travel of the incoming light (MODEL.md section 3).
vec3 light_direction(const light_desc& l);

struct refraction {
    bool enters = false; // false: unlit or total internal reflection
    double cos_i = 0, cos_t = 0;
    double transmission = 0; // Fresnel T (1 with fresnel off)
    vec3 lt{0, 0, -1};       // refracted direction, unit, points down
};

// Refraction through a unit normal N (double precision).
refraction refract(const vec3& li, const vec3& unit_normal, double n1, double n2, bool fresnel);
// Fresnel transmission T(cos_i) averaged over polarisations.
double fresnel_transmission(double cos_i, double n1, double n2);

// What the flat, undisturbed surface does with the light.
struct flat_surface {
    refraction r;      // through N = +z: lt is e-hat, the flat refracted direction
    double e_flat = 0; // E0 sin(e) T(sin e): the undisturbed floor (W/m^2)
    double path = 0;   // t0 = max(D, delta/2) / |e_z|, the flat path length
};
flat_surface flat(const scene& s);

// One cell's terms in double precision (the reference evaluates these directly).
struct cell_terms {
    double flux = 0;      // F (0 where unlit or totally reflected)
    vec3 lt{0, 0, -1};
};
cell_terms surface_cell(const scene& s, const vec3& li, const field& h, const field& pattern,
                        int i, int j);

// Per-cell surface terms, structure of arrays (float32, as a GPU holds them).
struct surface_terms {
    int n = 0;
    field flux;              // F, W/m^2 of horizontal area
    field ltx, lty, ltz;     // refracted direction, unit
    // Every field n x n and zero, to be filled.
    static surface_terms of_size(int n) { return {n, field(n), field(n), field(n), field(n)}; }
};

// Evaluates normals (numpy.gradient convention), refraction, Fresnel and F
// for every cell. `pattern` is Ls (empty = 1 everywhere).
surface_terms compute_surface(const scene& s, const field& h, const field& pattern);

// Per-cell slopes (dh/dx, dh/dy) exactly as numpy.gradient(h, delta) with edge
// order 1; a 1 x 1 grid has zero slope.
void gradient(const field& h, double delta, int i, int j, double& gx, double& gy);

} // namespace pond
