// render_cmd.cpp: `pond render` and `pond plan`.
#include "commands.h"
#include "scene_args.h"

#include "core/heightfield.h"
#include "core/plan.h"
#include "io/image.h"
#include "output.h"
#include "scene_view.h"
#include "select.h"

#include <chrono>

#include <cstdio>
#include <nlohmann/json.hpp>

namespace pond::cli {

namespace {

std::string extension_of(const std::string& path) {
    auto dot = path.rfind('.');
    auto slash = path.rfind('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    return path.substr(dot + 1);
}

} // namespace

scene_args parse_scene_args(const args& a, const std::vector<std::string>& extra_flags,
                            const std::vector<std::string>& extra_options) {
    scene_args out;
    nlohmann::json j = nlohmann::json::object();
    auto need = [&](std::size_t& k) -> const std::string& {
        if (k + 1 >= a.size()) throw usage_error(a[k] + " needs a value");
        return a[++k];
    };
    for (std::size_t k = 0; k < a.size(); ++k) {
        const std::string& o = a[k];
        if (o == "--scene") {
            std::string text = read_file(need(k), 16u << 20);
            j = nlohmann::json::parse(text);
            if (!j.is_object()) throw scene_error("", "a scene file must hold a JSON object");
        } else if (o == "--set") set_scene_value(j, need(k));
        else if (o == "--method") j["method"] = need(k);
        else if (o == "--time") {
            const std::string& t = need(k);
            nlohmann::json v = nlohmann::json::parse(t, nullptr, false);
            j["time"] = v.is_discarded() ? nlohmann::json(t) : v;
        } else if (o == "--heightfield") out.heightfield_path = need(k);
        else if (o == "--backend") out.backend = need(k);
        else {
            bool known = false;
            for (const std::string& f : extra_flags)
                if (o == f) out.flags.insert(o), known = true;
            for (const std::string& f : extra_options)
                if (o == f) out.options[o] = need(k), known = true;
            if (!known) throw usage_error("unknown option '" + o + "'");
        }
    }
    parse_options po;
    po.allow_pattern_files = true;
    out.s = parse_scene(j, po);
    const std::string& pat = out.s.light.pattern;
    if (pat.size() > 4 && pat.compare(pat.size() - 4, 4, ".npy") == 0) {
        out.pattern = decode_npy(read_file(pat));
        out.s.light.pattern = "file";
    }
    if (!out.heightfield_path.empty()) {
        out.heightfield = decode_npy(read_file(out.heightfield_path));
        out.s.grid = out.heightfield->n;
    }
    return out;
}

render_request scene_args::request() const {
    render_request rq;
    rq.s = s;
    rq.heightfield = heightfield ? &*heightfield : nullptr;
    rq.pattern = pattern ? &*pattern : nullptr;
    return rq;
}

int render_command(const args& a) {
    scene_args sa = parse_scene_args(a, {"--stretch"}, {"--out", "--view", "--format", "--exposure", "--gamma", "--size"});
    auto opt = [&](const std::string& k, const std::string& def) {
        auto it = sa.options.find(k);
        return it == sa.options.end() ? def : it->second;
    };
    std::string out = opt("--out", "");
    if (out.empty()) throw usage_error("render needs --out FILE");
    view v;
    if (!parse_view(opt("--view", "caustics"), v))
        throw usage_error("--view: must be caustics, height or scene, got '" + opt("--view", "") + "'");
    std::string ext = extension_of(out);
    format fmt;
    std::string fmt_name = opt("--format", ext == "npy" ? "npy" : "png");
    if (!parse_format(fmt_name, fmt))
        throw usage_error("--format: must be png, png16, png-index or npy, got '" + fmt_name + "'");
    display_desc d;
    try {
        d.exposure = std::stod(opt("--exposure", "1"));
        d.gamma = std::stod(opt("--gamma", "2.2"));
    } catch (const std::exception&) {
        throw usage_error("--exposure and --gamma take numbers");
    }
    if (!(d.exposure > 0 && d.exposure < 1e6)) throw usage_error("--exposure: must be in (0, 1e6)");
    if (!(d.gamma > 0.1 && d.gamma < 10)) throw usage_error("--gamma: must be in (0.1, 10)");
    d.stretch = sa.flags.count("--stretch") > 0;
    if (std::string e = view_format_error(v, fmt); !e.empty()) throw usage_error("--" + e);
    view_size vs; // the scene view's size, WxH
    if (auto sz = opt("--size", ""); !sz.empty()) {
        auto parsed = parse_view_size(sz);
        if (!parsed) throw usage_error(view_size_error("--size", sz));
        vs = *parsed;
    }

    backend_choice bc = make_backend(sa.backend);
    if (!bc.note.empty()) std::fprintf(stderr, "pond: %s\n", bc.note.c_str());
    frame f = bc.chosen->render(sa.request());
    std::string bytes;
    if (v == view::scene) {
        auto t0 = std::chrono::steady_clock::now();
        rgb8_image img = render_scene_view(*bc.chosen, f, sa.s, sa.s.camera, vs, d);
        double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::fprintf(stderr, "pond: scene view %dx%d on %s: %.1f ms\n", img.width, img.height,
                     bc.chosen->name().c_str(), ms);
        bytes = encode_image(img, fmt);
    } else {
        bytes = encode_view(f, v, fmt, d);
    }
    write_file_atomic(out, bytes);
    std::fprintf(stderr, "pond: %s %dx%d on %s (%s), %.1f ms: wrote %s (%zu bytes)\n",
                 std::string(to_string(sa.s.meth)).c_str(), f.e.n, f.e.n, bc.chosen->name().c_str(),
                 bc.chosen->renderer().c_str(), f.total_ms(), out.c_str(), bytes.size());
    return 0;
}

int plan_command(const args& a) {
    scene_args sa = parse_scene_args(a, {}, {});
    wave_sources src;
    if (!sa.heightfield) src = collect_wave_sources(sa.s);
    render_plan p = make_plan(sa.s, src, sa.heightfield.has_value());
    if (sa.pattern) p.light_pattern = sa.s.effects.light_pattern;
    std::printf("%s\n", p.to_json().dump(2).c_str());
    return 0;
}

} // namespace pond::cli
