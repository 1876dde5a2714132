// scene_view.cpp: runs scene_view.glsl: the scene view (render/core/view.h)
// from the heightfield texture and the packed RGB8 floor texture (the tone
// map pass's output) into RGBA8 per pixel, read back as RGB8.
#include "scene_view.h"

#include <algorithm>
#include <cstdint>

namespace pond::gl {

namespace {
void set3(const program& p, const char* u, const std::array<double, 3>& v) {
    p.set(u, static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
}
} // namespace

void run_scene_view(gl_resources& r, const view_setup& v, const texture& h, const buffer& floor_rgb,
                    texture& floor, buffer& first, buffer& list, buffer& out) {
    // The tone map's packed RGB8 is an RGB image already: unpack it into a texture.
    glMemoryBarrier(GL_PIXEL_BUFFER_BARRIER_BIT);
    floor.ensure(h.n(), GL_RGBA8);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, floor_rgb.id());
    glBindTexture(GL_TEXTURE_2D, floor.id());
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, h.n(), h.n(), GL_RGB, GL_UNSIGNED_BYTE, nullptr);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    first.ensure(static_cast<std::size_t>(v.width) * v.height * 4);
    out.ensure(static_cast<std::size_t>(v.width) * v.height * 4);
    // The first pass (one ray a pixel) into `first`, then RESOLVE into `out`:
    // the same uniforms, the pixels that stand out traced again.
    auto run = [&](const program& p, const buffer* src, buffer& dst, int nx, int ny) {
        p.use();
        glUniform2i(p.loc("size"), v.width, v.height);
        p.set("n", v.n);
        set3(p, "eye", v.eye);
        set3(p, "fwd", v.forward);
        set3(p, "right_v", v.right);
        set3(p, "up_v", v.up);
        set3(p, "sun", v.sun);
        p.set("tan_half", static_cast<float>(v.tan_half_fov));
        p.set("aspect", static_cast<float>(v.aspect));
        p.set("pix", static_cast<float>(2 * v.tan_half_fov / std::max(v.height, 1)));
        p.set("W", static_cast<float>(v.width_m));
        p.set("D", static_cast<float>(v.depth));
        p.set("delta", static_cast<float>(v.delta));
        p.set("hb", static_cast<float>(v.h_bound));
        p.set("zr", static_cast<float>(v.rim_height));
        p.set("rim", static_cast<float>(v.rim_width));
        p.set("cutaway", v.cutaway ? 1 : 0);
        glUniform4i(p.loc("walls"), v.wall[0], v.wall[1], v.wall[2], v.wall[3]);
        p.set("n1", static_cast<float>(v.n1));
        p.set("n2", static_cast<float>(v.n2));
        p.set("fresnel", v.fresnel ? 1 : 0);
        p.set("extinction", static_cast<float>(v.extinction));
        p.set("max_steps", v.max_steps);
        p.set("light_arrow", v.light_arrow ? 1 : 0);
        set3(p, "arrow_tip", v.arrow_tip);
        h.bind_sampler(0);
        floor.bind_sampler(1);
        if (src) src->bind(GL_SHADER_STORAGE_BUFFER, 3);
        dst.bind(GL_SHADER_STORAGE_BUFFER, 2);
        p.dispatch(nx, ny);
    };
    run(r.programs.get("scene_view"), nullptr, first, v.width, v.height);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    // CLASSIFY copies `first` into `out` and lists the pixels that stand out;
    // RESOLVE traces those again (scene_view.glsl).
    const std::uint32_t zero = 0;
    list.ensure((static_cast<std::size_t>(v.width) * v.height + 1) * 4);
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, list.id());
    glBufferSubData(GL_SHADER_STORAGE_BUFFER, 0, 4, &zero);
    list.bind(GL_SHADER_STORAGE_BUFFER, 4);
    run(r.programs.get("scene_view", {"CLASSIFY"}), &first, out, v.width, v.height);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    std::uint32_t count = 0;
    list.read(&count, 4);
    if (count > 0) {
        const program& resolve = r.programs.get("scene_view", {"RESOLVE"});
        resolve.use();
        resolve.set("count", static_cast<int>(count));
        run(resolve, &first, out, 64, static_cast<int>((count + 63) / 64));
    }
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
}

} // namespace pond::gl
