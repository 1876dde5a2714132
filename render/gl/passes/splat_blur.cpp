// splat_blur.cpp: the separable Gaussian of splat_blur.glsl, rows then
// columns, ping-ponging between the deposit (scratch) and e.
#include "passes.h"

#include <string>

namespace pond::gl {

namespace {
// splat_blur.glsl's BLUR_BODY for `radius` and `out` outputs per invocation:
// the window's values in order, each added to the outputs it reaches as soon
// as it is read (so only the `out` sums and one value are live: no spills),
// which is still each output's taps in the CPU's order, k ascending.
std::string blur_body(int radius, int out) {
    const int span = 2 * radius + out;
    std::string b = "float w";
    for (int m = 0; m < out; ++m) b += ", acc" + std::to_string(m) + " = 0.0";
    b += "; ";
    for (int t = 0; t < span; ++t) {
        b += "w = LOAD(" + std::to_string(t) + "); ";
        for (int m = 0; m < out; ++m)
            if (t - m >= 0 && t - m <= 2 * radius)
                b += "acc" + std::to_string(m) + " += taps[" + std::to_string(t - m) + "] * w; ";
    }
    for (int m = 0; m < out; ++m) b += "STORE(" + std::to_string(m) + ", acc" + std::to_string(m) + "); ";
    return b;
}
} // namespace

void run_splat_blur(gl_resources& r, const frame_inputs& in) {
    const int n = in.n;
    const std::vector<float> taps = gaussian_taps(in.plan.blur_sigma_cells, n - 1);
    const int radius = static_cast<int>(taps.size() / 2);
    constexpr int out = 16, max_unrolled = 64;
    const bool unrolled = radius <= max_unrolled;
    if (!unrolled) {
        r.taps.upload(taps.data(), taps.size() * sizeof(float));
        r.taps.bind(GL_SHADER_STORAGE_BUFFER, 2);
    }
    r.e.ensure(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * sizeof(float));

    // The deposit is in scratch. Rows: scratch -> e; columns: e -> scratch.
    // A radius up to 64 is compiled in (BLUR_BODY: `out` outputs per
    // invocation, see splat_blur.glsl); beyond, the generic loop.
    for (int pass = 0; pass < 2; ++pass) {
        std::vector<std::string> defines;
        if (unrolled) {
            defines.push_back("RADIUS " + std::to_string(radius));
            defines.push_back("OUT " + std::to_string(out));
            defines.push_back("BLUR_BODY " + blur_body(radius, out));
        }
        if (pass == 1) defines.push_back("COLUMNS");
        const program& p = r.programs.get("splat_blur", defines);
        p.use();
        p.set("n", n);
        if (unrolled) glUniform1fv(p.loc("taps"), static_cast<GLsizei>(taps.size()), taps.data());
        else p.set("radius", radius);
        (pass == 0 ? r.scratch : r.e).bind(GL_SHADER_STORAGE_BUFFER, 0);
        (pass == 0 ? r.e : r.scratch).bind(GL_SHADER_STORAGE_BUFFER, 1);
        const int blocks = (n + out - 1) / out;
        if (!unrolled) p.dispatch(n, n);
        else if (pass == 0) p.dispatch(blocks, n);
        else p.dispatch(n, blocks);
        glMemoryBarrier(pass == 0 ? GL_SHADER_STORAGE_BARRIER_BIT
                                  : GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    }
    r.e.swap(r.scratch); // E is in scratch's storage now: name it e
}

} // namespace pond::gl
