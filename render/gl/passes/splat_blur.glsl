// splat_blur.glsl: one direction of the splat method's separable truncated
// Gaussian (taps from gaussian_taps()); beyond the walls is dark, so light
// blurred there is lost. COLUMNS picks the vertical direction.
//
// BLUR_BODY (for radius <= 64): each invocation computes OUT consecutive
// outputs along the blur's direction from the window of 2 radius + OUT
// values they share, so a value is read once per OUT outputs instead of once
// per tap, and the taps are a uniform array read at constant indices
// (llvmpipe loads those once for all lanes). Mesa unrolls no loop of more
// than 32 iterations, and a register array indexed in a loop that is not
// unrolled goes to memory, so splat_blur.cpp writes the unrolled body as text:
//   float w, acc0 = 0.0, ...;
//   w = LOAD(t); acc<m> += taps[t - m] * w; ...   for t < 2 radius + OUT, each m it reaches
//   STORE(m, acc<m>);
// Each value is added to the outputs it reaches as soon as it is read (only
// OUT sums and one value are live), which is still each output's taps in
// the CPU's order (k ascending). Outside the grid the window holds 0, which
// adds exactly nothing, so each sum is the CPU's. Without BLUR_BODY one
// invocation per output loops over the taps (any radius).
layout(local_size_x = 64, local_size_y = 1) in;

layout(std430, binding = 0) readonly buffer src_buf { float src[]; };
layout(std430, binding = 1) writeonly buffer dst_buf { float dst[]; };

uniform int n;

#ifdef BLUR_BODY
uniform float taps[2 * RADIUS + 1];
int line, a0; // the row (column) and the first output along it

#ifdef COLUMNS
#define AT(a) ((a) * n + line)
#else
#define AT(a) (line * n + (a))
#endif
float load_at(int a) {
    int c = clamp(a, 0, n - 1);
    float v = src[AT(c)];
    return a == c ? v : 0.0;
}
#define LOAD(t) load_at(a0 - RADIUS + (t))
#define STORE(m, v) if (a0 + (m) < n) dst[AT(a0 + (m))] = (v)

void main() {
    // The columns pass keeps the lanes of a group on neighbouring columns.
#ifdef COLUMNS
    line = int(gl_GlobalInvocationID.x);
    a0 = int(gl_GlobalInvocationID.y) * OUT;
#else
    line = int(gl_GlobalInvocationID.y);
    a0 = int(gl_GlobalInvocationID.x) * OUT;
#endif
    if (line >= n || a0 >= n) return;
    BLUR_BODY;
}
#else
layout(std430, binding = 2) readonly buffer taps_buf { float taps[]; };
uniform int radius;

void main() {
    int i = int(gl_GlobalInvocationID.x), j = int(gl_GlobalInvocationID.y);
    if (i >= n || j >= n) return;
#ifdef COLUMNS
    int at = j;
#else
    int at = i;
#endif
    int k0 = max(-radius, -at), k1 = min(radius, n - 1 - at);
    float acc = 0.0;
    for (int k = k0; k <= k1; ++k) {
#ifdef COLUMNS
        acc += taps[k + radius] * src[(j + k) * n + i];
#else
        acc += taps[k + radius] * src[j * n + i + k];
#endif
    }
    dst[j * n + i] = acc;
}
#endif
