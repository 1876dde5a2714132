// surface.glsl: the per-cell surface terms of MODEL.md section 3 fused in one
// pass: normals (numpy.gradient, one-sided at the borders), Snell, Fresnel
// (FRESNEL), the light pattern (PATTERN) and the flux F. In double, like the
// CPU's refract(): the paper's (Lt.e)^(n-1) turns an ulp of Lt into 1e-4.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D h_tex;
#ifdef PATTERN
layout(binding = 1) uniform sampler2D ls_tex;
#endif
layout(rgba32f, binding = 0) uniform writeonly image2D surface_out;

uniform int n;
uniform double delta;
uniform dvec3 li;       // direction of travel of the light
uniform double n1, n2;  // air, water
uniform double e0;      // irradiance on a plane normal to the beam

double hat(int i, int j) { return double(texelFetch(h_tex, ivec2(i, j), 0).x); }

double fresnel_d(double cos_i, double cos_t) {
    double rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    double rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    return 1.0LF - 0.5LF * (rs * rs + rp * rp);
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (p.x >= n || p.y >= n) return;
    int i = p.x, j = p.y;
    double gx = 0.0LF, gy = 0.0LF;
    if (n >= 2) {
        if (i == 0) gx = (hat(1, j) - hat(0, j)) / delta;
        else if (i == n - 1) gx = (hat(n - 1, j) - hat(n - 2, j)) / delta;
        else gx = (hat(i + 1, j) - hat(i - 1, j)) / (2.0LF * delta);
        if (j == 0) gy = (hat(i, 1) - hat(i, 0)) / delta;
        else if (j == n - 1) gy = (hat(i, n - 1) - hat(i, n - 2)) / delta;
        else gy = (hat(i, j + 1) - hat(i, j - 1)) / (2.0LF * delta);
    }
    double len = sqrt(1.0LF + gx * gx + gy * gy);
    dvec3 nn = dvec3(-gx / len, -gy / len, 1.0LF / len);
    vec4 out_v = vec4(0.0, 0.0, -1.0, 0.0); // unlit: no flux, Lt straight down
    double cos_i = -dot(li, nn);
    double eta = n1 / n2;
    double k = 1.0LF - eta * eta * (1.0LF - cos_i * cos_i);
    if (cos_i > 0.0LF && k >= 0.0LF) {
        double cos_t = sqrt(k);
        dvec3 lt = eta * li + (eta * cos_i - cos_t) * nn;
        lt /= sqrt(dot(lt, lt));
        if (lt.z < 0.0LF) {
#ifdef FRESNEL
            double t = fresnel_d(cos_i, cos_t);
#else
            double t = 1.0LF;
#endif
#ifdef PATTERN
            double ls = double(texelFetch(ls_tex, p, 0).x);
#else
            double ls = 1.0LF;
#endif
            if (t > 0.0LF) out_v = vec4(vec3(lt), float(e0 * ls * cos_i * len * t));
        }
    }
    imageStore(surface_out, p, out_v);
}
