// hard_cases.h: the hard scenes of MODEL.md section 8.6 (grazing light,
// steep slopes, extreme a, epsilon, D and N, ten thousand impulses, TIR, ...),
// shared by the methods' test (hard_cases_test.cpp) and the scene view's.
#pragma once

#include "core/scene.h"

#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

namespace pond::test {

struct hard_case {
    std::string name;
    scene s;
};

inline std::vector<hard_case> hard_cases() {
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


} // namespace pond::test
