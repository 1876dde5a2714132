// paper.cpp: the paper method on the GPU: the per-cell terms, then the one
// pass of three K x K convolutions (shared with paper8, see run_paper_convolve).
#include "passes.h"

#include <algorithm>

namespace pond::gl {

void run_paper_convolve(gl_resources& r, const frame_inputs& in, const paper_kernel& k,
                        const texture& terms, const paper8_tables* t8) {
    const int n = in.n;
    std::vector<float> taps(static_cast<std::size_t>(k.k) * k.k * 3);
    for (std::size_t t = 0; t < k.gx.size(); ++t) {
        taps[3 * t] = k.gx[t];
        taps[3 * t + 1] = k.gy[t];
        taps[3 * t + 2] = k.gz[t];
    }
    r.taps.upload(taps.data(), taps.size() * sizeof(float));
    std::vector<std::string> defines{"CONVOLVE"};
    if (t8) defines.push_back("PAPER8");
    if (k.k <= 15) defines.push_back("KSIZE " + std::to_string(k.k));
    const program& prog = r.programs.get("paper", defines);
    prog.use();
    prog.set("n", n);
    prog.set("k", k.k);
    prog.set("offset", k.offset_x, k.offset_y);
    if (t8) {
        const float fb = static_cast<float>(t8->f_bound);
        const float eb = static_cast<float>(t8->e_bound);
        prog.set("scale", static_cast<float>(in.s.light.irradiance) * fb);
        prog.set("e_bound", eb);
    }
    terms.bind_sampler(2);
    r.e.ensure(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * sizeof(float));
    r.e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    r.taps.bind(GL_SHADER_STORAGE_BUFFER, 1);
    constexpr int out = 8; // OUT of paper.glsl: floor points per invocation with KSIZE
    prog.dispatch(k.k <= 15 ? (n + out - 1) / out : n, n);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

void run_paper(gl_resources& r, const frame_inputs& in) {
    const int n = in.n;
    const paper_kernel k = make_paper_kernel(in.host);
    r.terms.ensure(n, r.half_targets ? GL_RGBA16F : GL_RGBA32F);
    const program& terms = r.programs.get(
        "paper", r.half_targets ? std::vector<std::string>{"TERMS", "HALF_TARGETS"} : std::vector<std::string>{"TERMS"});
    terms.use();
    terms.set("n", n);
    terms.set("e_hat", static_cast<float>(k.e_hat[0]), static_cast<float>(k.e_hat[1]),
              static_cast<float>(k.e_hat[2]));
    terms.set("nm1", static_cast<float>(k.n - 1));
    r.surface.bind_sampler(1);
    r.terms.bind_image(0, GL_WRITE_ONLY);
    terms.dispatch(n, n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);
    run_paper_convolve(r, in, k, r.terms, nullptr);
}

} // namespace pond::gl
