// bench_live.cpp: `pond bench --live`: what live ponds cost, as people make
// them rather than the kindest scene. "k pebbles" throws k pebbles at random
// places, of every age a pebble lives (created over the last 5 s, seen at
// 5 s); "drag" is a pointer dragged along a circle, 20 impulses a second for
// 4 s, then 3 s of watching, every frame rendered at 30 fps pond time. Each
// row says what its heightfield did: the pass time, the live impulses, the
// sources, and the throughput in source·cells per second.
#include "bench_util.h"
#include "commands.h"
#include "scene_args.h"
#include "select.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>

namespace pond::cli {

namespace {

constexpr double frame_rate = 30;     // frames a second of pond time, and what a viewer asks for
constexpr double pebble_window_s = 5; // pebbles created over the last 5 s (about a pebble's life)
constexpr unsigned pebble_seed = 13;  // the same places every run (k pebbles: the first k of k')
constexpr double drag_rate_hz = 20;   // impulses a second while the pointer drags
constexpr double drag_turn_s = 4;     // the pointer goes once round its circle in 4 s
constexpr double drag_radius = 0.3;   // the circle's radius, in pond widths

const char* live_usage =
    "usage: pond bench --live [--backends cpu,gl] [--grids 256] [--methods splat] [--runs 7]\n"
    "                         [--scenes pebbles,drag] [--pebbles 3,32,128,256]\n"
    "                         [--drag-seconds 4] [--watch-seconds 3] [--csv FILE] [scene options]\n"
    "\n"
    "Times full frames (heightfield, the method, tone map to RGB8, read back; no PNG)\n"
    "of live ponds, on every backend, grid and method:\n"
    "  k pebbles  k pebbles (strength 1) at random places (a fixed seed), created\n"
    "             evenly over 5 s and seen at t = 5 s: one warm-up frame, then --runs\n"
    "             frames, the clock advancing 1/30 s a frame (nothing is reused).\n"
    "  drag       a pointer dragged round a circle (radius 0.3 W, one turn in 4 s),\n"
    "             20 impulses a second for --drag-seconds, then --watch-seconds of\n"
    "             watching; every frame at 30 fps pond time from t = 0 is rendered,\n"
    "             each holding the impulses made so far. One row while dragging,\n"
    "             one after.\n"
    "Each row: median and max ms, frames/s (1000 / median), what a 30 fps viewer\n"
    "gets (min(30, frames/s)), the median heightfield pass ms, the median live\n"
    "impulses and sources, source·cells (sources x cells before culling), the\n"
    "source·cells evaluated ('-' where the backend does not report it) and the\n"
    "heightfield's throughput: all frames' source·cells over their heightfield time.\n"
    "Prints a markdown table; --csv FILE writes backend,method,grid,scene,frames,\n"
    "median_ms,max_ms,fps,viewer_fps,heightfield_ms,live_impulses,sources,\n"
    "source_cells,evaluated,source_cells_per_s,note. The renderer of each backend\n"
    "is logged on stderr.\n";

// What one timed frame cost, and what its heightfield had to do.
struct frame_sample {
    double ms = 0;
    double heightfield_ms = -1; // -1: no heightfield pass (a flat pond)
    int live_impulses = 0, sources = 0;
    double source_cells = 0; // sources x cells before culling
    double evaluated = -1;   // source·cells evaluated; -1 when the backend does not say
};

struct live_row {
    std::string backend, method, scene, note;
    int grid = 0;
    std::vector<frame_sample> frames;
};

// A row's figures: medians over its frames, throughput over all of them.
struct row_summary {
    double median_ms = 0, max_ms = 0, fps = 0, viewer_fps = 0;
    double heightfield_ms = -1, live_impulses = 0, sources = 0, source_cells = 0;
    double evaluated = -1, throughput = -1; // -1: not known
};

double stat_or(const frame& f, const char* key, double def) {
    auto hf = f.stats.find("heightfield");
    if (hf == f.stats.end() || !hf->is_object()) return def;
    auto v = hf->find(key);
    return v != hf->end() && v->is_number() ? v->get<double>() : def;
}

frame_sample sample(const frame& f, double ms, int grid) {
    frame_sample out;
    out.ms = ms;
    for (const pass_time& p : f.times)
        if (p.name == "heightfield") out.heightfield_ms = p.ms;
    out.live_impulses = f.plan.live_impulses;
    out.sources = f.plan.sources;
    out.source_cells = stat_or(f, "source_cells", double(f.plan.sources) * grid * grid);
    out.evaluated = stat_or(f, "evaluated", -1);
    return out;
}

row_summary summarise(const std::vector<frame_sample>& frames) {
    row_summary s;
    std::vector<double> ms, hf, live, sources, cells, evaluated;
    double cells_in_hf = 0, hf_total_ms = 0;
    for (const frame_sample& f : frames) {
        ms.push_back(f.ms), live.push_back(f.live_impulses), sources.push_back(f.sources);
        cells.push_back(f.source_cells);
        s.max_ms = std::max(s.max_ms, f.ms);
        if (f.evaluated >= 0) evaluated.push_back(f.evaluated);
        if (f.heightfield_ms < 0) continue;
        hf.push_back(f.heightfield_ms);
        cells_in_hf += f.source_cells, hf_total_ms += f.heightfield_ms;
    }
    s.median_ms = median(ms);
    s.fps = s.median_ms > 0 ? 1000 / s.median_ms : 0;
    s.viewer_fps = std::min(frame_rate, s.fps);
    s.live_impulses = median(live), s.sources = median(sources), s.source_cells = median(cells);
    if (!hf.empty()) s.heightfield_ms = median(hf);
    if (!evaluated.empty()) s.evaluated = median(evaluated);
    if (hf_total_ms > 0) s.throughput = cells_in_hf / (hf_total_ms / 1000);
    return s;
}

// Times a full frame of each scene_at(0 .. count - 1) after one untimed
// warm-up frame (shader compile, allocation). A failure ends the run: what
// was timed is kept, and the reason goes to `note`.
std::vector<frame_sample> time_frames(backend& b, render_request rq, const scene& warm_up,
                                      int count, const std::function<scene(int)>& scene_at,
                                      std::string& note) {
    std::vector<frame_sample> out;
    std::vector<std::uint8_t> rgb;
    try {
        rq.s = warm_up;
        b.render_rgb8(rq, {}, rgb);
        for (int k = 0; k < count; ++k) {
            rq.s = scene_at(k);
            auto t0 = std::chrono::steady_clock::now();
            frame f = b.render_rgb8(rq, {}, rgb);
            out.push_back(sample(f, ms_since(t0), rq.s.grid));
        }
    } catch (const std::exception& e) {
        note = e.what();
    }
    return out;
}

// k pebbles of strength 1 at random places, created evenly over the window.
std::vector<impulse> pebbles(int k, double width) {
    std::mt19937 rng(pebble_seed);
    std::uniform_real_distribution<double> at(0.05 * width, 0.95 * width);
    std::vector<impulse> out(k);
    for (int i = 0; i < k; ++i) {
        out[i].x = at(rng), out[i].y = at(rng);
        out[i].t = pebble_window_s * (i + 0.5) / k;
        out[i].strength = 1;
    }
    return out;
}

// The impulses a pointer makes, 20 a second for `seconds`, where its path is at each one's time.
std::vector<impulse> drag_impulses(double seconds, double width) {
    std::vector<impulse> out;
    const double turn = 2 * std::numbers::pi / drag_turn_s;
    for (int i = 0; i / drag_rate_hz < seconds; ++i) {
        impulse im;
        im.t = i / drag_rate_hz;
        im.x = width * (0.5 + drag_radius * std::cos(turn * im.t));
        im.y = width * (0.5 + drag_radius * std::sin(turn * im.t));
        out.push_back(im);
    }
    return out;
}

// The pond at time t holds the impulses made by then.
scene pond_at(scene s, const std::vector<impulse>& made, double t) {
    s.time = t;
    s.impulses.clear();
    for (const impulse& im : made)
        if (im.t <= t) s.impulses.push_back(im);
    return s;
}

void log_row(const live_row& r) {
    row_summary s = summarise(r.frames);
    std::fprintf(stderr, "  %-4s %-7s %4d %-22s %9.2f ms median, %9.2f max, %zu frames%s%s\n",
                 r.backend.c_str(), r.method.c_str(), r.grid, r.scene.c_str(), s.median_ms,
                 s.max_ms, r.frames.size(), r.note.empty() ? "" : "  ", r.note.c_str());
}

live_row pebbles_row(backend& b, const render_request& rq, int k, int runs) {
    live_row r;
    r.scene = std::to_string(k) + (k == 1 ? " pebble" : " pebbles");
    const std::vector<impulse> made = pebbles(k, rq.s.width);
    auto at = [&](int k) { return pond_at(rq.s, made, pebble_window_s + k / frame_rate); };
    auto timed = [&](int i) { return at(i + 1); }; // as `pond bench`: the clock moves on
    r.frames = time_frames(b, rq, at(0), runs, timed, r.note);
    return r;
}

// Two rows: the frames while the pointer drags, and those after.
std::vector<live_row> drag_rows(backend& b, const render_request& rq, double drag_s,
                                double watch_s) {
    const std::vector<impulse> made = drag_impulses(drag_s, rq.s.width);
    const int count = static_cast<int>(std::lround((drag_s + watch_s) * frame_rate));
    auto at = [&](int k) { return pond_at(rq.s, made, k / frame_rate); };
    std::string note;
    std::vector<frame_sample> frames = time_frames(b, rq, at(0), count, at, note);
    std::vector<live_row> out(2);
    out[0].scene = "drag: while dragging", out[1].scene = "drag: after";
    for (std::size_t k = 0; k < frames.size(); ++k)
        out[k / frame_rate < drag_s ? 0 : 1].frames.push_back(frames[k]);
    out[0].note = out[1].note = note;
    if (out[1].frames.empty() && note.empty()) out.pop_back();
    return out;
}

std::string cell(double v, const char* fmt) {
    if (v < 0) return "-";
    char buf[48];
    std::snprintf(buf, sizeof buf, fmt, v);
    return buf;
}

void print_table(const std::vector<live_row>& rows) {
    std::printf("| backend | method | grid | scene | frames | median ms | max ms | frames/s "
                "| 30 fps viewer | heightfield ms | live impulses | sources | source·cells "
                "| evaluated | heightfield source·cells/s |\n"
                "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for (const live_row& r : rows) {
        if (r.frames.empty()) {
            std::printf("| %s | %s | %d | %s | 0 | failed: %s | | | | | | | | | |\n",
                        r.backend.c_str(), r.method.c_str(), r.grid, r.scene.c_str(),
                        r.note.c_str());
            continue;
        }
        row_summary s = summarise(r.frames);
        std::printf("| %s | %s | %d | %s | %zu | %.2f | %.2f | %.1f | %.1f | %s | %g | %g | %.3g | "
                    "%s | %s |\n",
                    r.backend.c_str(), r.method.c_str(), r.grid, r.scene.c_str(), r.frames.size(),
                    s.median_ms, s.max_ms, s.fps, s.viewer_fps,
                    cell(s.heightfield_ms, "%.2f").c_str(), s.live_impulses, s.sources,
                    s.source_cells, cell(s.evaluated, "%.3g").c_str(),
                    cell(s.throughput, "%.3g").c_str());
    }
}

void write_csv(const std::vector<live_row>& rows, const std::string& file) {
    std::ofstream out(file);
    out << "backend,method,grid,scene,frames,median_ms,max_ms,fps,viewer_fps,heightfield_ms,"
           "live_impulses,sources,source_cells,evaluated,source_cells_per_s,note\n";
    auto known = [&](double v) -> std::ostream& { return v < 0 ? out : out << v; };
    for (const live_row& r : rows) {
        row_summary s = summarise(r.frames);
        out << r.backend << ',' << r.method << ',' << r.grid << ',' << r.scene << ','
            << r.frames.size() << ',' << s.median_ms << ',' << s.max_ms << ',' << s.fps << ','
            << s.viewer_fps << ',';
        known(s.heightfield_ms) << ',' << s.live_impulses << ',' << s.sources << ','
                                << s.source_cells << ',';
        known(s.evaluated) << ',';
        known(s.throughput) << ',';
        std::string note = r.note;
        std::replace(note.begin(), note.end(), ',', ';');
        out << note << '\n';
    }
    if (!out) throw std::runtime_error("cannot write " + file);
}

} // namespace

int live_command(const args& a_in) {
    args a;
    for (const std::string& s : a_in) {
        if (s == "--help" || s == "-h") {
            std::fputs(live_usage, stdout);
            return 0;
        }
        if (s != "--live") a.push_back(s);
    }
    scene_args sa =
        parse_scene_args(a, {},
                         {"--grids", "--methods", "--backends", "--runs", "--csv", "--scenes",
                          "--pebbles", "--drag-seconds", "--watch-seconds"});
    if (sa.heightfield)
        throw usage_error("--heightfield: a live pond's surface comes from its impulses");
    const std::vector<int> grids =
        whole_numbers(option(sa, "--grids", "256"), "--grids", 1, scene_limits::max_grid);
    const std::vector<method> methods = parse_methods(option(sa, "--methods", "splat"));
    const int runs = std::max(1, static_cast<int>(positive_number(sa, "--runs", "7")));
    const std::vector<int> ks = whole_numbers(option(sa, "--pebbles", "3,32,128,256"), "--pebbles",
                                              1, static_cast<int>(scene_limits::max_impulses));
    const double drag_s = positive_number(sa, "--drag-seconds", "4");
    const double watch_s = positive_number(sa, "--watch-seconds", "3");
    if (drag_s + watch_s > 600)
        throw usage_error("--drag-seconds and --watch-seconds: at most 600 s together");
    bool with_pebbles = false, with_drag = false;
    for (const std::string& s : split(option(sa, "--scenes", "pebbles,drag"))) {
        if (s == "pebbles")
            with_pebbles = true;
        else if (s == "drag")
            with_drag = true;
        else
            throw usage_error("--scenes: must be pebbles or drag, got '" + s + "'");
    }

    std::vector<live_row> rows;
    for (const std::string& bname :
         split(option(sa, "--backends", gl_available_in_build() ? "cpu,gl" : "cpu"))) {
        backend_choice bc;
        try {
            bc = make_backend(bname);
        } catch (const std::exception& e) {
            std::fprintf(stderr, "pond bench --live: backend %s unavailable: %s\n", bname.c_str(),
                         e.what());
            continue;
        }
        std::fprintf(stderr, "pond bench --live: %s = %s\n", bname.c_str(),
                     bc.chosen->renderer().c_str());
        for (int n : grids)
            for (method m : methods) {
                render_request rq = sa.request();
                rq.s.grid = n;
                rq.s.meth = m;
                auto keep = [&](live_row r) {
                    r.backend = bname, r.method = std::string(to_string(m)), r.grid = n;
                    log_row(r);
                    rows.push_back(std::move(r));
                };
                if (with_pebbles)
                    for (int k : ks)
                        keep(pebbles_row(*bc.chosen, rq, k, runs));
                if (with_drag)
                    for (live_row& r : drag_rows(*bc.chosen, rq, drag_s, watch_s))
                        keep(std::move(r));
            }
    }
    print_table(rows);
    if (std::string csv = option(sa, "--csv", ""); !csv.empty()) write_csv(rows, csv);
    return 0;
}

} // namespace pond::cli
