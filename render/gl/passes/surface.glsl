// surface.glsl: the per-cell surface terms of MODEL.md section 3 fused in one
// pass: normals (numpy.gradient, one-sided at the borders), Snell, Fresnel
// (FRESNEL), the light pattern (PATTERN) and the flux F. In float32, or in
// double with DOUBLE (the paper method: its (Lt.e)^(n-1) turns an ulp of Lt
// into 1e-4, and the CPU rounds a double Lt to float).
layout(local_size_x = 64, local_size_y = 1) in;
#ifdef DOUBLE
#define real double
#define rvec3 dvec3
#else
#define real float
#define rvec3 vec3
#endif

layout(binding = 0) uniform sampler2D h_tex;
#ifdef PATTERN
layout(binding = 1) uniform sampler2D ls_tex;
#endif
layout(RGBA_TARGET, binding = 0) uniform writeonly image2D surface_out;

uniform int n;
uniform real delta;
uniform rvec3 li;       // direction of travel of the light
uniform real n1, n2;  // air, water
uniform real e0;      // irradiance on a plane normal to the beam

real hat(int i, int j) { return real(texelFetch(h_tex, ivec2(i, j), 0).x); }

real fresnel_f(real cos_i, real cos_t) {
    real rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    real rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    return real(1.0) - real(0.5) * (rs * rs + rp * rp);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    int i = p.x, j = p.y;
    int i0 = max(i - 1, 0), i1 = min(i + 1, n - 1), j0 = max(j - 1, 0), j1 = min(j + 1, n - 1);
    // numpy.gradient: central inside, one-sided at the borders (n = 1: zero).
    real gx = (hat(i1, j) - hat(i0, j)) / (real(max(i1 - i0, 1)) * delta);
    real gy = (hat(i, j1) - hat(i, j0)) / (real(max(j1 - j0, 1)) * delta);
    real len = sqrt(real(1.0) + gx * gx + gy * gy);
    rvec3 nn = rvec3(-gx / len, -gy / len, real(1.0) / len);
    vec4 out_v = vec4(0.0, 0.0, -1.0, 0.0); // unlit: no flux, Lt straight down
    real cos_i = -dot(li, nn);
    real eta = n1 / n2;
    real k = real(1.0) - eta * eta * (real(1.0) - cos_i * cos_i);
    if (cos_i > real(0.0) && k >= real(0.0)) {
        real cos_t = sqrt(k);
        rvec3 lt = eta * li + (eta * cos_i - cos_t) * nn;
        lt /= sqrt(dot(lt, lt));
        if (lt.z < real(0.0)) {
#ifdef FRESNEL
            real t = fresnel_f(cos_i, cos_t);
#else
            real t = real(1.0);
#endif
#ifdef PATTERN
            real ls = real(texelFetch(ls_tex, p, 0).x);
#else
            real ls = real(1.0);
#endif
            if (t > real(0.0)) out_v = vec4(vec3(lt), float(e0 * ls * cos_i * len * t));
        }
    }
    imageStore(surface_out, p, out_v);
}
