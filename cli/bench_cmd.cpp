// bench_cmd.cpp: `pond bench`: the median time per full frame (heightfield,
// the method, tone map to RGB8 and read back; no PNG) of every method on
// every backend and grid size, with its per-pass breakdown, and the GL/CPU
// time ratio of each method and grid from the same run.
#include "bench_util.h"
#include "commands.h"
#include "scene_args.h"

#include "io/image.h"
#include "output.h"
#include "select.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>

namespace pond::cli {

namespace {

struct row {
    std::string backend, method;
    int grid = 0, runs = 0;
    double median_ms = 0;
    std::map<std::string, double> pass_ms; // median per pass
    std::string note;
};

} // namespace

int accuracy_command(const args& a); // bench_accuracy.cpp
int live_command(const args& a);     // bench_live.cpp

const char* bench_usage =
    "usage: pond bench [--grids 128,256,512,1024] [--methods reference,exact,splat,paper,paper8]\n"
    "                  [--backends cpu,gl] [--runs 7] [--budget MS] [--csv FILE] [scene options]\n"
    "       pond bench accuracy ...   every method's error against reference, and its time\n"
    "       pond bench --live ...     live ponds: k pebbles and a pointer drag (--live --help)\n"
    "\n"
    "Times full frames (heightfield, the method, tone map to RGB8, read back; no PNG)\n"
    "of a moving pond (the clock advances 1/30 s a frame, so nothing is reused):\n"
    "one warm-up frame, then up to --runs frames while a configuration has spent\n"
    "less than --budget ms (default 20000). Prints a markdown table (median ms,\n"
    "frames/s, median per pass) and the GL/CPU ratio of each method and grid;\n"
    "--csv FILE writes backend,method,grid,median_ms,fps,runs,gl_cpu_time_ratio,passes.\n"
    "The renderer (GL_RENDERER, OpenGL GL_VERSION) of each backend is logged on stderr.\n";

int bench_command(const args& a_in) {
    if (!a_in.empty() && a_in[0] == "accuracy") return accuracy_command(args(a_in.begin() + 1, a_in.end()));
    if (std::find(a_in.begin(), a_in.end(), "--live") != a_in.end()) return live_command(a_in);
    for (const std::string& a : a_in)
        if (a == "--help" || a == "-h") {
            std::fputs(bench_usage, stdout);
            return 0;
        }
    scene_args sa = parse_scene_args(a_in, {}, {"--grids", "--methods", "--backends", "--runs", "--csv", "--budget"});
    auto opt = [&](const std::string& k, const std::string& def) { return option(sa, k, def); };
    const std::vector<int> grids = whole_numbers(opt("--grids", "128,256,512,1024"), "--grids", 1, 8192);
    const std::vector<method> methods = parse_methods(opt("--methods", "reference,exact,splat,paper,paper8"));
    const int runs = std::max(1, static_cast<int>(positive_number(sa, "--runs", "7")));
    const double budget_ms = positive_number(sa, "--budget", "20000"); // per configuration

    std::vector<row> rows;
    for (const std::string& bname : split(opt("--backends", gl_available_in_build() ? "cpu,gl" : "cpu"))) {
        backend_choice bc;
        try {
            bc = make_backend(bname);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "pond bench: backend %s unavailable: %s\n", bname.c_str(), e.what());
            continue;
        }
        std::fprintf(stderr, "pond bench: %s = %s\n", bname.c_str(), bc.chosen->renderer().c_str());
        for (int n : grids)
            for (method m : methods) {
                row r;
                r.backend = bname, r.method = std::string(to_string(m)), r.grid = n;
                scene s = sa.s;
                s.grid = n;
                s.meth = m;
                render_request rq = sa.request();
                rq.s = s;
                std::vector<double> totals;
                std::map<std::string, std::vector<double>> passes;
                std::vector<std::uint8_t> rgb;
                auto frame_at = [&](int k) {
                    rq.s.time = s.time + k / 30.0; // a moving pond: nothing is reused
                    return bc.chosen->render_rgb8(rq, {}, rgb);
                };
                try {
                    // One warm-up frame (shader compile, allocation), then timed frames.
                    auto t0 = std::chrono::steady_clock::now();
                    frame_at(0);
                    double spent = ms_since(t0);
                    for (int k = 0; k < runs && (k == 0 || spent < budget_ms); ++k) {
                        auto t1 = std::chrono::steady_clock::now();
                        frame f = frame_at(k + 1);
                        double ms = ms_since(t1);
                        spent += ms;
                        totals.push_back(ms);
                        for (const pass_time& p : f.times) passes[p.name].push_back(p.ms);
                    }
                } catch (const std::exception& e) {
                    r.note = e.what();
                }
                r.runs = static_cast<int>(totals.size());
                r.median_ms = median(totals);
                for (auto& [name, v] : passes) r.pass_ms[name] = median(v);
                std::fprintf(stderr, "  %-4s %-9s %4d: %9.2f ms (%d runs)%s%s\n", bname.c_str(), r.method.c_str(),
                             n, r.median_ms, r.runs, r.note.empty() ? "" : "  ", r.note.c_str());
                rows.push_back(std::move(r));
            }
    }

    std::printf("| backend | method | grid | median ms | frames/s | runs | passes (median ms) |\n");
    std::printf("|---|---|---:|---:|---:|---:|---|\n");
    for (const row& r : rows) {
        std::string ps;
        for (auto& [name, ms] : r.pass_ms) {
            char buf[96];
            std::snprintf(buf, sizeof buf, "%s%s %.2f", ps.empty() ? "" : ", ", name.c_str(), ms);
            ps += buf;
        }
        if (!r.note.empty()) ps = r.note;
        std::printf("| %s | %s | %d | %.2f | %.1f | %d | %s |\n", r.backend.c_str(), r.method.c_str(), r.grid,
                    r.median_ms, r.median_ms > 0 ? 1000.0 / r.median_ms : 0.0, r.runs, ps.c_str());
    }
    // The GL/CPU time ratio of each method and grid, from this run (the seed's
    // hardware-against-software column): cpu median / gl median, > 1 when GL is faster.
    auto find = [&](const std::string& b, const std::string& m, int n) -> const row* {
        for (const row& r : rows)
            if (r.backend == b && r.method == m && r.grid == n && r.runs > 0) return &r;
        return nullptr;
    };
    auto speedup = [&](const row& r) {
        const row* c = find("cpu", r.method, r.grid);
        const row* g = find("gl", r.method, r.grid);
        return (c && g && g->median_ms > 0) ? c->median_ms / g->median_ms : 0.0;
    };
    bool any_pair = false;
    for (const row& r : rows)
        if (r.backend == "gl" && speedup(r) > 0) any_pair = true;
    if (any_pair) {
        std::printf("\n| method | grid | gl ms | cpu ms | gl/cpu time | cpu/gl (GL speed-up) |\n"
                    "|---|---:|---:|---:|---:|---:|\n");
        for (const row& r : rows) {
            if (r.backend != "gl" || speedup(r) <= 0) continue;
            const row* c = find("cpu", r.method, r.grid);
            std::printf("| %s | %d | %.2f | %.2f | %.3f | %.2f |\n", r.method.c_str(), r.grid, r.median_ms,
                        c->median_ms, r.median_ms / c->median_ms, speedup(r));
        }
    }
    // Output encoding of one frame per grid (CPU, default display), median of 21.
    std::printf("\n| output | grid | median ms | bytes |\n|---|---:|---:|---:|\n");
    for (int n : grids) {
        scene s = sa.s;
        s.grid = n;
        render_request rq;
        rq.s = s;
        frame f = make_cpu_backend()->render(rq);
        for (format fmt : {format::png, format::png16, format::npy}) {
            std::vector<double> t;
            std::size_t bytes = 0;
            for (int k = 0; k < 21; ++k) {
                auto t0 = std::chrono::steady_clock::now();
                bytes = encode_view(f, view::caustics, fmt).size();
                t.push_back(ms_since(t0));
            }
            std::printf("| %s | %d | %.3f | %zu |\n", std::string(to_string(fmt)).c_str(), n, median(t), bytes);
        }
    }

    std::string csv = opt("--csv", "");
    if (!csv.empty()) {
        std::ofstream out(csv);
        out << "backend,method,grid,median_ms,fps,runs,gl_cpu_time_ratio,passes\n";
        for (const row& r : rows) {
            std::string ps;
            for (auto& [name, ms] : r.pass_ms) ps += (ps.empty() ? "" : ";") + name + "=" + std::to_string(ms);
            out << r.backend << ',' << r.method << ',' << r.grid << ',' << r.median_ms << ','
                << (r.median_ms > 0 ? 1000.0 / r.median_ms : 0.0) << ',' << r.runs << ',';
            if (speedup(r) > 0) out << 1.0 / speedup(r); // gl ms / cpu ms of this method and grid
            out << ',' << ps << '\n';
        }
        if (!out) throw std::runtime_error("cannot write " + csv);
    }
    return 0;
}

} // namespace pond::cli
