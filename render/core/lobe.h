// lobe.h: the forward-scattering lobe of MODEL.md section 4,
// p(P) = exp(-a (1 - (Lt.P)^2)) / Z(a), and its numerically safe pieces.
#pragma once

#include "scene.h"

namespace pond {

// Z(a) = 2 pi integral_0^1 exp(-a (1 - u^2)) du, never through exp(+a).
double lobe_norm(double a);
// Dawson's function F(x) = exp(-x^2) integral_0^x exp(t^2) dt.
double dawson(double x);

// The lobe a method actually evaluates. The floor is sampled every delta, so
// a lobe whose footprint on the floor is narrower than `min_sigma_cells`
// cells cannot be represented by point samples: its sum aliases and breaks
// energy conservation. Gather methods therefore never use a lobe narrower
// than that (a_eff <= a_res); scattering off means a = infinity, i.e. a_eff =
// a_res. The splat method does not need this: it deposits bilinearly.
struct lobe_params {
    bool scattering = true;   // the effect as the scene asks for it
    double a = 0;             // as asked (infinity when scattering is off)
    double a_res = 0;         // resolution limit t0^2 / (2 delta^2)
    double a_eff = 0;         // min(a, a_res)
    double z = 0;             // Z(a_eff)
    double sigma_floor = 0;   // t0 / sqrt(2 a), m (0 when scattering is off)
    bool clamped = false;     // a_eff < a
};
inline constexpr double min_sigma_cells = 1.0;
lobe_params lobe_for(const scene& s);

} // namespace pond
