// paper.glsl: the seed's approximation (MODEL.md 5) in two stages, picked by
// a #define:
//   TERMS     f_j = F Lt_j (Lt.e)^(n-1) per cell into an RGBA32F image
//   CONVOLVE  E = max(0, sum_j f_j (*) g_j): the three K x K convolutions in
//             one pass, taps from make_paper_kernel(); with PAPER8 (the f_j
//             are paper8's decoded 8-bit values) E is stored in 8 bits as
//             E / e_bound.
// Same arithmetic, same order as render/core/paper.cpp (and paper8.cpp).
layout(local_size_x = 64, local_size_y = 1) in;

uniform int n;

#ifdef TERMS
layout(binding = 1) uniform sampler2D surface_tex;
layout(RGBA_TARGET, binding = 0) uniform writeonly image2D terms_out;
uniform vec3 e_hat;
uniform float nm1; // n - 1

// log(x) for x in (0, 1]: near 1 the series of log(1 - d) keeps the relative
// precision a float log2 loses there; (n - 1) log(x) amplifies it 2000-fold.
float log_unit(float x) {
    float d = 1.0 - x; // exact for x in [0.5, 1]
    if (d < 0.0625)
        return -d * (1.0 + d * (0.5 + d * (1.0 / 3.0 + d * (0.25 + d * (0.2 + d * (1.0 / 6.0 +
                   d * (1.0 / 7.0 + d * 0.125)))))));
    return log(x);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    vec4 s = texelFetch(surface_tex, p, 0);
    float le = s.x * e_hat.x + s.y * e_hat.y + s.z * e_hat.z;
    float w = (s.w > 0.0 && le > 0.0) ? s.w * exp(nm1 * log_unit(le)) : 0.0;
    imageStore(terms_out, p, vec4(w * s.x, w * s.y, w * s.z, 0.0));
}
#endif

#ifdef CONVOLVE
layout(binding = 2) uniform sampler2D terms_tex;
layout(std430, binding = 0) writeonly buffer e_buf { float e[]; };
// gx, gy, gz interleaved per tap, row-major [dv][du].
layout(std430, binding = 1) readonly buffer taps_buf { float taps[]; };
uniform int k;
uniform ivec2 offset;
#ifdef PAPER8
uniform float scale; // E0 f_bound, in float as paper8.cpp multiplies
uniform float e_bound;
// paper8's tables; from 1024 on, k / 255 as the CPU rounds it (see paper8.glsl).
layout(std430, binding = 2) readonly buffer tables_buf { float tables[]; };
float q8(float u) {
    precise float c = clamp(u, 0.0, 1.0) * 255.0 + 0.5;
    return tables[1024 + int(c)];
}
#endif

#ifdef PAPER8
float store_e(float acc) {
    precise float v = acc * scale / e_bound;
    return q8(v) * e_bound;
}
#else
float store_e(float acc) { return acc; }
#endif

#ifdef KSIZE
// KSIZE (a compile-time K, for K <= 15): each invocation computes OUT
// neighbouring floor points of one row. Per kernel row it reads the
// KSIZE + OUT - 1 terms they share once into registers (the loops unroll) and
// the taps at constant addresses (llvmpipe loads those once for all lanes):
// (KSIZE + OUT - 1) / OUT texel fetches per tap row and floor point instead of
// KSIZE. Outside the grid the terms are 0, adding exactly nothing; every
// floor point sums in the CPU's order (dv, then du).
#define OUT 8
#define SPAN (KSIZE + OUT - 1)
void main() {
    const int half_k = KSIZE / 2;
    int x0 = int(gl_GlobalInvocationID.x) * OUT, y = int(gl_GlobalInvocationID.y);
    if (x0 >= n || y >= n) return;
    float acc[OUT];
    for (int m = 0; m < OUT; ++m) acc[m] = 0.0;
    const int ibase = x0 - offset.x - half_k;
    for (int dv = -half_k; dv <= half_k; ++dv) {
        int j = y - offset.y - dv;
        bool jin = j >= 0 && j < n;
        int jc = clamp(j, 0, n - 1);
        vec3 w[SPAN];
        for (int t = 0; t < SPAN; ++t) {
            int i = ibase + t;
            int ic = clamp(i, 0, n - 1);
            vec3 f = texelFetch(terms_tex, ivec2(ic, jc), 0).xyz;
            w[t] = (jin && i == ic) ? f : vec3(0.0);
        }
        for (int du = -half_k; du <= half_k; ++du) {
            int t = 3 * ((dv + half_k) * KSIZE + (du + half_k));
            float gx = taps[t], gy = taps[t + 1], gz = taps[t + 2];
            for (int m = 0; m < OUT; ++m) {
                vec3 f = w[m - du + half_k];
                precise float tap = f.x * gx + f.y * gy + f.z * gz;
                acc[m] += tap;
            }
        }
    }
    for (int m = 0; m < OUT; ++m)
        if (x0 + m < n) e[y * n + x0 + m] = store_e(max(acc[m], 0.0));
}
#else
// A runtime K: one floor point per invocation, the taps read per lane.
void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    if (q.x >= n || q.y >= n) return;
    const int half_k = k / 2;
    float acc = 0.0;
    for (int dv = -half_k; dv <= half_k; ++dv) {
        int j = q.y - offset.y - dv;
        bool jin = j >= 0 && j < n;
        for (int du = -half_k; du <= half_k; ++du) {
            int i = q.x - offset.x - du;
            int t = 3 * ((dv + half_k) * k + (du + half_k));
            vec3 f = (jin && i >= 0 && i < n) ? texelFetch(terms_tex, ivec2(i, j), 0).xyz : vec3(0.0);
            precise float tap = f.x * taps[t] + f.y * taps[t + 1] + f.z * taps[t + 2];
            acc += tap;
        }
    }
    e[q.y * n + q.x] = store_e(max(acc, 0.0));
}
#endif
#endif
