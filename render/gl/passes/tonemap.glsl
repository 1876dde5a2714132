// tonemap.glsl: v = E / E_flat onto the water-tinted 8-bit ramp of
// render/io/tonemap.cpp (tonemap_caustics), four pixels per invocation packed
// as twelve bytes, so the read back is already the RGB8 image.
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer e_buf { float e[]; };
layout(std430, binding = 1) writeonly buffer rgb_buf { uint rgb[]; };

uniform int count;    // pixels
uniform float inv;    // 1 / E_flat
uniform float lo, span;
uniform float exposure, inv_gamma;

const vec3 stop0 = vec3(8.0, 38.0, 58.0);
const vec3 stop1 = vec3(40.0, 150.0, 170.0);
const vec3 stop2 = vec3(235.0, 255.0, 250.0);
const float ramp_mid = 0.6;
const float ln2 = 0.693147181;

uvec3 pixel(float ev) {
    float v = max(0.0, (ev * inv - lo) / span);
    if (isnan(v) || isinf(v)) v = 0.0;
    float x = pow(1.0 - exp(-ln2 * exposure * v), inv_gamma);
    x = clamp(x, 0.0, 1.0);
    vec3 c = x < ramp_mid ? stop0 + (stop1 - stop0) * (x / ramp_mid)
                          : stop1 + (stop2 - stop1) * ((x - ramp_mid) / (1.0 - ramp_mid));
    return uvec3(clamp(c + 0.5, 0.0, 255.0));
}

void main() {
    int g = int(gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u + gl_GlobalInvocationID.x);
    int base = 4 * g;
    if (base >= count) return;
    uint b[12];
    for (int k = 0; k < 4; ++k) {
        uvec3 c = base + k < count ? pixel(e[base + k]) : uvec3(0u);
        b[3 * k] = c.r;
        b[3 * k + 1] = c.g;
        b[3 * k + 2] = c.b;
    }
    for (int w = 0; w < 3; ++w)
        rgb[3 * g + w] = b[4 * w] | (b[4 * w + 1] << 8) | (b[4 * w + 2] << 16) | (b[4 * w + 3] << 24);
}
