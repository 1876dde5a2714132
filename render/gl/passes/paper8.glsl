// paper8.glsl: the seed's 8-bit pipeline (MODEL.md 5) up to the function to
// convolve, mirroring render/core/paper8.cpp operation for operation (read its
// header comment): a signed field in [-b, b] is stored on codes 0..254 with
// zero on code 127 (store_signed), an unsigned one on 0..255 (q8); the
// 256-entry tables of make_paper8_tables() are read by nearest value
// (lut_index). The fields hold the decoded values the CPU holds, as floats
// (the decoded levels come from the host's tables, so every one is the CPU's
// float exactly). Two stages by #define:
//   STORE_H  h8 = store_signed(h, hb) into an R32F image
//   TERMS    passes 1-5 per cell: f_j into an RGBA32F image (paper's
//            convolution reads it, then stores E in 8 bits, PAPER8)
layout(local_size_x = 64, local_size_y = 1) in;

uniform int n;
uniform float h_bound;

// inv_len[256], transmission[256], refract[256], power[256], k / 255 for
// k = 0..255, then (k - 127) / 127 for k = 0..254, each as the CPU's float
// arithmetic rounds it (a shader compiler may turn / 255 into * (1 / 255)).
layout(std430, binding = 0) readonly buffer tables_buf { float tables[]; };

// `precise` everywhere: no fused multiply-add, so every rounding is the CPU's
// and a value on a quantisation step falls on the same side.
float q8(float u) {
    precise float c = clamp(u, 0.0, 1.0) * 255.0 + 0.5;
    return tables[1024 + int(c)];
}
int lut(float u) {
    precise float c = clamp(u, 0.0, 1.0) * 255.0 + 0.5;
    return int(c);
}
// The CPU's store_signed: code = round(clamp(127 + 127 x / b, 0, 254)),
// read back as (code - 127) / 127 * b.
float store_signed(float x, float bound) {
    precise float c = clamp(127.0 + 127.0 * x / bound, 0.0, 254.0);
    precise float r = tables[1280 + int(floor(c + 0.5))] * bound;
    return r;
}

#ifdef STORE_H
layout(binding = 0) uniform sampler2D h_tex;
layout(r32f, binding = 0) uniform writeonly image2D h8_out;
void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    imageStore(h8_out, p, vec4(store_signed(texelFetch(h_tex, p, 0).x, h_bound)));
}
#endif

#ifdef TERMS
layout(binding = 0) uniform sampler2D h8_tex;
#ifdef PATTERN
layout(binding = 1) uniform sampler2D ls_tex;
#endif
layout(rgba32f, binding = 0) uniform writeonly image2D terms_out;
uniform double delta; // the CPU's float delta, widened
uniform float g_bound, f_bound, eta;
uniform vec3 li;
uniform vec3 e_hat;
uniform float li_e; // Li . e, in float as the CPU sums it

double h8(int i, int j) { return double(texelFetch(h8_tex, ivec2(i, j), 0).x); }

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    int i = p.x, j = p.y;
    // Pass 1: derivatives (numpy convention, in double like gradient()) of
    // the stored h, stored adjusted; the normal through the 1/|n| table.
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
    precise float g2 = gx * gx + gy * gy;
    precise float inv_len = tables[lut(g2 / (1.0 + g2))];
    precise float nx = store_signed(-gx * inv_len, 1.0);
    precise float ny = store_signed(-gy * inv_len, 1.0);
    precise float nz = q8(inv_len);
    // Pass 2: cos_i, clamped.
    precise float ci = q8(-(li.x * nx + li.y * ny + li.z * nz));
    int ci_k = lut(ci);
    // Pass 3: G = Ls T(cos_i) (-Li . n) / f_bound.
#ifdef PATTERN
    precise float ls = q8(texelFetch(ls_tex, p, 0).x);
#else
    precise float ls = 1.0;
#endif
    precise float lin = li.x * gx + li.y * gy - li.z;
    precise float g = ci > 0.0 ? q8(ls * tables[256 + ci_k] * lin / f_bound) : 0.0;
    // Pass 4: Lt from the refraction table; Lt.e = eta (Li.e) + r (N.e).
    precise float r = tables[512 + ci_k];
    precise float ltx = store_signed(eta * li.x + r * nx, 1.0);
    precise float lty = store_signed(eta * li.y + r * ny, 1.0);
    precise float ltz = store_signed(eta * li.z + r * nz, 1.0);
    precise float le = q8(eta * li_e + r * (nx * e_hat.x + ny * e_hat.y + nz * e_hat.z));
    precise float pw = q8(tables[768 + lut(le)]);
    // Pass 5: the function to convolve, in units of E0 f_bound.
    precise float base = g * pw;
    imageStore(terms_out, p, vec4(store_signed(base * ltx, 1.0), store_signed(base * lty, 1.0),
                                  store_signed(base * ltz, 1.0), 0.0));
}
#endif
