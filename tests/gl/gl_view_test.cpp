// gl_view_test.cpp: the scene view's GL pass (scene_view.glsl) against the
// CPU tracer (core/view.cpp), on the frame's resident E and h and on an
// uploaded frame, and finite on the hard scenes.
#include "gl_util_test.h"
#include "hard_cases.h"
#include "outliers.h"

#include "core/view.h"
#include "io/image.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace pond;
using namespace pond::test;

namespace {

struct image_diff {
    double mean = 0;      // levels of 255, over every channel
    double over8 = 0;     // fraction of pixels with a channel more than 8 levels off
};

image_diff compare(const rgb8_image& a, const rgb8_image& b) {
    REQUIRE(a.width == b.width);
    REQUIRE(a.height == b.height);
    image_diff d;
    std::size_t px = a.rgb.size() / 3, off = 0;
    for (std::size_t k = 0; k < px; ++k) {
        int worst = 0;
        for (int c = 0; c < 3; ++c) {
            int e = std::abs(int(a.rgb[3 * k + c]) - int(b.rgb[3 * k + c]));
            d.mean += e;
            worst = std::max(worst, e);
        }
        if (worst > 8) ++off;
    }
    d.mean /= static_cast<double>(a.rgb.size());
    d.over8 = static_cast<double>(off) / px;
    return d;
}

} // namespace

TEST_CASE("GL scene view matches the CPU tracer") {
    backend& gl = shared_gl();
    std::vector<std::pair<std::string, nlohmann::json>> cases = {
        {"default pond", nlohmann::json::object()},
        {"cut away, slanted light", {{"camera", {{"cutaway", true}}}, {"light", {{"elevation", 50}, {"azimuth", 30}}}}},
        {"flat, leaves, from above", {{"impulses", nlohmann::json::array()}, {"light", {{"pattern", "leaves"}}},
                                      {"camera", {{"pitch", 90}, {"fov", 30}}}}},
        {"murky, low camera", {{"water", {{"extinction", 3}}}, {"camera", {{"pitch", 10}, {"yaw", 120}}}}},
        {"light's arrow",
         {{"light", {{"elevation", 40}, {"azimuth", 150}}}, {"camera", {{"light_arrow", true}, {"pitch", 25}}}}},
    };
    for (auto& [name, patch] : cases) {
        scene s = parse_scene(patch);
        s.grid = 128;
        frame f = render_with(gl, s);
        REQUIRE(f.serial != 0);
        rgb8_image g = gl.render_scene_view(f, s, s.camera, {256, 192}, {});
        rgb8_image c = render_scene_view_cpu(f, s, s.camera, {256, 192}, {});
        image_diff d = compare(g, c);
        INFO(name << ": mean " << d.mean << " levels, " << 100 * d.over8 << "% of pixels more than 8 off");
        CHECK(d.mean < 0.3);
        CHECK(d.over8 < 0.005);
    }
}

TEST_CASE("GL scene view of an older frame uploads it and gives the same image") {
    backend& gl = shared_gl();
    scene s;
    s.grid = 64;
    frame a = render_with(gl, s);
    rgb8_image resident = gl.render_scene_view(a, s, s.camera, {128, 96}, {});
    scene other = s;
    other.time = 2.0;
    frame b = render_with(gl, other); // now a's E and h are gone from the GPU
    rgb8_image uploaded = gl.render_scene_view(a, s, s.camera, {128, 96}, {});
    CHECK(resident.rgb == uploaded.rgb);
    rgb8_image of_b = gl.render_scene_view(b, other, other.camera, {128, 96}, {});
    CHECK(of_b.rgb != uploaded.rgb);
}

TEST_CASE("GL scene view renders every hard scene") {
    backend& gl = shared_gl();
    for (const hard_case& c : hard_cases()) {
        if (c.s.meth == method::reference) continue;
        INFO(c.name);
        frame f = render_with(gl, c.s);
        camera_desc cut;
        cut.cutaway = true;
        for (const camera_desc& cam : {c.s.camera, cut}) {
            rgb8_image g = gl.render_scene_view(f, c.s, cam, {48, 36}, {});
            rgb8_image cpu = render_scene_view_cpu(f, c.s, cam, {48, 36}, {});
            CHECK(g.rgb.size() == 48u * 36 * 3);
            // Float differences can flip a steep wave's hit; most pixels still agree.
            CHECK(compare(g, cpu).over8 < 0.1);
        }
    }
}

TEST_CASE("GL scene view: oblique cameras see no isolated pixels on flat water, none off the caustics on ripples") {
    backend& gl = shared_gl();
    check_no_specks("gl", [&](const scene& s) { return render_with(gl, s); },
                    [&](const frame& f, const scene& s, const camera_desc& c, view_size z) {
                        return gl.render_scene_view(f, s, c, z, {});
                    });
}
