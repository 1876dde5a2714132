// exact.glsl: the sum of MODEL.md section 4 in float32 over the square
// window of exact_window_for() about the flat landing offset (the same
// arithmetic, in the same order, as render/core/exact.cpp). Two stages:
//   NORMALISE  thin water: per cell, F /= its footprint weight summed over
//              the floor when that exceeds 1 (in place, in the surface image)
//   GATHER     E per floor point; ABSORPTION adds exp(-epsilon r)
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D h_tex;

uniform int n;
uniform float delta;
uniform float depth;
uniform float a;      // a_eff
uniform float inv_z;  // 1 / Z(a_eff)
uniform float eps;    // extinction
uniform ivec2 offset; // flat landing offset, cells
uniform int radius;   // window half-width, cells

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

#ifdef NORMALISE
layout(RGBA_TARGET, binding = 0) uniform image2D surface_img;
void main() {
    ivec2 c = ivec2(gl_GlobalInvocationID.xy);
    if (c.x >= n || c.y >= n) return;
    vec4 s = imageLoad(surface_img, c);
    if (s.w <= 0.0) return;
    float xs = (float(c.x) + 0.5) * delta, ys = (float(c.y) + 0.5) * delta;
    float h = texelFetch(h_tex, c, 0).x;
    ivec2 lo = max(ivec2(0), c + offset - radius);
    ivec2 hi = min(ivec2(n - 1), c + offset + radius);
    float total = 0.0, r2;
    for (int k = lo.y; k <= hi.y; ++k)
        for (int q = lo.x; q <= hi.x; ++q)
            total += weight(vec2((float(q) + 0.5) * delta - xs, (float(k) + 0.5) * delta - ys), h,
                            s.xyz, r2);
    total *= delta * delta;
    if (total > 1.0) imageStore(surface_img, c, vec4(s.xyz, s.w / total));
}
#endif

#ifdef GATHER
// OUT neighbouring floor points of one row per invocation. Along a window row
// they need the cells x0 - offset - radius + k + m (k = 0 .. 2 radius, m < OUT):
// a sliding window of OUT cells' terms (h, Lt, F) in registers, shifted by
// one cell per k, so each cell is fetched once for all OUT floor points
// instead of once per pair. Each floor point still sums its own square
// window in the order of the one-point gather (rows, then columns,
// ascending). A cell outside the grid, or dark, adds exactly 0.
#define OUT 8
layout(binding = 1) uniform sampler2D surface_tex;
layout(std430, binding = 0) writeonly buffer e_buf { float e[]; };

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
    int x0 = int(gl_GlobalInvocationID.x) * OUT, y = int(gl_GlobalInvocationID.y);
    if (x0 >= n || y >= n) return;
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
#endif
