// scene_view.glsl: the scene view (render/core/view.h), one invocation per
// output pixel: the eye ray marched to the heightfield h_tex, Snell and
// Fresnel at the surface, the floor textured with the tone-mapped caustics
// (floor_tex, RGBA8: the tone map pass's RGB8 copied into a texture), walls,
// deck, sky. Bilinear lookups gather their four texels in one call
// (textureGather) and weigh them as the CPU does.
// A twin by design of render/core/view.cpp's tracer, line by line (the CPU
// one is the oracle): change both; tests/gl/gl_view_test.cpp holds them
// together.
layout(local_size_x = 8, local_size_y = 8) in;

layout(binding = 0) uniform sampler2D h_tex;
layout(binding = 1) uniform sampler2D floor_tex; // RGBA8, N x N
layout(std430, binding = 2) writeonly buffer out_buf { uint px[]; };       // RGBA8 per pixel

uniform ivec2 size;
uniform int n;
uniform vec3 eye, fwd, right_v, up_v, sun;
uniform float tan_half, aspect;
uniform float pix; // a pixel's angle (view.cpp's tracer::pix)
uniform float W, D, delta, hb, zr, rim;
uniform int cutaway;
uniform ivec4 walls;
uniform float n1, n2;
uniform int fresnel;
uniform float extinction;
uniform int max_steps;
uniform int light_arrow;
uniform vec3 arrow_tip;

const float INF = 1e30;
const float SLAB_PAD = 1e-4; // view.cpp's slab_pad
const float BEAM_PIXELS = 1.5; // view.cpp's beam_pixels
const vec3 horizon = vec3(0.78, 0.86, 0.93), zenith = vec3(0.28, 0.52, 0.82), ground = vec3(0.42, 0.44, 0.40);
const vec3 coping = vec3(0.93, 0.93, 0.90), paving = vec3(0.58, 0.60, 0.55);
const vec3 tile = vec3(0.82, 0.88, 0.90), deep = vec3(0.05, 0.20, 0.26), underside = vec3(0.20, 0.20, 0.22);

bool wall_on(int k) { return walls[k] != 0; }

void cell(float x, float y, out ivec2 ij, out vec2 f) {
    float u = clamp(x / delta - 0.5, 0.0, float(n - 1));
    float w = clamp(y / delta - 0.5, 0.0, float(n - 1));
    ij = ivec2(min(int(u), max(n - 2, 0)), min(int(w), max(n - 2, 0)));
    f = vec2(u - float(ij.x), w - float(ij.y));
}

float hfetch(int i, int j) { return texelFetch(h_tex, ivec2(i, j), 0).x; }

float height(float x, float y) {
    if (n == 1) return hfetch(0, 0);
    ivec2 ij; vec2 f;
    cell(x, y, ij, f);
    // The 2 x 2 texels about (i0 + 1, j0 + 1): x (i0, j1), y (i1, j1), z (i1, j0), w (i0, j0).
    vec4 g = textureGather(h_tex, vec2(ij + 1) / float(n), 0);
    float h00 = g.w, h10 = g.z, h01 = g.x, h11 = g.y;
    float a = h00 + f.x * (h10 - h00);
    float b = h01 + f.x * (h11 - h01);
    return a + f.y * (b - a);
}

vec3 floor_at(float x, float y) {
    if (n == 1) return texelFetch(floor_tex, ivec2(0, 0), 0).rgb;
    ivec2 ij; vec2 f;
    cell(x, y, ij, f);
    vec2 p = vec2(ij + 1) / float(n);
    vec4 r = textureGather(floor_tex, p, 0), g = textureGather(floor_tex, p, 1), b = textureGather(floor_tex, p, 2);
    vec3 t00 = vec3(r.w, g.w, b.w), t10 = vec3(r.z, g.z, b.z), t01 = vec3(r.x, g.x, b.x), t11 = vec3(r.y, g.y, b.y);
    vec3 a = mix(t00, t10, f.x);
    vec3 c = mix(t01, t11, f.x);
    return mix(a, c, f.y);
}

vec3 sky(vec3 d) {
    vec3 c = d.z >= 0.0 ? mix(horizon, zenith, sqrt(d.z)) : mix(horizon, ground, min(1.0, -4.0 * d.z));
    float s = max(0.0, dot(d, sun));
    float glow = s * s;
    glow *= glow; glow *= glow; glow *= glow; glow *= glow; glow *= glow; glow *= glow;
    float disk = glow * glow;
    disk *= disk; disk *= disk;
    return c + (0.25 * glow + 3.0 * disk) * vec3(1.0, 0.95, 0.80);
}

// view.cpp's tracer::grout(): the grout lines box-filtered over the pixel's footprint f.
float grout_ramp(float y) { return floor(y) * 0.04 + min(fract(y), 0.04); }
float grout(float x, float f) {
    if (f < 1e-3) return fract(x) < 0.04 ? 1.0 : 0.0;
    return min((grout_ramp(x + 0.5 * f) - grout_ramp(x - 0.5 * f)) / f, 1.0);
}

vec3 wall_colour(vec3 p, int k, vec3 d, float travelled) {
    float u = k < 2 ? p.y : p.x;
    float g = W / 12.0;
    float across = max(abs(k < 2 ? d.x : d.y), 0.25);
    float f = travelled * pix / (across * g);
    float gv = (D + zr) / (max(0.0, round((D + zr) / g - 0.5)) + 0.5);
    float gu = grout(u / g, f), gz = grout((p.z + D) / gv, f * g / gv);
    float line = 1.0 - (1.0 - gu) * (1.0 - gz);
    float shade = 0.55 + 0.45 * clamp((p.z + D) / (D + zr), 0.0, 1.0);
    return (shade * (1.0 - 0.20 * line)) * tile;
}

vec3 deck(vec3 p) {
    float dx = max(max(-p.x, p.x - W), 0.0), dy = max(max(-p.y, p.y - W), 0.0);
    vec3 c = max(dx, dy) < rim ? coping : paving;
    float r = length(p.xy - vec2(0.5 * W));
    return mix(c, horizon, 1.0 - exp(-r / (8.0 * W)));
}

float to_side(vec3 p, vec3 d, out int k) {
    float tx = d.x > 0.0 ? (W - p.x) / d.x : d.x < 0.0 ? -p.x / d.x : INF;
    float ty = d.y > 0.0 ? (W - p.y) / d.y : d.y < 0.0 ? -p.y / d.y : INF;
    k = tx <= ty ? (d.x > 0.0 ? 1 : 0) : (d.y > 0.0 ? 3 : 2);
    return max(min(tx, ty), 0.0);
}

vec3 underwater(vec3 s, vec3 t, float travelled, out float r, out float facing) {
    int k;
    float ts = to_side(s, t, k);
    float tf = t.z < 0.0 ? (-D - s.z) / t.z : INF;
    vec3 c;
    if (tf <= ts) {
        r = max(tf, 0.0);
        vec3 q = s + r * t;
        c = floor_at(q.x, q.y);
        facing = abs(t.z);
    } else {
        r = ts;
        vec3 p = s + r * t;
        if (t.z > 0.0 && p.z > 0.0) c = deep;
        else c = wall_on(k) ? wall_colour(p, k, t, travelled + r) : sky(t);
        facing = abs(k < 2 ? t.x : t.y);
    }
    if (extinction > 0.0) c = exp(-extinction * r) * c;
    return c;
}

vec3 surface_normal(float x, float y) {
    float gx = (height(x + delta, y) - height(x - delta, y)) / (2.0 * delta);
    float gy = (height(x, y + delta) - height(x, y - delta)) / (2.0 * delta);
    return normalize(vec3(-gx, -gy, 1.0));
}

// Twin of view.cpp's tracer::at_water().
bool at_water(vec3 q, vec3 d, vec3 n, float travelled, out vec3 colour, out float r_len, out float facing,
              out vec3 t, out vec3 rd) {
    colour = vec3(0.0); r_len = 0.0; facing = 1.0; t = vec3(0.0);
    float c = -dot(d, n);
    if (c < 0.0) { n = -n; c = -c; }
    rd = d + (2.0 * c) * n;
    rd.z = abs(rd.z);
    float eta = n1 / n2;
    float k = 1.0 - eta * eta * (1.0 - c * c);
    if (k < 0.0) {
        colour = sky(rd);
        return false;
    }
    float ct = sqrt(k);
    t = eta * d + (eta * c - ct) * n;
    float tr = 1.0;
    if (fresnel != 0) {
        float rs = (n1 * c - n2 * ct) / (n1 * c + n2 * ct);
        float rp = (n1 * ct - n2 * c) / (n1 * ct + n2 * c);
        tr = 1.0 - 0.5 * (rs * rs + rp * rp);
    }
    colour = (1.0 - tr) * sky(rd) + tr * underwater(q, t, travelled, r_len, facing);
    return true;
}

// Twin of view.cpp's tracer::enter_water(); change both.
vec3 enter_water(vec3 p, vec3 d, vec3 nrm, float travelled, bool surface) {
    vec3 centre, t, rd;
    float r_len, facing;
    if (!at_water(p, d, nrm, travelled, centre, r_len, facing, t, rd)) return centre;
    float c = -dot(d, nrm);
    if (c < 0.0) { nrm = -nrm; c = -c; }
    float bw = BEAM_PIXELS * pix;
    vec3 u = d + c * nrm;
    float ul = sqrt(dot(u, u));
    if (ul < 1e-3) return centre;
    u = (1.0 / ul) * u;
    float ws = travelled * bw / max(c, 0.05);
    vec3 tq, rq;
    float uf, ug;
    float ct = abs(dot(t, nrm));
    float spread = bw * (n1 / n2) * c / max(ct, 0.05);
    float len = (ws * ct + r_len * spread) / max(facing, 0.05);
    // As the CPU twin: compared in float first (r_len may be infinite).
    float want = len / (2.0 * delta);
    int taps = want > 1.0 ? (want < 8.0 ? int(ceil(want)) : 8) : 1;
    if (taps == 1) return centre;
    vec3 sum = vec3(0.0), ck;
    for (int k = 0; k < taps; ++k) {
        vec3 q = p + (((float(k) + 0.5) / float(taps) - 0.5) * ws) * u;
        at_water(q, normalize(q - eye), surface ? surface_normal(q.x, q.y) : nrm, travelled, ck, uf, ug, tq, rq);
        sum += ck;
    }
    return (1.0 / float(taps)) * sum;
}

float fdist(vec3 o, vec3 d, float t) {
    vec3 p = o + t * d;
    return p.z - height(p.x, p.y);
}

// Twin of view.cpp's tracer::arrow(): the light's arrow (a cone and a capsule).
float arrow(vec3 o, vec3 d, out vec3 nrm) {
    float len = 0.45 * W, head = 0.09 * W, head_r = 0.035 * W, shaft_r = 0.012 * W;
    vec3 ax = sun;
    float best = INF;
    nrm = ax;
    vec3 pa = arrow_tip + head * ax, pb = arrow_tip + len * ax, ba = pb - pa, oa = o - pa;
    float baba = dot(ba, ba), bard = dot(ba, d), baoa = dot(ba, oa), rdoa = dot(d, oa), oaoa = dot(oa, oa);
    float qa = baba - bard * bard, qb = baba * rdoa - baoa * bard;
    float qc = baba * oaoa - baoa * baoa - shaft_r * shaft_r * baba;
    float disc = qb * qb - qa * qc;
    if (disc >= 0.0 && qa > 1e-12) {
        float t = (-qb - sqrt(disc)) / qa, y = baoa + t * bard;
        if (y > 0.0 && y < baba) {
            if (t > 0.0) best = t;
        } else {
            vec3 oc = y <= 0.0 ? oa : o - pb;
            float b2 = dot(d, oc), c2 = dot(oc, oc) - shaft_r * shaft_r, h2 = b2 * b2 - c2;
            if (h2 > 0.0 && -b2 - sqrt(h2) > 0.0) best = -b2 - sqrt(h2);
        }
    }
    if (best < INF) {
        vec3 q = o + best * d - pa;
        float f = clamp(dot(q, ba) / baba, 0.0, 1.0);
        nrm = normalize(q - f * ba);
    }
    float c2 = head * head / (head * head + head_r * head_r);
    vec3 co = o - arrow_tip;
    float dv = dot(d, ax), cv = dot(co, ax);
    float ka = dv * dv - c2, kb = 2.0 * (dv * cv - dot(d, co) * c2), kc = cv * cv - dot(co, co) * c2;
    float kd = kb * kb - 4.0 * ka * kc;
    if (kd >= 0.0 && abs(ka) > 1e-12) {
        float r = sqrt(kd);
        for (int i = 0; i < 2; ++i) {
            float t = (-kb + (i == 0 ? -r : r)) / (2.0 * ka);
            float along = cv + t * dv;
            if (t > 0.0 && t < best && along >= 0.0 && along <= head) {
                best = t;
                vec3 cp = co + t * d, radial = cp - along * ax;
                vec3 g = normalize(cp);
                nrm = normalize(radial - dot(radial, g) * g);
            }
        }
    }
    if (abs(dv) > 1e-12) {
        float t = (head - cv) / dv;
        vec3 q = co + t * d - head * ax;
        if (t > 0.0 && t < best && dot(q, q) <= head_r * head_r) { best = t; nrm = ax; }
    }
    return best;
}

// Twin of view.cpp's tracer::trace(); change both.
vec3 trace(vec3 o, vec3 d) {
    if (light_arrow != 0) {
        vec3 an;
        if (arrow(o, d, an) < INF) return (0.45 + 0.55 * abs(dot(an, d))) * vec3(1.0, 0.78, 0.25);
    }
    float t0 = 0.0;
    if (cutaway == 0) {
        if (d.z > -1e-7) return sky(d);
        t0 = (zr - o.z) / d.z;
        vec3 p = o + t0 * d;
        if (p.x < 0.0 || p.x > W || p.y < 0.0 || p.y > W) return deck(p);
    } else {
        float top = max(zr, hb);
        vec3 lo = vec3(0.0, 0.0, -D), hi = vec3(W, W, top);
        float tn = -INF, tf = INF;
        int face = -1;
        for (int a = 0; a < 3; ++a) {
            if (abs(d[a]) < 1e-12) {
                if (o[a] < lo[a] || o[a] > hi[a]) return sky(d);
                continue;
            }
            float t1 = (lo[a] - o[a]) / d[a], t2 = (hi[a] - o[a]) / d[a];
            float nr = min(t1, t2), fr = max(t1, t2);
            if (nr > tn) { tn = nr; face = 2 * a + (d[a] > 0.0 ? 0 : 1); }
            tf = min(tf, fr);
        }
        if (tn > tf || tf < 0.0) return sky(d);
        t0 = max(tn, 0.0);
        if (face == 4) return underside;
        if (face >= 0 && face < 4 && tn > 0.0) {
            vec3 p = o + t0 * d;
            if (wall_on(face)) return wall_colour(p, face, d, t0);
            if (p.z <= height(p.x, p.y)) {
                vec3 outn = face == 0 ? vec3(-1, 0, 0) : face == 1 ? vec3(1, 0, 0) : face == 2 ? vec3(0, -1, 0) : vec3(0, 1, 0);
                return enter_water(p, d, outn, t0, false);
            }
        }
    }
    vec3 p0 = o + t0 * d;
    int k;
    float t_side = t0 + to_side(p0, d, k);
    float t_floor = d.z < 0.0 ? (-D - o.z) / d.z : INF;
    float t_end = min(t_side, t_floor);
    float a = t0, b = t_end;
    if (d.z < 0.0) {
        float hs = hb + SLAB_PAD * W; // view.cpp's slab_pad: a ray through the slab's bottom is under water
        a = max(a, (hs - o.z) / d.z);
        b = min(b, (-hs - o.z) / d.z);
    } else {
        b = -INF;
    }
    bool hit = false;
    float th = 0.0;
    if (a <= b) {
        float dxy = length(d.xy);
        float span = b - a;
        int steps = int(ceil(span * dxy / (0.5 * delta)));
        steps = clamp(steps, 1, max_steps);
        float dt = span / float(steps);
        float tp = a, fp = fdist(o, d, a);
        if (fp <= 0.0) { hit = true; th = a; }
        for (int s = 1; s <= steps && !hit; ++s) {
            float t = a + float(s) * dt, ft = fdist(o, d, t);
            if (ft <= 0.0) {
                for (int it = 0; it < 5; ++it) {
                    float tm = tp + (t - tp) * fp / (fp - ft);
                    float fm = fdist(o, d, tm);
                    if (fm <= 0.0) { t = tm; ft = fm; }
                    else { tp = tm; fp = fm; }
                }
                hit = true;
                th = t;
            }
            tp = t;
            fp = ft;
        }
    }
    if (!hit) {
        if (t_floor <= t_side) {
            vec3 q = o + t_floor * d;
            return floor_at(q.x, q.y);
        }
        vec3 p = o + t_side * d;
        return wall_on(k) ? wall_colour(p, k, d, t_side) : sky(d);
    }
    vec3 s = o + th * d;
    return enter_water(s, d, surface_normal(s.x, s.y), th, true);
}

vec3 clamp01(vec3 c) {
    return vec3(c.x > 0.0 ? min(c.x, 1.0) : 0.0, c.y > 0.0 ? min(c.y, 1.0) : 0.0, c.z > 0.0 ? min(c.z, 1.0) : 0.0);
}

// The eye ray through point (qx, qy) of the image, in pixels from its top left corner.
vec3 eye_ray(float qx, float qy) {
    float x = (qx / float(size.x) * 2.0 - 1.0) * tan_half * aspect;
    float y = (1.0 - qy / float(size.y) * 2.0) * tan_half;
    return normalize(fwd + x * right_v + y * up_v);
}

#if !defined(CLASSIFY) && !defined(RESOLVE)
void main() {
    ivec2 ij = ivec2(gl_GlobalInvocationID.xy);
    if (ij.x >= size.x || ij.y >= size.y) return;
    vec3 c = clamp01(trace(eye, eye_ray(float(ij.x) + 0.5, float(ij.y) + 0.5)));
    px[ij.y * size.x + ij.x] = packUnorm4x8(vec4(c, 1.0));
}
#else
// The second pass (view.cpp's trace_view() and stands_out()), in two
// dispatches so that only the pixels it traces again run the tracer (in one
// dispatch over the image every SIMD group holding such a pixel would run
// it). CLASSIFY copies the first pass's
// image (first_px) and lists each pixel more than RESOLVE_LEVELS outside the
// range of its eight neighbours; RESOLVE traces each listed pixel again on a
// rotated grid and writes the five averaged.
layout(std430, binding = 3) readonly buffer first_buf { uint first_px[]; };
layout(std430, binding = 4) buffer list_buf { uint listed; uint list[]; };
const float RESOLVE_LEVELS = 8.0;
const vec2 RESOLVE_OFFSETS[4] =
    vec2[4](vec2(0.1875, -0.5625), vec2(0.5625, 0.1875), vec2(-0.1875, 0.5625), vec2(-0.5625, -0.1875));

vec3 levels_at(ivec2 p) { return floor(unpackUnorm4x8(first_px[p.y * size.x + p.x]).rgb * 255.0 + 0.5); }

#ifdef CLASSIFY
void main() {
    ivec2 ij = ivec2(gl_GlobalInvocationID.xy);
    if (ij.x >= size.x || ij.y >= size.y) return;
    px[ij.y * size.x + ij.x] = first_px[ij.y * size.x + ij.x];
    if (ij.x == 0 || ij.y == 0 || ij.x == size.x - 1 || ij.y == size.y - 1) return;
    vec3 lo = vec3(255.0), hi = vec3(0.0);
    for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di)
            if (di != 0 || dj != 0) {
                vec3 x = levels_at(ij + ivec2(di, dj));
                lo = min(lo, x);
                hi = max(hi, x);
            }
    vec3 p = levels_at(ij);
    if (any(greaterThan(p, hi + RESOLVE_LEVELS)) || any(lessThan(p, lo - RESOLVE_LEVELS)))
        list[atomicAdd(listed, 1u)] = uint(ij.y * size.x + ij.x);
}
#else
uniform int count; // how many CLASSIFY listed
void main() {
    uint k = gl_GlobalInvocationID.y * 8u * gl_NumWorkGroups.x + gl_GlobalInvocationID.x;
    if (k >= uint(count)) return;
    uint at = list[k];
    ivec2 ij = ivec2(int(at) % size.x, int(at) / size.x);
    vec3 sum = unpackUnorm4x8(first_px[at]).rgb;
    for (int m = 0; m < 4; ++m)
        sum += clamp01(trace(eye, eye_ray(float(ij.x) + 0.5 + RESOLVE_OFFSETS[m].x,
                                          float(ij.y) + 0.5 + RESOLVE_OFFSETS[m].y)));
    px[at] = packUnorm4x8(vec4(0.2 * sum, 1.0));
}
#endif
#endif
