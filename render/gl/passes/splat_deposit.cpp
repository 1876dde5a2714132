// splat_deposit.cpp: clears the deposit buffer and runs splat_deposit.glsl.
#include "passes.h"

namespace pond::gl {

void run_splat_deposit(gl_resources& r, const frame_inputs& in, bool blur_follows) {
    const int n = in.n;
    const std::size_t bytes = static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * 4;
    buffer& out = blur_follows ? r.scratch : r.e;
    out.ensure(bytes);
    const float zero = 0.0f;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, out.id());
    glClearBufferSubData(GL_SHADER_STORAGE_BUFFER, GL_R32F, 0, static_cast<GLsizeiptr>(bytes),
                         GL_RED, GL_FLOAT, &zero);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);

    const program& prog =
        r.programs.get("splat_deposit", in.host.absorption ? std::vector<std::string>{"ABSORPTION"}
                                                           : std::vector<std::string>{});
    prog.use();
    prog.set("n", n);
    prog.set("delta", static_cast<float>(in.delta));
    prog.set("depth", static_cast<float>(in.s.depth));
    prog.set("eps", static_cast<float>(in.s.extinction));
    r.h.bind_sampler(0);
    r.surface.bind_sampler(1);
    out.bind(GL_SHADER_STORAGE_BUFFER, 0);
    prog.dispatch(n, n);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

} // namespace pond::gl
