// splat_blur.cpp: the separable Gaussian of splat_blur.glsl, rows then
// columns, ping-ponging between the deposit (scratch) and e.
#include "passes.h"

namespace pond::gl {

void run_splat_blur(gl_resources& r, const frame_inputs& in) {
    const int n = in.n;
    const std::vector<float> taps = gaussian_taps(in.plan.blur_sigma_cells, n - 1);
    const int radius = static_cast<int>(taps.size() / 2);
    r.taps.upload(taps.data(), taps.size() * sizeof(float));
    r.taps.bind(GL_SHADER_STORAGE_BUFFER, 2);
    r.e.ensure(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * sizeof(float));

    // The deposit is in scratch. Rows: scratch -> e; columns: e -> scratch.
    const program& rows = r.programs.get("splat_blur");
    rows.use();
    rows.set("n", n);
    rows.set("radius", radius);
    r.scratch.bind(GL_SHADER_STORAGE_BUFFER, 0);
    r.e.bind(GL_SHADER_STORAGE_BUFFER, 1);
    rows.dispatch(n, n);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);

    const program& cols = r.programs.get("splat_blur", {"COLUMNS"});
    cols.use();
    cols.set("n", n);
    cols.set("radius", radius);
    r.e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    r.scratch.bind(GL_SHADER_STORAGE_BUFFER, 1);
    cols.dispatch(n, n);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    r.e.swap(r.scratch); // E is in scratch's storage now: name it e
}

} // namespace pond::gl
