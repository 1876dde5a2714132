// encode.cpp: the output formats and the 16-bit grey encodings (image.h).
#include "image.h"

#include "../core/names.h"

#include <algorithm>
#include <cmath>

namespace pond {

namespace {
constexpr enum_name<format> format_names[] = {{"png", format::png},
                                                 {"png-index", format::png_index},
                                                 {"png16", format::png16},
                                                 {"npy", format::npy}};
} // namespace

bool parse_format(std::string_view s, format& out) { return parse_name(format_names, s, out); }
std::string_view to_string(format f) { return name_of(format_names, f); }

std::string_view content_type(format f) { return f == format::npy ? "application/x-npy" : "image/png"; }

std::vector<std::uint16_t> grey16_from(const field& e, double e_flat) {
    const double inv = 1.0 / (e_flat > 0 ? e_flat : 1.0);
    std::vector<std::uint16_t> out(e.size());
    for (std::size_t k = 0; k < e.size(); ++k) {
        double v = std::round(static_cast<double>(e.v[k]) * inv * 16384.0);
        if (!std::isfinite(v)) v = 0;
        out[k] = static_cast<std::uint16_t>(std::clamp(v, 0.0, 65535.0));
    }
    return out;
}

std::vector<std::uint16_t> grey16_signed(const field& h, double scale) {
    std::vector<std::uint16_t> g(h.size());
    for (std::size_t k = 0; k < g.size(); ++k)
        g[k] = static_cast<std::uint16_t>(std::clamp(std::round((h.v[k] / scale + 1.0) * 32767.5), 0.0, 65535.0));
    return g;
}

} // namespace pond
