// gl_backend_test.cpp: the GL backend as a backend: its context and fault
// switch, the plan it runs and times, the flat-pond cache, the GPU tone map,
// and MODEL.md 8.6's hard cases (finite and non-negative on GL).
#include "gl_util_test.h"

#include <catch2/catch.hpp>
#include <cstdlib>

using namespace pond;
using namespace pond::test;

TEST_CASE("the GL backend names its renderer and lists EGL devices") {
    backend& b = shared_gl();
    CHECK(b.name() == "gl");
    CHECK(b.renderer().find("OpenGL") != std::string::npos);
    for (const std::string& d : list_egl_devices()) INFO(d);
}

TEST_CASE("POND_GL_FAIL=1 makes make_gl_backend throw with its reason") {
    ::setenv("POND_GL_FAIL", "1", 1);
    try {
        make_gl_backend();
        ::unsetenv("POND_GL_FAIL");
        FAIL("make_gl_backend did not throw");
    } catch (const std::runtime_error& e) {
        ::unsetenv("POND_GL_FAIL");
        CHECK(std::string(e.what()).find("POND_GL_FAIL") != std::string::npos);
    }
}

TEST_CASE("POND_EGL_DEVICE naming no device is refused") {
    ::setenv("POND_EGL_DEVICE", "99", 1);
    CHECK_THROWS_WITH(make_gl_backend(), Catch::Contains("POND_EGL_DEVICE"));
    ::unsetenv("POND_EGL_DEVICE");
}

TEST_CASE("reference runs on the CPU backend only") {
    scene s;
    s.grid = 16;
    s.meth = method::reference;
    CHECK_THROWS_WITH(render_with(shared_gl(), s),
                      "method reference runs on the CPU backend only");
}

TEST_CASE("the GL backend runs and times exactly the plan's passes") {
    for (method m : {method::splat, method::exact, method::paper, method::paper8}) {
        scene s;
        s.grid = 64;
        s.meth = m;
        frame f = render_with(shared_gl(), s);
        std::vector<std::string> timed;
        for (const pass_time& t : f.times) timed.push_back(t.name);
        std::vector<std::string> planned;
        for (const pass_desc& p : f.plan.passes) planned.push_back(p.name);
        planned.push_back("readback");
        CHECK(timed == planned);
        for (const pass_time& t : f.times) CHECK(t.ms >= 0);
    }
}

TEST_CASE("a flat pond is computed once and reused until the scene changes") {
    scene s = flat_scene(method::splat, 64);
    frame first = render_with(shared_gl(), s);
    CHECK_FALSE(first.reused);
    s.time = 5.0; // the clock does not change a flat pond
    frame second = render_with(shared_gl(), s);
    CHECK(second.reused);
    CHECK(second.times.empty());
    CHECK(second.e.v == first.e.v);
    s.depth = 0.5; // the depth does
    CHECK_FALSE(render_with(shared_gl(), s).reused);
    // Flat, no absorption: E = E_flat in the interior (MODEL.md 8.1).
    CHECK(first.e.at(32, 32) == Approx(first.e_flat).epsilon(1e-5));
}

TEST_CASE("render_rgb8 tone maps on the GPU like tonemap_caustics") {
    for (bool stretch : {false, true}) {
        scene s;
        s.grid = 128;
        display_desc d;
        d.exposure = 1.3;
        d.stretch = stretch;
        render_request rq;
        rq.s = s;
        frame f = shared_gl().render(rq);
        std::vector<std::uint8_t> want = tonemap_caustics(f.e, f.e_flat, d), got;
        frame g = shared_gl().render_rgb8(rq, d, got);
        REQUIRE(got.size() == want.size());
        int worst = 0;
        std::size_t differ = 0;
        for (std::size_t k = 0; k < got.size(); ++k) {
            int diff = std::abs(int(got[k]) - int(want[k]));
            worst = std::max(worst, diff);
            differ += diff != 0;
        }
        INFO("stretch " << stretch << ": " << differ << " of " << got.size()
                        << " bytes differ, by at most " << worst);
        CHECK(worst <= 1);
        CHECK(differ * 1000 <= got.size()); // at most 0.1 % off by one (pow rounding)
        CHECK(g.times.back().name == "readback");
    }
}

namespace {
struct hard_case {
    const char* name;
    nlohmann::json patch;
};
const hard_case hard_cases[] = {
    {"grazing light", {{"light", {{"elevation", 0.5}}}}},
    {"slopes far above 1", {{"waves", {{"amplitude", 0.5}}}}},
    {"a = 1e-6", {{"water", {{"scattering", 1e-6}}}}},
    {"a = 1e9", {{"water", {{"scattering", 1e9}}}}},
    {"epsilon = 1e3", {{"water", {{"extinction", 1e3}}}}},
    {"D = 1e-4 (waves reach the floor)", {{"depth", 1e-4}}},
    {"D = 100", {{"depth", 100.0}}},
    {"N = 1", {{"grid", 1}}},
    {"t = 1e7 with a fresh impulse", {{"time", 1e7}, {"impulses", {{{"x", 0.4}, {"y", 0.6}, {"t", 1e7 - 0.5}}}}}},
    {"impulses on a wall and a corner",
     {{"impulses", {{{"x", 0.0}, {"y", 0.5}, {"t", 0.0}}, {{"x", 1.0}, {"y", 1.0}, {"t", 0.2}}}}}},
    {"negative strengths", {{"impulses", {{{"x", 0.5}, {"y", 0.5}, {"t", 0.0}, {"strength", -3.0}}}}}},
    {"n1 > n2 (total internal reflection)", {{"air", {{"ior", 1.6}}}, {"water", {{"ior", 1.0}}}}},
};
} // namespace

TEST_CASE("every hard case of MODEL.md 8.6 is finite and non-negative on GL") {
    for (const hard_case& c : hard_cases)
        for (method m : {method::splat, method::exact, method::paper, method::paper8}) {
            nlohmann::json j = c.patch;
            if (!j.contains("grid")) j["grid"] = 48;
            scene s = apply_scene_patch(scene{}, j);
            s.meth = m;
            INFO(c.name << ", " << to_string(m));
            frame f = render_with(shared_gl(), s);
            CHECK(all_finite_nonnegative(f.e));
        }
}

TEST_CASE("ten thousand impulses and the largest grid stay finite on GL") {
    scene s;
    s.grid = 32;
    s.impulses.clear();
    for (int k = 0; k < 10000; ++k)
        s.impulses.push_back({0.05 + 0.9 * (k % 100) / 99.0, 0.05 + 0.9 * (k / 100) / 99.0,
                              1.2 - 0.0001 * k, k % 2 ? 1.0 : -1.0});
    CHECK(all_finite_nonnegative(render_with(shared_gl(), s).e));
    scene big;
    big.grid = scene_limits::max_grid;
    big.meth = method::splat;
    CHECK(all_finite_nonnegative(render_with(shared_gl(), big).e));
}

// POND_GL_HALF=1 (the float16 experiment, docs/gl.md): the surface and
// paper's terms in RGBA16F. The switch takes effect (the frame says so, and
// splat's E moves off the float32 result, by the order of half's ulp), and
// a value other than 0 or 1 is refused by name.
TEST_CASE("POND_GL_HALF=1 renders with RGBA16F targets and other values are refused") {
    ::setenv("POND_GL_HALF", "yes", 1);
    CHECK_THROWS_WITH(make_gl_backend(), Catch::Contains("POND_GL_HALF"));
    std::unique_ptr<backend> half = gl_backend_with("POND_GL_HALF", "1");
    scene s;
    s.grid = 128;
    s.meth = method::splat;
    frame h = render_with(*half, s);
    frame f = render_with(shared_gl(), s);
    CHECK(h.stats.value("gl_targets", "") == "rgba16f");
    CHECK(!f.stats.contains("gl_targets"));
    CHECK(all_finite_nonnegative(h.e));
    const double rms = relative_rms(h.e, f.e);
    INFO("splat 128^2, RGBA16F against RGBA32F targets: relative RMS " << rms);
    CHECK(rms > 1e-6);
    CHECK(rms < 1e-2);
}

TEST_CASE("the heightfield summed by the shader and on the host agree, term for term") {
    // On llvmpipe the backend sums h on the host by default; POND_GL_HEIGHTFIELD picks.
    scene s;
    s.grid = 128;
    s.time = 8.0;
    s.waves.reflection_order = 2;
    for (int k = 0; k < 40; ++k) // old and fresh pebbles: sources left out, cells behind fronts left out
        s.impulses.push_back({0.05 + 0.9 * std::fmod(k * 0.618034, 1.0), 0.05 + 0.9 * std::fmod(k * 0.754878, 1.0),
                              8.0 - 0.2 * k, k % 3 ? 1.0 : -1.5});
    auto with = [&](const char* where) {
        std::unique_ptr<backend> b = gl_backend_with("POND_GL_HEIGHTFIELD", where);
        render_request rq;
        rq.s = s;
        return b->render(rq);
    };
    frame shader = with("shader"), host = with("host");
    CHECK(shader.stats["heightfield"]["simd"] == "shader");
    CHECK(host.stats["heightfield"]["simd"].get<std::string>().starts_with("host "));
    CHECK(shader.stats["heightfield"]["evaluated"].get<double>() < shader.stats["heightfield"]["source_cells"].get<double>());
    REQUIRE(shader.h.n == host.h.n);
    double worst = 0;
    for (std::size_t k = 0; k < host.h.size(); ++k)
        worst = std::max(worst, std::fabs(double(shader.h.v[k]) - host.h.v[k]));
    INFO("worst |h_shader - h_host| " << worst << " m");
    CHECK(worst < 1e-7);
    ::setenv("POND_GL_HEIGHTFIELD", "gpu", 1);
    CHECK_THROWS_WITH(make_gl_backend(), Catch::Contains("POND_GL_HEIGHTFIELD"));
    ::unsetenv("POND_GL_HEIGHTFIELD");
}
