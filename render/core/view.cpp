// view.cpp: the CPU tracer of the scene view (view.h). Float arithmetic, as
// the GL pass does it. The tracer struct below is a twin by design of
// render/gl/passes/scene_view.glsl (sky, walls, deck, underwater,
// enter_water, trace: one function each side, the same lines): change both;
// tests/gl/gl_view_test.cpp holds them together.
#include "view.h"

#include "names.h"
#include "optics.h"
#include "parallel.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace pond {

namespace {
constexpr enum_name<view> view_names[] = {
    {"caustics", view::caustics}, {"height", view::height}, {"scene", view::scene}};
} // namespace

bool parse_view(std::string_view s, view& out) { return parse_name(view_names, s, out); }
std::string_view to_string(view v) { return name_of(view_names, v); }

std::optional<view_size> parse_view_size(const std::string& text) {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || x != 'x' || w < min_view_side ||
        h < min_view_side || w > max_view_side || h > max_view_side)
        return std::nullopt;
    return view_size{w, h};
}

std::string view_size_error(const std::string& field, const std::string& got) {
    return field + ": must be WxH, each in [" + std::to_string(min_view_side) + ", " + std::to_string(max_view_side) +
           "], got '" + got + "'";
}

namespace {

struct v3 {
    float x, y, z;
};
v3 operator+(v3 a, v3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
v3 operator-(v3 a, v3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
v3 operator*(float s, v3 a) { return {s * a.x, s * a.y, s * a.z}; }
float dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
v3 normalize(v3 a) { return (1.0f / std::sqrt(dot(a, a))) * a; }
v3 mix(v3 a, v3 b, float t) { return a + t * (b - a); }
v3 to_v3(const std::array<double, 3>& a) {
    return {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2])};
}
float clamp01(float x) { return std::clamp(x, 0.0f, 1.0f); }
float fract(float x) { return x - std::floor(x); }

constexpr float inf = 1e30f;
// The surface march's slab is |z| <= max|h| + slab_pad W: ten times the float
// rounding of a point on the ray 20 W from the eye (the farthest camera), so
// that a ray through the slab's bottom is under the water there.
constexpr float slab_pad = 1e-4f;
// The beam under water is averaged over this many pixels' width (a box a
// little wider than the pixel: a thin line then shades its pixels evenly).
constexpr float beam_pixels = 1.5f;
const v3 horizon{0.78f, 0.86f, 0.93f}, zenith{0.28f, 0.52f, 0.82f}, ground{0.42f, 0.44f, 0.40f};
const v3 coping{0.93f, 0.93f, 0.90f}, paving{0.58f, 0.60f, 0.55f};
const v3 tile{0.82f, 0.88f, 0.90f}, deep{0.05f, 0.20f, 0.26f}, underside{0.20f, 0.20f, 0.22f};

struct tracer {
    const view_setup& v;
    const field& h;
    const std::uint8_t* floor;
    float W, D, delta, hb, zr, rim;
    float pix; // a pixel's angle, radians (its width at distance r: r pix)
    v3 sun, eye, tip;

    tracer(const view_setup& s, const field& hf, const std::uint8_t* fl)
        : v(s), h(hf), floor(fl), W(float(s.width_m)), D(float(s.depth)), delta(float(s.delta)),
          hb(float(s.h_bound)), zr(float(s.rim_height)), rim(float(s.rim_width)),
          pix(float(2 * s.tan_half_fov / std::max(s.height, 1))), sun(to_v3(s.sun)), eye(to_v3(s.eye)),
          tip(to_v3(s.arrow_tip)) {}

    // Bilinear over the cell centres, clamped at the edges.
    void cell(float x, float y, int& i0, int& j0, float& fx, float& fy) const {
        const int n = h.n;
        float u = std::clamp(x / delta - 0.5f, 0.0f, float(n - 1));
        float w = std::clamp(y / delta - 0.5f, 0.0f, float(n - 1));
        i0 = std::min(int(u), std::max(n - 2, 0));
        j0 = std::min(int(w), std::max(n - 2, 0));
        fx = u - float(i0), fy = w - float(j0);
    }
    float height(float x, float y) const {
        if (h.n == 1) return h.v[0];
        int i0, j0;
        float fx, fy;
        cell(x, y, i0, j0, fx, fy);
        const float* r0 = h.row(j0);
        const float* r1 = h.row(j0 + 1);
        float a = r0[i0] + fx * (r0[i0 + 1] - r0[i0]);
        float b = r1[i0] + fx * (r1[i0 + 1] - r1[i0]);
        return a + fy * (b - a);
    }
    v3 texel(int i, int j) const {
        const std::uint8_t* p = floor + (std::size_t(j) * h.n + i) * 3;
        return {p[0] / 255.0f, p[1] / 255.0f, p[2] / 255.0f};
    }
    v3 floor_at(float x, float y) const {
        if (h.n == 1) return texel(0, 0);
        int i0, j0;
        float fx, fy;
        cell(x, y, i0, j0, fx, fy);
        v3 a = mix(texel(i0, j0), texel(i0 + 1, j0), fx);
        v3 b = mix(texel(i0, j0 + 1), texel(i0 + 1, j0 + 1), fx);
        return mix(a, b, fy);
    }
    v3 sky(v3 d) const {
        v3 c = d.z >= 0 ? mix(horizon, zenith, std::sqrt(d.z)) : mix(horizon, ground, std::min(1.0f, -4.0f * d.z));
        float s = std::max(0.0f, dot(d, sun));
        float glow = s * s;
        glow *= glow, glow *= glow, glow *= glow, glow *= glow, glow *= glow, glow *= glow; // s^128
        float disk = glow * glow; // s^256
        disk *= disk, disk *= disk; // s^1024
        return c + (0.25f * glow + 3.0f * disk) * v3{1.0f, 0.95f, 0.80f};
    }
    // The fraction of [x - f/2, x + f/2] that the grout covers: lines of width
    // 0.04 at every integer, box-filtered over the pixel's footprint f (both in
    // tiles): the grout is under a pixel wide from most cameras, and a point
    // sample of it would be a dotted line of isolated dark pixels.
    static float grout(float x, float f) {
        constexpr static float w = 0.04f;
        if (f < 1e-3f) return fract(x) < w ? 1.0f : 0.0f;
        auto ramp = [](float y) { return std::floor(y) * w + std::min(fract(y), w); }; // integral of the lines
        return std::min((ramp(x + 0.5f * f) - ramp(x - 0.5f * f)) / f, 1.0f);
    }
    // Wall k (x = 0, x = W, y = 0, y = W) at P, seen along unit d after a path
    // of `travelled` from the eye: tiles, darker toward the floor.
    v3 wall_colour(v3 p, int k, v3 d, float travelled) const {
        float u = k < 2 ? p.y : p.x;
        float g = W / 12.0f;
        // A pixel's width there, in tiles, stretched as the wall turns away.
        float across = std::max(std::fabs(k < 2 ? d.x : d.y), 0.25f);
        float f = travelled * pix / (across * g);
        // Rows of tiles from the floor up that end in half a tile at the top: no
        // strip thinner than a pixel along the top edge (a cut-away wall's
        // silhouette), no grout line on it.
        float gv = (D + zr) / (std::max(0.0f, std::round((D + zr) / g - 0.5f)) + 0.5f);
        float gu = grout(u / g, f), gz = grout((p.z + D) / gv, f * g / gv);
        float line = 1.0f - (1.0f - gu) * (1.0f - gz);
        float shade = 0.55f + 0.45f * clamp01((p.z + D) / (D + zr));
        return (shade * (1.0f - 0.20f * line)) * tile;
    }
    v3 deck(v3 p) const {
        float dx = std::max(std::max(-p.x, p.x - W), 0.0f), dy = std::max(std::max(-p.y, p.y - W), 0.0f);
        v3 c = std::max(dx, dy) < rim ? coping : paving;
        float r = std::sqrt((p.x - 0.5f * W) * (p.x - 0.5f * W) + (p.y - 0.5f * W) * (p.y - 0.5f * W));
        return mix(c, horizon, 1.0f - std::exp(-r / (8.0f * W)));
    }
    // From P inside the square's prism along d: the distance to its side and which wall.
    float to_side(v3 p, v3 d, int& k) const {
        float tx = d.x > 0 ? (W - p.x) / d.x : d.x < 0 ? -p.x / d.x : inf;
        float ty = d.y > 0 ? (W - p.y) / d.y : d.y < 0 ? -p.y / d.y : inf;
        k = tx <= ty ? (d.x > 0 ? 1 : 0) : (d.y > 0 ? 3 : 2);
        return std::max(std::min(tx, ty), 0.0f);
    }
    // The refracted ray under water, from S along unit t; r: the length under
    // water, facing: |cos| of the angle at which it meets what it ends on.
    v3 underwater(v3 s, v3 t, float travelled, float& r, float& facing) const {
        int k;
        float ts = to_side(s, t, k);
        float tf = t.z < 0 ? (-D - s.z) / t.z : inf;
        v3 c;
        if (tf <= ts) {
            r = std::max(tf, 0.0f);
            v3 q = s + r * t;
            c = floor_at(q.x, q.y);
            facing = std::fabs(t.z);
        } else {
            r = ts;
            v3 p = s + r * t;
            if (t.z > 0 && p.z > 0) c = deep; // rises to the surface from below: not traced further
            else c = v.wall[k] ? wall_colour(p, k, t, travelled + r) : sky(t); // cutaway: leaves through the side
            facing = std::fabs(k < 2 ? t.x : t.y);
        }
        if (v.extinction > 0) c = std::exp(-float(v.extinction) * r) * c;
        return c;
    }
    // What the eye sees along unit d where it meets the water at Q (normal n,
    // pointing out of the water) after a path of `travelled`: Fresnel's mix of
    // the reflected sky and the refracted ray's end (underwater(): r_len,
    // facing). t, rd: the refracted and reflected directions; false at total
    // internal reflection (the sky only). A reflection that points below the
    // horizon (the back of a wave seen at a grazing angle) is reflected again
    // by the mean water plane, not shown as the ground.
    bool at_water(v3 q, v3 d, v3 n, float travelled, v3& colour, float& r_len, float& facing, v3& t,
                  v3& rd) const {
        float c = -dot(d, n);
        if (c < 0) n = -1.0f * n, c = -c; // the back of a steep wave
        rd = d + (2.0f * c) * n;
        rd.z = std::fabs(rd.z);
        float n1 = float(v.n1), n2 = float(v.n2), eta = n1 / n2;
        float k = 1.0f - eta * eta * (1.0f - c * c);
        if (k < 0) { // total internal reflection
            colour = sky(rd);
            return false;
        }
        float ct = std::sqrt(k);
        t = eta * d + (eta * c - ct) * n;
        float tr = 1.0f;
        if (v.fresnel) {
            float rs = (n1 * c - n2 * ct) / (n1 * c + n2 * ct);
            float rp = (n1 * ct - n2 * c) / (n1 * ct + n2 * c);
            tr = 1.0f - 0.5f * (rs * rs + rp * rp);
        }
        colour = (1.0f - tr) * sky(rd) + tr * underwater(q, t, travelled, r_len, facing);
        return true;
    }
    // The eye ray meets water at P, the interface's normal N (pointing out of
    // the water); surface: P is on the heightfield (else on a cut-away side).
    // The pixel's beam, beam_pixels pixels wide, has a footprint on the water
    // ws long in the plane of incidence (along u). Where the refracted beam's
    // end (as flat water would spread it) is narrower than two cells, the one
    // ray; else the average of `taps` rays along the footprint (at most 8),
    // each reflected and refracted with the surface's own normal at its
    // point, so that what is narrower than a pixel there (the floor's dark
    // edge at the foot of a wall, where the lobe's light leaves the pool, seen
    // at a slant or through a wave; a wave's glints at a grazing angle) shades
    // every pixel it crosses instead of one in a few (docs/scene-view.md "Specks").
    // Twin of scene_view.glsl:enter_water(); change both.
    v3 enter_water(v3 p, v3 d, v3 nrm, float travelled, bool surface) const {
        v3 centre{0, 0, 0}, t{0, 0, 0}, rd;
        float r_len = 0, facing = 1;
        if (!at_water(p, d, nrm, travelled, centre, r_len, facing, t, rd)) return centre;
        float c = -dot(d, nrm);
        if (c < 0) nrm = -1.0f * nrm, c = -c;
        const float px = beam_pixels * pix;
        v3 u = d + c * nrm; // d along the surface
        float ul = std::sqrt(dot(u, u));
        if (ul < 1e-3f) return centre; // straight in: the beam is round and as wide as the pixel
        u = (1.0f / ul) * u;
        const float ws = travelled * px / std::max(c, 0.05f);
        v3 t0 = t, r0 = rd;
        float uf, ug; // (separate: underwater() reads its r after writing facing)
        float ct = std::fabs(dot(t, nrm));
        float spread = px * float(v.n1 / v.n2) * c / std::max(ct, 0.05f); // flat water's
        float length = (ws * ct + r_len * spread) / std::max(facing, 0.05f);
        // 1 to 8 taps; compared in float first, since a ray rising almost
        // straight up makes r_len infinite (and int(inf) is undefined).
        const float want = length / (2.0f * delta);
        const int taps = want > 1.0f ? (want < 8.0f ? int(std::ceil(want)) : 8) : 1;
        if (taps == 1) return centre;
        v3 sum{0, 0, 0}, ck;
        for (int k = 0; k < taps; ++k) {
            v3 q = p + (((float(k) + 0.5f) / float(taps) - 0.5f) * ws) * u;
            at_water(q, normalize(q - eye), surface ? normal(q.x, q.y) : nrm, travelled, ck, uf, ug, t0, r0);
            sum = sum + ck;
        }
        return (1.0f / float(taps)) * sum;
    }
    v3 normal(float x, float y) const {
        float gx = (height(x + delta, y) - height(x - delta, y)) / (2 * delta);
        float gy = (height(x, y + delta) - height(x, y - delta)) / (2 * delta);
        return normalize({-gx, -gy, 1.0f});
    }

    // The light's arrow (the seed's Fig. 2), a twin of scene_view.glsl's
    // arrow(): a cone (the head: its apex the tip, 0.09 W long, 0.035 W wide
    // at its base) and a capsule (the shaft, 0.012 W thick) along the light's
    // direction, 0.45 W from the tip toward the light. Wholly above the deck
    // (the tip 0.12 W above it, the light above the horizon), so that nothing
    // of the pool is in front of it. The distance along d to it, or inf; nrm:
    // its outward normal there.
    float arrow(v3 o, v3 d, v3& nrm) const {
        const float length = 0.45f * W, head = 0.09f * W, head_r = 0.035f * W, shaft_r = 0.012f * W;
        const v3 ax = sun;
        float best = inf;
        // The shaft: a capsule from pa to pb.
        v3 pa = tip + head * ax, pb = tip + length * ax, ba = pb - pa, oa = o - pa;
        float baba = dot(ba, ba), bard = dot(ba, d), baoa = dot(ba, oa), rdoa = dot(d, oa), oaoa = dot(oa, oa);
        float qa = baba - bard * bard, qb = baba * rdoa - baoa * bard;
        float qc = baba * oaoa - baoa * baoa - shaft_r * shaft_r * baba;
        float disc = qb * qb - qa * qc;
        if (disc >= 0 && qa > 1e-12f) {
            float t = (-qb - std::sqrt(disc)) / qa, y = baoa + t * bard;
            if (y > 0 && y < baba) {
                if (t > 0) best = t;
            } else {
                v3 oc = y <= 0 ? oa : o - pb;
                float b2 = dot(d, oc), c2 = dot(oc, oc) - shaft_r * shaft_r, h2 = b2 * b2 - c2;
                if (h2 > 0 && -b2 - std::sqrt(h2) > 0) best = -b2 - std::sqrt(h2);
            }
        }
        if (best < inf) {
            v3 q = o + best * d - pa;
            float f = std::clamp(dot(q, ba) / baba, 0.0f, 1.0f);
            nrm = normalize(q - f * ba);
        }
        // The head: a cone from its apex at the tip along ax, cos^2 of its half angle c2.
        const float c2 = head * head / (head * head + head_r * head_r);
        v3 co = o - tip;
        float dv = dot(d, ax), cv = dot(co, ax);
        float ka = dv * dv - c2, kb = 2.0f * (dv * cv - dot(d, co) * c2), kc = cv * cv - dot(co, co) * c2;
        float kd = kb * kb - 4.0f * ka * kc;
        if (kd >= 0 && std::fabs(ka) > 1e-12f) {
            float r = std::sqrt(kd);
            for (float t : {(-kb - r) / (2.0f * ka), (-kb + r) / (2.0f * ka)}) {
                float along = cv + t * dv;
                if (t > 0 && t < best && along >= 0 && along <= head) {
                    best = t;
                    v3 cp = co + t * d, radial = cp - along * ax;
                    v3 g = normalize(cp);
                    nrm = normalize(radial - dot(radial, g) * g);
                }
            }
        }
        if (std::fabs(dv) > 1e-12f) { // the head's base
            float t = (head - cv) / dv;
            v3 q = co + t * d - head * ax;
            if (t > 0 && t < best && dot(q, q) <= head_r * head_r) best = t, nrm = ax;
        }
        return best;
    }

    // Twin of scene_view.glsl:trace(); change both.
    v3 trace(v3 o, v3 d) const {
        if (v.light_arrow) {
            v3 an{0, 0, 0}; // set by arrow() where it hits
            if (arrow(o, d, an) < inf) // sun-coloured, shaded by how squarely it faces the eye
                return (0.45f + 0.55f * std::fabs(dot(an, d))) * v3{1.0f, 0.78f, 0.25f};
        }
        float t0 = 0;
        if (!v.cutaway) {
            if (d.z > -1e-7f) return sky(d);
            t0 = (zr - o.z) / d.z;
            v3 p = o + t0 * d;
            if (p.x < 0 || p.x > W || p.y < 0 || p.y > W) return deck(p);
        } else {
            // The pool's box [0, W]^2 x [-D, top], entered from outside.
            float top = std::max(zr, hb);
            float lo[3] = {0, 0, -D}, hi[3] = {W, W, top};
            float oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
            float tn = -inf, tf = inf;
            int face = -1;
            for (int a = 0; a < 3; ++a) {
                if (std::fabs(dd[a]) < 1e-12f) {
                    if (oo[a] < lo[a] || oo[a] > hi[a]) return sky(d);
                    continue;
                }
                float t1 = (lo[a] - oo[a]) / dd[a], t2 = (hi[a] - oo[a]) / dd[a];
                float near = std::min(t1, t2), far = std::max(t1, t2);
                if (near > tn) tn = near, face = 2 * a + (dd[a] > 0 ? 0 : 1);
                tf = std::min(tf, far);
            }
            if (tn > tf || tf < 0) return sky(d);
            t0 = std::max(tn, 0.0f);
            if (face == 4) return underside; // under the floor
            if (face >= 0 && face < 4 && tn > 0) {
                v3 p = o + t0 * d;
                if (v.wall[face]) return wall_colour(p, face, d, t0); // (a drawn wall faces the camera)
                if (p.z <= height(p.x, p.y)) {
                    v3 out = face == 0 ? v3{-1, 0, 0} : face == 1 ? v3{1, 0, 0} : face == 2 ? v3{0, -1, 0} : v3{0, 1, 0};
                    return enter_water(p, d, out, t0, false); // into the water through its side
                }
            }
        }
        // In air inside the pool: march to the surface.
        v3 p0 = o + t0 * d;
        int k;
        float t_side = t0 + to_side(p0, d, k);
        float t_floor = d.z < 0 ? (-D - o.z) / d.z : inf;
        float t_end = std::min(t_side, t_floor);
        float a = t0, b = t_end;
        if (d.z < 0) {
            // The slab |z| <= max|h|, widened by slab_pad: at its exact bottom
            // o + t d rounds to either side of the lowest water (all of flat
            // water), and a ray that read "above" there would miss the surface
            // and see the wall or floor unrefracted.
            const float hs = hb + slab_pad * W;
            a = std::max(a, (hs - o.z) / d.z);
            b = std::min(b, (-hs - o.z) / d.z);
        } else {
            b = -inf; // a rising ray in air meets no surface
        }
        bool hit = false;
        float th = 0;
        if (a <= b) {
            auto f = [&](float t) { v3 p = o + t * d; return p.z - height(p.x, p.y); };
            float dxy = std::sqrt(d.x * d.x + d.y * d.y);
            float span = b - a;
            int steps = int(std::ceil(span * dxy / (0.5f * delta)));
            steps = std::clamp(steps, 1, v.max_steps);
            float dt = span / float(steps);
            float tp = a, fp = f(a);
            if (fp <= 0) hit = true, th = a;
            for (int s = 1; s <= steps && !hit; ++s) {
                float t = a + float(s) * dt, ft = f(t);
                if (ft <= 0) {
                    for (int it = 0; it < 5; ++it) { // secant, kept inside [tp, t]
                        float tm = tp + (t - tp) * fp / (fp - ft);
                        float fm = f(tm);
                        if (fm <= 0) t = tm, ft = fm;
                        else tp = tm, fp = fm;
                    }
                    hit = true, th = t;
                }
                tp = t, fp = ft;
            }
        }
        if (!hit) {
            if (t_floor <= t_side) { // dry floor: the waves reach below it
                v3 q = o + t_floor * d;
                return floor_at(q.x, q.y);
            }
            v3 p = o + t_side * d;
            return v.wall[k] ? wall_colour(p, k, d, t_side) : sky(d);
        }
        v3 s = o + th * d;
        return enter_water(s, d, normal(s.x, s.y), th, true);
    }
};

} // namespace

view_setup make_view_setup(const scene& s, const camera_desc& c, const field& h, view_size size) {
    view_setup v;
    v.width = size.width, v.height = size.height;
    v.n = std::max(h.n, 1);
    v.width_m = s.width, v.depth = s.depth, v.delta = s.width / v.n;
    float hb = 0;
    for (float x : h.v)
        if (std::isfinite(x)) hb = std::max(hb, std::fabs(x));
    v.h_bound = hb;
    v.rim_height = 0.04 * s.width;
    v.rim_width = 0.1 * s.width;
    const double yaw = radians(c.yaw), pitch = radians(c.pitch);
    const std::array<double, 3> target{0.5 * s.width, 0.5 * s.width, -0.25 * std::min(s.depth, s.width)};
    const std::array<double, 3> back{std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)};
    const double r = c.distance * s.width;
    for (int a = 0; a < 3; ++a) v.eye[a] = target[a] + r * back[a];
    v.eye[2] = std::max(v.eye[2], v.rim_height + 0.01 * s.width);
    // Look at the target from where the eye is (after the clamp).
    std::array<double, 3> f{target[0] - v.eye[0], target[1] - v.eye[1], target[2] - v.eye[2]};
    double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (double& x : f) x /= fl;
    v.forward = f;
    v.right = {-std::sin(yaw), std::cos(yaw), 0.0};
    v.up = {v.right[1] * f[2] - v.right[2] * f[1], v.right[2] * f[0] - v.right[0] * f[2],
            v.right[0] * f[1] - v.right[1] * f[0]};
    double ul = std::sqrt(v.up[0] * v.up[0] + v.up[1] * v.up[1] + v.up[2] * v.up[2]);
    for (double& x : v.up) x /= ul;
    v.tan_half_fov = std::tan(0.5 * radians(c.fov));
    v.aspect = static_cast<double>(size.width) / size.height;
    v.cutaway = c.cutaway;
    v.wall = {true, true, true, true};
    if (c.cutaway)
        v.wall = {v.eye[0] > 0, v.eye[0] < s.width, v.eye[1] > 0, v.eye[1] < s.width};
    v.n1 = s.air_ior, v.n2 = s.water_ior;
    v.fresnel = s.effects.fresnel;
    v.extinction = s.effects.absorption ? s.extinction : 0.0;
    const double e = radians(s.light.elevation), az = radians(s.light.azimuth);
    v.sun = {std::cos(e) * std::cos(az), std::cos(e) * std::sin(az), std::sin(e)};
    v.light_arrow = c.light_arrow;
    v.arrow_tip = {0.5 * s.width, 0.5 * s.width, v.rim_height + 0.12 * s.width};
    return v;
}

std::array<double, 3> eye_ray(const view_setup& v, double i, double j) {
    double x = ((i + 0.5) / v.width * 2 - 1) * v.tan_half_fov * v.aspect;
    double y = (1 - (j + 0.5) / v.height * 2) * v.tan_half_fov;
    std::array<double, 3> d;
    for (int a = 0; a < 3; ++a) d[a] = v.forward[a] + x * v.right[a] + y * v.up[a];
    double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (double& c : d) c /= l;
    return d;
}

std::array<float, 3> trace_pixel(const view_setup& v, const field& h, const std::uint8_t* floor_rgb, int i,
                                 int j) {
    tracer tr(v, h, floor_rgb);
    v3 c = tr.trace(to_v3(v.eye), to_v3(eye_ray(v, i, j)));
    return {c.x, c.y, c.z};
}

namespace {
// A display value as an 8-bit level, as to_rgb8() and the GL pass's packUnorm4x8 round it.
int level(float c) { return static_cast<int>(std::min(c > 0 ? c : 0.0f, 1.0f) * 255.0f + 0.5f); }
} // namespace

bool stands_out(const std::uint8_t* levels, int width, int height, int i, int j) {
    if (i <= 0 || j <= 0 || i >= width - 1 || j >= height - 1) return false;
    for (int c = 0; c < 3; ++c) {
        int lo = 255, hi = 0;
        for (int dj = -1; dj <= 1; ++dj) {
            const std::uint8_t* row = levels + (static_cast<std::size_t>(j + dj) * width + i - 1) * 3 + c;
            for (int di = 0; di < 3; ++di)
                if (di != 1 || dj != 0) lo = std::min(lo, int(row[3 * di])), hi = std::max(hi, int(row[3 * di]));
        }
        int p = levels[(static_cast<std::size_t>(j) * width + i) * 3 + c];
        if (p > hi + resolve_levels || p < lo - resolve_levels) return true;
    }
    return false;
}

std::vector<float> trace_view(const view_setup& v, const field& h, const std::uint8_t* floor_rgb) {
    if (h.empty()) throw std::invalid_argument("scene view: the frame has no heightfield");
    std::vector<float> first(static_cast<std::size_t>(v.width) * v.height * 3);
    const tracer tr(v, h, floor_rgb);
    const v3 eye = to_v3(v.eye);
    parallel_for(v.height, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < v.width; ++i) {
                v3 c = tr.trace(eye, to_v3(eye_ray(v, i, j)));
                float* o = first.data() + (static_cast<std::size_t>(j) * v.width + i) * 3;
                o[0] = c.x, o[1] = c.y, o[2] = c.z;
            }
    });
    // Twin of scene_view.glsl's RESOLVE pass: a pixel that stands out of its
    // eight neighbours (where three surfaces meet in a pixel: a corner's tip, a
    // wall's foot at a pool corner) is traced again at the four points of a
    // rotated grid and the five averaged.
    std::vector<std::uint8_t> levels(first.size());
    for (std::size_t k = 0; k < first.size(); ++k) levels[k] = static_cast<std::uint8_t>(level(first[k]));
    std::vector<float> out = first;
    parallel_for(v.height, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < v.width; ++i) {
                if (!stands_out(levels.data(), v.width, v.height, i, j)) continue;
                float* o = out.data() + (static_cast<std::size_t>(j) * v.width + i) * 3;
                v3 sum{std::clamp(o[0], 0.0f, 1.0f), std::clamp(o[1], 0.0f, 1.0f), std::clamp(o[2], 0.0f, 1.0f)};
                for (auto [dx, dy] : resolve_offsets) {
                    v3 c = tr.trace(eye, to_v3(eye_ray(v, i + dx, j + dy)));
                    sum = sum + v3{std::clamp(c.x, 0.0f, 1.0f), std::clamp(c.y, 0.0f, 1.0f),
                                   std::clamp(c.z, 0.0f, 1.0f)};
                }
                sum = 0.2f * sum;
                o[0] = sum.x, o[1] = sum.y, o[2] = sum.z;
            }
    });
    return out;
}

rgb8_image to_rgb8(const std::vector<float>& rgb, int width, int height) {
    rgb8_image img;
    img.width = width, img.height = height;
    img.rgb.resize(rgb.size());
    for (std::size_t k = 0; k < rgb.size(); ++k) {
        float c = rgb[k];
        if (!(c > 0)) c = 0; // also NaN
        img.rgb[k] = static_cast<std::uint8_t>(std::min(c, 1.0f) * 255.0f + 0.5f);
    }
    return img;
}

} // namespace pond
