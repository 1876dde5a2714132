// view_test.cpp: the scene view's CPU tracer (render/core/view.h) against
// answers known without it: flat water seen from straight above shows the
// floor's caustics image undistorted (up to the apparent-depth scale of
// Snell's law), Fresnel's normal-incidence reflectance, a camera that moves
// changes the image, and every hard scene stays finite.
#include "hard_cases.h"
#include "outliers.h"
#include "test_util.h"

#include "core/view.h"
#include "io/image.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace pond;
using namespace pond::test;

namespace {

struct viewed {
    frame f;
    std::vector<std::uint8_t> floor; // the caustics view, N x N RGB8
    view_setup v;
    std::vector<float> rgb;
};

viewed view_of(const scene& s, view_size size) {
    viewed out;
    out.f = render_cpu(s);
    out.floor = tonemap_caustics(out.f.e, out.f.e_flat, {});
    out.v = make_view_setup(s, s.camera, out.f.h, size);
    out.rgb = trace_view(out.v, out.f.h, out.floor.data());
    return out;
}

// The caustics image resampled bilinearly at floor point (x, y), channel c, in [0, 1].
float caustics_at(const viewed& w, double x, double y, int c) {
    const int n = w.f.e.n;
    const double d = w.v.delta;
    double u = std::clamp(x / d - 0.5, 0.0, n - 1.0), v = std::clamp(y / d - 0.5, 0.0, n - 1.0);
    int i = std::min(static_cast<int>(u), n - 2), j = std::min(static_cast<int>(v), n - 2);
    double fx = u - i, fy = v - j;
    auto px = [&](int a, int b) { return w.floor[(static_cast<std::size_t>(b) * n + a) * 3 + c] / 255.0; };
    double top = px(i, j) + fx * (px(i + 1, j) - px(i, j));
    double bot = px(i, j + 1) + fx * (px(i + 1, j + 1) - px(i, j + 1));
    return static_cast<float>(top + fy * (bot - top));
}

scene overhead_flat_scene() {
    // A flat pond lit through the leaves pattern: a floor with structure.
    return apply_scene_patch(scene{}, {{"grid", 128},
                                       {"impulses", nlohmann::json::array()},
                                       {"light", {{"pattern", "leaves"}}},
                                       {"effects", {{"fresnel", false}}},
                                       {"camera", {{"yaw", -90}, {"pitch", 90}, {"distance", 2.1}, {"fov", 20}}}});
}

} // namespace

TEST_CASE("a camera is validated field by field, with defaults") {
    scene s = parse_scene(nlohmann::json::object());
    CHECK(s.camera.pitch == 35);
    CHECK(s.camera.fov == 45);
    CHECK_FALSE(s.camera.cutaway);
    auto reason = [](nlohmann::json j) {
        try {
            parse_scene(j);
        } catch (const scene_error& e) {
            return e.path() + " | " + e.reason();
        }
        return std::string("accepted");
    };
    CHECK(reason({{"camera", {{"pitch", 0}}}}) == "camera.pitch | must be in [2, 90], got 0");
    CHECK(reason({{"camera", {{"fov", 170}}}}) == "camera.fov | must be in [5, 120], got 170");
    CHECK(reason({{"camera", {{"distance", "far"}}}}) == "camera.distance | must be a number, got string");
    CHECK(reason({{"camera", {{"cutaway", 1}}}}) == "camera.cutaway | must be a boolean, got number");
    CHECK(reason({{"camera", {{"light_arrow", "yes"}}}}) == "camera.light_arrow | must be a boolean, got string");
    CHECK(reason({{"camera", {{"zoom", 2}}}}) == "camera.zoom | unknown key");
    CHECK(reason({{"camera", 3}}) == "camera | must be an object, got number");
    scene c = parse_scene({{"camera", {{"yaw", 30}, {"cutaway", true}}}});
    scene back = parse_scene(to_json(c));
    CHECK(back.camera.yaw == 30);
    CHECK(back.camera.cutaway);
    CHECK_FALSE(s.camera.light_arrow);
    CHECK(parse_scene(to_json(parse_scene({{"camera", {{"light_arrow", true}}}}))).camera.light_arrow);
    CHECK(parse_camera({{"fov", 60}}, c.camera).yaw == 30);
}

TEST_CASE("flat water seen from straight above shows the floor undistorted") {
    scene s = overhead_flat_scene();
    viewed w = view_of(s, {256, 192});
    // Straight above the centre, looking down.
    REQUIRE(w.v.eye[0] == Approx(0.5));
    REQUIRE(w.v.eye[1] == Approx(0.5));
    REQUIRE(w.v.forward[2] == Approx(-1));
    const double height = w.v.eye[2]; // above the water plane z = 0
    const double eta = s.air_ior / s.water_ior;
    // A floor point at horizontal distance rho from the axis is seen at angle
    // theta with rho = H tan(theta) + D tan(theta_t); paraxially (|theta| < 12
    // degrees here, under 0.03 of a cell off) tan(theta_t) = eta tan(theta):
    // the floor looks like the caustics image scaled about the centre.
    auto error = [&](double depth_scale) {
        double sum = 0;
        std::vector<double> errs;
        int count = 0;
        for (int j = 0; j < w.v.height; ++j)
            for (int i = 0; i < w.v.width; ++i) {
                auto d = eye_ray(w.v, i, j);
                double t = std::sqrt(d[0] * d[0] + d[1] * d[1]) / -d[2]; // tan(theta)
                double rho = (height + depth_scale * s.depth) * t;
                double l = std::sqrt(d[0] * d[0] + d[1] * d[1]);
                double x = 0.5 + (l > 0 ? rho * d[0] / l : 0), y = 0.5 + (l > 0 ? rho * d[1] / l : 0);
                if (x < 0.02 || x > 0.98 || y < 0.02 || y > 0.98) continue; // the floor only, off the walls
                for (int c = 0; c < 3; ++c) {
                    double got = w.rgb[(static_cast<std::size_t>(j) * w.v.width + i) * 3 + c];
                    double e = std::fabs(got - caustics_at(w, x, y, c)) * 255;
                    sum += e;
                    errs.push_back(e);
                    ++count;
                }
            }
        REQUIRE(count > 0.5 * w.v.width * w.v.height * 3);
        std::sort(errs.begin(), errs.end());
        return std::pair{sum / count, errs[static_cast<std::size_t>(0.99 * errs.size())]};
    };
    auto [mean, p99] = error(eta);
    INFO("mean " << mean << ", p99 " << p99 << " levels of 255");
    CHECK(mean < 0.5);
    CHECK(p99 < 3);
    // The same measure fails without Snell (the floor where straight rays meet it).
    auto [mean_straight, p99_straight] = error(1.0);
    INFO("without refraction: mean " << mean_straight << ", p99 " << p99_straight);
    CHECK(mean_straight > 4 * mean);
}

TEST_CASE("flat water at normal incidence reflects Fresnel's R0 of the sky") {
    scene s = overhead_flat_scene();
    s.effects.fresnel = true;
    s.light.pattern = "none";
    s.light.elevation = 45; // the sun's glow far from the zenith the centre pixel reflects
    viewed w = view_of(s, {64, 48});
    const double r0 = std::pow((s.air_ior - s.water_ior) / (s.air_ior + s.water_ior), 2);
    const float zenith[3] = {0.28f, 0.52f, 0.82f}; // view.cpp's sky straight up
    // The centre of an even image: four pixels about the axis, rays within 0.3 degrees of it.
    for (int c = 0; c < 3; ++c) {
        double floor = caustics_at(w, 0.5, 0.5, c);
        double want = (1 - r0) * floor + r0 * zenith[c];
        double got = w.rgb[(static_cast<std::size_t>(24) * 64 + 32) * 3 + c];
        CHECK(got == Approx(want).margin(0.5 / 255));
    }
}

TEST_CASE("moving the camera changes the image, and the same camera gives the same image") {
    scene s;
    s.grid = 64;
    viewed a = view_of(s, {128, 96});
    viewed again = view_of(s, {128, 96});
    CHECK(a.rgb == again.rgb);
    auto changed = [&](const scene& t) {
        viewed b = view_of(t, {128, 96});
        int differ = 0;
        for (std::size_t k = 0; k < a.rgb.size(); k += 3)
            if (std::fabs(a.rgb[k] - b.rgb[k]) + std::fabs(a.rgb[k + 1] - b.rgb[k + 1]) +
                    std::fabs(a.rgb[k + 2] - b.rgb[k + 2]) > 3.0 / 255)
                ++differ;
        return static_cast<double>(differ) / (a.rgb.size() / 3);
    };
    scene t = s;
    t.camera.yaw += 40;
    CHECK(changed(t) > 0.2);
    t = s;
    t.camera.pitch = 70;
    CHECK(changed(t) > 0.2);
    t = s;
    t.camera.distance = 1.2;
    CHECK(changed(t) > 0.2);
    t = s;
    t.camera.cutaway = true;
    CHECK(changed(t) > 0.1);
}

TEST_CASE("the cut-away drops the walls on the camera's side and shows the water's side") {
    scene s;
    s.grid = 64;
    s.camera.cutaway = true;
    s.camera.yaw = -60; // the camera beyond x = W and before y = 0
    view_setup v = make_view_setup(s, s.camera, field(64, 0.0f), {64, 48});
    CHECK(v.wall == std::array<bool, 4>{true, false, false, true});
    s.camera.pitch = 90; // straight above: every wall is a far wall
    v = make_view_setup(s, s.camera, field(64, 0.0f), {64, 48});
    CHECK(v.wall == std::array<bool, 4>{true, true, true, true});
    // A ray into the near side below the water line sees the floor through the water.
    s.camera = camera_desc{};
    s.camera.cutaway = true;
    s.impulses.clear();
    viewed w = view_of(s, {128, 96});
    v = w.v;
    int through_side = 0, water_tinted = 0;
    for (int j = 0; j < v.height; ++j)
        for (int i = 0; i < v.width; ++i) {
            auto d = eye_ray(v, i, j);
            double t = -v.eye[1] / d[1]; // the y = 0 face
            double x = v.eye[0] + t * d[0], z = v.eye[2] + t * d[2];
            if (!(d[1] > 0 && x > 0.05 && x < 0.95 && z < -0.02 && z > -0.25)) continue;
            ++through_side;
            const float* c = &w.rgb[(static_cast<std::size_t>(j) * v.width + i) * 3];
            // The lit floor's ramp is blue-green; the deck, walls and sky it would be otherwise are not.
            if (c[2] > c[0] + 0.15f && c[1] > c[0] + 0.1f) ++water_tinted;
        }
    CHECK(through_side > 100);
    CHECK(water_tinted > 0.85 * through_side); // (a few leave again through the other cut side)
}

TEST_CASE("every hard scene gives a finite scene view, from every side") {
    std::vector<camera_desc> cams(4);
    cams[1].cutaway = true;
    cams[2].pitch = 2, cams[2].distance = 0.3, cams[2].fov = 120;
    cams[3].pitch = 90, cams[3].fov = 5, cams[3].cutaway = true;
    for (const hard_case& c : hard_cases()) {
        frame f = render_cpu(c.s);
        std::vector<std::uint8_t> floor = tonemap_caustics(f.e, f.e_flat, {});
        for (const camera_desc& cam : cams) {
            view_setup v = make_view_setup(c.s, cam, f.h, {48, 36});
            std::vector<float> rgb = trace_view(v, f.h, floor.data());
            INFO(c.name << ", pitch " << cam.pitch << (cam.cutaway ? ", cut away" : ""));
            bool ok = true;
            for (float x : rgb) ok = ok && std::isfinite(x) && x >= 0 && x <= 4;
            CHECK(ok);
        }
    }
}

TEST_CASE("the outlier count finds an isolated pixel and passes a smooth edge") {
    rgb8_image img;
    img.width = 32, img.height = 24;
    img.rgb.assign(32 * 24 * 3, 0);
    for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 32; ++i)
            for (int c = 0; c < 3; ++c) img.rgb[(j * 32 + i) * 3 + c] = static_cast<std::uint8_t>(i < 16 ? 60 : 200);
    auto o = outlier_pixels(img);
    CHECK(std::count(o.begin(), o.end(), true) == 0); // a hard edge is no speck
    img.rgb[(10 * 32 + 5) * 3 + 1] = 100; // one channel 40 levels off, inside the dark half
    o = outlier_pixels(img);
    CHECK(std::count(o.begin(), o.end(), true) == 1);
    CHECK(o[10 * 32 + 5]);
}

// Flat water at rest from oblique cameras: no isolated pixel on the walls or
// along the water's far edge (docs/scene-view.md "Specks" names what made
// them); on rippled water none away from the caustics (where the floor lit
// evenly gives another picture: the caustic lines are thinner than a pixel
// and may stand out, as they should).
TEST_CASE("oblique cameras see no isolated pixels on flat water, and none off the caustics on rippled water") {
    check_no_specks(
        "cpu", [](const scene& s) { return render_cpu(s); },
        [](const frame& f, const scene& s, const camera_desc& c, view_size z) {
            return render_scene_view_cpu(f, s, c, z, {});
        });
}

// The seed's Fig. 2 draws the light's direction as an arrow above the pool.
TEST_CASE("the light's arrow is drawn above the pool's centre, along the light, only when asked") {
    scene s;
    s.grid = 64;
    s.light.elevation = 50, s.light.azimuth = 200;
    s.camera.yaw = -60, s.camera.pitch = 25;
    viewed plain = view_of(s, {320, 240});
    s.camera.light_arrow = true;
    viewed with = view_of(s, {320, 240});
    const view_setup& v = with.v;
    // Where a world point is seen, in pixels.
    auto pixel_of = [&](std::array<double, 3> p) {
        double q[3] = {p[0] - v.eye[0], p[1] - v.eye[1], p[2] - v.eye[2]};
        auto dot = [&](const std::array<double, 3>& a) { return q[0] * a[0] + q[1] * a[1] + q[2] * a[2]; };
        double z = dot(v.forward);
        double u = (dot(v.right) / (z * v.tan_half_fov * v.aspect) + 1) / 2;
        double w = (1 - dot(v.up) / (z * v.tan_half_fov)) / 2;
        return std::pair{static_cast<int>(u * v.width), static_cast<int>(w * v.height)};
    };
    int differ = 0;
    for (std::size_t k = 0; k < plain.rgb.size(); k += 3)
        differ += std::fabs(plain.rgb[k] - with.rgb[k]) + std::fabs(plain.rgb[k + 2] - with.rgb[k + 2]) > 3.0 / 255;
    const double frac = static_cast<double>(differ) / (v.width * v.height);
    INFO("the arrow covers " << 100 * frac << "% of the image");
    CHECK(frac > 0.002);
    CHECK(frac < 0.1);
    // Its shaft's middle, 0.27 W from the tip toward the light: sun-coloured (red > green > blue).
    for (double along : {0.2, 0.3, 0.4}) {
        std::array<double, 3> p;
        for (int a = 0; a < 3; ++a) p[a] = v.arrow_tip[a] + along * s.width * v.sun[a];
        auto [i, j] = pixel_of(p);
        INFO("along " << along << ": pixel " << i << ", " << j);
        REQUIRE(i >= 0);
        REQUIRE(j >= 0);
        REQUIRE(i < v.width);
        REQUIRE(j < v.height);
        const float* c = &with.rgb[(static_cast<std::size_t>(j) * v.width + i) * 3];
        CHECK(c[0] > c[1]);
        CHECK(c[1] > c[2] + 0.2f);
        const float* o = &plain.rgb[(static_cast<std::size_t>(j) * v.width + i) * 3];
        CHECK(std::fabs(c[2] - o[2]) > 0.2f); // the sky or the deck was there before
    }
    // The tip above the pool's centre, above the deck.
    CHECK(v.arrow_tip[0] == Approx(0.5 * s.width));
    CHECK(v.arrow_tip[2] > v.rim_height);
}
