// splat_blur.glsl: one direction of the splat method's separable truncated
// Gaussian (taps from gaussian_taps()); beyond the walls is dark, so light
// blurred there is lost. COLUMNS picks the vertical direction.
layout(local_size_x = 64, local_size_y = 1) in;

layout(std430, binding = 0) readonly buffer src_buf { float src[]; };
layout(std430, binding = 1) writeonly buffer dst_buf { float dst[]; };
layout(std430, binding = 2) readonly buffer taps_buf { float taps[]; };

uniform int n;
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
