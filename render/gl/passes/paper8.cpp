// paper8.cpp: the seed's 8-bit hardware experiment on the GPU, mirroring
// render/core/paper8.cpp: h stored in 8 bits, passes 1-5 into f_j (the
// decoded 8-bit values, RGBA32F), then paper's convolution reading them and
// storing E in 8 bits.
#include "passes.h"

namespace pond::gl {

void run_paper8(gl_resources& r, const frame_inputs& in, const paper8_tables& t) {
    const int n = in.n;
    r.h8.ensure(n, GL_R32F);
    r.terms.ensure(n, GL_RGBA32F);
    const float hb = static_cast<float>(t.h_bound);

    std::vector<float> tables(1280 + 255);
    for (int k = 0; k < 256; ++k) {
        tables[static_cast<std::size_t>(k)] = t.inv_len[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(256 + k)] = t.transmission[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(512 + k)] = t.refract[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(768 + k)] = t.power[static_cast<std::size_t>(k)];
        tables[static_cast<std::size_t>(1024 + k)] = static_cast<float>(k) / 255.0f; // quantise8
    }
    for (int k = 0; k < 255; ++k) // store_signed's levels, as paper8.cpp divides
        tables[static_cast<std::size_t>(1280 + k)] = (static_cast<float>(k) - 127.0f) / 127.0f;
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
    const vec3 li3 = light_direction(in.s.light);
    const paper_kernel k = make_paper_kernel(in.host);
    const float li[3] = {static_cast<float>(li3[0]), static_cast<float>(li3[1]),
                         static_cast<float>(li3[2])};
    const float e[3] = {static_cast<float>(k.e_hat[0]), static_cast<float>(k.e_hat[1]),
                        static_cast<float>(k.e_hat[2])};
    terms.set("n", n);
    terms.set("h_bound", hb);
    terms.set_double("delta", static_cast<double>(static_cast<float>(in.delta)));
    terms.set("g_bound", static_cast<float>(t.g_bound));
    terms.set("f_bound", static_cast<float>(t.f_bound));
    terms.set("eta", static_cast<float>(in.s.air_ior / in.s.water_ior));
    terms.set("li", li[0], li[1], li[2]);
    terms.set("e_hat", e[0], e[1], e[2]);
    terms.set("li_e", li[0] * e[0] + li[1] * e[1] + li[2] * e[2]);
    r.h8.bind_sampler(0);
    if (in.plan.light_pattern) r.pattern.bind_sampler(1);
    r.terms.bind_image(0, GL_WRITE_ONLY);
    terms.dispatch(n, n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT);

    r.tables8.bind(GL_SHADER_STORAGE_BUFFER, 2);
    run_paper_convolve(r, in, k, r.terms, &t);
}

} // namespace pond::gl
