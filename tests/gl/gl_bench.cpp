// gl_bench.cpp: per-pass timings of the GL backend's full frame (heightfield,
// surface, the method, tone map and RGB8 read back, as render_rgb8 runs it)
// for docs/gl.md, and the relative RMS of one frame's E against the CPU
// backend's (the same method). Not a test: `gl_bench [grid] [frames] [method]`;
// POND_GL_HALF=1 times the RGBA16F targets.
#include "gl/gl_backend.h"

#include <cmath>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

using namespace pond;

int main(int argc, char** argv) {
    const int grid = argc > 1 ? std::atoi(argv[1]) : 256;
    const int frames = argc > 2 ? std::atoi(argv[2]) : 10;
    gl_backend b;
    std::printf("%s, grid %d, median of %d frames (ms)\n", b.renderer().c_str(), grid, frames);
    for (method m : {method::paper, method::splat, method::exact, method::paper8}) {
        if (argc > 3 && to_string(m) != argv[3]) continue;
        scene s;
        s.grid = grid;
        s.meth = m;
        render_request rq;
        std::vector<std::uint8_t> rgb;
        std::map<std::string, std::vector<double>> per_pass;
        std::vector<double> wall;
        for (int k = 0; k < frames + 1; ++k) {
            s.time = 1.2 + 0.033 * k; // a moving pond: nothing is reused
            rq.s = s;
            auto t0 = std::chrono::steady_clock::now();
            frame f = b.render_rgb8(rq, display_desc{}, rgb);
            double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            if (k == 0) continue; // the first frame compiles the programs
            wall.push_back(ms);
            for (const pass_time& p : f.times) per_pass[p.name].push_back(p.ms);
        }
        auto median = [](std::vector<double> v) {
            std::sort(v.begin(), v.end());
            return v[v.size() / 2];
        };
        std::printf("%-7s wall %8.2f |", std::string(to_string(m)).c_str(), median(wall));
        for (auto& [name, v] : per_pass) std::printf(" %s %.2f", name.c_str(), median(v));
        // E of the last frame's scene on both backends: sqrt(sum (g - c)^2 / sum c^2).
        if (grid <= 512) {
            frame g = b.render(rq);
            frame c = make_cpu_backend()->render(rq);
            double num = 0, den = 0;
            for (std::size_t k = 0; k < c.e.v.size(); ++k) {
                const double d = static_cast<double>(g.e.v[k]) - c.e.v[k];
                num += d * d;
                den += static_cast<double>(c.e.v[k]) * c.e.v[k];
            }
            std::printf(" | vs cpu: relative RMS %.2e", den > 0 ? std::sqrt(num / den) : 0.0);
        }
        std::printf("\n");
    }
}
