// common.glsl: prepended to every pass (after #version and the variant's
// #defines): the surface-terms layout and the Fresnel transmission of MODEL.md 3.

// surface texture (RGBA32F): xyz = Lt (unit, points down), w = F (W/m^2).
// HALF_TARGETS (POND_GL_HALF=1): the surface and paper's terms are RGBA16F.
#ifdef HALF_TARGETS
#define RGBA_TARGET rgba16f
#else
#define RGBA_TARGET rgba32f
#endif

float fresnel_t(float cos_i, float cos_t, float n1, float n2) {
    float rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    float rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    return 1.0 - 0.5 * (rs * rs + rp * rp);
}
