// exact.cpp: the exact gather on the GPU. The window rule is the CPU's own
// (exact_window_for); it needs the frame's extremes of h and Lt, so the
// surface terms are read back once (a few MB at most) and handed to it.
#include "passes.h"

namespace pond::gl {

exact_window run_exact(gl_resources& r, const frame_inputs& in) {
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
    method_inputs mi{in.s, h, st, in.host.pattern, in.fl, in.host.lobe, in.delta,
                     in.host.absorption};
    exact_window win = exact_window_for(mi);

    const program& prog =
        r.programs.get("exact", in.host.absorption ? std::vector<std::string>{"ABSORPTION"}
                                                   : std::vector<std::string>{});
    prog.use();
    prog.set("n", n);
    prog.set("delta", static_cast<float>(in.delta));
    prog.set("depth", static_cast<float>(in.s.depth));
    prog.set("a", static_cast<float>(in.host.lobe.a_eff));
    prog.set("inv_z", static_cast<float>(1.0 / in.host.lobe.z));
    prog.set("eps", static_cast<float>(in.s.extinction));
    prog.set("offset", win.offset_x, win.offset_y);
    prog.set("radius", win.radius);
    r.h.bind_sampler(0);
    r.surface.bind_sampler(1);
    r.e.ensure(cells * sizeof(float));
    r.e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    prog.dispatch(n, n);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    return win;
}

} // namespace pond::gl
