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
const v3 horizon{0.78f, 0.86f, 0.93f}, zenith{0.28f, 0.52f, 0.82f}, ground{0.42f, 0.44f, 0.40f};
const v3 coping{0.93f, 0.93f, 0.90f}, paving{0.58f, 0.60f, 0.55f};
const v3 tile{0.82f, 0.88f, 0.90f}, deep{0.05f, 0.20f, 0.26f}, underside{0.20f, 0.20f, 0.22f};

struct tracer {
    const view_setup& v;
    const field& h;
    const std::uint8_t* floor;
    float W, D, delta, hb, zr, rim;
    v3 sun;

    tracer(const view_setup& s, const field& hf, const std::uint8_t* fl)
        : v(s), h(hf), floor(fl), W(float(s.width_m)), D(float(s.depth)), delta(float(s.delta)),
          hb(float(s.h_bound)), zr(float(s.rim_height)), rim(float(s.rim_width)), sun(to_v3(s.sun)) {}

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
    // Wall k (x = 0, x = W, y = 0, y = W) at P: tiles, darker toward the floor.
    v3 wall_colour(v3 p, int k) const {
        float u = k < 2 ? p.y : p.x;
        float g = W / 12.0f;
        bool line = fract(u / g) < 0.04f || fract((p.z + D) / g) < 0.04f;
        float shade = 0.55f + 0.45f * clamp01((p.z + D) / (D + zr));
        return (shade * (line ? 0.80f : 1.0f)) * tile;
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
    // The refracted ray under water, from S along unit t.
    v3 underwater(v3 s, v3 t) const {
        int k;
        float ts = to_side(s, t, k);
        float tf = t.z < 0 ? (-D - s.z) / t.z : inf;
        v3 c;
        float r;
        if (tf <= ts) {
            r = std::max(tf, 0.0f);
            v3 q = s + r * t;
            c = floor_at(q.x, q.y);
        } else {
            r = ts;
            v3 p = s + r * t;
            if (t.z > 0 && p.z > 0) c = deep; // rises to the surface from below: not traced further
            else c = v.wall[k] ? wall_colour(p, k) : sky(t); // cutaway: leaves through the side
        }
        if (v.extinction > 0) c = std::exp(-float(v.extinction) * r) * c;
        return c;
    }
    // The eye ray meets water at P, the interface's normal N (pointing out of the water).
    // Twin of scene_view.glsl:enter_water(); change both.
    v3 enter_water(v3 p, v3 d, v3 nrm) const {
        float c = -dot(d, nrm);
        if (c < 0) nrm = -1.0f * nrm, c = -c; // the back of a steep wave
        v3 r = d + (2.0f * c) * nrm;
        float n1 = float(v.n1), n2 = float(v.n2), eta = n1 / n2;
        float k = 1.0f - eta * eta * (1.0f - c * c);
        if (k < 0) return sky(r); // total internal reflection
        float ct = std::sqrt(k);
        float tr = 1.0f;
        if (v.fresnel) {
            float rs = (n1 * c - n2 * ct) / (n1 * c + n2 * ct);
            float rp = (n1 * ct - n2 * c) / (n1 * ct + n2 * c);
            tr = 1.0f - 0.5f * (rs * rs + rp * rp);
        }
        v3 t = eta * d + (eta * c - ct) * nrm;
        v3 under = underwater(p, t);
        return (1.0f - tr) * sky(r) + tr * under;
    }
    v3 normal(float x, float y) const {
        float gx = (height(x + delta, y) - height(x - delta, y)) / (2 * delta);
        float gy = (height(x, y + delta) - height(x, y - delta)) / (2 * delta);
        return normalize({-gx, -gy, 1.0f});
    }

    // Twin of scene_view.glsl:trace(); change both.
    v3 trace(v3 o, v3 d) const {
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
                if (v.wall[face]) return wall_colour(p, face); // (a drawn wall faces the camera)
                if (p.z <= height(p.x, p.y)) {
                    v3 out = face == 0 ? v3{-1, 0, 0} : face == 1 ? v3{1, 0, 0} : face == 2 ? v3{0, -1, 0} : v3{0, 1, 0};
                    return enter_water(p, d, out); // into the water through its side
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
            a = std::max(a, (hb - o.z) / d.z);
            b = std::min(b, (-hb - o.z) / d.z);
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
            return v.wall[k] ? wall_colour(p, k) : sky(d);
        }
        v3 s = o + th * d;
        return enter_water(s, d, normal(s.x, s.y));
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

std::vector<float> trace_view(const view_setup& v, const field& h, const std::uint8_t* floor_rgb) {
    if (h.empty()) throw std::invalid_argument("scene view: the frame has no heightfield");
    std::vector<float> out(static_cast<std::size_t>(v.width) * v.height * 3);
    const tracer tr(v, h, floor_rgb);
    const v3 eye = to_v3(v.eye);
    parallel_for(v.height, [&](int j0, int j1) {
        for (int j = j0; j < j1; ++j)
            for (int i = 0; i < v.width; ++i) {
                v3 c = tr.trace(eye, to_v3(eye_ray(v, i, j)));
                float* o = out.data() + (static_cast<std::size_t>(j) * v.width + i) * 3;
                o[0] = c.x, o[1] = c.y, o[2] = c.z;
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
