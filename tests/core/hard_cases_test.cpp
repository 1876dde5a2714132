// hard_cases_test.cpp: MODEL.md section 8.6: every output finite and
// non-negative, for every method, on each hard scene the validator accepts,
// with the invariants that still apply (energy never created).
#include "hard_cases.h"
#include "test_util.h"

#include "core/optics.h"
#include "core/pattern.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using namespace pond;
using namespace pond::test;


TEST_CASE("every hard case stays finite and non-negative for every method") {
    for (const hard_case& c : hard_cases())
        for (method m : all_methods) {
            scene s = c.s;
            s.meth = m;
            if (m == method::reference && s.grid > 24 && s.scattering < 1) s.grid = 24; // O(N^4)
            frame f = render_cpu(s);
            INFO(c.name << ", " << to_string(m));
            REQUIRE(f.e.n == s.grid);
            CHECK(all_finite_nonnegative(f.e));
            for (float x : f.h.v) REQUIRE(std::isfinite(x));
            CHECK(std::isfinite(f.e_flat));
            surface_terms st = compute_surface(s, f.h, make_pattern(s));
            // paper8 holds energy to one 8-bit output step per pixel.
            double slack = m == method::paper8 ? double(s.grid) * s.grid * 2 * s.light.irradiance / 255 : 0.0;
            CHECK(sum(f.e) <= sum(st.flux) * (1 + 1e-5) + slack);
        }
}

TEST_CASE("total internal reflection lets nothing into the water") {
    scene s = apply_scene_patch(scene{}, {{"grid", 32}, {"air", {{"ior", 1.5}}}, {"water", {{"ior", 1.0}}},
                                          {"light", {{"elevation", 30}}}, {"impulses", nlohmann::json::array()}});
    for (method m : all_methods) {
        s.meth = m;
        frame f = render_cpu(s);
        CHECK(f.e_flat == 0);
        CHECK(sum(f.e) == 0);
    }
}

TEST_CASE("the largest allowed grid renders") {
    scene s;
    s.grid = scene_limits::max_grid;
    s.time = 0.5;
    s.impulses = {{0.5, 0.5, 0.0, 1.0}};
    s.waves.reflection_order = 0;
    frame f = render_cpu(s);
    CHECK(f.e.n == scene_limits::max_grid);
    CHECK(all_finite_nonnegative(f.e));
}
