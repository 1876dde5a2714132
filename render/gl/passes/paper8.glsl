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

float q8(float u) { return float(int(clamp(u, 0.0, 1.0) * 255.0 + 0.5)) / 255.0; }
int lut(float u) { return int(clamp(u, 0.0, 1.0) * 255.0 + 0.5); }
float store_signed(float x, float bound) { return (q8(0.5 + 0.5 * x / bound) - 0.5) * 2.0 * bound; }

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
// inv_len[256], transmission[256], refract[256], power[256]
layout(std430, binding = 0) readonly buffer tables_buf { float tables[]; };
uniform double delta;
uniform float g_bound, f_bound, eta;
uniform vec3 li;
uniform vec3 e_hat;

// The stored h, decoded as the CPU holds it.
double h8(int i, int j) { return double((texelFetch(h8_tex, ivec2(i, j), 0).x - 0.5) * 2.0 * h_bound); }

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
    float gx = store_signed(float(gxd), g_bound);
    float gy = store_signed(float(gyd), g_bound);
    float inv_len = tables[lut((gx * gx + gy * gy) / (2.0 * g_bound * g_bound))];
    float nx = store_signed(-gx * inv_len, 1.0);
    float ny = store_signed(-gy * inv_len, 1.0);
    float nz = q8(inv_len);
    // Pass 2: cos_i, clamped.
    float ci = q8(-(li.x * nx + li.y * ny + li.z * nz));
    int ci_k = lut(ci);
    // Pass 3: Ls cos_i T(cos_i).
#ifdef PATTERN
    float ls = q8(texelFetch(ls_tex, p, 0).x);
#else
    float ls = 1.0;
#endif
    float g = q8(ls * ci * tables[256 + ci_k]);
    // Pass 4: Lt from the refraction table, then Lt_j (Lt.e)^(n-1).
    float r = tables[512 + ci_k];
    vec3 lt = vec3(store_signed(eta * li.x + r * nx, 1.0), store_signed(eta * li.y + r * ny, 1.0),
                   store_signed(eta * li.z + r * nz, 1.0));
    float le = q8(lt.x * e_hat.x + lt.y * e_hat.y + lt.z * e_hat.z);
    float pw = q8(tables[768 + lut(le)]);
    // Pass 5: the function to convolve, adjusted, in units of E0 f_bound.
    float len = 1.0 / inv_len;
    float base = g * len / f_bound * pw;
    imageStore(terms_out, p, vec4(q8(0.5 + 0.5 * base * lt.x), q8(0.5 + 0.5 * base * lt.y),
                                  q8(0.5 + 0.5 * base * lt.z), 0.0));
}
#endif
