// paper8.cpp: the seed's 8-bit hardware experiment on the GPU: h stored in
// 8 bits, passes 1-5 into RGBA8, then paper's convolution reading them.
#include "passes.h"

namespace pond::gl {

void run_paper8(gl_resources& r, const frame_inputs& in, const paper8_tables& t) {
    const int n = in.n;
    r.h8.ensure(n, GL_R8);
    r.terms8.ensure(n, GL_RGBA8);
    const float hb = static_cast<float>(t.h_bound);

    std::vector<float> tables(1280);
    for (int k = 0; k < 256; ++k) {
        tables[static_cast<std::size_t>(k)] = t.inv_len[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(256 + k)] = t.transmission[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(512 + k)] = t.refract[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(768 + k)] = t.power[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(1024 + k)] = static_cast<float>(k) / 255.0f;
    }
    r.tables8.upload(tables.data(), tables.size() * sizeof(float));
    r.tables8.bind(GL_SHADER_STORAGE_BUFFER, 0);

    const program& store = r.programs.get("paper8", {"STORE_H"});
    store.use();
    store.set("n", n);
    store.set("h_bound", hb);
    r.h.bind_sampler(0);
    r.h8.bind_image(0, GL_WRITE_ONLY);
    store.dispatch(n, n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);


    std::vector<std::string> defines{"TERMS"};
    if (in.plan.light_pattern) defines.push_back("PATTERN");
    const program& terms = r.programs.get("paper8", defines);
    terms.use();
    const vec3 li = light_direction(in.s.light);
    const vec3& e = in.fl.r.lt;
    terms.set("n", n);
    terms.set("h_bound", hb);
    terms.set_double("delta", in.delta);
    terms.set("g_bound", static_cast<float>(t.g_bound));
    terms.set("f_bound", static_cast<float>(t.f_bound));
    terms.set("eta", static_cast<float>(in.s.air_ior / in.s.water_ior));
    terms.set("li", static_cast<float>(li[0]), static_cast<float>(li[1]),
              static_cast<float>(li[2]));
    terms.set("e_hat", static_cast<float>(e[0]), static_cast<float>(e[1]),
              static_cast<float>(e[2]));
    r.h8.bind_sampler(0);
    if (in.plan.light_pattern) r.pattern.bind_sampler(1);
    r.terms8.bind_image(0, GL_WRITE_ONLY);
    terms.dispatch(n, n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);

    r.tables8.bind(GL_SHADER_STORAGE_BUFFER, 2);
    run_paper_convolve(r, in, make_paper_kernel(in.host), r.terms8, &t);
}

} // namespace pond::gl
