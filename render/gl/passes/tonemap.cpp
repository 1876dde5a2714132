// tonemap.cpp: runs tonemap.glsl over an E buffer into the packed RGB8
// buffer, through the CPU's own ramp table (core/tonemap.h: tone_ramp), so
// the GPU's bytes are tonemap_caustics()'s.
#include "passes.h"

#include "core/tonemap.h"

#include <algorithm>

namespace pond::gl {

namespace {
// tone_ramp() packed one entry per uint, 0x00bbggrr, as tonemap.glsl reads it.
std::vector<std::uint32_t> packed_ramp(double exposure, double gamma) {
    const tone_table& t = tone_ramp(exposure, gamma);
    std::vector<std::uint32_t> out(t.size());
    for (std::size_t k = 0; k < t.size(); ++k)
        out[k] = std::uint32_t{t[k][0]} | (std::uint32_t{t[k][1]} << 8) | (std::uint32_t{t[k][2]} << 16);
    return out;
}
} // namespace

void run_tonemap(gl_resources& r, int n, const tonemap_params& p, const buffer& e) {
    const int count = n * n;
    const int groups4 = (count + 3) / 4;
    if (p.exposure != r.table_exposure || p.gamma != r.table_gamma) {
        std::vector<std::uint32_t> t = packed_ramp(p.exposure, p.gamma);
        r.tone_table.upload(t.data(), t.size() * sizeof(std::uint32_t));
        r.table_exposure = p.exposure;
        r.table_gamma = p.gamma;
    }
    r.rgb.ensure(static_cast<std::size_t>(groups4) * 12);
    const program& prog = r.programs.get("tonemap");
    prog.use();
    const float inv = static_cast<float>(1.0 / display_norm(p.e_flat));
    const float span = static_cast<float>(p.span), lo = static_cast<float>(p.lo);
    prog.set("count", count);
    prog.set("scale", inv / span / tone_table_vmax);
    prog.set("offset", lo / span / tone_table_vmax);
    prog.set("table_size", tone_table_size);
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
