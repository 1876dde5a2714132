// render_api.cpp: POST and GET /api/v1/render (proto/openapi.yaml). The
// arguments are checked here (render_args.h); the render runs as a job of
// the renderer (renderer.h: the render thread with GL, the CPU pool with the
// CPU backend); its bytes are encoded back on the session's executor, as
// `pond render` encodes them, so that both give the same bytes.
#include "handlers.h"

#include "output.h"
#include "render_args.h"
#include "render_cost.h"
#include "responses.h"
#include "scene_view.h"

#include "log.h"
#include "metrics.h"

#include <chrono>
#include <cstdio>
#include <memory>

namespace pond {
namespace {

// A png-index answer's colours: base64 of the 256 RGB triplets its indices
// take (png is palette[index]), the default display as REST renders it.
std::string ramp_header(view v) { return base64_encode(palette_bytes(ramp_palette_for(v))); }

struct rest_result {
    frame f;
    rgb8_image image; // the scene view
    std::string backend, error;
    std::string stopped, stopped_code; // a render stopped: why, and "deadline" or "stopping"
    double render_ms = 0;
};

// "surface=0.412, splat=1.003, ...": each pass's time in ms.
// "sources=N, source_cells=X, pairs=Y": the estimate admission judged.
std::string work_header(const render_cost& c) {
    char work[96];
    std::snprintf(work, sizeof work, "sources=%d, source_cells=%.4g, pairs=%.4g", c.sources, c.source_cells, c.pairs);
    return work;
}

std::string passes_header(const frame& f) {
    std::string passes;
    for (auto& p : f.times) {
        char b[64];
        std::snprintf(b, sizeof b, "%.3f", p.ms);
        passes += (passes.empty() ? "" : ", ") + p.name + "=" + b;
    }
    return passes;
}

http_response rendered_response(const rest_result& r, const render_args& a, const render_cost& cost,
                                 unsigned version, bool keep_alive, std::chrono::steady_clock::time_point t0) {
    if (!r.stopped.empty())
        return error_response(version, keep_alive, http::status::service_unavailable, r.stopped_code, r.stopped, "");
    if (!r.error.empty()) {
        log_line("error: REST render failed: " + r.error);
        return error_response(version, keep_alive, http::status::internal_server_error, "render_failed",
                              "render: " + r.error, "");
    }
    const frame& f = r.f;
    http_response res{http::status::ok, version};
    try {
        // What `pond render` writes for the same scene.
        res.body() = a.v == view::scene ? encode_image(r.image, a.fmt) : encode_view(f, a.v, a.fmt);
        res.set(http::field::content_type, std::string(content_type(a.fmt)));
    } catch (const std::exception& e) {
        return error_response(version, keep_alive, http::status::internal_server_error, "encode_failed",
                              std::string("encode: ") + e.what(), "");
    }
    double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    server_metrics().rest_render(total_ms);
    res.set("X-Pond-Method", std::string(to_string(f.plan.meth)));
    res.set("X-Pond-Backend", r.backend);
    res.set("X-Pond-Grid", std::to_string(f.e.n));
    res.set("X-Pond-Format", std::string(to_string(a.fmt)));
    res.set("X-Pond-View", std::string(to_string(a.v)));
    res.set("X-Pond-Render-Ms", std::to_string(r.render_ms));
    res.set("X-Pond-Passes", passes_header(f));
    res.set("X-Pond-Work", work_header(cost)); // the estimate admission judged (render_cost.h)
    if (a.fmt == format::png_index) res.set("X-Pond-Ramp", ramp_header(a.v));
    res.set(http::field::cache_control, "no-store");
    res.keep_alive(keep_alive);
    return res;
}

} // namespace

void handle_render(const handler_context& cx, const http_request& req, const std::vector<query_param>& query,
                   const responder& r) {
    const auto& lim = cx.state.cfg.limits;
    std::shared_ptr<const render_args> args;
    try {
        auto accept = req[http::field::accept];
        render_inputs in{req.method() == http::verb::post, req.body(), std::string_view(accept.data(), accept.size()),
                         &query};
        args = std::make_shared<const render_args>(parse_render_args(in, lim));
    } catch (const proto_error& e) {
        return r.send(error_response(req, e));
    }
    const render_cost cost = estimate_render_cost(args->s, args->heightfield.has_value());
    if (auto refusal = cost_refusal(args->s, cost, {lim.rest_max_source_cells, lim.rest_max_pairs}, "REST renders"))
        return r.send(error_response(req, http::status::payload_too_large, refusal->code(), refusal->what(),
                                     refusal->field()));
    if (!cx.state.render->ready())
        return r.send(error_response(req, http::status::service_unavailable, "not_ready",
                                     "renderer: the backend is not up yet", ""));
    if (req.method() == http::verb::head) {
        // Answered from the arguments and the cost estimate alone, nothing
        // rendered: the status and headers a GET would get, but for those
        // only a render gives (Content-Length, X-Pond-Render-Ms, X-Pond-Passes).
        http_response res{http::status::ok, req.version()};
        res.set(http::field::content_type, std::string(content_type(args->fmt)));
        res.set("X-Pond-Method", std::string(to_string(args->s.meth)));
        res.set("X-Pond-Backend", cx.state.render->rest_backend_name());
        res.set("X-Pond-Grid", std::to_string(args->heightfield ? args->heightfield->n : args->s.grid));
        res.set("X-Pond-Format", std::string(to_string(args->fmt)));
        res.set("X-Pond-View", std::string(to_string(args->v)));
        res.set("X-Pond-Work", work_header(cost));
        if (args->fmt == format::png_index) res.set("X-Pond-Ramp", ramp_header(args->v));
        res.set(http::field::cache_control, "no-store");
        res.keep_alive(req.keep_alive());
        return r.send(std::move(res));
    }
    unsigned version = req.version();
    bool keep_alive = req.keep_alive();
    // The deadline counts from the request's arrival: time in the queue is the client's wait too.
    auto deadline = std::chrono::steady_clock::now() +
                    std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                        std::chrono::duration<double>(lim.rest_deadline_s));
    std::string deadline_why = "render: abandoned after " + shown_number(lim.rest_deadline_s) +
                               " s (limits.rest_deadline_s); ask for less work: fewer impulses, a smaller grid, splat";
    bool queued = cx.state.render->submit([r, args, cost, version, keep_alive, deadline,
                                           deadline_why](backend& b, const render_stop& server_stop) {
        auto res = std::make_shared<rest_result>();
        auto t0 = std::chrono::steady_clock::now();
        render_stop stop(&server_stop);
        stop.set_deadline(deadline, deadline_why);
        try {
            render_request rq;
            rq.s = args->s;
            rq.stop = &stop;
            if (args->heightfield) rq.heightfield = &*args->heightfield;
            res->f = b.render(rq);
            if (args->v == view::scene) res->image = render_scene_view(b, res->f, args->s, args->s.camera, args->size);
            res->backend = b.name();
        } catch (const render_stopped& e) {
            res->stopped = e.what();
            res->stopped_code = server_stop.requested() ? "stopping" : "deadline";
            log_line("REST render stopped: " + res->stopped);
        } catch (const std::exception& e) {
            res->error = e.what();
        }
        res->render_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        r.post([r, res, args, cost, version, keep_alive, t0] {
            r.send(rendered_response(*res, *args, cost, version, keep_alive, t0));
        });
    });
    if (!queued)
        return r.send(error_response(req, http::status::service_unavailable, "busy",
                                     "renderer: " + std::to_string(lim.rest_queue) + " renders are already waiting",
                                     ""));
}

} // namespace pond
