// hard_cases_test.cpp: MODEL.md section 8.6: every output finite and
// non-negative, for every method, on each hard scene the validator accepts,
// with the invariants that still apply (energy never created).
#include "test_util.h"

#include "core/optics.h"
#include "core/pattern.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <random>

using namespace pond;
using namespace pond::test;

namespace {

struct hard_case {
    std::string name;
    scene s;
};

std::vector<hard_case> hard_cases() {
    std::vector<hard_case> out;
    auto add = [&](std::string name, nlohmann::json patch) {
        scene base;
        base.grid = 32;
        out.push_back({std::move(name), apply_scene_patch(base, patch)});
    };
    add("grazing light 0.5 degrees", {{"light", {{"elevation", 0.5}, {"azimuth", 45}}}});
    add("slopes far above 1", {{"waves", {{"amplitude", 0.5}}}});
    add("slopes far above 1, grazing light", {{"waves", {{"amplitude", 0.5}}}, {"light", {{"elevation", 2}}}});
    add("a = 1e-6", {{"water", {{"scattering", 1e-6}}}});
    add("a = 1e9", {{"water", {{"scattering", 1e9}}}});
    add("scattering off", {{"effects", {{"scattering", false}}}});
    add("extinction 1e3", {{"water", {{"extinction", 1e3}}}});
    add("depth 1e-4, waves reach the floor", {{"depth", 1e-4}});
    add("depth 100", {{"depth", 100}});
    add("grid 1", {{"grid", 1}});
    add("grid 2", {{"grid", 2}});
    add("t = 1e7 with a fresh impulse",
        {{"time", 1e7 + 0.5}, {"impulses", {{{"x", 0.5}, {"y", 0.5}, {"t", 1e7}, {"strength", 1}}}}});
    add("impulses on a wall and in a corner",
        {{"impulses",
          {{{"x", 0}, {"y", 0.5}}, {{"x", 1}, {"y", 1}}, {{"x", 0}, {"y", 0}, {"t", 0.4}}}}});
    add("negative strengths", {{"impulses", {{{"x", 0.4}, {"y", 0.5}, {"strength", -100}}}}});
    add("n1 > n2, total internal reflection", {{"air", {{"ior", 1.5}}}, {"water", {{"ior", 1.0}}}, {"light", {{"elevation", 30}}}});
    add("n1 > n2, partly reflected", {{"air", {{"ior", 1.5}}}, {"water", {{"ior", 1.0}}}, {"light", {{"elevation", 60}}}, {"waves", {{"amplitude", 0.05}}}});
    add("high reflection order", {{"waves", {{"reflection_order", 16}}}, {"time", 3}});
    add("light pattern, no Fresnel", {{"light", {{"pattern", "leaves"}}}, {"effects", {{"fresnel", false}}}});
    {
        // Ten thousand impulses, strengths of both signs.
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> u(0, 1);
        nlohmann::json imp = nlohmann::json::array();
        for (int k = 0; k < 10000; ++k)
            imp.push_back({{"x", u(rng)}, {"y", u(rng)}, {"t", 1.2 * u(rng)}, {"strength", 2 * u(rng) - 1}});
        add("ten thousand impulses", {{"impulses", imp}});
    }
    return out;
}

} // namespace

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
