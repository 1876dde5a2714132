// field.h: a square N x N grid of samples, row-major a[j][i] (row = y), the
// storage shared by every pass of the model (MODEL.md section 1), and the
// RGB8 image that the tone maps and the scene view hand out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pond {

template <class T> struct basic_field {
    int n = 0;
    std::vector<T> v;

    basic_field() = default;
    explicit basic_field(int size, T fill = T{})
        : n(size), v(static_cast<std::size_t>(size) * static_cast<std::size_t>(size), fill) {}

    T& at(int i, int j) { return v[static_cast<std::size_t>(j) * n + i]; }
    const T& at(int i, int j) const { return v[static_cast<std::size_t>(j) * n + i]; }
    T* row(int j) { return v.data() + static_cast<std::size_t>(j) * n; }
    const T* row(int j) const { return v.data() + static_cast<std::size_t>(j) * n; }
    std::size_t size() const { return v.size(); }
    bool empty() const { return v.empty(); }
};

using field = basic_field<float>;
using field_d = basic_field<double>;

struct rgb8_image {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgb; // rows top to bottom
    bool empty() const { return rgb.empty(); }
};

} // namespace pond
