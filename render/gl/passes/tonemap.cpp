// tonemap.cpp: runs tonemap.glsl over an E buffer into the packed RGB8 buffer.
#include "passes.h"

#include <algorithm>

namespace pond::gl {

void run_tonemap(gl_resources& r, int n, const tonemap_params& p, const buffer& e) {
    const int count = n * n;
    const int groups4 = (count + 3) / 4;
    r.rgb.ensure(static_cast<std::size_t>(groups4) * 12);
    const program& prog = r.programs.get("tonemap");
    prog.use();
    prog.set("count", count);
    prog.set("inv", static_cast<float>(1.0 / (p.e_flat > 0 ? p.e_flat : 1.0)));
    prog.set("lo", static_cast<float>(p.lo));
    prog.set("span", static_cast<float>(p.span));
    prog.set("exposure", static_cast<float>(p.exposure));
    prog.set("inv_gamma", static_cast<float>(1.0 / p.gamma));
    e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    r.rgb.bind(GL_SHADER_STORAGE_BUFFER, 1);
    // Rows of 4096 invocations: a 1D grid of a 4096^2 frame exceeds what
    // llvmpipe accepts in one dimension.
    const int row = 4096;
    prog.dispatch(std::min(groups4, row), (groups4 + row - 1) / row);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
}

} // namespace pond::gl
