// surface.cpp: runs surface.glsl, the fused normals + Snell + Fresnel + F pass.
#include "passes.h"

namespace pond::gl {

void run_surface(gl_resources& r, const frame_inputs& in) {
    std::vector<std::string> defines;
    // The CPU evaluates Fresnel whenever the switch is on; with n1 = n2 it is
    // exactly 1, which is why the plan may call it off.
    if (in.plan.fresnel) defines.push_back("FRESNEL");
    if (in.plan.light_pattern) defines.push_back("PATTERN");
    // Double only where float's last ulp of Lt shows: paper's (Lt.e)^(n-1).
    const bool dbl = in.s.meth == method::paper;
    if (dbl) defines.push_back("DOUBLE");
    if (r.half_targets) defines.push_back("HALF_TARGETS");
    const program& prog = r.programs.get("surface", defines);
    prog.use();
    vec3 li = light_direction(in.s.light);
    prog.set("n", in.n);
    if (dbl) {
        prog.set_double("delta", in.delta);
        prog.set_double("li", li[0], li[1], li[2]);
        prog.set_double("n1", in.s.air_ior);
        prog.set_double("n2", in.s.water_ior);
        prog.set_double("e0", in.s.light.irradiance);
    } else {
        prog.set("delta", static_cast<float>(in.delta));
        prog.set("li", static_cast<float>(li[0]), static_cast<float>(li[1]), static_cast<float>(li[2]));
        prog.set("n1", static_cast<float>(in.s.air_ior));
        prog.set("n2", static_cast<float>(in.s.water_ior));
        prog.set("e0", static_cast<float>(in.s.light.irradiance));
    }
    r.h.bind_sampler(0);
    if (in.plan.light_pattern) r.pattern.bind_sampler(1);
    r.surface.bind_image(0, GL_WRITE_ONLY);
    prog.dispatch(in.n, in.n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

} // namespace pond::gl
