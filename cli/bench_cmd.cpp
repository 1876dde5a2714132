// bench_cmd.cpp: `pond bench`: the median time per frame of every method on
// every backend and grid size, with its per-pass breakdown.
#include "commands.h"
#include "scene_args.h"

#include "io/image.h"
#include "select.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

namespace pond::cli {

namespace {

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : (v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]));
}

struct row {
    std::string backend, method;
    int grid = 0, runs = 0;
    double median_ms = 0;
    std::map<std::string, double> pass_ms; // median per pass
    std::string note;
};

} // namespace

int accuracy_command(const args& a); // bench_accuracy.cpp

int bench_command(const args& a_in) {
    if (!a_in.empty() && a_in[0] == "accuracy") return accuracy_command(args(a_in.begin() + 1, a_in.end()));
    scene_args sa = parse_scene_args(a_in, {}, {"--grids", "--methods", "--backends", "--runs", "--csv", "--budget"});
    auto opt = [&](const std::string& k, const std::string& def) {
        auto it = sa.options.find(k);
        return it == sa.options.end() ? def : it->second;
    };
    std::vector<int> grids;
    for (const std::string& g : split(opt("--grids", "128,256,512,1024"))) grids.push_back(std::stoi(g));
    std::vector<method> methods;
    for (const std::string& m : split(opt("--methods", "reference,exact,splat,paper,paper8"))) {
        method mm;
        if (!parse_method(m, mm)) throw usage_error("--methods: unknown method '" + m + "'");
        methods.push_back(mm);
    }
    const int runs = std::max(1, std::stoi(opt("--runs", "7")));
    const double budget_ms = std::stod(opt("--budget", "20000")); // per configuration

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
                double spent = 0;
                try {
                    // One warm-up frame (shader compile, allocation), then timed frames.
                    auto t0 = std::chrono::steady_clock::now();
                    bc.chosen->render(rq);
                    spent = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
                    for (int k = 0; k < runs && (k == 0 || spent < budget_ms); ++k) {
                        auto t1 = std::chrono::steady_clock::now();
                        frame f = bc.chosen->render(rq);
                        double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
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
                t.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
            }
            std::printf("| %s | %d | %.3f | %zu |\n", std::string(to_string(fmt)).c_str(), n, median(t), bytes);
        }
    }

    std::string csv = opt("--csv", "");
    if (!csv.empty()) {
        std::ofstream out(csv);
        out << "backend,method,grid,median_ms,fps,runs,passes\n";
        for (const row& r : rows) {
            std::string ps;
            for (auto& [name, ms] : r.pass_ms) ps += (ps.empty() ? "" : ";") + name + "=" + std::to_string(ms);
            out << r.backend << ',' << r.method << ',' << r.grid << ',' << r.median_ms << ','
                << (r.median_ms > 0 ? 1000.0 / r.median_ms : 0.0) << ',' << r.runs << ',' << ps << '\n';
        }
        if (!out) throw std::runtime_error("cannot write " + csv);
    }
    return 0;
}

} // namespace pond::cli
