// heightfield.cpp: uploads the frame's wave sources and runs heightfield.glsl.
#include "passes.h"

namespace pond::gl {

void run_heightfield(gl_resources& r, const frame_inputs& in) {
    const auto& src = in.src.sources;
    std::vector<double> packed(src.size() * 6, 0.0);
    for (std::size_t k = 0; k < src.size(); ++k) {
        double* p = packed.data() + 6 * k;
        p[0] = src[k].x;
        p[1] = src[k].y;
        p[2] = src[k].front;
        p[3] = src[k].gain;
        p[4] = src[k].phase; // omega tau mod 2 pi, reduced on the host (MODEL.md 2)
    }
    r.sources.upload(packed.data(), packed.size() * sizeof(double));

    const program& prog = r.programs.get("heightfield");
    prog.use();
    prog.set("n", in.n);
    prog.set_double("delta", in.delta);
    prog.set("count", static_cast<int>(src.size()));
    prog.set_double("alpha", in.s.waves.alpha);
    prog.set_double("wavenumber", in.s.waves.wavenumber);
    r.sources.bind(GL_SHADER_STORAGE_BUFFER, 0);
    r.h.bind_image(0, GL_WRITE_ONLY);
    prog.dispatch(in.n, in.n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

} // namespace pond::gl
