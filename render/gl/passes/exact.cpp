// exact.cpp: the exact method on the GPU, by cell as on the CPU. The surface
// terms are read back once; the host computes exact_window_for() (reported in
// the frame's stats) and every lit cell's cone box (exact_cell_boxes(), the
// boxes render/core/exact.cpp sums over), cut into work items of at most
// item_pairs pairs. Then, in thin water, the footprint normalisation, and the
// deposit, each in dispatches of at most dispatch_pairs pairs with a glFinish
// between them (see exact.glsl for why no invocation may loop long).
#include "passes.h"
#include "core/stop.h"

#include <algorithm>
#include <stdexcept>

namespace pond::gl {

namespace {

// Pairs per work item: well under llvmpipe's 65535 loop iterations per
// invocation (rows + pairs), and small enough to balance the threads.
constexpr long long item_pairs = 4096;
// Pairs per dispatch: a bounded GPU job (about 0.2 s on llvmpipe, 2 threads);
// real GPUs have watchdogs too.
constexpr long long dispatch_pairs = 1LL << 24;
// Work groups per dispatch along x (GL guarantees 65535), 64 items each.
constexpr long long max_items_per_dispatch = 65535LL * 64;
// The gather's loop iterations per invocation, at most (rows times window
// columns, with margin under llvmpipe's 65535).
constexpr long long gather_loop_limit = 60000;
// A deposited pair (a float atomic) costs about 7 gathered pairs on llvmpipe
// (256^2 default pond: 2.8e7 deposited pairs in ~280 ms, 1.3e8 gathered in
// ~200 ms): the gather is taken while its window holds at most this many
// times the pairs of a cell's box.
constexpr double gather_vs_deposit = 6;

const program& exact_program(gl_resources& r, const frame_inputs& in,
                             std::vector<std::string> defines) {
    const program& prog = r.programs.get("exact", defines);
    prog.use();
    prog.set("n", in.n);
    prog.set("delta", static_cast<float>(in.delta));
    prog.set("depth", static_cast<float>(in.s.depth));
    prog.set("a", static_cast<float>(in.host.lobe.a_eff));
    prog.set("inv_z", static_cast<float>(1.0 / in.host.lobe.z));
    prog.set("eps", static_cast<float>(in.s.extinction));
    return prog;
}

// Runs `prog` over the items, one bounded dispatch at a time.
void dispatch_items(gl_resources& r, const program& prog) {
    r.exact_items.bind(GL_SHADER_STORAGE_BUFFER, 2);
    const std::vector<int>& c = r.exact_chunks;
    for (std::size_t k = 0; k + 1 < c.size(); ++k) {
        prog.set("item0", c[k]);
        prog.set("items", c[k + 1] - c[k]);
        prog.dispatch(c[k + 1] - c[k], 1);
        glFinish(); // one bounded job at a time
        check_stop(); // between jobs, a stopped render ends (core/stop.h)
    }
}

void clear_floats(buffer& b, std::size_t count) {
    b.ensure(count * sizeof(float));
    const float zero = 0.0f;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, b.id());
    glClearBufferSubData(GL_SHADER_STORAGE_BUFFER, GL_R32F, 0,
                         static_cast<GLsizeiptr>(count * sizeof(float)), GL_RED, GL_FLOAT, &zero);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

} // namespace

bool exact_uses_gather(const exact_window& w, int n, double delta) {
    const long long side = 2LL * w.radius + 1;
    if (std::min<long long>(side, n) * (side + 2) > gather_loop_limit) return false;
    const double box = 2 * w.lobe_radius * 1.01 / delta + 3; // a cell's box, cells a side
    return static_cast<double>(side) * static_cast<double>(side) <= gather_vs_deposit * box * box;
}

exact_window exact_window_gl(gl_resources& r, const frame_inputs& in) {
    const int n = in.n;
    if (n > 65535) throw std::invalid_argument("gl exact: grid above 65535 (work items pack 16-bit indices)");
    const std::size_t cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
    field h(n);
    surface_terms st = surface_terms::of_size(n);
    std::vector<float> rgba(cells * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glBindTexture(GL_TEXTURE_2D, r.surface.id());
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RGBA, GL_FLOAT, rgba.data());
    glBindTexture(GL_TEXTURE_2D, r.h.id());
    glGetTexImage(GL_TEXTURE_2D, 0, GL_RED, GL_FLOAT, h.v.data());
    for (std::size_t k = 0; k < cells; ++k) {
        st.ltx.v[k] = rgba[4 * k];
        st.lty.v[k] = rgba[4 * k + 1];
        st.ltz.v[k] = rgba[4 * k + 2];
        st.flux.v[k] = rgba[4 * k + 3];
    }
    method_inputs mi{in.s,   h,        st, in.host.pattern, in.fl, in.host.lobe, in.delta,
                     in.host.absorption, in.host.normalise_footprints};
    const exact_window w = exact_window_for(mi);
    r.exact_gather = exact_uses_gather(w, n, in.delta);
    r.exact_chunks.assign(1, 0);
    if (r.exact_gather && !in.host.normalise_footprints) return w; // no boxes needed

    // Work items: each lit cell's box, in bands of rows of at most item_pairs pairs.
    const std::vector<exact_cell_box> boxes = exact_cell_boxes(mi);
    std::vector<GLuint> items;
    items.reserve(cells * 4);
    std::vector<int>& chunks = r.exact_chunks;
    long long pairs = 0;
    for (std::size_t c = 0; c < cells; ++c) {
        const exact_cell_box& b = boxes[c];
        if (b.q1 < b.q0 || b.k1 < b.k0) continue;
        const long long width = b.q1 - b.q0 + 1;
        const int band = static_cast<int>(std::max(1LL, item_pairs / width));
        for (int k0 = b.k0; k0 <= b.k1; k0 += band) {
            const int k1 = std::min(b.k1, k0 + band - 1);
            const long long item_count = static_cast<long long>(items.size() / 4);
            if (pairs >= dispatch_pairs || item_count - chunks.back() >= max_items_per_dispatch) {
                chunks.push_back(static_cast<int>(item_count));
                pairs = 0;
            }
            items.push_back(static_cast<GLuint>(c));
            items.push_back(static_cast<GLuint>(k0) | (static_cast<GLuint>(k1) << 16));
            items.push_back(static_cast<GLuint>(b.q0) | (static_cast<GLuint>(b.q1) << 16));
            items.push_back(0);
            pairs += width * (k1 - k0 + 1);
        }
    }
    const int count = static_cast<int>(items.size() / 4);
    if (count > chunks.back()) chunks.push_back(count);
    if (!items.empty()) r.exact_items.upload(items.data(), items.size() * sizeof(GLuint));
    return w;
}

void run_exact_normalise(gl_resources& r, const frame_inputs& in, const exact_window&) {
    const std::size_t cells = static_cast<std::size_t>(in.n) * static_cast<std::size_t>(in.n);
    clear_floats(r.scratch, cells);
    r.h.bind_sampler(0);
    r.surface.bind_sampler(1);
    r.scratch.bind(GL_SHADER_STORAGE_BUFFER, 1);
    dispatch_items(r, exact_program(r, in, {"NORM_SUM"}));
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);

    const program& apply = exact_program(
        r, in, r.half_targets ? std::vector<std::string>{"NORM_APPLY", "HALF_TARGETS"}
                              : std::vector<std::string>{"NORM_APPLY"});
    r.surface.bind_image(0, GL_READ_WRITE);
    r.scratch.bind(GL_SHADER_STORAGE_BUFFER, 1);
    apply.dispatch(in.n, in.n);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

namespace {

// The gather over the square window, in bands of floor rows of at most
// dispatch_pairs pairs.
void run_exact_gather(gl_resources& r, const frame_inputs& in, const exact_window& w) {
    const int n = in.n;
    std::vector<std::string> defines{"GATHER"};
    if (in.host.absorption) defines.push_back("ABSORPTION");
    const program& prog = exact_program(r, in, defines);
    prog.set("offset", w.offset_x, w.offset_y);
    prog.set("radius", w.radius);
    r.h.bind_sampler(0);
    r.surface.bind_sampler(1);
    r.e.ensure(static_cast<std::size_t>(n) * static_cast<std::size_t>(n) * sizeof(float));
    r.e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    const long long side = 2LL * w.radius + 1;
    const long long row_pairs = static_cast<long long>(n) * std::min<long long>(side, n) * side;
    int band = static_cast<int>(std::clamp<long long>(dispatch_pairs / row_pairs, 1, n));
    band = std::min(n, (band + 7) / 8 * 8); // whole work groups
    constexpr int out = 8; // OUT of exact.glsl's GATHER: floor points per invocation
    for (int y0 = 0; y0 < n; y0 += band) {
        const int y1 = std::min(n, y0 + band);
        prog.set("y0", y0);
        prog.set("y1", y1);
        prog.dispatch((n + out - 1) / out, y1 - y0);
        glFinish(); // one bounded job at a time
        check_stop(); // between jobs, a stopped render ends (core/stop.h)
    }
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

} // namespace

void run_exact(gl_resources& r, const frame_inputs& in, const exact_window& w) {
    if (r.exact_gather) {
        run_exact_gather(r, in, w);
        return;
    }
    std::vector<std::string> defines{"DEPOSIT"};
    if (in.host.absorption) defines.push_back("ABSORPTION");
    clear_floats(r.e, static_cast<std::size_t>(in.n) * static_cast<std::size_t>(in.n));
    const program& prog = exact_program(r, in, defines);
    r.h.bind_sampler(0);
    r.surface.bind_sampler(1);
    r.e.bind(GL_SHADER_STORAGE_BUFFER, 0);
    dispatch_items(r, prog);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

} // namespace pond::gl
