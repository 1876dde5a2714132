// outliers.h: isolated pixels in a scene view, shared by
// view_test.cpp (CPU tracer) and gl_view_test.cpp (GL pass). A pixel is an
// outlier when, in some channel, it stands more than 20 levels from its 3x3
// median and more than 10 outside the range of all eight neighbours (the
// image's border rows and columns are not judged).
#pragma once

#include "core/field.h"
#include "core/backend.h"

#include "core/scene.h"
#include "core/view.h"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace pond::test {

inline std::vector<bool> outlier_pixels(const rgb8_image& img) {
    const int w = img.width, h = img.height;
    std::vector<bool> out(static_cast<std::size_t>(w) * h, false);
    auto at = [&](int i, int j, int c) { return int(img.rgb[(static_cast<std::size_t>(j) * w + i) * 3 + c]); };
    for (int j = 1; j + 1 < h; ++j)
        for (int i = 1; i + 1 < w; ++i)
            for (int c = 0; c < 3; ++c) {
                std::array<int, 9> v{};
                int lo = 255, hi = 0, k = 0;
                for (int dj = -1; dj <= 1; ++dj)
                    for (int di = -1; di <= 1; ++di) {
                        int x = at(i + di, j + dj, c);
                        v[k++] = x;
                        if (di != 0 || dj != 0) lo = std::min(lo, x), hi = std::max(hi, x);
                    }
                std::nth_element(v.begin(), v.begin() + 4, v.end());
                int p = at(i, j, c);
                if (std::abs(p - v[4]) > 20 && std::max(lo - p, p - hi) > 10) {
                    out[static_cast<std::size_t>(j) * w + i] = true;
                    break;
                }
            }
    return out;
}

// Pixels within one of a place where `a` and `b` differ by more than `levels`
// in some channel (a, b: the same view of two floors).
inline std::vector<bool> near_difference(const rgb8_image& a, const rgb8_image& b, int levels) {
    const int w = a.width, h = a.height;
    std::vector<bool> differ(static_cast<std::size_t>(w) * h, false), near(differ.size(), false);
    for (std::size_t k = 0; k < differ.size(); ++k)
        for (int c = 0; c < 3; ++c)
            if (std::abs(int(a.rgb[3 * k + c]) - int(b.rgb[3 * k + c])) > levels) differ[k] = true;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di) {
                    int x = i + di, y = j + dj;
                    if (x >= 0 && y >= 0 && x < w && y < h && differ[static_cast<std::size_t>(y) * w + x])
                        near[static_cast<std::size_t>(j) * w + i] = true;
                }
    return near;
}

// The frame as it would be with the caustics taken off the floor: E = E_flat
// everywhere (the floor lit evenly), the same surface. Its serial is 0, so a
// GL backend uploads it.
inline frame without_caustics(const frame& f) {
    frame g = f;
    std::fill(g.e.v.begin(), g.e.v.end(), static_cast<float>(f.e_flat));
    g.serial = 0;
    return g;
}

// The check, for a backend: flat water at rest and the default pond's
// ripples, at 640 x 480 from oblique cameras (the four, one more, and
// a cut-away). No outlier at all on flat water; on rippled water none away
// from the caustics (more than one pixel from where the frame with its floor
// lit evenly, without_caustics(), differs by over 8 levels: the caustic lines
// are thinner than a pixel at a slant and may stand out, as they should).
// render(scene) -> frame; view(frame, scene, camera, size) -> rgb8_image.
template <class Render, class View>
void check_no_specks(const char* backend, Render render, View view) {
    struct cam {
        double yaw, pitch;
        bool cutaway;
    };
    const cam cams[] = {{-60, 35, false}, {30, 20, false}, {135, 50, false},
                        {-10, 12, false}, {-100, 25, false}, {45, 30, true}};
    const view_size size{640, 480};
    for (bool rippled : {false, true}) {
        const nlohmann::json still{{"impulses", nlohmann::json::array()}};
        scene s = parse_scene(rippled ? nlohmann::json::object() : still);
        frame f = render(s);
        frame even = without_caustics(f);
        for (const cam& k : cams) {
            camera_desc c = s.camera;
            c.yaw = k.yaw, c.pitch = k.pitch, c.cutaway = k.cutaway;
            rgb8_image img = view(f, s, c, size);
            std::vector<bool> o = outlier_pixels(img);
            const long all = std::count(o.begin(), o.end(), true);
            long off = all;
            if (rippled) {
                std::vector<bool> lines = near_difference(img, view(even, s, c, size), 8);
                off = 0;
                for (std::size_t p = 0; p < o.size(); ++p) off += o[p] && !lines[p];
            }
            std::printf("%s, %s water, camera (%g, %g)%s: %ld outliers, %ld off the caustics, of %d pixels\n", backend,
                        rippled ? "rippled" : "flat", k.yaw, k.pitch, k.cutaway ? " cut away" : "", all, off,
                        size.width * size.height);
            INFO(backend << ", " << (rippled ? "rippled" : "flat") << " water, yaw " << k.yaw << ", pitch " << k.pitch
                         << (k.cutaway ? ", cut away" : "") << ": " << all << " outliers, " << off
                         << " off the caustics");
            CHECK(off == 0);
        }
    }
}

} // namespace pond::test
