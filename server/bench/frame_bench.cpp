// frame_bench.cpp: what a live frame costs on the wire and to encode, per PNG
// setting (docs/frames.md). Renders the default pond with the CPU backend at
// 256² and 512², and its scene view at 512 x 384; encodes each image kind
// (the ramp index as 8-bit grey, the RGB8 frame, the scene view's RGB8) with
// every zlib level x strategy x filter asked, many times, and prints one
// markdown table per image: bytes, min and median encode ms, and the setting
// chosen by the rule of docs/frames.md: the fewest bytes among the settings whose
// median is at most 0.5 ms over today's (level 1, Z_RLE, Up). Then the whole
// per-frame encode (tone map + PNG, as frame_encoder runs it) before and after.
//
//   build/release/server/frame_bench [--runs 21] [--levels 1,2,3,4,6,9] [--strategies 0,1,3] [--live-only]
//
// Timings are wall clock on a shared machine: min and median of --runs.
#include "core/backend.h"
#include "core/scene.h"
#include "io/image.h"
#include "output.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

using namespace pond;

namespace {

struct timing {
    double min_ms = 0, median_ms = 0;
};

timing time_it(int runs, const std::function<void()>& fn) {
    std::vector<double> t;
    fn(); // warm: caches, the worker pool, the tone table
    for (int r = 0; r < runs; ++r) {
        auto t0 = std::chrono::steady_clock::now();
        fn();
        t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(t.begin(), t.end());
    return {t.front(), t[t.size() / 2]};
}

struct image_case {
    std::string name;
    int width, height;
    bool grey;
    std::vector<std::uint8_t> px;
};

std::string encode(const image_case& c, const png_settings& s) {
    return c.grey ? encode_png_grey8(c.width, c.height, c.px.data(), s)
                  : encode_png_rgb8(c.width, c.height, c.px.data(), s);
}

const char* strategy_name(int s) {
    static const char* names[] = {"default", "filtered", "huffman", "rle", "fixed"};
    return names[s];
}

std::vector<int> parse_list(const std::string& s) {
    std::vector<int> out;
    std::stringstream in(s);
    for (std::string item; std::getline(in, item, ',');) out.push_back(std::atoi(item.c_str()));
    return out;
}

frame render_default(backend& b, int grid, scene& s) {
    s = parse_scene(nlohmann::json{{"grid", grid}});
    render_request rq;
    rq.s = s;
    return b.render(rq);
}

} // namespace

int main(int argc, char** argv) {
    int runs = 21;
    std::vector<int> levels = {1, 2, 3, 4, 6, 9};
    std::vector<int> strategies = {0, 1, 3};
    bool live_only = false; // only the last table (one live frame's whole encode)
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--runs" && i + 1 < argc) runs = std::max(3, std::atoi(argv[++i]));
        else if (a == "--levels" && i + 1 < argc) levels = parse_list(argv[++i]);
        else if (a == "--strategies" && i + 1 < argc) strategies = parse_list(argv[++i]);
        else if (a == "--live-only") live_only = true;
        else {
            std::fprintf(stderr, "usage: frame_bench [--runs N] [--levels 1,2,3] [--strategies 0,1,3] [--live-only]\n");
            return 2;
        }
    }
    const std::vector<png_filter> filters = {png_filter::none,    png_filter::sub,   png_filter::up,
                                             png_filter::average, png_filter::paeth, png_filter::adaptive};
    const png_settings today{1, 3, png_filter::up};

    auto b = make_cpu_backend();
    std::vector<image_case> cases;
    std::vector<std::pair<std::string, std::function<void()>>> paths; // the whole per-frame encode
    std::vector<frame> frames;
    std::vector<scene> scenes;
    frames.reserve(2), scenes.resize(2);
    for (int grid : {256, 512}) {
        frames.push_back(render_default(*b, grid, scenes[frames.size()]));
        const frame& f = frames.back();
        const std::string g = std::to_string(grid);
        cases.push_back({"caustics " + g + "² ramp index (grey)", grid, grid, true, ramp_index_view(f, view::caustics)});
        cases.push_back({"caustics " + g + "² RGB", grid, grid, false, tonemap_caustics(f.e, f.e_flat, {})});
        cases.push_back({"height " + g + "² ramp index (grey)", grid, grid, true, ramp_index_view(f, view::height)});
        cases.push_back({"height " + g + "² RGB", grid, grid, false, tonemap_height(f.h, height_scale(f.h))});
    }
    const rgb8_image sv = b->render_scene_view(frames[0], scenes[0], scenes[0].camera, {512, 384}, {});
    cases.push_back({"scene view 512x384 RGB (from the 256² frame)", sv.width, sv.height, false, sv.rgb});

    std::printf("# frame_bench: PNG bytes and encode time per setting (%d runs each, min / median ms)\n\n", runs);
    std::printf("Today: level 1, rle, up. Rule: fewest bytes with median <= today's median + 0.5 ms.\n\n");
    for (const image_case& c : cases) {
        if (live_only) break;
        struct row {
            png_settings s;
            std::size_t bytes;
            timing t;
        };
        std::vector<row> rows;
        for (int level : levels)
            for (int strategy : strategies)
                for (png_filter f : filters) {
                    png_settings s{level, strategy, f};
                    std::size_t bytes = encode(c, s).size();
                    rows.push_back({s, bytes, time_it(runs, [&] { (void)encode(c, s); })});
                }
        std::sort(rows.begin(), rows.end(), [](const row& a, const row& b) { return a.bytes < b.bytes; });
        const row* base = nullptr;
        for (const row& r : rows)
            if (r.s.level == today.level && r.s.strategy == today.strategy && r.s.filter == today.filter) base = &r;
        const row* chosen = nullptr;
        for (const row& r : rows)
            if (!chosen && base && r.t.median_ms <= base->t.median_ms + 0.5) chosen = &r;
        std::printf("## %s\n\n", c.name.c_str());
        if (base) std::printf("today: %zu bytes, %.3f ms median\n", base->bytes, base->t.median_ms);
        if (chosen)
            std::printf("chosen: level %d, %s, %s: %zu bytes (%.1f%% of today), %.3f ms median\n\n", chosen->s.level,
                        strategy_name(chosen->s.strategy), std::string(to_string(chosen->s.filter)).c_str(),
                        chosen->bytes, base ? 100.0 * static_cast<double>(chosen->bytes) / static_cast<double>(base->bytes) : 0.0,
                        chosen->t.median_ms);
        std::printf("| level | strategy | filter | bytes | min ms | median ms |\n|---|---|---|---|---|---|\n");
        for (const row& r : rows)
            std::printf("| %d | %s | %s | %zu | %.3f | %.3f |%s\n", r.s.level, strategy_name(r.s.strategy),
                        std::string(to_string(r.s.filter)).c_str(), r.bytes, r.t.min_ms, r.t.median_ms,
                        &r == chosen ? " chosen" : &r == base ? " today" : "");
        std::printf("\n");
    }

    // The whole encode of one live frame (what frame_encoder does at the grid's
    // size), today's path against the ramp8 and rgb paths with the defaults.
    // The paths take turns, one run each a round, so that the machine's load
    // falls on all of them alike.
    struct path {
        std::string frame, name;
        std::function<std::string()> run;
    };
    std::vector<path> ps;
    for (const frame& f : frames) {
        const int n = f.e.n;
        const std::string name = "caustics " + std::to_string(n) + "²";
        ps.push_back({name, "today: tonemap_caustics + RGB (level 1, rle, up)",
                      [&f, n, today] { return encode_png_rgb8(n, n, tonemap_caustics(f.e, f.e_flat, {}).data(), today); }});
        ps.push_back({name, "tone map to RGB alone", [&f] { return std::string(tonemap_caustics(f.e, f.e_flat, {}).size(), 'x'); }});
        ps.push_back({name, "ramp index alone", [&f] { return std::string(ramp_index_view(f, view::caustics).size(), 'x'); }});
        ps.push_back({name, "rgb: encode_view png (defaults)", [&f] { return encode_view(f, view::caustics, format::png); }});
        ps.push_back({name, "ramp8: encode_view png-index (defaults)",
                      [&f] { return encode_view(f, view::caustics, format::png_index); }});
    }
    ps.push_back({"scene 512x384", "today: RGB (level 1, rle, up)",
                  [&sv, today] { return encode_png_rgb8(sv.width, sv.height, sv.rgb.data(), today); }});
    ps.push_back({"scene 512x384", "encode_image png (defaults)", [&sv] { return encode_image(sv, format::png); }});
    const int rounds = runs * 3;
    std::vector<std::vector<double>> t(ps.size());
    for (auto& p : ps) (void)p.run(); // warm
    for (int r = 0; r < rounds; ++r)
        for (std::size_t k = 0; k < ps.size(); ++k) {
            auto t0 = std::chrono::steady_clock::now();
            (void)ps[k].run();
            t[k].push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
    std::printf("## One live frame: tone map + PNG (the defaults of image.h), %d rounds, paths in turn\n\n", rounds);
    std::printf("| frame | path | bytes | min ms | median ms |\n|---|---|---|---|---|\n");
    for (std::size_t k = 0; k < ps.size(); ++k) {
        std::sort(t[k].begin(), t[k].end());
        std::printf("| %s | %s | %zu | %.3f | %.3f |\n", ps[k].frame.c_str(), ps[k].name.c_str(), ps[k].run().size(),
                    t[k].front(), t[k][t[k].size() / 2]);
    }
    return 0;
}
