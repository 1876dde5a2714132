// exact.glsl: the sum of MODEL.md section 4 in float32, by cell as in
// render/core/exact.cpp: each lit cell adds its light to the floor points of
// its own cone box (exact_cell_boxes(), computed on the host), with float
// atomics (GL_NV_shader_atomic_float). The boxes come as work items of at
// most a few thousand pairs each (a cell's box, or a band of its rows for a
// large box), so no invocation runs a long loop: llvmpipe ends every loop of
// an invocation after 65535 iterations in all (LP_MAX_TGSI_LOOP_ITERATIONS),
// which silently cut the square-window gather short when it was used for
// every window (it is kept for small windows only, GATHER). Stages:
//   NORM_SUM    thin water: per item, the cell's footprint weights summed
//               over the item's pairs, added to total[cell]
//   NORM_APPLY  thin water: per cell, F /= total delta^2 when that exceeds 1
//               (in place, in the surface image)
//   DEPOSIT     per item, F delta^2 w (times exp(-epsilon r): ABSORPTION)
//               added to E at each floor point
//   GATHER      a small window (see exact.cpp, exact_uses_gather): E per
//               floor point over the square window of exact_window_for()
//               about the flat landing offset, rows y0 .. y1 - 1 per dispatch
#extension GL_NV_shader_atomic_float : require
#if defined(NORM_APPLY) || defined(GATHER)
layout(local_size_x = 8, local_size_y = 8) in;
#else
layout(local_size_x = 64, local_size_y = 1) in;
#endif

layout(binding = 0) uniform sampler2D h_tex;

uniform int n;
uniform float delta;
uniform float depth;
uniform float a;      // a_eff
uniform float inv_z;  // 1 / Z(a_eff)
uniform float eps;    // extinction
uniform int item0;    // the first item of this dispatch
uniform int items;    // items in this dispatch

// The lobe and solid-angle weight of light from a cell (h, lt) reaching a
// floor point offset p from it; r2 is returned.
float weight(vec2 p, float h, vec3 lt, out float r2) {
    float column = max(depth + h, 0.5 * delta);
    float pz = -column;
    r2 = p.x * p.x + p.y * p.y + pz * pz;
    float dt = lt.x * p.x + lt.y * p.y + lt.z * pz;
    if (dt <= 0.0) return 0.0;
    vec3 c = vec3(lt.y * pz - lt.z * p.y, lt.z * p.x - lt.x * pz, lt.x * p.y - lt.y * p.x);
    float expo = a * (c.x * c.x + c.y * c.y + c.z * c.z) / r2;
    if (expo > 87.0) return 0.0;
    float rinv = 1.0 / sqrt(r2);
    return exp(-expo) * inv_z * column * rinv * rinv * rinv;
}

#ifdef GATHER
// OUT neighbouring floor points of one row per invocation. Along a window row
// they need the cells x0 - offset - radius + k + m (k = 0 .. 2 radius, m < OUT):
// a sliding window of OUT cells' terms (h, Lt, F) in registers, shifted by
// one cell per k, so each cell is fetched once for all OUT floor points
// instead of once per pair. A cell outside the grid, or dark, adds exactly 0.
#define OUT 8
layout(binding = 1) uniform sampler2D surface_tex;
layout(std430, binding = 0) writeonly buffer e_buf { float e[]; };
uniform ivec2 offset; // flat landing offset, cells
uniform int radius;   // window half-width, cells
uniform int y0, y1;   // the floor rows of this dispatch

struct cell_terms {
    vec3 lt;
    float f, h, xc;
};
cell_terms cell_at(int i, int j) {
    int ic = clamp(i, 0, n - 1);
    vec4 s = texelFetch(surface_tex, ivec2(ic, j), 0);
    cell_terms c;
    c.lt = s.xyz;
    c.f = (i == ic && s.w > 0.0) ? s.w : 0.0;
    c.h = texelFetch(h_tex, ivec2(ic, j), 0).x;
    c.xc = (float(i) + 0.5) * delta;
    return c;
}

void main() {
    int x0 = int(gl_GlobalInvocationID.x) * OUT, y = y0 + int(gl_GlobalInvocationID.y);
    if (x0 >= n || y >= y1) return;
    float yq = (float(y) + 0.5) * delta;
    float acc[OUT];
    float xq[OUT];
    for (int m = 0; m < OUT; ++m) {
        acc[m] = 0.0;
        xq[m] = (float(x0 + m) + 0.5) * delta;
    }
    const int ibase = x0 - offset.x - radius; // the first cell of floor point x0's window
    int jlo = max(0, y - offset.y - radius), jhi = min(n - 1, y - offset.y + radius);
    for (int j = jlo; j <= jhi; ++j) {
        float py = yq - (float(j) + 0.5) * delta;
        cell_terms w[OUT];
        for (int m = 0; m < OUT - 1; ++m) w[m + 1] = cell_at(ibase + m, j);
        for (int k = 0; k <= 2 * radius; ++k) {
            for (int m = 0; m < OUT - 1; ++m) w[m] = w[m + 1];
            w[OUT - 1] = cell_at(ibase + k + OUT - 1, j);
            for (int m = 0; m < OUT; ++m) {
                float r2;
                float wgt = weight(vec2(xq[m] - w[m].xc, py), w[m].h, w[m].lt, r2);
#ifdef ABSORPTION
                wgt *= exp(-eps * sqrt(r2));
#endif
                acc[m] += w[m].f * wgt;
            }
        }
    }
    for (int m = 0; m < OUT; ++m)
        if (x0 + m < n) e[y * n + x0 + m] = acc[m] * (delta * delta);
}
#elif defined(NORM_APPLY)
layout(RGBA_TARGET, binding = 0) uniform image2D surface_img;
layout(std430, binding = 1) readonly buffer total_buf { float total[]; };
void main() {
    ivec2 c = ivec2(gl_GlobalInvocationID.xy);
    if (c.x >= n || c.y >= n) return;
    vec4 s = imageLoad(surface_img, c);
    if (s.w <= 0.0) return;
    float t = total[c.y * n + c.x] * (delta * delta);
    if (t > 1.0) imageStore(surface_img, c, vec4(s.xyz, s.w / t));
}
#else
// One item: cell index; rows k0 | k1 << 16; columns q0 | q1 << 16.
layout(std430, binding = 2) readonly buffer item_buf { uvec4 item[]; };
layout(binding = 1) uniform sampler2D surface_tex;
#ifdef NORM_SUM
layout(std430, binding = 1) buffer total_buf { float total[]; };
#else
layout(std430, binding = 0) buffer e_buf { float e[]; };
#endif

void main() {
    int id = int(gl_GlobalInvocationID.x);
    if (id >= items) return;
    uvec4 it = item[item0 + id];
    int cell = int(it.x);
    int i = cell % n, j = cell / n;
    int k0 = int(it.y & 0xffffu), k1 = int(it.y >> 16), q0 = int(it.z & 0xffffu),
        q1 = int(it.z >> 16);
    vec4 s = texelFetch(surface_tex, ivec2(i, j), 0);
    float h = texelFetch(h_tex, ivec2(i, j), 0).x;
    float xs = (float(i) + 0.5) * delta, ys = (float(j) + 0.5) * delta;
#ifdef NORM_SUM
    float sum = 0.0, r2;
    for (int k = k0; k <= k1; ++k) {
        float py = (float(k) + 0.5) * delta - ys;
        for (int q = q0; q <= q1; ++q) sum += weight(vec2((float(q) + 0.5) * delta - xs, py), h, s.xyz, r2);
    }
    if (sum != 0.0) atomicAdd(total[cell], sum);
#else
    float fa = s.w * (delta * delta);
    if (!(fa > 0.0)) return;
    for (int k = k0; k <= k1; ++k) {
        float py = (float(k) + 0.5) * delta - ys;
        for (int q = q0; q <= q1; ++q) {
            float r2;
            float w = weight(vec2((float(q) + 0.5) * delta - xs, py), h, s.xyz, r2);
            if (w == 0.0) continue;
#ifdef ABSORPTION
            w *= exp(-eps * sqrt(r2));
#endif
            atomicAdd(e[k * n + q], fa * w);
        }
    }
#endif
}
#endif
