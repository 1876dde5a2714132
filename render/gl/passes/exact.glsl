// exact.glsl: the sum of MODEL.md section 4 in float32, gathered per floor
// point over the square window of exact_window_for() about the flat landing
// offset (the same arithmetic, in the same order, as render/core/exact.cpp).
// ABSORPTION adds exp(-epsilon r).
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D h_tex;
layout(binding = 1) uniform sampler2D surface_tex;
layout(std430, binding = 0) writeonly buffer e_buf { float e[]; };

uniform int n;
uniform float delta;
uniform float depth;
uniform float a;      // a_eff
uniform float inv_z;  // 1 / Z(a_eff)
uniform float eps;    // extinction
uniform ivec2 offset; // flat landing offset, cells
uniform int radius;   // window half-width, cells

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    if (q.x >= n || q.y >= n) return;
    float half_cell = 0.5 * delta;
    float x0 = (float(q.x) + 0.5) * delta;
    float y0 = (float(q.y) + 0.5) * delta;
    ivec2 lo = max(ivec2(0), q - offset - radius);
    ivec2 hi = min(ivec2(n - 1), q - offset + radius);
    float acc = 0.0;
    for (int j = lo.y; j <= hi.y; ++j) {
        float py = y0 - (float(j) + 0.5) * delta;
        for (int i = lo.x; i <= hi.x; ++i) {
            vec4 s = texelFetch(surface_tex, ivec2(i, j), 0);
            if (s.w <= 0.0) continue;
            float px = x0 - (float(i) + 0.5) * delta;
            float column = max(depth + texelFetch(h_tex, ivec2(i, j), 0).x, half_cell);
            float pz = -column;
            float r2 = px * px + py * py + pz * pz;
            float dt = s.x * px + s.y * py + s.z * pz;
            if (dt <= 0.0) continue;
            vec3 c = cross(s.xyz, vec3(px, py, pz));
            float expo = a * dot(c, c) / r2;
            if (expo > 87.0) continue;
            float rinv = 1.0 / sqrt(r2);
            float wgt = exp(-expo) * inv_z * column * rinv * rinv * rinv;
#ifdef ABSORPTION
            wgt *= exp(-eps * r2 * rinv);
#endif
            acc += s.w * wgt;
        }
    }
    e[q.y * n + q.x] = acc * (delta * delta);
}
