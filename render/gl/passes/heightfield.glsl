// heightfield.glsl: h(x, y) of MODEL.md section 2, the sum over every live
// wave source (impulses and their wall images; gain and phase from the host).
// Distances and the phase are evaluated in double and reduced to [-pi, pi]
// before the float sin, so a float GPU matches the CPU's double sum.
layout(local_size_x = 8, local_size_y = 8) in;

layout(r32f, binding = 0) uniform writeonly image2D h_out;
// Six doubles per source: x, y, front, gain, phase, unused.
layout(std430, binding = 0) readonly buffer sources_buf { double sources[]; };

uniform int n;
uniform double delta;
uniform int count;
uniform double alpha;
uniform double wavenumber;

const double two_pi = 6.28318530717958647692LF;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    dvec2 x = (dvec2(p) + 0.5LF) * delta;
    double h = 0.0LF;
    for (int s = 0; s < count; ++s) {
        int b = 6 * s;
        dvec2 r = x - dvec2(sources[b], sources[b + 1]);
        double d = sqrt(dot(r, r));
        double front = sources[b + 2];
        if (d <= front) {
            double arg = wavenumber * d - sources[b + 4];
            arg -= two_pi * floor(arg / two_pi + 0.5LF);
            h += sources[b + 3] *
                 double(exp(float(-alpha * (front - d))) * sin(float(arg)));
        }
    }
    imageStore(h_out, p, vec4(float(h)));
}
