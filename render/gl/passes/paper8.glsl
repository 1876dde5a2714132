// paper8.glsl: the seed's 8-bit pipeline (MODEL.md 5, render/core/paper8.cpp)
// up to the function to convolve. Every stored field is an RGBA8 image of an
// adjusted value 0.5 + 0.5 f / bound; every value is quantised exactly as the
// CPU's quantise8() before it is stored, so the image holds k / 255 exactly.
// Two stages by #define:
//   STORE_H  h~ = 1/2 + h / (2 hb) into an R8 image
//   TERMS    passes 1-5 of the seed per cell, f_j adjusted into an RGBA8 image
// The 256-entry tables are read by nearest value (lut_index of the CPU).
layout(local_size_x = 8, local_size_y = 8) in;

uniform int n;
uniform float h_bound;

// inv_len[256], transmission[256], refract[256], power[256], then k / 255
// for k = 0..255 as the CPU's float division rounds it (a shader compiler may
// turn / 255 into * (1 / 255), one ulp off, and products of stored values
// often fall exactly on a quantisation step).
layout(std430, binding = 0) readonly buffer tables_buf { float tables[]; };

// `precise` everywhere: no fused multiply-add, so every rounding is the CPU's
// and a value on a quantisation step falls on the same side.
float q8(float u) {
    precise float c = clamp(u, 0.0, 1.0) * 255.0 + 0.5;
    return tables[1024 + int(c)];
}
// A stored 8-bit texel back to the CPU's k / 255.
float texel8(float t) { return tables[1024 + int(t * 255.0 + 0.5)]; }
int lut(float u) {
    precise float c = clamp(u, 0.0, 1.0) * 255.0 + 0.5;
    return int(c);
}
float store_signed(float x, float bound) {
    precise float u = 0.5 + 0.5 * x / bound;
    precise float r = (q8(u) - 0.5) * 2.0 * bound;
    return r;
}

#ifdef STORE_H
layout(binding = 0) uniform sampler2D h_tex;
layout(r8, binding = 0) uniform writeonly image2D h8_out;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    imageStore(h8_out, p, vec4(q8(0.5 + 0.5 * texelFetch(h_tex, p, 0).x / h_bound)));
}
#endif

#ifdef TERMS
layout(binding = 0) uniform sampler2D h8_tex;
#ifdef PATTERN
layout(binding = 1) uniform sampler2D ls_tex;
#endif
layout(rgba8, binding = 0) uniform writeonly image2D terms_out;
uniform double delta;
uniform float g_bound, f_bound, eta;
uniform vec3 li;
uniform vec3 e_hat;

// The stored h, decoded as the CPU holds it.
double h8(int i, int j) {
    precise float h = (texel8(texelFetch(h8_tex, ivec2(i, j), 0).x) - 0.5) * 2.0 * h_bound;
    return double(h);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    int i = p.x, j = p.y;
    // Pass 1: derivatives of the stored h (numpy convention), stored adjusted.
    double gxd = 0.0LF, gyd = 0.0LF;
    if (n >= 2) {
        if (i == 0) gxd = (h8(1, j) - h8(0, j)) / delta;
        else if (i == n - 1) gxd = (h8(n - 1, j) - h8(n - 2, j)) / delta;
        else gxd = (h8(i + 1, j) - h8(i - 1, j)) / (2.0LF * delta);
        if (j == 0) gyd = (h8(i, 1) - h8(i, 0)) / delta;
        else if (j == n - 1) gyd = (h8(i, n - 1) - h8(i, n - 2)) / delta;
        else gyd = (h8(i, j + 1) - h8(i, j - 1)) / (2.0LF * delta);
    }
    precise float gx = store_signed(float(gxd), g_bound);
    precise float gy = store_signed(float(gyd), g_bound);
    precise float inv_len = tables[lut((gx * gx + gy * gy) / (2.0 * g_bound * g_bound))];
    precise float nx = store_signed(-gx * inv_len, 1.0);
    precise float ny = store_signed(-gy * inv_len, 1.0);
    precise float nz = q8(inv_len);
    // Pass 2: cos_i, clamped.
    precise float ci = q8(-(li.x * nx + li.y * ny + li.z * nz));
    int ci_k = lut(ci);
    // Pass 3: Ls cos_i T(cos_i).
#ifdef PATTERN
    precise float ls = q8(texelFetch(ls_tex, p, 0).x);
#else
    precise float ls = 1.0;
#endif
    precise float g = q8(ls * ci * tables[256 + ci_k]);
    // Pass 4: Lt from the refraction table, then Lt_j (Lt.e)^(n-1).
    precise float r = tables[512 + ci_k];
    precise vec3 lt = vec3(store_signed(eta * li.x + r * nx, 1.0), store_signed(eta * li.y + r * ny, 1.0),
                   store_signed(eta * li.z + r * nz, 1.0));
    precise float le = q8(lt.x * e_hat.x + lt.y * e_hat.y + lt.z * e_hat.z);
    precise float pw = q8(tables[768 + lut(le)]);
    // Pass 5: the function to convolve, adjusted, in units of E0 f_bound.
    precise float len = 1.0 / inv_len;
    precise float base = g * len / f_bound * pw;
    precise vec3 f = 0.5 + 0.5 * (base * lt);
    imageStore(terms_out, p, vec4(q8(f.x), q8(f.y), q8(f.z), 0.0));
}
#endif
