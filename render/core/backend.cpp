// backend.cpp: what every backend gets unless it does better (backend.h): the
// RGB8 frame and the scene view, both on the host.
#include "backend.h"

#include <chrono>
#include <stdexcept>

namespace pond {

double frame::total_ms() const {
    double t = 0;
    for (const pass_time& p : times) t += p.ms;
    return t;
}

frame backend::render_rgb8(const render_request& rq, const display_desc& d, std::vector<std::uint8_t>& rgb) {
    frame f = render(rq);
    const auto t0 = std::chrono::steady_clock::now();
    rgb = tonemap_caustics(f.e, f.e_flat, d);
    f.times.push_back(
        {"tonemap", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()});
    return f;
}

rgb8_image backend::render_scene_view(const frame& f, const scene& s, const camera_desc& c, view_size size,
                                      const display_desc& d) {
    return render_scene_view_cpu(f, s, c, size, d);
}

rgb8_image render_scene_view_cpu(const frame& f, const scene& s, const camera_desc& c, view_size size,
                                 const display_desc& d) {
    if (f.e.empty() || f.h.empty() || f.e.n != f.h.n)
        throw std::invalid_argument("scene view: the frame carries no E and h to view");
    const std::vector<std::uint8_t> floor = tonemap_caustics(f.e, f.e_flat, d);
    const view_setup v = make_view_setup(s, c, f.h, size);
    return to_rgb8(trace_view(v, f.h, floor.data()), v.width, v.height);
}

} // namespace pond
