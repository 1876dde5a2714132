// frame_encoder.cpp: see frame_encoder.h.
#include "frame_encoder.h"

#include "metrics.h"
#include "protocol.h"
#include "output.h"
#include "scene_view.h"

#include <algorithm>
#include <chrono>

namespace pond {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

} // namespace

shared_msg encode_frame(backend& b, const frame& f, const scene& s, view v, int size, const camera_desc& cam,
                        const nlohmann::json& meta) {
    auto t0 = std::chrono::steady_clock::now();
    const std::string backend = b.name();
    if (v == view::scene) {
        // The 3D view: the GL pass on the frame still on the GPU, or the CPU tracer.
        view_size vs;
        if (size) vs = {size, std::max(min_view_side, size * 3 / 4)};
        rgb8_image img = render_scene_view(b, f, s, cam, vs);
        nlohmann::json m = meta;
        m["width"] = img.width;
        m["height"] = img.height;
        m["format"] = "png";
        m["view"] = "scene";
        m["backend"] = backend;
        m["camera"] = to_json(cam);
        auto out = std::make_shared<const std::string>(pack_frame(m, encode_image(img, format::png)));
        server_metrics().frame_encoded(ms_since(t0));
        return out;
    }
    if (v == view::height && f.h.empty()) v = view::caustics;
    const field& src = v == view::height ? f.h : f.e;
    std::string png;
    if (size == src.n) {
        png = encode_view(f, v, format::png); // the CLI's and REST's encoder
    } else {
        std::vector<std::uint8_t> rgb;
        if (v == view::caustics) {
            rgb = tonemap_caustics(src, f.e_flat, display_desc{});
        } else {
            rgb = tonemap_height(src, height_scale(src)); // encode_view's scale
        }
        rgb = resize_rgb8(rgb, src.n, size);
        png = encode_png_rgb8(size, size, rgb.data());
    }
    nlohmann::json m = meta;
    m["width"] = size;
    m["height"] = size;
    m["format"] = "png";
    m["view"] = std::string(to_string(v));
    m["backend"] = backend;
    auto out = std::make_shared<const std::string>(pack_frame(m, png));
    server_metrics().frame_encoded(ms_since(t0));
    return out;
}

} // namespace pond
