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

nlohmann::json ramps_json() {
    return {{"caustics", base64_encode(palette_bytes(ramp_palette_for(view::caustics)))},
            {"height", base64_encode(palette_bytes(ramp_palette_for(view::height)))}};
}

shared_msg encode_frame(backend& b, const frame& f, const scene& s, view v, int size, const camera_desc& cam,
                        frame_encoding enc, const nlohmann::json& meta) {
    auto t0 = std::chrono::steady_clock::now();
    const std::string backend = b.name();
    if (v == view::scene) {
        // The 3D view: the GL pass on the frame still on the GPU, or the CPU
        // tracer. On a software GL (llvmpipe) the CPU tracer, its twin, is
        // the faster: 25 against 44 ms at 512 x 384 (docs/scene-view.md).
        view_size vs;
        if (size) vs = {size, std::max(min_view_side, size * 3 / 4)};
        const bool cpu_tracer = b.on_cpu() && !f.e.empty() && !f.h.empty();
        rgb8_image img = cpu_tracer ? render_scene_view_cpu(f, s, cam, vs) : render_scene_view(b, f, s, cam, vs);
        nlohmann::json m = meta;
        m["width"] = img.width;
        m["height"] = img.height;
        m["format"] = "png";
        m["encoding"] = "rgb";
        m["view"] = "scene";
        m["backend"] = backend;
        m["camera"] = to_json(cam);
        auto out = std::make_shared<const std::string>(pack_frame(m, encode_image(img, format::png)));
        server_metrics().frame_encoded(ms_since(t0));
        server_metrics().frame_bytes("rgb", out->size());
        return out;
    }
    if (v == view::height && f.h.empty()) v = view::caustics;
    const field& src = v == view::height ? f.h : f.e;
    std::string png;
    if (enc == frame_encoding::rgb && size == src.n) {
        png = encode_view(f, v, format::png); // the CLI's and REST's encoder
    } else {
        // The index on the host from the frame's field, as encode_view's png
        // tone maps it (either backend); a resize interpolates positions on
        // the ramp, so rgb at any size is still palette[index].
        std::vector<std::uint8_t> index = ramp_index_view(f, v);
        if (size != src.n) index = resize_grey8(index, src.n, size);
        if (enc == frame_encoding::ramp8) png = encode_png_grey8(size, size, index.data());
        else png = encode_png_rgb8(size, size, expand_ramp(index, ramp_palette_for(v)).data());
    }
    nlohmann::json m = meta;
    m["width"] = size;
    m["height"] = size;
    m["format"] = "png";
    m["encoding"] = std::string(to_string(enc));
    m["view"] = std::string(to_string(v));
    m["backend"] = backend;
    auto out = std::make_shared<const std::string>(pack_frame(m, png));
    server_metrics().frame_encoded(ms_since(t0));
    server_metrics().frame_bytes(std::string(to_string(enc)), out->size());
    return out;
}

} // namespace pond
