// resize.cpp: bilinear resampling of an RGB8 or 8-bit grey image, for a live viewer that
// asks for a frame side other than the pond's grid (see image.h).
#include "image.h"

#include <algorithm>
#include <cmath>

namespace pond {

namespace {
std::vector<std::uint8_t> resize(const std::vector<std::uint8_t>& px, int n, int size, int channels) {
    const auto ch = static_cast<std::size_t>(channels);
    std::vector<std::uint8_t> out(static_cast<std::size_t>(size) * size * ch);
    double scale = static_cast<double>(n) / size;
    for (int y = 0; y < size; ++y) {
        double sy = std::clamp((y + 0.5) * scale - 0.5, 0.0, n - 1.0);
        int y0 = static_cast<int>(sy), y1 = std::min(y0 + 1, n - 1);
        double fy = sy - y0;
        for (int x = 0; x < size; ++x) {
            double sx = std::clamp((x + 0.5) * scale - 0.5, 0.0, n - 1.0);
            int x0 = static_cast<int>(sx), x1 = std::min(x0 + 1, n - 1);
            double fx = sx - x0;
            for (std::size_t c = 0; c < ch; ++c) {
                auto at = [&](int i, int j) { return px[(static_cast<std::size_t>(j) * n + i) * ch + c]; };
                double v = (at(x0, y0) * (1 - fx) + at(x1, y0) * fx) * (1 - fy) +
                           (at(x0, y1) * (1 - fx) + at(x1, y1) * fx) * fy;
                out[(static_cast<std::size_t>(y) * size + x) * ch + c] = static_cast<std::uint8_t>(std::lround(v));
            }
        }
    }
    return out;
}
} // namespace

std::vector<std::uint8_t> resize_rgb8(const std::vector<std::uint8_t>& rgb, int n, int size) {
    return resize(rgb, n, size, 3);
}

std::vector<std::uint8_t> resize_grey8(const std::vector<std::uint8_t>& grey, int n, int size) {
    return resize(grey, n, size, 1);
}

} // namespace pond
