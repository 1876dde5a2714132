// encode.cpp: one frame view to bytes, shared by every front end.
#include "image.h"

#include <algorithm>
#include <cmath>

namespace pond {

bool parse_format(std::string_view s, format& out) {
    if (s == "png") out = format::png;
    else if (s == "png16") out = format::png16;
    else if (s == "npy") out = format::npy;
    else return false;
    return true;
}

std::string_view to_string(format f) {
    switch (f) {
    case format::png: return "png";
    case format::png16: return "png16";
    case format::npy: return "npy";
    }
    return "?";
}

std::string_view content_type(format f) { return f == format::npy ? "application/x-npy" : "image/png"; }

bool parse_view(std::string_view s, view& out) {
    if (s == "caustics") out = view::caustics;
    else if (s == "height") out = view::height;
    else if (s == "scene") out = view::scene;
    else return false;
    return true;
}

std::string_view to_string(view v) {
    switch (v) {
    case view::caustics: return "caustics";
    case view::height: return "height";
    case view::scene: return "scene";
    }
    return "?";
}

std::string view_format_error(view v, format fmt) {
    if (v == view::scene && fmt != format::png)
        return "format: the scene view is an 8-bit colour image, only png; got " + std::string(to_string(fmt));
    return {};
}

rgb8_image render_scene_view_cpu(const frame& f, const scene& s, const camera_desc& c, view_size size,
                                 const display_desc& d) {
    if (f.e.empty() || f.h.empty() || f.e.n != f.h.n)
        throw io_error("scene view: the frame carries no E and h to view");
    const std::vector<std::uint8_t> floor = tonemap_caustics(f.e, f.e_flat, d);
    const view_setup v = make_view_setup(s, c, f.h, size);
    return to_rgb8(trace_view(v, f.h, floor.data()), v.width, v.height);
}

std::string encode_image(const rgb8_image& img, format fmt) {
    if (fmt != format::png) throw io_error(view_format_error(view::scene, fmt));
    if (img.empty()) throw io_error("scene view: no image");
    return encode_png_rgb8(img.width, img.height, img.rgb.data());
}

double height_scale(const field& h) {
    float peak = 0;
    for (float x : h.v)
        if (std::isfinite(x)) peak = std::max(peak, std::fabs(x));
    return std::max(static_cast<double>(peak), 1e-9);
}

std::string encode_view(const frame& f, view v, format fmt, const display_desc& d) {
    if (v == view::scene)
        throw io_error("view scene: needs a scene and a camera; use render_scene_view() and encode_image()");
    const field& src = v == view::caustics ? f.e : f.h;
    const int n = src.n;
    if (fmt == format::npy) return encode_npy(src);
    if (v == view::caustics) {
        if (fmt == format::png) return encode_png_rgb8(n, n, tonemap_caustics(src, f.e_flat, d).data());
        return encode_png_grey16(n, n, grey16_from(src, f.e_flat).data());
    }
    double scale = height_scale(src);
    if (fmt == format::png) return encode_png_rgb8(n, n, tonemap_height(src, scale).data());
    std::vector<std::uint16_t> g(src.size());
    for (std::size_t k = 0; k < g.size(); ++k)
        g[k] = static_cast<std::uint16_t>(std::clamp(std::round((src.v[k] / scale + 1.0) * 32767.5), 0.0, 65535.0));
    return encode_png_grey16(n, n, g.data());
}

} // namespace pond
