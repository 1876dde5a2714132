// tonemap.cpp: the tone ramps of tonemap.h (MODEL.md section 7).
#include "tonemap.h"

#include <algorithm>
#include <cmath>

namespace pond {

namespace {
struct rgb {
    float r, g, b;
};
// The ramp: deep water, lit water, a bright caustic line.
constexpr rgb ramp_stops[3] = {{8, 38, 58}, {40, 150, 170}, {235, 255, 250}};
constexpr float ramp_mid = 0.6f;

rgb ramp(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    const rgb& a = x < ramp_mid ? ramp_stops[0] : ramp_stops[1];
    const rgb& b = x < ramp_mid ? ramp_stops[1] : ramp_stops[2];
    float t = x < ramp_mid ? x / ramp_mid : (x - ramp_mid) / (1 - ramp_mid);
    return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

std::uint8_t byte(float c) { return static_cast<std::uint8_t>(std::clamp(c + 0.5f, 0.0f, 255.0f)); }
// Position x in [0, 1] on a ramp -> its index, round(255 x).
std::uint8_t ramp_index(double x) { return static_cast<std::uint8_t>(std::clamp(x, 0.0, 1.0) * 255.0 + 0.5); }

// One loop for the caustics' colours and indices: put(k, entry) for pixel k
// and its tone table entry (tonemap.glsl's pixel() is its twin).
template <class Put>
void for_each_entry(const field& e, double e_flat, const display_desc& d, Put put) {
    const float inv = static_cast<float>(1.0 / display_norm(e_flat));
    const tone_window w = tone_window_for(e, e_flat, d);
    const float scale = inv / w.span / tone_table_vmax, offset = w.lo / w.span / tone_table_vmax;
    for (std::size_t k = 0; k < e.size(); ++k) {
        float u = e.v[k] * scale - offset; // v / v_max
        if (!(u > 0)) u = 0; // also NaN
        float s = u < 1 ? std::sqrt(u) : 1.0f;
        put(k, static_cast<std::size_t>(s * (tone_table_size - 1) + 0.5f));
    }
}

// The height view's position on its ramp: +-scale to the ends, 0.5 if not finite.
template <class Put>
void for_each_height(const field& h, double scale, Put put) {
    const float inv = static_cast<float>(scale > 0 ? 1.0 / scale : 1.0);
    for (std::size_t k = 0; k < h.size(); ++k) {
        float x = std::clamp(0.5f + 0.5f * h.v[k] * inv, 0.0f, 1.0f);
        if (!std::isfinite(x)) x = 0.5f;
        put(k, ramp_index(x));
    }
}
} // namespace

const tone_tables& tone_ramp_tables(double exposure, double gamma) {
    struct cached {
        double exposure = -1, gamma = -1;
        tone_tables t;
    };
    thread_local cached c;
    if (c.exposure == exposure && c.gamma == gamma) return c.t;
    for (int i = 0; i < ramp_size; ++i) {
        rgb col = ramp(static_cast<float>(i) / (ramp_size - 1));
        c.t.palette[static_cast<std::size_t>(i)] = {byte(col.r), byte(col.g), byte(col.b)};
    }
    constexpr double ln2 = 0.69314718055994531;
    for (int k = 0; k < tone_table_size; ++k) {
        double sk = static_cast<double>(k) / (tone_table_size - 1);
        double v = tone_table_vmax * sk * sk;
        // 1 - 2^(-exposure v): the undisturbed floor (v = 1) sits at mid-ramp.
        double x = std::pow(1.0 - std::exp(-ln2 * exposure * v), 1.0 / gamma);
        auto i = ramp_index(x);
        c.t.index[static_cast<std::size_t>(k)] = i;
        c.t.rgb[static_cast<std::size_t>(k)] = c.t.palette[i];
    }
    c.exposure = exposure, c.gamma = gamma;
    return c.t;
}

const ramp_palette& height_palette() {
    static const ramp_palette p = [] {
        ramp_palette out{};
        for (int i = 0; i < ramp_size; ++i) {
            float x = static_cast<float>(i) / (ramp_size - 1);
            out[static_cast<std::size_t>(i)] = {byte(30 + 200 * x), byte(50 + 195 * x), byte(90 + 165 * x)};
        }
        return out;
    }();
    return p;
}

tone_window tone_window_for(const field& e, double e_flat, const display_desc& d) {
    tone_window w;
    if (!d.stretch || e.empty()) return w;
    const float inv = static_cast<float>(1.0 / display_norm(e_flat));
    std::vector<float> v(e.v);
    auto at = [&](double q) {
        auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
        std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
        return v[k] * inv;
    };
    float p1 = at(0.01), p99 = at(0.99);
    if (p99 > p1) w.lo = p1, w.span = 0.5f * (p99 - p1);
    return w;
}

std::vector<std::uint8_t> tonemap_caustics(const field& e, double e_flat, const display_desc& d) {
    const tone_table& t = tone_ramp(d.exposure, d.gamma);
    std::vector<std::uint8_t> out(e.size() * 3);
    for_each_entry(e, e_flat, d, [&](std::size_t k, std::size_t entry) {
        const auto& c = t[entry];
        out[3 * k] = c[0], out[3 * k + 1] = c[1], out[3 * k + 2] = c[2];
    });
    return out;
}

std::vector<std::uint8_t> tone_index_caustics(const field& e, double e_flat, const display_desc& d) {
    const auto& index = tone_ramp_tables(d.exposure, d.gamma).index;
    std::vector<std::uint8_t> out(e.size());
    for_each_entry(e, e_flat, d, [&](std::size_t k, std::size_t entry) { out[k] = index[entry]; });
    return out;
}

std::vector<std::uint8_t> tonemap_height(const field& h, double scale) {
    const ramp_palette& p = height_palette();
    std::vector<std::uint8_t> out(h.size() * 3);
    for_each_height(h, scale, [&](std::size_t k, std::uint8_t i) {
        out[3 * k] = p[i][0], out[3 * k + 1] = p[i][1], out[3 * k + 2] = p[i][2];
    });
    return out;
}

std::vector<std::uint8_t> tone_index_height(const field& h, double scale) {
    std::vector<std::uint8_t> out(h.size());
    for_each_height(h, scale, [&](std::size_t k, std::uint8_t i) { out[k] = i; });
    return out;
}

std::vector<std::uint8_t> expand_ramp(const std::vector<std::uint8_t>& index, const ramp_palette& p) {
    std::vector<std::uint8_t> out(index.size() * 3);
    for (std::size_t k = 0; k < index.size(); ++k) {
        const auto& c = p[index[k]];
        out[3 * k] = c[0], out[3 * k + 1] = c[1], out[3 * k + 2] = c[2];
    }
    return out;
}

double height_scale(const field& h) {
    float peak = 0;
    for (float x : h.v)
        if (std::isfinite(x)) peak = std::max(peak, std::fabs(x));
    return std::max(static_cast<double>(peak), 1e-9);
}

} // namespace pond
