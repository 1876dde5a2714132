// heightfield_simd.h: the float32 inner loop of compute_heightfield, apart so
// that it can be built for several instruction sets (heightfield_simd.cpp).
#pragma once

namespace pond::detail {

// One source on one row, in cell units: cell i lies u = (i - sxi) - sxf cells
// from the source along the row and dyc2 cells^2 off it, so d = delta sqrt(u^2 + dyc2);
// its term is gain exp(a1 dc + a0) sin(k1 dc + k0) with dc = d / delta.
struct row_term {
    int sxi;
    float sxf, dyc2;
    float a1, a0; // alpha delta, -alpha f
    float k1, k0; // K delta, -(omega tau mod 2 pi)
    float gain;
};

// acc[i] += the term, for i in [lo, hi]; acc must have 16 floats of room past hi.
void add_source_terms(float* acc, int lo, int hi, const row_term& t);

// "avx512", "avx2", "sse2" (x86-64 clones) or "generic".
const char* simd_path();

} // namespace pond::detail
