// pond_test.cpp: a pond's render scheduling (pond::step) in process, with the
// real CPU backend and a viewer that records what it is handed. The timings
// that matter here (a render thread whose clock reading is older than the
// newest impulse) are set up exactly instead of waited for.
#include "core/backend.h"
#include "core/heightfield.h"
#include "pond.h"

#include <catch2/catch.hpp>
#include "frame_message.h"

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <tuple>
#include <vector>

using namespace std::chrono_literals;

namespace {

// Keeps every frame it is handed; never slow.
class recording_viewer : public pond::viewer_sink {
  public:
    void deliver_frame(pond::shared_msg msg, std::uint64_t frame_no) override {
        frames.push_back({std::move(msg), frame_no});
    }
    void deliver_text(pond::shared_msg) override {}
    bool wants_frame() const override { return true; }
    void frame_skipped() override {}

    nlohmann::json meta(std::size_t k) const { return split_frame(*frames.at(k).first).meta; }

    std::vector<std::pair<pond::shared_msg, std::uint64_t>> frames;
};

// A pond "t" with one recording viewer (id 1), the real CPU backend, and the
// render thread's next-wake time that step() lowers.
struct one_viewer_pond {
    pond::server_limits lim;
    pond::live_pond p{"t", lim, [] {}};
    std::shared_ptr<recording_viewer> viewer = std::make_shared<recording_viewer>();
    std::unique_ptr<pond::backend> b = pond::make_cpu_backend();
    pond::steady_clock::time_point wake = pond::steady_clock::now() + 1s;
    one_viewer_pond() { p.join(1, viewer, pond::viewer_prefs{}); }
    auto parts() { return std::tie(p, viewer, b, wake); }
};

} // namespace

TEST_CASE("an impulse that starts after the frame being rendered is rendered once it has begun",
          "[pond]") {
    one_viewer_pond t;
    auto [p, viewer, b, wake] = t.parts(); // references into t

    // The calm pond's first frame; a flat pond with nothing in it is then still.
    REQUIRE(p.step(*b, pond::steady_clock::now(), wake) == pond::live_pond::step_result::rendered);
    REQUIRE(viewer->frames.size() == 1);
    CHECK(viewer->meta(0)["plan"]["flat"] == true);
    std::this_thread::sleep_for(50ms); // past the frame period
    CHECK(p.step(*b, pond::steady_clock::now(), wake) == pond::live_pond::step_result::idle);

    // The render thread reads its clock, and a click lands before it steps
    // this pond (another pond's render took the time in between).
    auto stale = pond::steady_clock::now();
    std::this_thread::sleep_for(5ms);
    auto msg = p.add_impulse(pond::impulse_request{}, 1);
    REQUIRE(p.step(*b, stale, wake) == pond::live_pond::step_result::rendered);
    REQUIRE(viewer->frames.size() == 2);
    auto m1 = viewer->meta(1);
    CHECK(m1["time"].get<double>() < msg["t"].get<double>()); // the frame predates the impulse...
    CHECK(m1["plan"]["flat"] == true);                        // ...so shows nothing of it

    // Once the impulse has begun the pond renders again, and its ripple shows.
    std::this_thread::sleep_for(50ms);
    REQUIRE(p.step(*b, pond::steady_clock::now(), wake) == pond::live_pond::step_result::rendered);
    REQUIRE(viewer->frames.size() == 3);
    auto m2 = viewer->meta(2);
    CHECK(m2["time"].get<double>() > msg["t"].get<double>());
    CHECK(m2["plan"]["flat"] == false);
    CHECK(m2["plan"]["live_impulses"] == 1);
}

TEST_CASE("a pebble leaves the pond when its bound says, long before 10.6 s, and the pond is then still",
          "[pond]") {
    one_viewer_pond t;
    auto [p, viewer, b, wake] = t.parts(); // references into t

    // When the renderer's rule (MODEL.md section 2) kills a pebble at the centre.
    pond::scene s = pond::parse_scene(nlohmann::json::object());
    pond::impulse im{0.5, 0.5, 0.0, 1.0};
    double lo = 0, hi = 10.6;
    while (hi - lo > 1e-3) (pond::impulse_dead(s, im, 0.5 * (lo + hi)) ? hi : lo) = 0.5 * (lo + hi);
    INFO("the pebble dies at " << hi << " s");
    REQUIRE(hi < 6.0); // exp(-beta tau) alone would keep it 10.6 s

    nlohmann::json pebble = {{{"x", 0.5}, {"y", 0.5}, {"t", 0.0}}};
    p.apply_patch({{"time", lo - 0.3}, {"impulses", pebble}}, 1);
    REQUIRE(p.step(*b, pond::steady_clock::now(), wake) == pond::live_pond::step_result::rendered);
    CHECK(viewer->meta(viewer->frames.size() - 1)["plan"]["live_impulses"] == 1);
    CHECK(p.summary(false)["impulses"].size() == 1);

    p.apply_patch({{"time", hi + 0.2}}, 1); // a moment after its death
    std::this_thread::sleep_for(50ms);
    REQUIRE(p.step(*b, pond::steady_clock::now(), wake) == pond::live_pond::step_result::rendered);
    auto last = viewer->meta(viewer->frames.size() - 1);
    CHECK(last["plan"]["live_impulses"] == 0);
    CHECK(last["plan"]["flat"] == true);
    CHECK(p.summary(false)["impulses"].empty()); // the server dropped it too
    std::this_thread::sleep_for(50ms);
    CHECK(p.step(*b, pond::steady_clock::now(), wake) == pond::live_pond::step_result::idle); // still
}
