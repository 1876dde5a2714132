// plan_test.cpp: MODEL.md section 6: what is off or has no effect is not in
// the plan and costs nothing; a flat pond is computed once.
#include "test_util.h"

#include "core/plan.h"

#include <catch2/catch.hpp>

using namespace pond;
using namespace pond::test;

namespace {
render_plan plan_of(const scene& s) { return make_plan(s, collect_wave_sources(s), false); }
} // namespace

TEST_CASE("effects that are off, or on without effect, leave the plan") {
    scene s;
    CHECK(plan_of(s).has("heightfield"));
    CHECK(plan_of(s).has("splat.blur"));
    CHECK_FALSE(plan_of(s).absorption); // extinction 0: no absorption term although the switch is on
    CHECK_FALSE(plan_of(s).has("pattern"));
    s.extinction = 0.5;
    CHECK(plan_of(s).absorption);
    s.effects.absorption = false;
    CHECK_FALSE(plan_of(s).absorption);
    s.effects.scattering = false;
    CHECK_FALSE(plan_of(s).has("splat.blur"));
    s.light.pattern = "spot";
    CHECK(plan_of(s).has("pattern"));
    s.effects.light_pattern = false;
    CHECK_FALSE(plan_of(s).has("pattern"));
    s.water_ior = s.air_ior;
    CHECK_FALSE(plan_of(s).fresnel); // eta = 1: Fresnel has nothing to do
    s.effects.reflections = false;
    CHECK(plan_of(s).reflection_order == 0);
    CHECK(plan_of(s).sources == plan_of(s).live_impulses);
}

TEST_CASE("a pond with no live impulse is flat: no heightfield pass, computed once, then reused") {
    scene s = flat_scene(method::exact, 48);
    CHECK(plan_of(s).flat);
    CHECK_FALSE(plan_of(s).has("heightfield"));
    auto b = make_cpu_backend();
    render_request rq;
    rq.s = s;
    frame first = b->render(rq);
    CHECK_FALSE(first.reused);
    CHECK_FALSE(first.times.empty());
    rq.s.time = 5; // the clock moves, nothing else
    frame second = b->render(rq);
    CHECK(second.reused);
    CHECK(second.times.empty());
    CHECK(second.e.v == first.e.v);
    rq.s.light.elevation = 60; // something that matters changes
    frame third = b->render(rq);
    CHECK_FALSE(third.reused);
    // Impulses long dead count as none.
    rq.s.impulses = {{0.5, 0.5, 0.0, 1.0}};
    rq.s.time = 100;
    CHECK(plan_of(rq.s).flat);
}

TEST_CASE("every pass of the plan is timed under its name") {
    for (method m : all_methods) {
        scene s = scene_of(m, 32);
        s.extinction = 1;
        frame f = render_cpu(s);
        INFO(to_string(m));
        REQUIRE(f.times.size() == f.plan.passes.size());
        for (std::size_t k = 0; k < f.times.size(); ++k) {
            CHECK(f.times[k].name == f.plan.passes[k].name);
            CHECK(f.times[k].ms >= 0);
        }
    }
}

TEST_CASE("the lobe never gets narrower than the floor grid resolves") {
    scene s;
    s.scattering = 1e9;
    render_plan p = plan_of(s);
    CHECK(p.lobe.clamped);
    CHECK(p.lobe.a_eff == Approx(p.lobe.a_res));
    s.scattering = 10;
    CHECK_FALSE(plan_of(s).lobe.clamped);
}

TEST_CASE("accuracy as a request picks the method, and the plan says which") {
    scene fast = parse_scene({{"accuracy", "fast"}});
    CHECK(fast.meth == method::splat);
    CHECK(make_plan(fast, collect_wave_sources(fast), false).to_json()["method"] == "splat");
    CHECK(make_plan(fast, collect_wave_sources(fast), false).to_json()["accuracy"] == "fast");
    CHECK(parse_scene({{"accuracy", "exact"}}).meth == method::exact);
    // balanced: exact where it is cheap, splat where it is not.
    CHECK(parse_scene({{"accuracy", "balanced"}, {"grid", 64}}).meth == method::exact);
    CHECK(parse_scene({{"accuracy", "balanced"}, {"grid", 1024}}).meth == method::splat);
    // A later explicit method wins; both at once is an error.
    scene s = apply_scene_patch(fast, {{"method", "paper"}});
    CHECK(s.meth == method::paper);
    CHECK(s.accuracy == accuracy_level::none);
    CHECK_THROWS_WITH(parse_scene({{"accuracy", "fast"}, {"method", "exact"}}),
                      "accuracy: give either method or accuracy, not both");
    CHECK_THROWS_WITH(parse_scene({{"accuracy", "perfect"}}),
                      "accuracy: must be one of fast, balanced, exact, got \"perfect\"");
    // The request survives a round trip.
    CHECK(parse_scene(to_json(fast)).accuracy == accuracy_level::fast);
}
