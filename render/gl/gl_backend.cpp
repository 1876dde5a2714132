// gl_backend.cpp: the GL backend (gl_backend.h). The frame driver
// (core/frame_driver.h) makes the plan, keeps a flat pond's frame and times
// each pass; here each pass runs on the GPU (passes/), then E is read back (or
// tone mapped on the GPU and read back as RGB8), and a kept frame's E is
// copied on the GPU so that a new display needs no passes.
#include "gl_backend.h"

#include "context.h"
#include "core/frame_driver.h"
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

std::string display_key(const display_desc& d) {
    return std::to_string(d.exposure) + "|" + std::to_string(d.gamma) + "|" +
           (d.stretch ? "1" : "0");
}

// The tone map's parameters for a display; with `stretch`, the p1 and p99
// percentiles of E taken on the host (tone_window_for, as tonemap_caustics does).
gl::tonemap_params tonemap_params_for(const display_desc& d, double e_flat, const field& e_host) {
    const tone_window w = tone_window_for(e_host, e_flat, d);
    gl::tonemap_params p;
    p.e_flat = e_flat;
    p.exposure = d.exposure;
    p.gamma = d.gamma;
    p.lo = w.lo, p.span = w.span;
    return p;
}

} // namespace

// The GL passes of one frame (frame_driver.h), on the backend's context.
struct gl_backend::impl final : frame_passes {
    gl::egl_context ctx;
    gl::gl_resources res;
    bool timer_queries = false;
    bool float_atomics = false;
    std::string pattern_key; // what r.pattern holds; empty: nothing cached

    frame_driver driver;
    // A flat pond's E on the GPU (the driver keeps its frame), and its last
    // tone-mapped image.
    gl::buffer flat_e;
    std::vector<std::uint8_t> flat_rgb;
    std::string flat_rgb_key;

    // The scene view: the frame number whose E and h are in res.e and res.h
    // (0: none), and the view's own uploads and output.
    std::uint64_t serial = 0, resident = 0;
    gl::texture view_h, view_floor;
    gl::buffer view_e, view_first, view_list, view_out;

    // This call's output: E as floats, or (rgb set) RGB8 tone-mapped with d.
    const display_desc* d = nullptr;
    std::vector<std::uint8_t>* rgb = nullptr;
    // The frame in the making: its inputs, its pass clock, what is on the GPU.
    std::optional<method_inputs> host;
    std::optional<gl::frame_inputs> in;
    std::optional<gl::pass_timer> timer;
    bool h_ready = false;
    std::optional<exact_window> window;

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

    frame run_frame(const render_request& rq, const display_desc* d, std::vector<std::uint8_t>* rgb);
    void upload_pattern(const render_request& rq, const scene& s);
    void tonemap_and_read(int n, double e_flat, const display_desc& d, const gl::buffer& e,
                          const field& e_host, gl::pass_timer& t, std::vector<std::uint8_t>& rgb);
    void zero_h(int n); // a flat pond has no heightfield pass

    // frame_passes
    void check(const scene& s) override {
        if (s.meth == method::reference)
            throw std::runtime_error("method reference runs on the CPU backend only");
    }
    void begin(frame_job& j) override;
    void run(const std::string& pass, frame_job& j) override;
    void end(frame_job& j) override;
    void start(const std::string& pass) override { timer->begin(pass); }
    void stop() override { timer->end(); }
    std::vector<pass_time> times() override {
        std::vector<pass_time> out;
        for (auto& [name, ms] : timer->collect()) out.push_back({name, ms});
        return out;
    }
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
                                        const gl::buffer& e, const field& e_host,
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

void gl_backend::impl::zero_h(int n) {
    std::vector<float> zero(static_cast<std::size_t>(n) * static_cast<std::size_t>(n), 0.0f);
    res.h.upload_r32f(zero.data());
    h_ready = true;
}

frame gl_backend::impl::run_frame(const render_request& rq, const display_desc* dd,
                                  std::vector<std::uint8_t>* out_rgb) {
    if (fail_after >= 0 && frames_run >= fail_after)
        throw std::runtime_error("gl: the context is lost (fault switch POND_GL_FAIL_AFTER=" +
                                 std::to_string(fail_after) + ")");
    ++frames_run;
    ctx.make_current();
    d = dd, rgb = out_rgb;
    frame f = driver.render(rq, *this);
    if (!rgb) return f;
    if (f.reused) { // the kept frame's E is in flat_e; tone map it again for a new display
        const std::string dk = display_key(*d);
        if (dk != flat_rgb_key) {
            gl::pass_timer t(timer_queries);
            tonemap_and_read(f.plan.grid, f.e_flat, *d, flat_e, f.e, t, flat_rgb);
            flat_rgb_key = dk;
            for (auto& [name, ms] : t.collect()) f.times.push_back({name, ms});
        }
        *rgb = flat_rgb;
    }
    f.e = field();
    f.h = field();
    return f;
}

void gl_backend::impl::begin(frame_job& j) {
    const scene& s = j.s;
    frame& f = j.f;
    if (res.half_targets) f.stats["gl_targets"] = "rgba16f";
    resident = 0; // the passes overwrite res.e and res.h
    const int n = s.grid;
    const double delta = s.width / n;
    const flat_surface fl = flat(s);
    f.e_flat = fl.e_flat;
    static const field empty_field;
    static const surface_terms empty_st;
    host.emplace(method_inputs{s, j.rq.heightfield ? *j.rq.heightfield : empty_field, empty_st, empty_field, fl,
                               f.plan.lobe, delta, f.plan.absorption, f.plan.normalise_footprints});
    in.emplace(gl::frame_inputs{s, f.plan, j.src, fl, n, delta, *host});
    timer.emplace(timer_queries);
    res.h.ensure(n, GL_R32F);
    res.surface.ensure(n, res.half_targets ? GL_RGBA16F : GL_RGBA32F);
    res.e.ensure(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * sizeof(float));
    h_ready = false;
    window.reset();
}

void gl_backend::impl::run(const std::string& name, frame_job& j) {
    const render_request& rq = j.rq;
    const scene& s = j.s;
    frame& f = j.f;
    const int n = s.grid;
    if (name == "heightfield") {
        heightfield_work work;
        if (rq.heightfield) {
            res.h.upload_r32f(rq.heightfield->v.data());
        } else if (host_heightfield) {
            field h = compute_heightfield(s, j.src, heightfield_precision::float32, &work);
            res.h.upload_r32f(h.v.data());
        } else {
            gl::run_heightfield(res, *in);
        }
        h_ready = true;
        if (rq.heightfield) return;
        if (!host_heightfield) // counted on the host
            work = {static_cast<double>(j.src.reaching) * n * n, heightfield_terms(s, j.src)};
        f.stats["heightfield"] = {{"source_cells", work.source_cells},
                                  {"evaluated", work.evaluated},
                                  {"precision", "float32"},
                                  {"simd", host_heightfield ? std::string("host ") + heightfield_simd()
                                                            : std::string("shader")}};
    } else if (name == "pattern") {
        upload_pattern(rq, s);
    } else if (name == "surface") {
        if (!h_ready) zero_h(n);
        gl::run_surface(res, *in);
    } else if (name == "exact.normalise" || name == "exact") {
        if (!float_atomics)
            throw std::runtime_error("gl: exact needs GL_NV_shader_atomic_float, which this driver lacks");
        if (!window) window = gl::exact_window_gl(res, *in);
        if (name == "exact.normalise") {
            gl::run_exact_normalise(res, *in, *window);
            return;
        }
        gl::run_exact(res, *in, *window);
        f.stats["exact_window"] = {{"gl_pass", res.exact_gather ? "gather" : "deposit"},
                                   {"radius_cells", window->radius},
                                   {"lobe_radius_m", window->lobe_radius},
                                   {"max_displacement_m", window->max_displacement}};
    } else if (name == "splat.deposit") {
        if (!float_atomics)
            throw std::runtime_error("gl: splat needs GL_NV_shader_atomic_float, which this driver lacks");
        gl::run_splat_deposit(res, *in, f.plan.has("splat.blur"));
    } else if (name == "splat.blur") {
        gl::run_splat_blur(res, *in);
    } else if (name == "paper.convolve") {
        gl::run_paper(res, *in);
    } else if (name == "paper8") {
        if (!h_ready) zero_h(n);
        const paper8_tables tables = make_paper8_tables(*host, j.src);
        gl::run_paper8(res, *in, tables);
        f.stats["paper8"] = {{"h_bound", tables.h_bound},
                             {"g_bound", tables.g_bound},
                             {"f_bound", tables.f_bound},
                             {"e_bound", tables.e_bound}};
    } else {
        throw std::logic_error("gl: the plan's pass '" + name + "' has no GL implementation");
    }
}

void gl_backend::impl::end(frame_job& j) {
    frame& f = j.f;
    const int n = j.s.grid;
    const std::size_t cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    gl::check_gl("the frame's passes");
    f.serial = ++serial;
    resident = h_ready ? f.serial : 0;

    // A kept frame is kept whole (E on the host and on the GPU) for reuse.
    if (!rgb || j.kept || d->stretch) {
        timer->begin("readback");
        f.e = field(n);
        res.e.read(f.e.v.data(), cells * sizeof(float));
        if (!rgb) {
            f.h = field(n);
            glBindTexture(GL_TEXTURE_2D, res.h.id());
            glPixelStorei(GL_PACK_ALIGNMENT, 4);
            glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, f.h.v.data());
        }
        timer->end();
    }
    if (rgb) tonemap_and_read(n, f.e_flat, *d, res.e, f.e, *timer, *rgb);
    gl::check_gl("the frame's read back");
    if (!j.kept) return;
    if (f.h.empty()) f.h = field(n, 0.0f);
    flat_e.ensure(cells * sizeof(float));
    glBindBuffer(GL_COPY_READ_BUFFER, res.e.id());
    glBindBuffer(GL_COPY_WRITE_BUFFER, flat_e.id());
    glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0, 0,
                        static_cast<GLsizeiptr>(cells * sizeof(float)));
    flat_rgb_key.clear();
    if (rgb) {
        flat_rgb = *rgb;
        flat_rgb_key = display_key(*d);
    }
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
bool gl_backend::on_cpu() const { return impl_->ctx.software(); }

frame gl_backend::render(const render_request& rq) { return impl_->run_frame(rq, nullptr, nullptr); }

frame gl_backend::render_rgb8(const render_request& rq, const display_desc& d,
                              std::vector<std::uint8_t>& rgb) {
    return impl_->run_frame(rq, &d, &rgb);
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
    gl::tonemap_params p = tonemap_params_for(d, f.e_flat, f.e);
    gl::run_tonemap(m.res, n, p, *e);
    gl::run_scene_view(m.res, v, *h, m.res.rgb, m.view_floor, m.view_first, m.view_list, m.view_out);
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
