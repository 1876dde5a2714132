// heightfield.cpp: uploads the frame's wave sources (doubles, a uniform block
// of up to 512 sources per dispatch) and runs heightfield.glsl once per chunk.
#include "passes.h"

#include <algorithm>

namespace pond::gl {

void run_heightfield(gl_resources& r, const frame_inputs& in) {
    constexpr std::size_t chunk = 512; // sources_block's size in heightfield.glsl
    const auto& src = in.src.sources;
    std::vector<double> packed(std::max<std::size_t>(src.size(), 1) * 8, 0.0f);
    for (std::size_t k = 0; k < src.size(); ++k) {
        double* p = packed.data() + 8 * k;
        p[0] = src[k].x;
        p[1] = src[k].y;
        p[2] = src[k].front;
        p[3] = src[k].gain;
        p[4] = src[k].phase; // omega tau mod 2 pi, reduced on the host
        p[5] = src[k].front * src[k].front;
        p[6] = src[k].inner > 0 ? src[k].inner * src[k].inner : -1.0; // left out nearer (MODEL.md section 2)
    }
    const std::size_t chunk_bytes = chunk * 8 * sizeof(double);
    const std::size_t chunks = std::max<std::size_t>(1, (src.size() + chunk - 1) / chunk);
    packed.resize(chunks * chunk * 8, 0.0); // every bound range is a full block
    r.sources.upload(packed.data(), packed.size() * sizeof(double), GL_UNIFORM_BUFFER);
    for (std::size_t c = 0; c < chunks; ++c) {
        const program& prog =
            r.programs.get("heightfield", c == 0 ? std::vector<std::string>{}
                                                 : std::vector<std::string>{"ACCUMULATE"});
        prog.use();
        prog.set("n", in.n);
        prog.set_double("delta", in.delta);
        prog.set("count", static_cast<int>(std::min(chunk, src.size() - std::min(src.size(), c * chunk))));
        prog.set("alpha", static_cast<float>(in.s.waves.alpha));
        prog.set("wavenumber", static_cast<float>(in.s.waves.wavenumber));
        glBindBufferRange(GL_UNIFORM_BUFFER, 0, r.sources.id(),
                          static_cast<GLintptr>(c * chunk_bytes), static_cast<GLsizeiptr>(chunk_bytes));
        r.h.bind_image(0, c == 0 ? GL_WRITE_ONLY : GL_READ_WRITE);
        prog.dispatch(in.n, in.n);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
}

} // namespace pond::gl
