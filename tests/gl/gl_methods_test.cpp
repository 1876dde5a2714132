// gl_methods_test.cpp: every GL method against its CPU twin (MODEL.md 8.7:
// relative RMS <= 1e-4 for the float methods; paper8 to a few 8-bit codes).
#include "gl_util_test.h"

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdlib>

using namespace pond;
using namespace pond::test;

namespace {

struct variant {
    const char* name;
    nlohmann::json patch;
};

// The default pond and the effects that change what the passes compute.
const variant variants[] = {
    {"default pond", nlohmann::json::object()},
    {"slanted light", {{"light", {{"elevation", 35.0}, {"azimuth", 30.0}}}}},
    {"absorption", {{"water", {{"extinction", 2.0}}}}},
    {"no fresnel, no scattering",
     {{"effects", {{"fresnel", false}, {"scattering", false}}}}},
    {"broad lobe, light pattern",
     {{"water", {{"scattering", 40.0}}}, {"light", {{"pattern", "spot"}}}}},
    {"order 3 reflections, late time",
     {{"waves", {{"reflection_order", 3}}}, {"time", 2.5}}},
};

// POND_GL_REPORT=1 prints every figure (docs/gl.md).
void compare(method m, int grid, double tolerance) {
    auto cpu = make_cpu_backend();
    for (const variant& v : variants) {
        scene s = apply_scene_patch(scene{}, v.patch);
        s.grid = grid;
        s.meth = m;
        frame g = render_with(shared_gl(), s);
        frame c = render_with(*cpu, s);
        double rms = relative_rms(g.e, c.e);
        INFO(to_string(m) << " at " << grid << "^2, " << v.name << ": relative RMS " << rms);
        if (std::getenv("POND_GL_REPORT"))
            WARN(to_string(m) << " at " << grid << "^2, " << v.name << ": relative RMS " << rms);
        CHECK(g.e.n == grid);
        CHECK(all_finite_nonnegative(g.e));
        CHECK(rms <= tolerance);
        CHECK(relative_rms(g.h, c.h) <= 1e-5);
    }
}

} // namespace

TEST_CASE("GL splat matches the CPU splat to 1e-4 relative RMS") {
    compare(method::splat, 128, 1e-4);
    compare(method::splat, 256, 1e-4);
}

TEST_CASE("GL exact matches the CPU exact to 1e-4 relative RMS") { compare(method::exact, 96, 1e-4); }

TEST_CASE("GL paper matches the CPU paper to 1e-4 relative RMS") {
    compare(method::paper, 128, 1e-4);
    compare(method::paper, 256, 1e-4);
}

// The blur and the convolution each have a compiled-in path (several outputs
// per invocation from one shared window: splat's blur radius <= 64, paper's
// K <= 15) and a loop for the rest, and exact's gather takes 8 floor points
// per invocation; every path against the CPU, at the sizes
// where each is taken (1024^2 default pond: blur radius 28; 512^2 broad lobe:
// radius 69, the loop; K = 3, 15 (compiled) and 17 (the loop)), edges where
// a window runs past the grid included.
TEST_CASE("GL blur, convolution and gather match the CPU on every path") {
    auto cpu = make_cpu_backend();
    struct one_case {
        method m;
        int grid;
        nlohmann::json patch;
        const char* name;
    };
    const one_case cases[] = {
        {method::splat, 1024, nlohmann::json::object(), "splat 1024^2, blur radius 28"},
        {method::splat, 512, {{"water", {{"scattering", 40.0}}}}, "splat 512^2, broad lobe, blur radius 69"},
        {method::splat, 100, {{"water", {{"scattering", 40.0}}}}, "splat 100^2 (not a multiple of 16)"},
        {method::paper, 128, {{"kernel", 3}}, "paper 128^2, K = 3"},
        {method::paper, 100, {{"kernel", 15}, {"light", {{"elevation", 50.0}}}}, "paper 100^2, K = 15, slanted"},
        {method::paper, 128, {{"kernel", 17}}, "paper 128^2, K = 17 (the loop)"},
        {method::paper8, 100, {{"kernel", 9}}, "paper8 100^2, K = 9"},
        {method::exact, 100, {{"light", {{"elevation", 60.0}}}}, "exact 100^2 (not a multiple of 8), slanted"},
        {method::exact, 100, {{"depth", 0.004}}, "exact 100^2, thin water (footprints normalised)"},
    };
    for (const one_case& c : cases) {
        scene s = apply_scene_patch(scene{}, c.patch);
        s.grid = c.grid;
        s.meth = c.m;
        frame g = render_with(shared_gl(), s);
        frame r = render_with(*cpu, s);
        double rms = relative_rms(g.e, r.e);
        INFO(c.name << ": relative RMS " << rms);
        if (std::getenv("POND_GL_REPORT")) WARN(c.name << ": relative RMS " << rms);
        CHECK(all_finite_nonnegative(g.e));
        CHECK(rms <= (c.m == method::paper8 ? 1e-3 : 1e-4));
    }
}

// Exact with a window of hundreds of cells (low, slanted light: the window
// about the flat landing offset must hold every cell's landing displacement,
// which grows with N at a wavefront). The old GL pass gathered the square
// window per floor point, min(2R + 1, N) x (2R + 1) pairs in one invocation,
// and llvmpipe ends an invocation's loops after 65535 iterations in all: the
// rows of cells past the cut added nothing (before the fix, this case: most
// rows black; the slanted pond at 512^2: 0.915 relative RMS). The case
// checks that its window is past that count, so it keeps covering the path.
TEST_CASE("GL exact matches the CPU with a window of hundreds of cells") {
    scene s = apply_scene_patch(scene{}, {{"light", {{"elevation", 20.0}, {"azimuth", 20.0}}}});
    s.grid = 320;
    s.meth = method::exact;
    auto cpu = make_cpu_backend();
    auto t0 = std::chrono::steady_clock::now();
    frame g = render_with(shared_gl(), s);
    double gl_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    frame r = render_with(*cpu, s);
    const long long radius = g.stats["exact_window"]["radius_cells"].get<int>();
    const long long side = 2 * radius + 1;
    const long long old_loop = std::min<long long>(side, s.grid) * side; // the old gather's, per invocation
    double rms = relative_rms(g.e, r.e);
    INFO("slanted 20 degrees, 320^2: window radius " << radius << ", relative RMS " << rms << ", GL " << gl_ms << " ms");
    if (std::getenv("POND_GL_REPORT"))
        WARN("slanted 20 degrees, 320^2: window radius " << radius << ", relative RMS " << rms << ", GL "
                                                        << gl_ms << " ms");
    CHECK(old_loop > 2 * 65535);
    CHECK(g.stats["exact_window"]["gl_pass"] == "deposit"); // not the gather, kept for small windows
    CHECK(all_finite_nonnegative(g.e));
    CHECK(rms <= 1e-4);
}

// paper8 mirrors render/core/paper8.cpp operation for operation (signed
// codes with zero on 127, the same tables, the same float roundings), so the
// 8-bit steps agree (llvmpipe: bit for bit in most variants, <= 7e-5 in the
// others); a tie that falls the other way moves one code. Bounded at 1e-3
// relative RMS in every variant, slanted light included.
TEST_CASE("GL paper8 matches the CPU paper8 to a few 8-bit codes") {
    compare(method::paper8, 128, 1e-3);
    compare(method::paper8, 256, 1e-3);
}

TEST_CASE("GL methods take a given heightfield like the CPU") {
    scene s;
    s.grid = 64;
    field h(64);
    for (int j = 0; j < 64; ++j)
        for (int i = 0; i < 64; ++i)
            h.at(i, j) = 0.003f * std::sin(0.3f * i) * std::cos(0.2f * j);
    auto cpu = make_cpu_backend();
    for (method m : {method::splat, method::exact, method::paper, method::paper8}) {
        s.meth = m;
        frame g = render_with(shared_gl(), s, &h);
        frame c = render_with(*cpu, s, &h);
        double rms = relative_rms(g.e, c.e);
        INFO(to_string(m) << ": relative RMS " << rms);
        if (std::getenv("POND_GL_REPORT"))
            WARN("given heightfield, " << to_string(m) << ": relative RMS " << rms);
        if (m == method::paper8) {
            CHECK(rms <= 1e-3); // as above
        } else {
            CHECK(rms <= 1e-4);
        }
    }
}
