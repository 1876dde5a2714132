// heightfield.glsl: h(x, y) of MODEL.md section 2, the sum over every live
// wave source (impulses and their wall images; gain and phase from the host).
// The wavefront test in double, as d^2 <= front^2 (a cell centre within a
// float ulp of a wavefront would otherwise fall on the other side of the step
// there); the rest in float: the phase omega tau mod 2 pi comes reduced from
// the host, so the largest argument is K times the pond's diagonal.
// The sources come in a uniform block (llvmpipe reads a uniform array in a
// loop far faster than an SSBO); more than fit are summed chunk by chunk
// (ACCUMULATE adds to what the previous chunk stored).
layout(local_size_x = 64, local_size_y = 1) in;

#ifdef ACCUMULATE
layout(r32f, binding = 0) uniform image2D h_out;
#else
layout(r32f, binding = 0) uniform writeonly image2D h_out;
#endif
// Two dvec4 per source: (x, y, front, gain), (phase, front^2, inner^2, -).
// A cell nearer than `inner` is left out: the source's bound there is under
// 1e-7 m (MODEL.md section 2); the CPU's runs of cells leave out the same.
layout(std140, binding = 0) uniform sources_block { dvec4 sources[2 * 512]; };

uniform int n;
uniform double delta;
uniform int count;
uniform float alpha;
uniform float wavenumber; // K in float: the argument K d is float anyway

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    dvec2 x = (dvec2(p) + 0.5LF) * delta;
    float h = 0.0;
    for (int s = 0; s < count; ++s) {
        dvec4 a = sources[2 * s];
        dvec2 r = x - a.xy;
        double d2 = dot(r, r);
        dvec3 b = sources[2 * s + 1].xyz;
        if (d2 <= b.y && d2 >= b.z) {
            float d = sqrt(float(d2));
            h += float(a.w) * exp(-alpha * (float(a.z) - d)) * sin(wavenumber * d - float(b.x));
        }
    }
#ifdef ACCUMULATE
    h += imageLoad(h_out, p).x;
#endif
    imageStore(h_out, p, vec4(h));
}
