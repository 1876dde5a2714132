// output.cpp: see output.h.
#include "output.h"

namespace pond {

std::string view_format_error(view v, format fmt) {
    if (v == view::scene && fmt != format::png)
        return "format: the scene view is an 8-bit colour image, only png; got " + std::string(to_string(fmt));
    return {};
}

std::string encode_image(const rgb8_image& img, format fmt) {
    if (fmt != format::png) throw io_error(view_format_error(view::scene, fmt));
    if (img.empty()) throw io_error("scene view: no image");
    return encode_png_rgb8(img.width, img.height, img.rgb.data());
}

std::vector<std::uint8_t> ramp_index_view(const frame& f, view v, const display_desc& d) {
    if (v == view::scene) throw io_error("view scene: a colour image, it has no ramp index");
    if (v == view::caustics) return tone_index_caustics(f.e, f.e_flat, d);
    return tone_index_height(f.h, height_scale(f.h));
}

const ramp_palette& ramp_palette_for(view v, const display_desc& d) {
    if (v == view::scene) throw io_error("view scene: a colour image, it has no ramp");
    return v == view::caustics ? tone_ramp_tables(d.exposure, d.gamma).palette : height_palette();
}

std::string palette_bytes(const ramp_palette& p) {
    std::string out;
    out.reserve(p.size() * 3);
    for (const auto& c : p) out.append(reinterpret_cast<const char*>(c.data()), c.size());
    return out;
}

std::string encode_view(const frame& f, view v, format fmt, const display_desc& d) {
    if (v == view::scene)
        throw io_error("view scene: needs a scene and a camera; use render_scene_view() and encode_image()");
    const field& src = v == view::caustics ? f.e : f.h;
    const int n = src.n;
    if (fmt == format::npy) return encode_npy(src);
    if (fmt == format::png_index) return encode_png_grey8(n, n, ramp_index_view(f, v, d).data());
    if (v == view::caustics) {
        if (fmt == format::png) return encode_png_rgb8(n, n, tonemap_caustics(src, f.e_flat, d).data());
        return encode_png_grey16(n, n, grey16_from(src, f.e_flat).data());
    }
    const double scale = height_scale(src);
    if (fmt == format::png) return encode_png_rgb8(n, n, tonemap_height(src, scale).data());
    return encode_png_grey16(n, n, grey16_signed(src, scale).data());
}

} // namespace pond
