// scene_test.cpp: defaults, round trips, patches, and the validator's
// message for each kind of bad input.
#include "core/scene.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using nlohmann::json;
using namespace pond;

TEST_CASE("an empty scene has every default of MODEL.md and the issue") {
    scene s = parse_scene(json::object());
    CHECK(s.grid == 256);
    CHECK(s.width == 1.0);
    CHECK(s.depth == 0.3);
    CHECK(s.meth == method::splat);
    CHECK(s.kernel == 7);
    CHECK(s.scattering == 1000.0);
    CHECK(s.extinction == 0.0);
    CHECK(s.air_ior == 1.0);
    CHECK(s.water_ior == 1.333);
    CHECK(s.light.irradiance == 1.0);
    CHECK(s.waves.amplitude == 0.004);
    CHECK(s.waves.alpha == 8);
    CHECK(s.waves.beta == 1);
    CHECK(s.waves.wavenumber == 60);
    CHECK(s.waves.omega == 30);
    CHECK(s.waves.speed == 0.6);
    CHECK(s.waves.reflection_order == 1);
    CHECK(s.effects.fresnel);
    CHECK(s.impulses.size() == default_impulses().size());
}

TEST_CASE("a scene survives a round trip through JSON") {
    json j = {{"grid", 64},
              {"method", "exact"},
              {"light", {{"elevation", 35}, {"azimuth", 20}, {"pattern", "leaves"}}},
              {"water", {{"scattering", 300}, {"extinction", 0.5}}},
              {"effects", {{"fresnel", false}}},
              {"impulses", json::array({{{"x", 0.2}, {"y", 0.3}, {"t", 0.1}, {"strength", -2}}})}};
    scene s = parse_scene(j);
    scene r = parse_scene(to_json(s));
    CHECK(to_json(r) == to_json(s));
    CHECK(r.light.pattern == "leaves");
    CHECK(r.impulses.at(0).strength == -2);
}

TEST_CASE("a patch changes only what it names") {
    scene base = parse_scene({{"grid", 64}, {"depth", 0.5}});
    scene s = apply_scene_patch(base, {{"light", {{"elevation", 40}}}});
    CHECK(s.light.elevation == 40);
    CHECK(s.light.azimuth == base.light.azimuth);
    CHECK(s.depth == 0.5);
    CHECK(s.grid == 64);
}

TEST_CASE("set_scene_value: --set assignments build nested JSON") {
    json j = json::object();
    set_scene_value(j, "water.scattering=300");
    set_scene_value(j, "effects.fresnel=false");
    set_scene_value(j, "method=exact");
    CHECK(j["water"]["scattering"] == 300);
    CHECK(j["effects"]["fresnel"] == false);
    CHECK(j["method"] == "exact");
    CHECK_THROWS_AS(set_scene_value(j, "novalue"), scene_error);
}

namespace {
struct bad_case {
    const char* json_text;
    const char* path;
    const char* message;
};
} // namespace

TEST_CASE("each bad scene gets a message naming the field and the reason") {
    const bad_case cases[] = {
        {R"({"water": {"scattering": -3}})", "water.scattering", "water.scattering: must be > 0, got -3"},
        {R"({"grid": 100000})", "grid", "grid: must be an integer in [1, 4096], got 100000"},
        {R"({"grid": -5})", "grid", "grid: must be an integer in [1, 4096], got -5"},
        {R"({"grid": 12.5})", "grid", "grid: must be an integer, got 12.5"},
        {R"({"grid": "256"})", "grid", "grid: must be an integer, got string"},
        {R"({"depth": 1e308})", "depth", "depth: must be in [0.0001, 100], got 1e+308"},
        {R"({"depth": 0})", "depth", "depth: must be in [0.0001, 100], got 0"},
        {R"({"light": {"elevation": 0}})", "light.elevation", "light.elevation: must be in (0, 90], got 0"},
        {R"({"light": {"elevation": 91}})", "light.elevation", "light.elevation: must be in (0, 90], got 91"},
        {R"({"light": {"pattern": "/etc/passwd.npy"}})", "light.pattern",
         "light.pattern: files are not accepted here; use one of none, spot, leaves"},
        {R"({"light": {"pattern": "stripes"}})", "light.pattern",
         "light.pattern: must be one of none, spot, leaves (or a .npy file on the command line), got \"stripes\""},
        {R"({"method": "magic"})", "method",
         "method: must be one of reference, exact, splat, paper, paper8, got \"magic\""},
        {R"({"kernel": 8})", "kernel", "kernel: must be odd, got 8"},
        {R"({"colour": 1})", "colour", "colour: unknown key"},
        {R"({"water": {"salinity": 3}})", "water.salinity", "water.salinity: unknown key"},
        {R"({"effects": {"fresnel": 1}})", "effects.fresnel", "effects.fresnel: must be a boolean, got number"},
        {R"({"waves": {"reflection_order": 17}})", "waves.reflection_order",
         "waves.reflection_order: must be an integer in [0, 16], got 17"},
        {R"({"impulses": [{"x": 0.5}]})", "impulses[0].y", "impulses[0].y: is required"},
        {R"({"impulses": [{"x": 1.5, "y": 0.5}]})", "impulses[0].x",
         "impulses[0].x: must be inside the pond, in [0, 1], got 1.5"},
        {R"({"impulses": {"x": 1}})", "impulses", "impulses: must be an array, got object"},
        {R"({"air": {"ior": 0.5}})", "air.ior", "air.ior: must be in [1, 4], got 0.5"},
        {R"({"water": {"extinction": -1}})", "water.extinction", "water.extinction: must be in [0, 10000], got -1"},
        {R"({"time": -1})", "time", "time: must be in [0, 1000000000], got -1"},
        {R"([1, 2])", "", "must be an object, got array"},
    };
    for (const bad_case& c : cases) {
        INFO(c.json_text);
        json j = json::parse(c.json_text);
        try {
            parse_scene(j);
            FAIL("accepted");
        } catch (const scene_error& e) {
            CHECK(e.path() == c.path);
            CHECK(std::string(e.what()) == c.message);
        }
    }
}

TEST_CASE("NaN and infinity are refused even when they arrive as doubles") {
    scene s;
    s.depth = std::nan("");
    CHECK_THROWS_WITH(validate_scene(s), "depth: must be finite, got NaN");
    s = scene{};
    s.light.azimuth = INFINITY;
    CHECK_THROWS_AS(validate_scene(s), scene_error);
}

TEST_CASE("too many impulses are refused with their count") {
    json imp = json::array();
    for (int k = 0; k < 16385; ++k) imp.push_back({{"x", 0.5}, {"y", 0.5}});
    CHECK_THROWS_WITH(parse_scene({{"impulses", imp}}), "impulses: at most 16384 impulses, got 16385");
}

TEST_CASE("the command line may name a pattern file; the network may not") {
    parse_options cli;
    cli.allow_pattern_files = true;
    CHECK(parse_scene({{"light", {{"pattern", "shade.npy"}}}}, cli).light.pattern == "shade.npy");
    CHECK_THROWS_AS(parse_scene({{"light", {{"pattern", "shade.npy"}}}}), scene_error);
}
