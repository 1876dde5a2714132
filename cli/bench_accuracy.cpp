// bench_accuracy.cpp: `pond bench accuracy` (issue 6): for a documented set
// of scenes and grid sizes, every method on every backend, its median time per
// frame and its error against `reference`, side by side. Writes a CSV, a
// markdown table and, through tools/plot_accuracy.py, a log-log plot.
#include "bench_util.h"
#include "commands.h"
#include "scene_args.h"

#include "core/methods.h"
#include "core/optics.h"
#include "core/plan.h"
#include "io/image.h"
#include "select.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

namespace pond::cli {

namespace {

using nlohmann::json;

struct named_scene {
    std::string name, what;
    json patch;
};

// The scenes of issue 6. Each is a patch on the default scene.
std::vector<named_scene> accuracy_scenes() {
    json storm = json::array();
    std::mt19937 rng(2000);
    std::uniform_real_distribution<double> u(0.05, 0.95), t(0.0, 1.1), s(-1.5, 1.5);
    for (int k = 0; k < 40; ++k) storm.push_back({{"x", u(rng)}, {"y", u(rng)}, {"t", t(rng)}, {"strength", s(rng)}});
    return {
        {"default", "the default pond: three pebbles, overhead light", json::object()},
        {"slanted", "slanted light, 35 degrees elevation, azimuth 20", {{"light", {{"elevation", 35}, {"azimuth", 20}}}}},
        {"murky", "deep murky pond: D = 0.6 m, a = 200, extinction 2 /m",
         {{"depth", 0.6}, {"water", {{"scattering", 200}, {"extinction", 2}}}}},
        {"storm", "a storm: 40 pebbles of both signs, amplitude 0.012 m (slopes above 1)",
         {{"impulses", storm}, {"waves", {{"amplitude", 0.012}}}}},
        {"glassy", "glassy pond: a very narrow lobe, a = 1e5", {{"water", {{"scattering", 1e5}}}}},
    };
}

std::uint64_t fnv1a(const std::string& s) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

struct errors {
    double rel_rms = 0, contrast_rms = 0, peak = 0, energy = 0;
};

errors compare(const field& e, const field& r) {
    errors out;
    const double n = static_cast<double>(r.size());
    double me = 0, mr = 0, peak_r = 0;
    for (std::size_t k = 0; k < r.size(); ++k) me += e.v[k], mr += r.v[k], peak_r = std::max(peak_r, double(r.v[k]));
    me /= n, mr /= n;
    double d2 = 0, r2 = 0, c2 = 0, rc2 = 0, peak = 0;
    for (std::size_t k = 0; k < r.size(); ++k) {
        double d = double(e.v[k]) - r.v[k];
        d2 += d * d, r2 += double(r.v[k]) * r.v[k];
        double dc = (e.v[k] - me) - (r.v[k] - mr);
        c2 += dc * dc, rc2 += (r.v[k] - mr) * (r.v[k] - mr);
        peak = std::max(peak, std::fabs(d));
    }
    out.rel_rms = r2 > 0 ? std::sqrt(d2 / r2) : 0;
    out.contrast_rms = rc2 > 0 ? std::sqrt(c2 / rc2) : 0;
    out.peak = peak_r > 0 ? peak / peak_r : 0;
    out.energy = mr > 0 ? me / mr - 1 : 0;
    return out;
}

// Pairs the reference sums: cells times the floor points of one footprint.
double reference_pairs(const scene& s) {
    lobe_params lobe = lobe_for(s);
    flat_surface fl = flat(s);
    double delta = s.width / s.grid;
    double r = lobe_footprint_radius(s, fl, lobe, 1e-12, std::max(s.depth, 0.5 * delta) * 1.05) / delta;
    double side = std::min(2 * r + 1, double(s.grid));
    return double(s.grid) * s.grid * side * side;
}

struct result_row {
    std::string scene, backend, method, note;
    std::string targets = "float32"; // GL: "float16" for the RGBA16F sweep rows
    int grid = 0, kernel = 7, subsample = 1, runs = 0;
    double vs_paper = -1; // paper8 only: relative RMS against paper (the seed's 26% measure)
    double median_ms = 0;
    errors err;
    bool has_error = false;
};

} // namespace

int accuracy_command(const args& a) {
    scene_args sa = parse_scene_args(a, {"--no-plot"},
                                     {"--grids", "--scenes", "--methods", "--backends", "--runs", "--csv",
                                      "--markdown", "--plot", "--cache", "--budget", "--max-pairs", "--kernels"});
    auto opt = [&](const std::string& k, const std::string& def) {
        auto it = sa.options.find(k);
        return it == sa.options.end() ? def : it->second;
    };
    std::vector<int> grids;
    for (const std::string& g : split(opt("--grids", "128,256,512"))) grids.push_back(std::stoi(g));
    std::vector<std::string> scene_filter = split(opt("--scenes", ""));
    std::vector<method> methods;
    for (const std::string& m : split(opt("--methods", "reference,exact,splat,paper,paper8"))) {
        method mm;
        if (!parse_method(m, mm)) throw usage_error("--methods: unknown method '" + m + "'");
        methods.push_back(mm);
    }
    std::vector<int> kernels;
    for (const std::string& k : split(opt("--kernels", "3,15,31"))) kernels.push_back(std::stoi(k));
    const int runs = std::max(1, std::stoi(opt("--runs", "5")));
    const double budget_ms = std::stod(opt("--budget", "8000"));
    const double max_pairs = std::stod(opt("--max-pairs", "3e9"));
    const std::filesystem::path cache = opt("--cache", "build/reference-cache");
    std::filesystem::create_directories(cache);

    std::vector<std::pair<std::string, std::unique_ptr<backend>>> backends;
    for (const std::string& b : split(opt("--backends", gl_available_in_build() ? "cpu,gl" : "cpu"))) {
        try {
            backend_choice bc = make_backend(b);
            std::fprintf(stderr, "pond bench accuracy: %s = %s\n", b.c_str(), bc.chosen->renderer().c_str());
            backends.emplace_back(b, std::move(bc.chosen));
        } catch (const std::exception& e) {
            std::fprintf(stderr, "pond bench accuracy: backend %s unavailable: %s\n", b.c_str(), e.what());
        }
    }
    backend* cpu = nullptr;
    bool have_gl = false;
    for (auto& [name, b] : backends) {
        if (name == "cpu") cpu = b.get();
        if (name == "gl" && b->name() == "gl") have_gl = true;
    }
    // The float16 sweep: a second GL backend with RGBA16F surface and paper
    // targets (POND_GL_HALF is read when a GL backend is made).
    std::unique_ptr<backend> gl_half;
    if (have_gl) {
        const char* was = std::getenv("POND_GL_HALF");
        std::string saved = was ? was : "";
        setenv("POND_GL_HALF", "1", 1);
        try {
            gl_half = make_backend("gl").chosen;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "pond bench accuracy: no float16 sweep: %s\n", e.what());
        }
        if (was) setenv("POND_GL_HALF", saved.c_str(), 1);
        else unsetenv("POND_GL_HALF");
    }
    std::unique_ptr<backend> own_cpu;
    if (!cpu) own_cpu = make_cpu_backend(), cpu = own_cpu.get();

    auto time_it = [&](backend& b, const render_request& rq, frame& last, int& n_runs) {
        std::vector<double> t;
        double spent = 0;
        for (int k = 0; k < runs + 1 && (k < 2 || spent < budget_ms); ++k) {
            auto t0 = std::chrono::steady_clock::now();
            last = b.render(rq);
            double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            spent += ms;
            if (k > 0 || runs == 1) t.push_back(ms); // the first frame warms up (shaders, caches)
            if (k == 0 && ms > budget_ms) { t.push_back(ms); break; }
        }
        n_runs = static_cast<int>(t.size());
        return median(t);
    };

    std::vector<result_row> rows;
    for (const named_scene& ns : accuracy_scenes()) {
        if (!scene_filter.empty() && std::find(scene_filter.begin(), scene_filter.end(), ns.name) == scene_filter.end())
            continue;
        for (int n : grids) {
            scene base = apply_scene_patch(sa.s, ns.patch);
            base.grid = n;
            // The reference, from the cache when this exact scene was summed before.
            scene rs = base;
            rs.meth = method::reference;
            std::string key = to_json(rs).dump();
            char name[32];
            std::snprintf(name, sizeof name, "%016llx.npy", static_cast<unsigned long long>(fnv1a(key)));
            std::filesystem::path file = cache / name;
            field ref;
            double ref_ms = 0;
            int ref_runs = 0;
            std::string ref_note;
            render_request rq;
            rq.s = rs;
            bool have_ref = false;
            if (std::filesystem::exists(file)) {
                ref = decode_npy(read_file(file.string()));
                have_ref = ref.n == n;
                std::string timing = file.string() + ".ms";
                if (std::ifstream in(timing); in) in >> ref_ms >> ref_runs;
                ref_note = "cached";
            }
            if (!have_ref) {
                double pairs = reference_pairs(rs);
                if (pairs > max_pairs) {
                    std::fprintf(stderr, "  %-8s %4d: reference skipped (%.1e pairs > --max-pairs %.0e)\n",
                                 ns.name.c_str(), n, pairs, max_pairs);
                    result_row r;
                    r.scene = ns.name, r.backend = "cpu", r.method = "reference", r.grid = n;
                    r.note = "skipped: too many pairs";
                    rows.push_back(r);
                    continue;
                }
                frame f;
                int saved_runs = runs;
                (void)saved_runs;
                auto t0 = std::chrono::steady_clock::now();
                f = cpu->render(rq);
                ref_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                ref_runs = 1;
                ref = f.e;
                write_file_atomic(file.string(), encode_npy(ref));
                std::ofstream(file.string() + ".ms") << ref_ms << ' ' << ref_runs << '\n';
            }
            std::fprintf(stderr, "  %-8s %4d: reference %.0f ms%s\n", ns.name.c_str(), n, ref_ms,
                         ref_note.empty() ? "" : " (cached)");
            result_row rr;
            rr.scene = ns.name, rr.backend = "cpu", rr.method = "reference", rr.grid = n;
            rr.median_ms = ref_ms, rr.runs = ref_runs, rr.has_error = true, rr.note = ref_note;
            rows.push_back(rr);

            std::map<std::string, field> paper_frames; // per backend, K = default
            auto measure = [&](const std::string& bname, backend& b, method m, int kernel, int subsample,
                               const char* targets = "float32") {
                result_row r;
                r.scene = ns.name, r.backend = bname, r.method = std::string(to_string(m)), r.grid = n;
                r.targets = targets;
                r.kernel = kernel;
                r.subsample = subsample;
                scene s = base;
                s.meth = m;
                s.kernel = kernel;
                render_request q;
                q.s = s;
                q.splat_subsample = subsample;
                if (m == method::exact && reference_pairs(s) > 4 * max_pairs) {
                    r.note = "skipped: too many pairs";
                    rows.push_back(r);
                    return;
                }
                try {
                    frame f;
                    r.median_ms = time_it(b, q, f, r.runs);
                    r.err = compare(f.e, ref);
                    r.has_error = true;
                    if (m == method::paper && kernel == base.kernel && r.targets == "float32")
                        paper_frames[bname] = f.e; // paper8 is compared with this one
                    if (m == method::paper8 && paper_frames.count(bname))
                        r.vs_paper = compare(f.e, paper_frames[bname]).rel_rms;
                } catch (const std::exception& e) {
                    r.note = e.what();
                }
                std::fprintf(stderr, "  %-8s %4d: %-4s %-7s K=%-2d sub=%d %s %9.2f ms  rms %.3g  contrast %.3g%s%s\n",
                             ns.name.c_str(), n, bname.c_str(), r.method.c_str(), kernel, subsample,
                             r.targets == "float16" ? "f16" : "f32", r.median_ms, r.err.rel_rms,
                             r.err.contrast_rms, r.note.empty() ? "" : "  ", r.note.c_str());
                rows.push_back(r);
            };
            for (auto& [bname, b] : backends)
                for (method m : methods) {
                    if (m == method::reference) continue;
                    measure(bname, *b, m, base.kernel, 1);
                    // The sweeps, on the default pond at 256: the paper's kernel size, the
                    // splat's rays per cell (CPU).
                    if (ns.name != "default" || n != 256) continue;
                    if (m == method::paper)
                        for (int k : kernels)
                            if (k != base.kernel) measure(bname, *b, m, k, 1);
                    if (m == method::splat && bname == "cpu")
                        for (int sub : {2, 4}) measure(bname, *b, m, base.kernel, sub);
                    // float16 targets on GL (paper8 keeps its 8-bit targets).
                    if (bname == "gl" && gl_half && m != method::paper8)
                        measure(bname, *gl_half, m, base.kernel, 1, "float16");
                }
        }
    }

    // CSV
    std::string csv = opt("--csv", "");
    if (!csv.empty()) {
        std::ofstream out(csv);
        out << "scene,grid,backend,method,kernel,subsample,median_ms,fps,runs,rel_rms,contrast_rms,peak_err,energy_err,"
               "paper8_vs_paper,targets,note\n";
        for (const result_row& r : rows) {
            out << r.scene << ',' << r.grid << ',' << r.backend << ',' << r.method << ',' << r.kernel << ','
                << r.subsample << ',' << r.median_ms << ',' << (r.median_ms > 0 ? 1000 / r.median_ms : 0) << ',' << r.runs << ',';
            if (r.has_error) out << r.err.rel_rms << ',' << r.err.contrast_rms << ',' << r.err.peak << ',' << r.err.energy;
            else out << ",,,";
            out << ',';
            if (r.vs_paper >= 0) out << r.vs_paper;
            out << ',' << r.targets << ',' << r.note << '\n';
        }
        if (!out) throw std::runtime_error("cannot write " + csv);
    }
    // Markdown
    std::ostringstream md;
    md << "| scene | grid | backend | method | variant | median ms | frames/s | rel. RMS | contrast RMS | peak | energy "
          "| paper8 vs paper |\n"
       << "|---|---:|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const result_row& r : rows) {
        char buf[512], variant[48] = "", vs[32] = "";
        if (r.method == "paper" || r.method == "paper8") std::snprintf(variant, sizeof variant, "K=%d", r.kernel);
        if (r.subsample > 1) std::snprintf(variant, sizeof variant, "%d rays/cell", r.subsample * r.subsample);
        if (r.targets == "float16") {
            std::string v = std::string(variant) + (*variant ? ", " : "") + "RGBA16F";
            std::snprintf(variant, sizeof variant, "%s", v.c_str());
        }
        if (r.vs_paper >= 0) std::snprintf(vs, sizeof vs, "%.1f%%", 100 * r.vs_paper);
        if (r.has_error)
            std::snprintf(buf, sizeof buf, "| %s | %d | %s | %s | %s | %.2f | %.1f | %.2e | %.2e | %.2e | %+.2e | %s |\n",
                          r.scene.c_str(), r.grid, r.backend.c_str(), r.method.c_str(), variant, r.median_ms,
                          r.median_ms > 0 ? 1000 / r.median_ms : 0, r.err.rel_rms, r.err.contrast_rms, r.err.peak,
                          r.err.energy, vs);
        else
            std::snprintf(buf, sizeof buf, "| %s | %d | %s | %s | %s | | | %s | | | | |\n", r.scene.c_str(), r.grid,
                          r.backend.c_str(), r.method.c_str(), variant, r.note.c_str());
        md << buf;
    }
    std::printf("%s", md.str().c_str());
    std::string mdfile = opt("--markdown", "");
    if (!mdfile.empty()) write_file_atomic(mdfile, md.str());
    std::string plot = opt("--plot", "");
    if (!plot.empty()) {
        if (csv.empty()) throw usage_error("--plot needs --csv");
        std::string cmd = "/usr/bin/python3 '" POND_SOURCE_DIR "/tools/plot_accuracy.py' '" + csv + "' '" + plot + "'";
        if (std::system(cmd.c_str()) != 0) throw std::runtime_error("plotting failed: " + cmd);
    }
    return 0;
}

} // namespace pond::cli
