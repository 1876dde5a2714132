// tonemap.cpp: runs tonemap.glsl over an E buffer into the packed RGB8 buffer.
// The ramp table is built here the way render/io/tonemap.cpp builds its own
// (that one is private to pond_io; see docs/gl.md for the change asked).
#include "passes.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace pond::gl {

namespace {
constexpr int table_size = 4096;
constexpr float table_vmax = 16.0f;

std::array<float, 3> ramp(float x) {
    constexpr float stops[3][3] = {{8, 38, 58}, {40, 150, 170}, {235, 255, 250}};
    constexpr float mid = 0.6f;
    x = std::clamp(x, 0.0f, 1.0f);
    const float* a = x < mid ? stops[0] : stops[1];
    const float* b = x < mid ? stops[1] : stops[2];
    float t = x < mid ? x / mid : (x - mid) / (1 - mid);
    return {a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, a[2] + (b[2] - a[2]) * t};
}

std::uint32_t byte(float c) { return static_cast<std::uint8_t>(std::clamp(c + 0.5f, 0.0f, 255.0f)); }

std::vector<std::uint32_t> ramp_table(double exposure, double gamma) {
    constexpr double ln2 = 0.69314718055994531;
    std::vector<std::uint32_t> t(table_size);
    for (int k = 0; k < table_size; ++k) {
        double sk = static_cast<double>(k) / (table_size - 1);
        double v = table_vmax * sk * sk;
        double x = std::pow(1.0 - std::exp(-ln2 * exposure * v), 1.0 / gamma);
        auto c = ramp(static_cast<float>(x));
        t[static_cast<std::size_t>(k)] = byte(c[0]) | (byte(c[1]) << 8) | (byte(c[2]) << 16);
    }
    return t;
}
} // namespace

void run_tonemap(gl_resources& r, int n, const tonemap_params& p, const buffer& e) {
    const int count = n * n;
    const int groups4 = (count + 3) / 4;
    if (p.exposure != r.table_exposure || p.gamma != r.table_gamma) {
        std::vector<std::uint32_t> t = ramp_table(p.exposure, p.gamma);
        r.tone_table.upload(t.data(), t.size() * sizeof(std::uint32_t));
        r.table_exposure = p.exposure;
        r.table_gamma = p.gamma;
    }
    r.rgb.ensure(static_cast<std::size_t>(groups4) * 12);
    const program& prog = r.programs.get("tonemap");
    prog.use();
    const float inv = static_cast<float>(1.0 / (p.e_flat > 0 ? p.e_flat : 1.0));
    const float span = static_cast<float>(p.span), lo = static_cast<float>(p.lo);
    prog.set("count", count);
    prog.set("scale", inv / span / table_vmax);
    prog.set("offset", lo / span / table_vmax);
    prog.set("table_size", table_size);
    e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    r.rgb.bind(GL_SHADER_STORAGE_BUFFER, 1);
    r.tone_table.bind(GL_SHADER_STORAGE_BUFFER, 2);
    // Rows of 4096 invocations: a 1D grid of a 4096^2 frame exceeds what
    // llvmpipe accepts in one dimension.
    const int row = 4096;
    prog.dispatch(std::min(groups4, row), (groups4 + row - 1) / row);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
}

} // namespace pond::gl
