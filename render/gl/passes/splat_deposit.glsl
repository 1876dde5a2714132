// splat_deposit.glsl: the splat method's forward deposit (MODEL.md 5): each
// cell's refracted ray lands at S + t Lt and its flux F exp(-epsilon t)
// (ABSORPTION) is added bilinearly to the four nearest floor samples, with
// float atomics (GL_NV_shader_atomic_float). E = deposit / delta^2 and the
// deposit is F delta^2, so the areas cancel, as in render/core/splat.cpp.
#extension GL_NV_shader_atomic_float : require
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D h_tex;
layout(binding = 1) uniform sampler2D surface_tex;
layout(std430, binding = 0) buffer deposit_buf { float deposit[]; };

uniform int n;
uniform float delta;
uniform float depth;
uniform float eps;

void add(int qi, int qj, float v) {
    if (qi < 0 || qi >= n || qj < 0 || qj >= n || v == 0.0) return;
    atomicAdd(deposit[qj * n + qi], v);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    vec4 s = texelFetch(surface_tex, p, 0);
    float f = s.w;
    if (f <= 0.0) return;
    float inv_delta = 1.0 / delta;
    float column = max(depth + texelFetch(h_tex, p, 0).x, 0.5 * delta);
    float t = column / -s.z;
    float lx = (float(p.x) + 0.5) * delta + t * s.x;
    float ly = (float(p.y) + 0.5) * delta + t * s.y;
#ifdef ABSORPTION
    f *= exp(-eps * t);
#endif
    float fx = lx * inv_delta - 0.5, fy = ly * inv_delta - 0.5;
    if (!(fx > -1.0 && fx < float(n) && fy > -1.0 && fy < float(n))) return; // lost
    int ix = int(floor(fx)), iy = int(floor(fy));
    float wx = fx - float(ix), wy = fy - float(iy);
    add(ix, iy, f * ((1.0 - wx) * (1.0 - wy)));
    add(ix + 1, iy, f * (wx * (1.0 - wy)));
    add(ix, iy + 1, f * ((1.0 - wx) * wy));
    add(ix + 1, iy + 1, f * (wx * wy));
}
