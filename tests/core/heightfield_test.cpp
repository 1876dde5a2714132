// heightfield_test.cpp: the surface against the formula of MODEL.md section 2.
#include "core/heightfield.h"
#include "core/optics.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace pond;

namespace {
// MODEL.md section 2 written out directly, for one impulse and order k.
double formula(const scene& s, const impulse& im, double x, double y) {
    const waves_desc& w = s.waves;
    double tau = s.time - im.t, f = w.speed * tau, W = s.width, h = 0;
    int k = s.effects.reflections ? w.reflection_order : 0;
    for (int a = -k; a <= k; ++a)
        for (int b = -k; b <= k; ++b) {
            if (std::abs(a) + std::abs(b) > k) continue;
            double xa = a * W + (a % 2 == 0 ? im.x : W - im.x);
            double yb = b * W + (b % 2 == 0 ? im.y : W - im.y);
            double d = std::hypot(x - xa, y - yb);
            if (d > f) continue;
            h += im.strength * w.amplitude * std::exp(-w.alpha * (f - d)) * std::exp(-w.beta * tau) *
                 std::sin(w.wavenumber * d - w.omega * tau);
        }
    return h;
}
} // namespace

TEST_CASE("the heightfield matches the impulse formula at sample points") {
    for (int order : {0, 1, 2, 3}) {
        scene s;
        s.grid = 64;
        s.time = 1.4;
        s.waves.reflection_order = order;
        s.impulses = {{0.3, 0.7, 0.1, 1.5}, {0.9, 0.2, 0.5, -0.7}};
        field h = compute_heightfield(s, collect_wave_sources(s));
        double delta = s.width / s.grid;
        for (int j = 0; j < s.grid; j += 7)
            for (int i = 0; i < s.grid; i += 5) {
                double x = (i + 0.5) * delta, y = (j + 0.5) * delta;
                double want = formula(s, s.impulses[0], x, y) + formula(s, s.impulses[1], x, y);
                INFO("order " << order << " at " << i << "," << j);
                CHECK(h.at(i, j) == Approx(want).margin(1e-9));
            }
    }
}

TEST_CASE("order 1 is the seed's four mirrored impulses; order 0 is none") {
    scene s;
    s.time = 2.0;
    s.impulses = {{0.5, 0.5, 0.0, 1.0}};
    s.waves.reflection_order = 1;
    CHECK(collect_wave_sources(s).sources.size() == 5);
    s.waves.reflection_order = 0;
    CHECK(collect_wave_sources(s).sources.size() == 1);
    s.waves.reflection_order = 2;
    s.effects.reflections = false;
    CHECK(collect_wave_sources(s).sources.size() == 1);
}

TEST_CASE("an image whose nearest pond point is beyond the wavefront is skipped") {
    scene s;
    s.impulses = {{0.5, 0.5, 0.0, 1.0}};
    s.time = 0.5; // front 0.3 m: the walls, 0.5 m away, are not reached
    s.waves.reflection_order = 3;
    wave_sources src = collect_wave_sources(s);
    CHECK(src.sources.size() == 1);
    CHECK(src.skipped_images == 24);
}

TEST_CASE("a dead impulse is dropped") {
    scene s;
    s.impulses = {{0.5, 0.5, 0.0, 1.0}};
    // |s| A exp(-beta tau) < 1e-7  <=>  tau > ln(0.004 / 1e-7) = 10.6 s
    s.time = 10.5;
    CHECK(collect_wave_sources(s).live_impulses == 1);
    s.time = 10.7;
    wave_sources src = collect_wave_sources(s);
    CHECK(src.live_impulses == 0);
    CHECK(src.dead_impulses == 1);
}

TEST_CASE("a fresh impulse at t = 1e7 s has a small, exact phase") {
    scene s;
    s.grid = 32;
    s.time = 1e7 + 0.25;
    s.impulses = {{0.4, 0.6, 1e7, 1.0}};
    wave_sources src = collect_wave_sources(s);
    REQUIRE(src.sources.size() == 1);
    CHECK(src.sources[0].phase == Approx(std::fmod(30 * 0.25, 2 * pi)).margin(1e-9));
    scene young = s;
    young.time = 0.25;
    young.impulses = {{0.4, 0.6, 0.0, 1.0}};
    field a = compute_heightfield(s, src), b = compute_heightfield(young, collect_wave_sources(young));
    for (std::size_t k = 0; k < a.size(); ++k) REQUIRE(a.v[k] == Approx(b.v[k]).margin(1e-12));
}

TEST_CASE("the gradient is numpy.gradient with edge order 1") {
    field h(4);
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i) h.at(i, j) = static_cast<float>(i * i + 3 * j);
    double gx, gy;
    gradient(h, 0.5, 0, 0, gx, gy);
    CHECK(gx == Approx((1 - 0) / 0.5));
    CHECK(gy == Approx(3 / 0.5));
    gradient(h, 0.5, 2, 1, gx, gy);
    CHECK(gx == Approx((9 - 1) / 1.0));
    gradient(h, 0.5, 3, 3, gx, gy);
    CHECK(gx == Approx((9 - 4) / 0.5));
    field one(1, 5.0f);
    gradient(one, 0.5, 0, 0, gx, gy);
    CHECK(gx == 0);
    CHECK(gy == 0);
}
