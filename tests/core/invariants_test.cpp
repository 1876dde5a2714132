// invariants_test.cpp: MODEL.md section 8, invariants 1 to 5 and 7, for
// every method on the CPU.
#include "test_util.h"

#include "core/lobe.h"
#include "core/methods.h"
#include "core/optics.h"
#include "core/pattern.h"

#include <catch2/catch.hpp>

using namespace pond;
using namespace pond::test;

namespace {

// Floor points farther than the lobe footprint (plus the landing offset)
// from every wall: both Q and the cells that light it lie inside.
struct interior {
    int i0, i1, j0, j1;
};
interior interior_of(const scene& s) {
    flat_surface fl = flat(s);
    lobe_params lobe = lobe_for(s);
    double delta = s.width / s.grid;
    double column = std::max(s.depth, 0.5 * delta);
    double reach = lobe_footprint_radius(s, fl, lobe, 1e-6, column);
    int m = static_cast<int>(std::ceil(reach / delta)) + 2 + s.kernel;
    double ox = column * fl.r.lt[0] / -fl.r.lt[2], oy = column * fl.r.lt[1] / -fl.r.lt[2];
    int oi = static_cast<int>(std::lround(ox / delta)), oj = static_cast<int>(std::lround(oy / delta));
    return {m + std::max(0, oi), s.grid - m + std::min(0, oi), m + std::max(0, oj), s.grid - m + std::min(0, oj)};
}

double max_rel_dev(const field& e, const interior& in, double want) {
    double worst = 0;
    for (int j = in.j0; j < in.j1; ++j)
        for (int i = in.i0; i < in.i1; ++i) worst = std::max(worst, std::fabs(e.at(i, j) / want - 1));
    return worst;
}

// paper8 rounds every pixel to an 8-bit code: its energy holds to one output
// step per pixel (e_bound / 255, e_bound = 2 E0); the float methods have none.
double rounding_slack(const scene& s) {
    return s.meth == method::paper8 ? double(s.grid) * s.grid * 2 * s.light.irradiance / 255 : 0.0;
}

double tolerance(method m) {
    switch (m) {
    case method::reference:
    case method::exact: return 1e-4;
    case method::splat:
    case method::paper: return 1e-5; // exact by construction, up to float rounding
    case method::paper8: return 3.0 / 255; // a few 8-bit steps
    }
    return 0;
}

} // namespace

TEST_CASE("1. a flat surface gives E0 Ls sin(e) T(90 - e) away from the walls") {
    for (method m : all_methods)
        for (double elevation : {90.0, 60.0, 35.0}) {
            scene s = flat_scene(m, 128);
            s.depth = 0.1;
            s.light.elevation = elevation;
            s.light.azimuth = 30;
            s.light.irradiance = 2.5;
            frame f = render_cpu(s);
            double e = radians(elevation);
            double want = 2.5 * std::sin(e) * fresnel_transmission(std::sin(e), 1.0, 1.333);
            CHECK(f.e_flat == Approx(want).epsilon(1e-12));
            interior in = interior_of(s);
            REQUIRE(in.i1 - in.i0 >= 4);
            REQUIRE(in.j1 - in.j0 >= 4);
            INFO(to_string(m) << " at elevation " << elevation);
            CHECK(max_rel_dev(f.e, in, want) <= tolerance(m));
        }
}

TEST_CASE("1. a uniform light pattern scales the flat floor by Ls") {
    for (method m : {method::exact, method::splat, method::paper}) {
        scene s = flat_scene(m, 48);
        field ls(48, 0.25f);
        auto b = make_cpu_backend();
        render_request rq;
        rq.s = s;
        rq.pattern = &ls;
        frame f = b->render(rq);
        INFO(to_string(m));
        CHECK(max_rel_dev(f.e, interior_of(s), 0.25 * f.e_flat) <= tolerance(m));
    }
}

TEST_CASE("2. absorption darkens a flat floor by exp(-eps D / |e_z|)") {
    for (double elevation : {90.0, 40.0}) {
        scene s = flat_scene(method::splat, 64);
        s.depth = 0.1;
        s.light.elevation = elevation;
        s.extinction = 2.0;
        frame f = render_cpu(s);
        flat_surface fl = flat(s);
        double want = fl.e_flat * std::exp(-2.0 * 0.1 / std::fabs(fl.r.lt[2]));
        interior in = interior_of(s);
        CHECK(max_rel_dev(f.e, in, want) <= 1e-5);
        // exact's lobe paths are longer on average: slightly darker, never brighter.
        s.meth = method::exact;
        frame fe = render_cpu(s);
        for (int j = in.j0; j < in.j1; ++j)
            for (int i = in.i0; i < in.i1; ++i) {
                REQUIRE(fe.e.at(i, j) < want);
                REQUIRE(fe.e.at(i, j) > 0.97 * want);
            }
    }
}

TEST_CASE("3. energy: the floor never receives more than enters; all of it when no light reaches a wall") {
    // A disc of light in the middle, ripples from an impulse at its centre.
    const int n = 64;
    field disc(n, 0.0f);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
            if (std::hypot(i + 0.5 - n / 2.0, j + 0.5 - n / 2.0) < n * 0.25) disc.at(i, j) = 1.0f;
    for (method m : all_methods) {
        scene s = flat_scene(m, n);
        s.depth = 0.1;
        s.time = 0.6;
        s.impulses = {{0.5, 0.5, 0.0, 1.0}};
        auto b = make_cpu_backend();
        render_request rq;
        rq.s = s;
        rq.pattern = &disc;
        frame f = b->render(rq);
        surface_terms st = compute_surface(s, f.h, disc);
        double in_flux = sum(st.flux), out_flux = sum(f.e);
        INFO(to_string(m) << ": in " << in_flux << " out " << out_flux);
        CHECK(out_flux <= in_flux * (1 + 1e-5) + rounding_slack(s));
        if (m == method::reference || m == method::exact || m == method::splat)
            CHECK(out_flux == Approx(in_flux).epsilon(1e-3));
    }
    // With the default ripples reaching the walls, light is lost, never made.
    for (method m : all_methods) {
        scene s = scene_of(m, 48);
        frame f = render_cpu(s);
        surface_terms st = compute_surface(s, f.h, field{});
        INFO(to_string(m));
        CHECK(sum(f.e) <= sum(st.flux) * (1 + 1e-5) + rounding_slack(s));
    }
}

TEST_CASE("4. eta = 1 and Fresnel off: a flat floor gets E0 sin(e)") {
    for (method m : all_methods) {
        scene s = flat_scene(m, 64);
        s.depth = 0.1;
        s.water_ior = 1.0;
        s.effects.fresnel = false;
        s.light.elevation = 50;
        frame f = render_cpu(s);
        INFO(to_string(m));
        CHECK(max_rel_dev(f.e, interior_of(s), std::sin(radians(50))) <= tolerance(m));
    }
}

TEST_CASE("5. a heightfield symmetric in x under overhead light gives a floor symmetric in x") {
    for (method m : all_methods) {
        scene s = scene_of(m, 48);
        s.time = 0.9;
        s.impulses = {{0.3, 0.4, 0.0, 1.0}, {0.7, 0.4, 0.0, 1.0}, {0.5, 0.7, 0.3, -1.0}};
        frame f = render_cpu(s);
        double worst = 0, peak = 0;
        for (int j = 0; j < s.grid; ++j)
            for (int i = 0; i < s.grid; ++i) {
                worst = std::max(worst, static_cast<double>(std::fabs(f.e.at(i, j) - f.e.at(s.grid - 1 - i, j))));
                peak = std::max(peak, static_cast<double>(f.e.at(i, j)));
            }
        INFO(to_string(m) << ": worst asymmetry " << worst << " of peak " << peak);
        // paper8 rounds each side to its own 8-bit code: one output step apart at most.
        CHECK(worst <= (m == method::paper8 ? 1.01 * 2.0 / 255 : 1e-4 * peak));
    }
}

TEST_CASE("7. exact agrees with reference to 1e-3 relative RMS") {
    struct named {
        const char* name;
        scene s;
    };
    std::vector<named> cases;
    scene d;
    d.grid = 128;
    cases.push_back({"default pond at 128", d});
    scene slanted = d;
    slanted.grid = 64;
    slanted.light.elevation = 35;
    slanted.light.azimuth = 20;
    cases.push_back({"slanted light 35 degrees", slanted});
    scene grazing = d;
    grazing.grid = 48;
    grazing.light.elevation = 0.5;
    grazing.depth = 0.1;
    cases.push_back({"grazing light 0.5 degrees", grazing});
    scene steep = d;
    steep.grid = 64;
    steep.waves.amplitude = 0.05; // slopes far above 1
    steep.extinction = 3;
    cases.push_back({"steep slopes with absorption", steep});
    scene broad = d;
    broad.grid = 24;
    broad.scattering = 1e-6;
    cases.push_back({"broad lobe a = 1e-6", broad});
    scene thin = d;
    thin.grid = 64;
    thin.depth = 1e-3;
    cases.push_back({"thin water, waves reach the floor", thin});
    // Still water takes exact's table of offsets (exact.cpp, run_exact_uniform):
    // a light pattern varies the flux and absorption the weights.
    scene still = d;
    still.grid = 96;
    still.impulses.clear();
    still.light.pattern = "leaves";
    still.light.elevation = 50;
    still.light.azimuth = 30;
    still.extinction = 2;
    cases.push_back({"still water, leaves, slanted light, absorption", still});
    for (named& c : cases) {
        c.s.meth = method::reference;
        frame r = render_cpu(c.s);
        c.s.meth = method::exact;
        frame e = render_cpu(c.s);
        double err = relative_rms(e.e, r.e);
        INFO(c.name << ": relative RMS " << err);
        CHECK(err <= 1e-3);
        CHECK(all_finite_nonnegative(e.e));
    }
}
