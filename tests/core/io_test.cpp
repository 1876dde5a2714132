// io_test.cpp: PNG and .npy round trips, tone map anchors, and refusals.
#include "test_util.h"

#include "io/image.h"

#include <catch2/catch.hpp>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

using namespace pond;

TEST_CASE(".npy float32 round trip is exact") {
    field f(5);
    for (std::size_t k = 0; k < f.size(); ++k) f.v[k] = static_cast<float>(k) * 0.37f - 2;
    std::string bytes = encode_npy(f);
    CHECK(bytes.size() % 64 == (25 * 4) % 64);
    CHECK(bytes.compare(0, 6, "\x93NUMPY") == 0);
    field g = decode_npy(bytes);
    CHECK(g.n == 5);
    CHECK(g.v == f.v);
}

TEST_CASE("bad .npy files are refused with a reason") {
    field f(3, 1.0f);
    std::string ok = encode_npy(f);
    CHECK_THROWS_WITH(decode_npy("hello"), "npy: not a .npy file");
    CHECK_THROWS_WITH(decode_npy(ok.substr(0, ok.size() - 1)), "npy: truncated data");
    std::string f2 = ok;
    f2.replace(f2.find("<f4"), 3, "<i4");
    CHECK_THROWS_WITH(decode_npy(f2), "npy: dtype must be <f4 or <f8");
    std::string rect = ok;
    rect.replace(rect.find("(3, 3)"), 6, "(3, 4)");
    CHECK_THROWS_WITH(decode_npy(rect), "npy: must be a square 2D array (N, N)");
    std::string huge = ok;
    huge.replace(huge.find("(3, 3)"), 6, "(99999999999, 99999999999)");
    CHECK_THROWS_AS(decode_npy(huge), io_error);
}

TEST_CASE("16-bit grey PNG stores round(v 16384)") {
    field e(4, 0.5f);
    e.v[0] = 1.0f;  // v = 2
    e.v[1] = -1.0f; // clamps at 0
    e.v[2] = 100.0f; // clamps at 65535
    std::string png = encode_png_grey16(4, 4, grey16_from(e, 0.5).data());
    png_image img = decode_png(png);
    CHECK(img.bit_depth == 16);
    CHECK(img.channels == 1);
    CHECK(img.samples[0] == 32768);
    CHECK(img.samples[1] == 0);
    CHECK(img.samples[2] == 65535);
    CHECK(img.samples[3] == 16384);
}

TEST_CASE("8-bit PNG decodes to the tone-mapped pixels; the flat floor sits mid-ramp") {
    field e(8, 2.0f);
    e.v[5] = 6.0f;
    std::vector<std::uint8_t> rgb = tonemap_caustics(e, 2.0, {});
    std::string png = encode_png_rgb8(8, 8, rgb.data());
    png_image img = decode_png(png);
    REQUIRE(img.channels == 3);
    for (std::size_t k = 0; k < rgb.size(); ++k) REQUIRE(img.samples[k] == rgb[k]);
    // v = 1 -> 1 - 2^-1 = 0.5 -> 0.5^(1/2.2) = 0.73 on the ramp; v = 3 is brighter.
    CHECK(rgb[0 * 3 + 1] > 100);
    CHECK(rgb[5 * 3 + 1] > rgb[0 * 3 + 1]);
    CHECK_THROWS_AS(decode_png("not a png"), io_error);
    CHECK_THROWS_AS(decode_png(png.substr(0, png.size() / 2)), io_error);
}

TEST_CASE("files are written whole or not at all") {
    std::string path = "/tmp/pond_io_test_out.npy";
    std::remove(path.c_str());
    write_file_atomic(path, "abc");
    CHECK(read_file(path) == "abc");
    CHECK_THROWS_AS(write_file_atomic("/nonexistent-dir/x.png", "abc"), io_error);
    std::remove(path.c_str());
}

namespace {
// A caustic-like field over the whole ramp: dark troughs, the flat floor,
// lines far brighter than v_max, and values that are not numbers.
field varied_field(int n, double e_flat) {
    field e(n);
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            double r = std::sin(0.37 * i) * std::cos(0.23 * j) + 0.2 * std::sin(1.7 * (i + j));
            e.at(i, j) = static_cast<float>(e_flat * std::max(0.0, 1.0 + 3.0 * r * std::abs(r)));
        }
    e.v[3] = std::nanf(""), e.v[4] = -1.0f, e.v[5] = 1e9f;
    return e;
}
} // namespace

TEST_CASE("the RGB tone map is its ramp index through the palette, caustics and height") {
    field e = varied_field(96, 2.5);
    for (display_desc d : {display_desc{}, display_desc{2.0, 1.0, false}, display_desc{0.5, 2.2, true}}) {
        const tone_tables& t = tone_ramp_tables(d.exposure, d.gamma);
        std::vector<std::uint8_t> index = tone_index_caustics(e, 2.5, d);
        REQUIRE(index.size() == e.size());
        CHECK(expand_ramp(index, t.palette) == tonemap_caustics(e, 2.5, d));
        for (std::size_t k = 0; k < t.rgb.size(); ++k) REQUIRE(t.rgb[k] == t.palette[t.index[k]]);
        // The index runs up the table and uses the whole ramp.
        CHECK(t.index.front() == 0);
        CHECK(t.index.back() == 255);
        CHECK(std::is_sorted(t.index.begin(), t.index.end()));
    }
    field h = varied_field(64, 1e-3);
    for (float& x : h.v) x -= 2e-3f;
    const double scale = height_scale(h);
    CHECK(expand_ramp(tone_index_height(h, scale), height_palette()) == tonemap_height(h, scale));
    // The ramps' ends and the flat floor (v = 1: x = 0.5^(1/2.2) = 0.730, index 186).
    const ramp_palette& p = tone_ramp_tables(1.0, 2.2).palette;
    CHECK(p[0] == std::array<std::uint8_t, 3>{8, 38, 58});
    CHECK(p[255] == std::array<std::uint8_t, 3>{235, 255, 250});
    CHECK(tone_index_caustics(field(2, 3.0f), 3.0, {})[0] == 186);
    CHECK(height_palette()[0] == std::array<std::uint8_t, 3>{30, 50, 90});
    CHECK(height_palette()[255] == std::array<std::uint8_t, 3>{230, 245, 255});
}

TEST_CASE("8-bit grey and RGB PNGs decode to their pixels under every filter, level and strategy") {
    field e = varied_field(77, 1.0); // rows not a multiple of anything
    std::vector<std::uint8_t> grey = tone_index_caustics(e, 1.0, {});
    std::vector<std::uint8_t> rgb = tonemap_caustics(e, 1.0, {});
    for (png_filter f : {png_filter::none, png_filter::sub, png_filter::up, png_filter::average, png_filter::paeth,
                         png_filter::adaptive})
        for (int level : {0, 1, 6, 9})
            for (int strategy : {0, 1, 2, 3, 4}) {
                INFO("filter " << to_string(f) << ", level " << level << ", strategy " << strategy);
                png_image g = decode_png(encode_png_grey8(77, 77, grey.data(), {level, strategy, f}));
                REQUIRE(g.channels == 1);
                REQUIRE(g.bit_depth == 8);
                REQUIRE(std::equal(grey.begin(), grey.end(), g.samples.begin(), g.samples.end()));
                png_image c = decode_png(encode_png_rgb8(77, 77, rgb.data(), {level, strategy, f}));
                REQUIRE(c.channels == 3);
                REQUIRE(std::equal(rgb.begin(), rgb.end(), c.samples.begin(), c.samples.end()));
            }
    // The defaults, on an image tall enough to be deflated in several slices.
    field big = varied_field(300, 1.0);
    std::vector<std::uint8_t> gi = tone_index_caustics(big, 1.0, {});
    png_image g = decode_png(encode_png_grey8(300, 300, gi.data()));
    CHECK(std::equal(gi.begin(), gi.end(), g.samples.begin(), g.samples.end()));
    CHECK_THROWS_WITH(encode_png_grey8(4, 4, gi.data(), {10, 0, png_filter::up}),
                      "png: zlib level must be 0..9 and strategy 0..4");
    CHECK_THROWS_WITH(encode_png_grey8(0, 4, gi.data()), "png: empty image");
}

TEST_CASE("a resized index image is the resized RGB of a grey image, channel by channel") {
    field e = varied_field(50, 1.0);
    std::vector<std::uint8_t> grey = tone_index_caustics(e, 1.0, {});
    std::vector<std::uint8_t> tripled;
    for (std::uint8_t g : grey) tripled.insert(tripled.end(), {g, g, g});
    for (int size : {20, 50, 64, 131}) {
        std::vector<std::uint8_t> small = resize_grey8(grey, 50, size), rgb = resize_rgb8(tripled, 50, size);
        REQUIRE(small.size() == static_cast<std::size_t>(size) * size);
        for (std::size_t k = 0; k < small.size(); ++k) REQUIRE(rgb[3 * k] == small[k]);
    }
    CHECK(resize_grey8(grey, 50, 50) == grey);
}

TEST_CASE("format names: png-index is the ramp index form") {
    format f = format::png;
    CHECK(parse_format("png-index", f));
    CHECK(f == format::png_index);
    CHECK(to_string(format::png_index) == "png-index");
    CHECK(content_type(format::png_index) == "image/png");
    CHECK_FALSE(parse_format("png_index", f));
}
