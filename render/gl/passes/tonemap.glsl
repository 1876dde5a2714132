// tonemap.glsl: v = E / E_flat onto the water-tinted 8-bit ramp exactly as
// render/core/tonemap.cpp's tonemap_caustics() does it: through the same
// 4096-entry table over s = sqrt(v / v_max) (tone_ramp(), uploaded by
// tonemap.cpp; pixel() is the twin of tonemap_caustics' loop: change both),
// four pixels per invocation packed
// as twelve bytes, so the read back is already the RGB8 image.
layout(local_size_x = 64) in;

layout(std430, binding = 0) readonly buffer e_buf { float e[]; };
layout(std430, binding = 1) writeonly buffer rgb_buf { uint rgb[]; };
layout(std430, binding = 2) readonly buffer table_buf { uint table[]; }; // 0x00bbggrr

uniform int count;   // pixels
uniform float scale; // 1 / (E_flat span v_max)
uniform float offset; // lo / (span v_max)
uniform int table_size;

uint pixel(float ev) {
    float u = ev * scale - offset; // v / v_max
    if (!(u > 0.0)) u = 0.0;       // also NaN
    float s = u < 1.0 ? sqrt(u) : 1.0;
    return table[int(s * float(table_size - 1) + 0.5)];
}

void main() {
    int g = int(gl_GlobalInvocationID.y * gl_NumWorkGroups.x * 64u + gl_GlobalInvocationID.x);
    int base = 4 * g;
    if (base >= count) return;
    uint p0 = pixel(e[base]);
    uint p1 = base + 1 < count ? pixel(e[base + 1]) : 0u;
    uint p2 = base + 2 < count ? pixel(e[base + 2]) : 0u;
    uint p3 = base + 3 < count ? pixel(e[base + 3]) : 0u;
    // r0 g0 b0 r1 | g1 b1 r2 g2 | b2 r3 g3 b3
    rgb[3 * g] = (p0 & 0xffffffu) | (p1 << 24);
    rgb[3 * g + 1] = ((p1 >> 8) & 0xffffu) | (p2 << 16);
    rgb[3 * g + 2] = ((p2 >> 16) & 0xffu) | (p3 << 8);
}
