// io_test.cpp: PNG and .npy round trips, tone map anchors, and refusals.
#include "test_util.h"

#include "io/image.h"

#include <catch2/catch.hpp>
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
