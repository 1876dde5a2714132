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

TEST_CASE("a dead impulse is dropped when the bound of every one of its sources says so") {
    scene s;
    s.impulses = {{0.5, 0.5, 0.0, 1.0}};
    // The old rule alone, |s| A exp(-beta tau) < 1e-7, kept it for 10.6 s. Behind
    // the front the wave decays as exp(-alpha (f - d)) too: with the defaults
    // and order 1 its last image's bound over the pond falls under 1e-7 m
    // between 4 and 6 s (MODEL.md section 2).
    auto live_at = [&](double t) {
        s.time = t;
        return collect_wave_sources(s).live_impulses == 1;
    };
    CHECK(live_at(3.0));
    CHECK(!live_at(6.0));
    double lo = 3, hi = 6; // the death time, to 1e-6 s
    while (hi - lo > 1e-6) (live_at(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
    // At the death time the first form of the bound, over the pond, crosses
    // 1e-7 m for the last of the five sources.
    const waves_desc& w = s.waves;
    auto last_bound = [&](double t) {
        double gain = w.amplitude * std::exp(-w.beta * t), f = w.speed * t, top = 0;
        for (auto [x, y] : {std::pair{0.5, 0.5}, {-0.5, 0.5}, {1.5, 0.5}, {0.5, -0.5}, {0.5, 1.5}}) {
            double far = std::hypot(std::max(x, 1 - x), std::max(y, 1 - y));
            top = std::max(top, gain * std::exp(-w.alpha * std::max(0.0, f - far)));
        }
        return top;
    };
    CHECK(last_bound(lo) >= 1e-7);
    CHECK(last_bound(hi) < 1e-7);
    CHECK(impulse_dead(s, s.impulses[0], hi));
    CHECK(!impulse_dead(s, s.impulses[0], lo));
    CHECK(!impulse_dead(s, s.impulses[0], -1.0)); // not started: not dead
    s.time = hi;
    wave_sources src = collect_wave_sources(s);
    CHECK(src.live_impulses == 0);
    CHECK(src.dead_impulses == 1);
    CHECK(src.sources.empty());
}

namespace {
// Fresh and old pebbles together: the scene of a pond a few seconds after a drag.
scene busy_pond(int order, int grid) {
    scene s;
    s.grid = grid;
    s.time = 8.0;
    s.waves.reflection_order = order;
    for (int k = 0; k < 40; ++k) {
        double u = (k * 0.6180339887) - std::floor(k * 0.6180339887);
        double v = (k * 0.7548776662) - std::floor(k * 0.7548776662);
        s.impulses.push_back({0.05 + 0.9 * u, 0.05 + 0.9 * v, 8.0 - 0.2 * k, k % 3 ? 1.0 : -1.5});
    }
    return s;
}
} // namespace

TEST_CASE("the per-source rule: old and fresh pebbles agree with the full sum within 1e-7 m per left-out source") {
    for (int order : {1, 2}) {
        scene s = busy_pond(order, 64);
        wave_sources src = collect_wave_sources(s);
        INFO("order " << order << ": " << src.live_impulses << " live, " << src.dead_impulses << " dead, "
                      << src.sources.size() << " sources, " << src.left_out << " left out over the pond");
        CHECK(src.dead_impulses > 0);
        CHECK(src.live_impulses > 0);
        CHECK(src.left_out > 0);
        heightfield_work work;
        field h = compute_heightfield(s, src, heightfield_precision::float64, &work);
        CHECK(work.evaluated < work.source_cells); // cells behind old fronts were left out
        int every = 0; // every source of every impulse that has started: the most that can be left out
        for (auto& im : s.impulses)
            if (im.t <= s.time) every += 2 * order * order + 2 * order + 1;
        double delta = s.width / s.grid, worst = 0;
        for (int j = 0; j < s.grid; j += 3)
            for (int i = 0; i < s.grid; i += 3) {
                double x = (i + 0.5) * delta, y = (j + 0.5) * delta, full = 0;
                for (auto& im : s.impulses)
                    if (im.t <= s.time) full += formula(s, im, x, y);
                worst = std::max(worst, std::fabs(h.at(i, j) - full));
            }
        INFO("worst |h - full sum| " << worst << " m over " << every << " sources");
        CHECK(worst <= 1e-7 * every);
        CHECK(worst < 1e-6); // in practice far under the per-source allowance
    }
}

TEST_CASE("float32 lanes and the double path sum the same terms: within 1e-7 m") {
    for (int order : {1, 2})
        for (int grid : {61, 256}) { // 61: runs that end mid-vector
            scene s = busy_pond(order, grid);
            wave_sources src = collect_wave_sources(s);
            heightfield_work w32, w64;
            field a = compute_heightfield(s, src, heightfield_precision::float32, &w32);
            field b = compute_heightfield(s, src, heightfield_precision::float64, &w64);
            CHECK(w32.evaluated == w64.evaluated);
            double worst = 0;
            for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::fabs(double(a.v[k]) - b.v[k]));
            INFO("order " << order << ", grid " << grid << ", " << heightfield_simd() << ": worst " << worst << " m");
            CHECK(worst < 1e-7);
        }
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

TEST_CASE("float32 hands a source to the double sum where its rounding could pass 1e-7 m") {
    // Strength 100 and K = 1000: float32's rounding of K d alone would be
    // ~1e-6 m here; those sources are summed in double, the others in lanes.
    scene s;
    s.grid = 128;
    s.time = 0.8;
    s.waves.wavenumber = 1000;
    s.impulses = {{0.3, 0.4, 0.1, 100.0}, {0.7, 0.6, 0.7, 1.0}}; // the second stays in lanes
    wave_sources src = collect_wave_sources(s);
    field a = compute_heightfield(s, src, heightfield_precision::float32);
    field b = compute_heightfield(s, src, heightfield_precision::float64);
    double worst = 0, top = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
        worst = std::max(worst, std::fabs(double(a.v[k]) - b.v[k]));
        top = std::max(top, std::fabs(double(b.v[k])));
    }
    INFO("worst " << worst << " m where |h| reaches " << top << " m");
    CHECK(top > 0.01);
    CHECK(worst <= 1e-7 + top * 1.2e-7); // the float32 field itself holds |h| to ~6e-8 of it
}
