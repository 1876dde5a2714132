// gl_backend.cpp: the GL backend (gl_backend.h). One frame: make the plan on
// the host, run its passes in order (passes/), time each under the plan's
// name, read E back (or tone map on the GPU and read RGB8 back), and keep a
// flat pond's frame until something it depends on changes.
#include "gl_backend.h"

#include "context.h"
#include "core/methods.h"
#include "core/pattern.h"
#include "passes/passes.h"
#include "passes/scene_view.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>

namespace pond {

namespace {

// What a flat frame depends on: the scene without its clock and impulses
// (the same key as the CPU backend's).
std::string flat_key(const scene& s) {
    scene k = s;
    k.time = 0;
    k.impulses.clear();
    k.camera = {}; // the scene view's camera changes no caustic
    return to_json(k).dump();
}

std::string display_key(const display_desc& d) {
    return std::to_string(d.exposure) + "|" + std::to_string(d.gamma) + "|" +
           (d.stretch ? "1" : "0");
}

// The tone map's parameters for a display; with `stretch`, the p1 and p99
// percentiles of E taken on the host, as tonemap_caustics() takes them.
gl::tonemap_params tonemap_params_for(const display_desc& d, double e_flat, const field* e_host) {
    gl::tonemap_params p;
    p.e_flat = e_flat;
    p.exposure = d.exposure;
    p.gamma = d.gamma;
    if (d.stretch && e_host && !e_host->empty()) {
        const float inv = static_cast<float>(1.0 / (e_flat > 0 ? e_flat : 1.0));
        std::vector<float> v(e_host->v);
        auto at = [&](double q) {
            auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
            std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
            return v[k] * inv;
        };
        float p1 = at(0.01), p99 = at(0.99);
        if (p99 > p1) p.lo = p1, p.span = 0.5f * (p99 - p1);
    }
    return p;
}

} // namespace

struct gl_backend::impl {
    gl::egl_context ctx;
    gl::gl_resources res;
    bool timer_queries = false;
    bool float_atomics = false;
    std::string pattern_key; // what r.pattern holds; empty: nothing cached

    // A flat pond's frame, its E on the GPU, and its last tone-mapped image.
    std::optional<frame> flat_frame;
    std::string flat_frame_key;
    gl::buffer flat_e;
    std::vector<std::uint8_t> flat_rgb;
    std::string flat_rgb_key;

    // The scene view: the frame number whose E and h are in res.e and res.h
    // (0: none), and the view's own uploads and output.
    std::uint64_t serial = 0, resident = 0;
    gl::texture view_h, view_floor;
    gl::buffer view_e, view_out;

    impl() {
        timer_queries = !ctx.software() && gl::has_gl_extension("GL_ARB_timer_query");
        float_atomics = gl::has_gl_extension("GL_NV_shader_atomic_float");
        if (const char* half = std::getenv("POND_GL_HALF")) {
            const std::string v = half;
            if (v != "0" && v != "1" && !v.empty())
                throw std::runtime_error("POND_GL_HALF: must be 0 or 1 (RGBA16F targets), got '" + v + "'");
            res.half_targets = v == "1";
        }
        // Where the heightfield is summed: on llvmpipe the "GPU" is these same
        // cores, and the host's float32 SIMD evaluator is several times faster
        // than the shader there (docs/gl.md): sum on the host and upload.
        host_heightfield = ctx.software();
        if (const char* where = std::getenv("POND_GL_HEIGHTFIELD")) {
            const std::string v = where;
            if (v != "host" && v != "shader")
                throw std::runtime_error("POND_GL_HEIGHTFIELD: must be host or shader, got '" + v + "'");
            host_heightfield = v == "host";
        }
        if (const char* after = std::getenv("POND_GL_FAIL_AFTER")) {
            char* end = nullptr;
            long v = std::strtol(after, &end, 10);
            if (!*after || *end || v < 0)
                throw std::runtime_error("POND_GL_FAIL_AFTER: must be a whole number >= 0, got '" +
                                         std::string(after) + "'");
            fail_after = v;
        }
    }

    // Fault switch: after this many frames every render fails, as on a lost context.
    long fail_after = -1, frames_run = 0;
    bool host_heightfield = false; // sum h on the CPU and upload it (POND_GL_HEIGHTFIELD)

    frame run(const render_request& rq, const display_desc* d, std::vector<std::uint8_t>* rgb);
    void upload_pattern(const render_request& rq, const scene& s);
    void tonemap_and_read(int n, double e_flat, const display_desc& d, const gl::buffer& e,
                          const field* e_host, gl::pass_timer& t,
                          std::vector<std::uint8_t>& rgb);
};

void gl_backend::impl::upload_pattern(const render_request& rq, const scene& s) {
    std::string key = rq.pattern ? std::string()
                                 : s.light.pattern + "|" + std::to_string(s.grid) + "|" +
                                       std::to_string(s.width);
    if (!key.empty() && key == pattern_key && res.pattern.n() == s.grid) return;
    field ls = rq.pattern ? resample_pattern(*rq.pattern, s.grid) : make_pattern(s);
    if (ls.empty()) ls = field(s.grid, 1.0f);
    res.pattern.ensure(s.grid, GL_R32F);
    res.pattern.upload_r32f(ls.v.data());
    pattern_key = key;
}

void gl_backend::impl::tonemap_and_read(int n, double e_flat, const display_desc& d,
                                        const gl::buffer& e, const field* e_host,
                                        gl::pass_timer& t, std::vector<std::uint8_t>& rgb) {
    gl::tonemap_params p = tonemap_params_for(d, e_flat, e_host);
    t.begin("tonemap");
    gl::run_tonemap(res, n, p, e);
    t.end();
    t.begin("readback");
    rgb.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * 3);
    res.rgb.read(rgb.data(), rgb.size());
    t.end();
}

frame gl_backend::impl::run(const render_request& rq, const display_desc* d,
                            std::vector<std::uint8_t>* rgb) {
    if (fail_after >= 0 && frames_run >= fail_after)
        throw std::runtime_error("gl: the context is lost (fault switch POND_GL_FAIL_AFTER=" +
                                 std::to_string(fail_after) + ")");
    ++frames_run;
    ctx.make_current();
    scene s = rq.s;
    if (rq.heightfield) s.grid = rq.heightfield->n;
    if (s.grid < 1) throw std::invalid_argument("grid: must be >= 1");
    if (s.meth == method::reference)
        throw std::runtime_error("method reference runs on the CPU backend only");

    wave_sources src;
    if (!rq.heightfield) src = collect_wave_sources(s);
    frame f;
    double bound = -1; // |h| bound of a given heightfield, as the CPU backend takes it
    if (rq.heightfield)
        for (float x : rq.heightfield->v) bound = std::max(bound, static_cast<double>(std::fabs(x)));
    f.plan = make_plan(s, src, rq.heightfield != nullptr, bound);
    if (res.half_targets) f.stats["gl_targets"] = "rgba16f";
    if (rq.pattern) f.plan.light_pattern = s.effects.light_pattern;
    const int n = s.grid;
    const std::size_t cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    gl::pass_timer t(timer_queries);

    std::string key;
    if (f.plan.flat && !rq.pattern) {
        key = flat_key(s);
        if (flat_frame && flat_frame_key == key) {
            frame out = *flat_frame;
            out.plan = f.plan;
            out.reused = true;
            out.times.clear();
            if (rgb) {
                std::string dk = display_key(*d);
                if (dk != flat_rgb_key) {
                    tonemap_and_read(n, out.e_flat, *d, flat_e, &out.e, t, flat_rgb);
                    flat_rgb_key = dk;
                    for (auto& [name, ms] : t.collect()) out.times.push_back({name, ms});
                }
                *rgb = flat_rgb;
                out.e = field();
                out.h = field();
            }
            return out;
        }
    }

    resident = 0; // the passes below overwrite res.e and res.h
    const double delta = s.width / n;
    const flat_surface fl = flat(s);
    f.e_flat = fl.e_flat;
    static const field empty_field;
    static const surface_terms empty_st;
    method_inputs host{s,  rq.heightfield ? *rq.heightfield : empty_field,
                       empty_st, empty_field, fl, f.plan.lobe, delta, f.plan.absorption,
                       f.plan.normalise_footprints};
    gl::frame_inputs in{s, f.plan, src, fl, n, delta, host};

    res.h.ensure(n, GL_R32F);
    res.surface.ensure(n, res.half_targets ? GL_RGBA16F : GL_RGBA32F);
    res.e.ensure(cells * sizeof(float));
    bool h_ready = false, pattern_ready = false;
    std::optional<exact_window> window;
    auto zero_h = [&] { // a flat pond has no heightfield pass
        std::vector<float> zero(cells, 0.0f);
        res.h.upload_r32f(zero.data());
        h_ready = true;
    };

    for (const pass_desc& pass : f.plan.passes) {
        const std::string& name = pass.name;
        if (name == "heightfield") {
            t.begin(name);
            heightfield_work work;
            if (rq.heightfield) {
                res.h.upload_r32f(rq.heightfield->v.data());
            } else if (host_heightfield) {
                field h = compute_heightfield(s, src, heightfield_precision::float32, &work);
                res.h.upload_r32f(h.v.data());
            } else {
                gl::run_heightfield(res, in);
            }
            t.end();
            h_ready = true;
            if (!rq.heightfield && !host_heightfield) // counted on the host, outside the pass's time
                work = {static_cast<double>(src.reaching) * n * n, heightfield_terms(s, src)};
            if (!rq.heightfield)
                f.stats["heightfield"] = {{"source_cells", work.source_cells},
                                          {"evaluated", work.evaluated},
                                          {"precision", "float32"},
                                          {"simd", host_heightfield ? std::string("host ") + heightfield_simd()
                                                                    : std::string("shader")}};
        } else if (name == "pattern") {
            t.begin(name);
            upload_pattern(rq, s);
            t.end();
            pattern_ready = true;
        } else if (name == "surface") {
            if (!h_ready) zero_h();
            if (f.plan.light_pattern && !pattern_ready) { // a pattern the plan did not list
                t.begin("pattern");
                upload_pattern(rq, s);
                t.end();
                pattern_ready = true;
            }
            t.begin(name);
            gl::run_surface(res, in);
            t.end();
        } else if (name == "exact.normalise" || name == "exact") {
            if (!float_atomics)
                throw std::runtime_error(
                    "gl: exact needs GL_NV_shader_atomic_float, which this driver lacks");
            t.begin(name);
            if (!window) window = gl::exact_window_gl(res, in);
            if (name == "exact") gl::run_exact(res, in, *window);
            else gl::run_exact_normalise(res, in, *window);
            t.end();
            if (name == "exact")
                f.stats["exact_window"] = {{"gl_pass", res.exact_gather ? "gather" : "deposit"},
                                           {"radius_cells", window->radius},
                                           {"lobe_radius_m", window->lobe_radius},
                                           {"max_displacement_m", window->max_displacement}};
        } else if (name == "splat.deposit") {
            if (!float_atomics)
                throw std::runtime_error(
                    "gl: splat needs GL_NV_shader_atomic_float, which this driver lacks");
            t.begin(name);
            gl::run_splat_deposit(res, in, f.plan.has("splat.blur"));
            t.end();
        } else if (name == "splat.blur") {
            t.begin(name);
            gl::run_splat_blur(res, in);
            t.end();
        } else if (name == "paper.convolve") {
            t.begin(name);
            gl::run_paper(res, in);
            t.end();
        } else if (name == "paper8") {
            t.begin(name);
            if (!h_ready) zero_h();
            if (f.plan.light_pattern && !pattern_ready) upload_pattern(rq, s);
            const paper8_tables tables = make_paper8_tables(host, src);
            gl::run_paper8(res, in, tables);
            t.end();
            f.stats["paper8"] = {{"h_bound", tables.h_bound},
                                 {"g_bound", tables.g_bound},
                                 {"f_bound", tables.f_bound},
                                 {"e_bound", tables.e_bound}};
        } else if (name == "reference") {
            throw std::runtime_error("method reference runs on the CPU backend only");
        } else {
            throw std::logic_error("gl: the plan's pass '" + name + "' has no GL implementation");
        }
    }
    gl::check_gl("the frame's passes");
    f.serial = ++serial;
    resident = h_ready ? f.serial : 0;

    // A flat frame is kept whole (E on the host and on the GPU) for reuse.
    const bool read_e = !rgb || !key.empty() || d->stretch;
    if (read_e) {
        t.begin("readback");
        f.e = field(n);
        res.e.read(f.e.v.data(), cells * sizeof(float));
        if (!rgb) {
            f.h = field(n);
            glBindTexture(GL_TEXTURE_2D, res.h.id());
            glPixelStorei(GL_PACK_ALIGNMENT, 4);
            glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, f.h.v.data());
        }
        t.end();
    }
    if (rgb) tonemap_and_read(n, f.e_flat, *d, res.e, &f.e, t, *rgb);
    gl::check_gl("the frame's read back");
    for (auto& [name, ms] : t.collect()) f.times.push_back({name, ms});

    if (!key.empty()) {
        if (f.h.empty()) f.h = field(n, 0.0f);
        flat_e.ensure(cells * sizeof(float));
        glBindBuffer(GL_COPY_READ_BUFFER, res.e.id());
        glBindBuffer(GL_COPY_WRITE_BUFFER, flat_e.id());
        glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0,
                            static_cast<GLsizeiptr>(cells * sizeof(float)));
        flat_frame = f;
        flat_frame_key = key;
        flat_rgb_key.clear();
        if (rgb) {
            flat_rgb = *rgb;
            flat_rgb_key = display_key(*d);
        }
    }
    if (rgb) {
        f.e = field();
        f.h = field();
    }
    return f;
}

gl_backend::gl_backend() : impl_(std::make_unique<impl>()) {}
gl_backend::~gl_backend() {
    // The resources are deleted by name in whatever context is current: make
    // it ours, or a second backend on this thread deletes the first one's.
    try {
        impl_->ctx.make_current();
    } catch (...) {
    }
}

std::string gl_backend::renderer() const { return impl_->ctx.renderer(); }

frame gl_backend::render(const render_request& rq) { return impl_->run(rq, nullptr, nullptr); }

frame gl_backend::render_rgb8(const render_request& rq, const display_desc& d,
                              std::vector<std::uint8_t>& rgb) {
    return impl_->run(rq, &d, &rgb);
}

rgb8_image gl_backend::render_scene_view(const frame& f, const scene& s, const camera_desc& c,
                                         view_size size, const display_desc& d) {
    impl& m = *impl_;
    m.ctx.make_current();
    const bool resident = f.serial != 0 && f.serial == m.resident;
    const gl::texture* h = &m.res.h;
    const gl::buffer* e = &m.res.e;
    field h_host; // for the view's bound on |h| when f carries no h
    if (!resident) {
        if (f.e.empty() || f.h.empty())
            throw std::invalid_argument("scene view: the frame carries no E and h to view");
        m.view_h.ensure(f.h.n, GL_R32F);
        m.view_h.upload_r32f(f.h.v.data());
        m.view_e.upload(f.e.v.data(), f.e.size() * sizeof(float));
        h = &m.view_h, e = &m.view_e;
    } else if (f.h.empty()) {
        h_host = field(m.res.h.n());
        glBindTexture(GL_TEXTURE_2D, m.res.h.id());
        glPixelStorei(GL_PACK_ALIGNMENT, 4);
        glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, h_host.v.data());
    }
    const int n = h->n();
    const view_setup v = make_view_setup(s, c, f.h.empty() ? h_host : f.h, size);
    gl::tonemap_params p = tonemap_params_for(d, f.e_flat, &f.e);
    gl::run_tonemap(m.res, n, p, *e);
    gl::run_scene_view(m.res, v, *h, m.res.rgb, m.view_floor, m.view_out);
    std::vector<std::uint32_t> rgba(static_cast<std::size_t>(v.width) * v.height);
    m.view_out.read(rgba.data(), rgba.size() * sizeof(std::uint32_t));
    gl::check_gl("the scene view");
    rgb8_image img;
    img.width = v.width, img.height = v.height;
    img.rgb.resize(rgba.size() * 3);
    for (std::size_t k = 0; k < rgba.size(); ++k) {
        img.rgb[3 * k] = static_cast<std::uint8_t>(rgba[k] & 0xff);
        img.rgb[3 * k + 1] = static_cast<std::uint8_t>((rgba[k] >> 8) & 0xff);
        img.rgb[3 * k + 2] = static_cast<std::uint8_t>((rgba[k] >> 16) & 0xff);
    }
    return img;
}

std::unique_ptr<backend> make_gl_backend() { return std::make_unique<gl_backend>(); }

std::vector<std::string> list_egl_devices() { return gl::egl_devices(); }

} // namespace pond
