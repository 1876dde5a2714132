// bench_util.cpp: the helpers the benchmarks share (bench_util.h).
#include "bench_util.h"

#include <algorithm>
#include <sstream>

namespace pond::cli {

std::vector<std::string> split(const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ','))
        if (!item.empty()) out.push_back(item);
    return out;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::string option(const scene_args& sa, const std::string& key, const std::string& def) {
    auto it = sa.options.find(key);
    return it == sa.options.end() ? def : it->second;
}

std::vector<int> whole_numbers(const std::string& list, const std::string& key, int lo, int hi) {
    std::vector<int> out;
    for (const std::string& item : split(list)) {
        std::size_t used = 0;
        int n = 0;
        try {
            n = std::stoi(item, &used);
        } catch (const std::exception&) {
        }
        if (used != item.size() || n < lo || n > hi)
            throw usage_error(key + ": each must be a whole number in " + std::to_string(lo) +
                              ".." + std::to_string(hi) + ", got '" + item + "'");
        out.push_back(n);
    }
    if (out.empty()) throw usage_error(key + ": needs at least one value");
    return out;
}

double positive_number(const scene_args& sa, const std::string& key, const std::string& def) {
    const std::string v = option(sa, key, def);
    try {
        std::size_t used = 0;
        double x = std::stod(v, &used);
        if (used == v.size() && x > 0) return x;
    } catch (const std::exception&) {
    }
    throw usage_error(key + ": must be a positive number, got '" + v + "'");
}

std::vector<method> parse_methods(const std::string& list) {
    std::vector<method> out;
    for (const std::string& m : split(list)) {
        method mm;
        if (!parse_method(m, mm)) throw usage_error("--methods: unknown method '" + m + "'");
        out.push_back(mm);
    }
    return out;
}

} // namespace pond::cli
