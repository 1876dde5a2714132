// heightfield_simd.cpp: the float32 inner loop of the heightfield (see
// heightfield.h): one source's terms added along a run of cells of one row,
// 16 cells a step in GCC vector types, with exp and sin as polynomials.
// target_clones builds it for AVX-512, for AVX2 + FMA and for plain x86-64
// (or once, portably, elsewhere); the loader picks the clone the CPU has.
// Accuracy, per term and relative to its gain: exp to ~2e-7, sin to ~1e-7
// absolute, the distance to float rounding (tests/core/heightfield_test.cpp
// holds the sum to 1e-7 m of the double path).
#include "heightfield_simd.h"

#include <cstring>

namespace pond::detail {
namespace {

constexpr int lanes = 16;
typedef float vf __attribute__((vector_size(lanes * sizeof(float))));
typedef int vi __attribute__((vector_size(lanes * sizeof(int))));
typedef unsigned vu __attribute__((vector_size(lanes * sizeof(unsigned)))); // for shifts into the sign bit

[[gnu::always_inline]] inline vf splat(float x) { return vf{} + x; }

// The same bits as another vector type of the same size (GCC's vector cast).
template <class To, class From> [[gnu::always_inline]] inline To reinterpret_cast_v(From v) {
    static_assert(sizeof(To) == sizeof(From));
    return (To)v;
}

// Round to nearest (ties to even) for |x| < 2^22, without a library call.
[[gnu::always_inline]] inline vf round_near(vf x) {
    const vf magic = splat(12582912.0f); // 1.5 * 2^23
    return (x + magic) - magic;
}

// e^x for -126 ln 2 < x <= ~0. The terms summed never go lower: a cell is
// evaluated only where |gain| e^x >= 1e-7 m, and |gain| <= 100 m (strength
// and amplitude limits), so x >= -21 (or x = 0 when alpha is 0).
[[gnu::always_inline]] inline vf exp_neg(vf x) {
    vf y = x * splat(1.44269504088896341f); // log2 e
    vf n = round_near(y);
    vf z = (y - n) * splat(0.693147180559945309f); // |z| <= ln2 / 2
    // e^z by its Taylor series to z^7 (truncation under 5e-9 on |z| <= 0.35).
    vf p = splat(1.0f / 5040);
    p = p * z + splat(1.0f / 720);
    p = p * z + splat(1.0f / 120);
    p = p * z + splat(1.0f / 24);
    p = p * z + splat(1.0f / 6);
    p = p * z + splat(0.5f);
    p = p * z + splat(1.0f);
    p = p * z + splat(1.0f);
    vu e = reinterpret_cast_v<vu>(__builtin_convertvector(n, vi) + 127) << 23; // 2^n, n in [-126, 0]
    return p * reinterpret_cast_v<vf>(e);
}

// sin x for |x| < ~1e5: reduced by multiples of pi (Cody and Waite's three
// parts of pi), then the odd Taylor series to x^13 on [-pi/2, pi/2].
[[gnu::always_inline]] inline vf sin_any(vf x) {
    vf q = round_near(x * splat(0.318309886183790672f)); // 1 / pi
    vf r = x - q * splat(3.140625f);
    r = r - q * splat(9.67502593994140625e-4f);
    r = r - q * splat(1.509957990978376432e-7f);
    vf r2 = r * r;
    vf p = splat(1.0f / 6227020800.0f); // 1 / 13!
    p = p * r2 - splat(1.0f / 39916800.0f);
    p = p * r2 + splat(1.0f / 362880.0f);
    p = p * r2 - splat(1.0f / 5040.0f);
    p = p * r2 + splat(1.0f / 120.0f);
    p = p * r2 - splat(1.0f / 6.0f);
    vf s = r + r * r2 * p;
    vu odd = reinterpret_cast_v<vu>(__builtin_convertvector(q, vi)) << 31; // sin(r + q pi) = (-1)^q sin r
    return reinterpret_cast_v<vf>(reinterpret_cast_v<vu>(s) ^ odd);
}

// Lane by lane: GCC turns it into one vector square root (vsqrtps) in each clone.
[[gnu::always_inline]] inline vf sqrt_lanes(vf x) {
    vf r;
    for (int k = 0; k < lanes; ++k) r[k] = __builtin_sqrtf(x[k]);
    return r;
}

} // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
#define POND_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define POND_SIMD_CLONES
#endif

POND_SIMD_CLONES
void add_source_terms(float* acc, int lo, int hi, const row_term& t) {
    // Locals, so that the stores to acc need not reload them (acc may alias t as far as C++ knows).
    const vf sxf = splat(t.sxf), dyc2 = splat(t.dyc2), a1 = splat(t.a1), a0 = splat(t.a0);
    const vf k1 = splat(t.k1), k0 = splat(t.k0), gain = splat(t.gain);
    const int sxi = t.sxi;
    vf lanef;
    for (int k = 0; k < lanes; ++k) lanef[k] = static_cast<float>(k);
    // Lanes past the run's end add nothing: their mask, from a ramp of all
    // ones then zeros (a vector comparison here would be done lane by lane).
    static const int ramp[2 * lanes] = {-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
    for (int i = lo; i <= hi; i += lanes) {
        // u: the cell's offset from the source along the row, in cells; the
        // integer part is exact, so u is as good as float can hold it.
        vf u = splat(static_cast<float>(i - sxi)) + lanef - sxf;
        vf dc = sqrt_lanes(u * u + dyc2);
        vf h = gain * exp_neg(a1 * dc + a0) * sin_any(k1 * dc + k0);
        int left = hi - i + 1;
        if (left < lanes) {
            vi in;
            std::memcpy(&in, ramp + lanes - left, sizeof in);
            h = reinterpret_cast_v<vf>(reinterpret_cast_v<vi>(h) & in);
        }
        vf a;
        std::memcpy(&a, acc + i, sizeof a); // acc has `lanes` floats of room past the row
        a += h;
        std::memcpy(acc + i, &a, sizeof a);
    }
}

const char* simd_path() {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("x86-64-v4")) return "avx512";
    if (__builtin_cpu_supports("x86-64-v3")) return "avx2";
    return "sse2";
#else
    return "generic";
#endif
}

} // namespace pond::detail
