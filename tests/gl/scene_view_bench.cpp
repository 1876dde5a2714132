// scene_view_bench.cpp: the scene view's time at a size (default 512 x 384)
// for docs/scene-view.md: the GL pass (tone map of the floor, the trace, read
// back; E and h resident from the frame just rendered) and the CPU tracer
// (tone map, trace) on the same frames, median of a moving pond's frames.
// Not a test: `scene_view_bench [frames] [width] [height] [grid]`.
#include "gl/gl_backend.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace pond;

int main(int argc, char** argv) {
    const int frames = argc > 1 ? std::atoi(argv[1]) : 15;
    const view_size size{argc > 2 ? std::atoi(argv[2]) : 512, argc > 3 ? std::atoi(argv[3]) : 384};
    const int grid = argc > 4 ? std::atoi(argv[4]) : 256;
    gl_backend b;
    auto ms_since = [](std::chrono::steady_clock::time_point t0) {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    };
    auto median = [](std::vector<double> v) {
        std::sort(v.begin(), v.end());
        return v[v.size() / 2];
    };
    std::printf("%s; scene view %dx%d of the default pond at grid %d, median of %d frames\n",
                b.renderer().c_str(), size.width, size.height, grid, frames);
    for (bool cutaway : {false, true}) {
        std::vector<double> gl_ms, cpu_ms;
        for (int k = 0; k < frames + 1; ++k) {
            scene s;
            s.grid = grid;
            s.time = 1.2 + 0.033 * k;
            s.camera.cutaway = cutaway;
            render_request rq;
            rq.s = s;
            frame f = b.render(rq);
            auto t0 = std::chrono::steady_clock::now();
            rgb8_image g = b.render_scene_view(f, s, s.camera, size, {});
            double tg = ms_since(t0);
            t0 = std::chrono::steady_clock::now();
            rgb8_image c = render_scene_view_cpu(f, s, s.camera, size, {});
            double tc = ms_since(t0);
            if (k == 0) continue; // the first compiles the program
            gl_ms.push_back(tg);
            cpu_ms.push_back(tc);
        }
        double g = median(gl_ms), c = median(cpu_ms);
        std::printf("%-9s gl %.1f ms, cpu %.1f ms, gl/cpu %.2f\n", cutaway ? "cut-away" : "default", g, c, g / c);
    }
}
