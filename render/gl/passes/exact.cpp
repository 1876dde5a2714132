// exact.cpp: the exact method on the GPU. The window rule is the CPU's own
// (exact_window_for); it needs the frame's extremes of h and Lt, so the
// surface terms are read back once and handed to it. Then, in thin water,
// the footprint normalisation, and the gather.
#include "passes.h"

namespace pond::gl {

namespace {
const program& exact_program(gl_resources& r, const frame_inputs& in, const exact_window& w,
                             std::vector<std::string> defines) {
    const program& prog = r.programs.get("exact", defines);
    prog.use();
    prog.set("n", in.n);
    prog.set("delta", static_cast<float>(in.delta));
    prog.set("depth", static_cast<float>(in.s.depth));
    prog.set("a", static_cast<float>(in.host.lobe.a_eff));
    prog.set("inv_z", static_cast<float>(1.0 / in.host.lobe.z));
    prog.set("eps", static_cast<float>(in.s.extinction));
    prog.set("offset", w.offset_x, w.offset_y);
    prog.set("radius", w.radius);
    return prog;
}
} // namespace

exact_window exact_window_gl(gl_resources& r, const frame_inputs& in) {
    const int n = in.n;
    const std::size_t cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    field h(n);
    surface_terms st;
    st.n = n;
    st.flux = field(n);
    st.ltx = field(n);
    st.lty = field(n);
    st.ltz = field(n);
    std::vector<float> rgba(cells * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glBindTexture(GL_TEXTURE_2D, r.surface.id());
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, rgba.data());
    glBindTexture(GL_TEXTURE_2D, r.h.id());
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, h.v.data());
    for (std::size_t k = 0; k < cells; ++k) {
        st.ltx.v[k] = rgba[4 * k];
        st.lty.v[k] = rgba[4 * k + 1];
        st.ltz.v[k] = rgba[4 * k + 2];
        st.flux.v[k] = rgba[4 * k + 3];
    }
    method_inputs mi{in.s,   h,        st, in.host.pattern, in.fl, in.host.lobe, in.delta,
                     in.host.absorption, in.host.normalise_footprints};
    return exact_window_for(mi);
}

void run_exact_normalise(gl_resources& r, const frame_inputs& in, const exact_window& w) {
    const program& prog = exact_program(
        r, in, w, r.half_targets ? std::vector<std::string>{"NORMALISE", "HALF_TARGETS"}
                                 : std::vector<std::string>{"NORMALISE"});
    r.h.bind_sampler(0);
    r.surface.bind_image(0, GL_READ_WRITE);
    prog.dispatch(in.n, in.n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

void run_exact(gl_resources& r, const frame_inputs& in, const exact_window& w) {
    std::vector<std::string> defines{"GATHER"};
    if (in.host.absorption) defines.push_back("ABSORPTION");
    const program& prog = exact_program(r, in, w, defines);
    r.h.bind_sampler(0);
    r.surface.bind_sampler(1);
    r.e.ensure(static_cast<std::size_t>(in.n) * static_cast<std::size_t>(in.n) * sizeof(float));
    r.e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    constexpr int out = 8; // OUT of exact.glsl's GATHER: floor points per invocation
    prog.dispatch((in.n + out - 1) / out, in.n);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

} // namespace pond::gl
