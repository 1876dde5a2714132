// handlers_test.cpp: the HTTP handlers (server/handlers/handlers.h) without
// a socket: a request built in memory, handle_request, and what the
// responder is handed. The renderer is the real one (its thread, the CPU
// backend), the ponds a real registry, the web root a real folder.
#include "handlers/handlers.h"
#include "handlers/render_args.h"

#include "frame_encoder.h"
#include "io/image.h"
#include "output.h"
#include "protocol.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <vector>

using namespace std::chrono_literals;
namespace fs = std::filesystem;
namespace http = boost::beast::http;

namespace {

// A server without a network: its state, a CPU renderer and the ponds.
struct offline_server {
    explicit offline_server(pond::server_config c = {})
        : state(with_cpu(std::move(c))), ponds(state.cfg.limits, [] {}), render("cpu", state.cfg.limits) {
        state.render = &render;
        state.ponds = &ponds;
        render.attach(&ponds);
        render.start([](const std::string& why) { FAIL("no renderer: " << why); });
        for (int i = 0; i < 500 && !render.ready(); ++i) std::this_thread::sleep_for(10ms);
        REQUIRE(render.ready());
    }
    static pond::server_config with_cpu(pond::server_config c) {
        c.backend = "cpu";
        return c;
    }
    pond::server_state state;
    pond::pond_registry ponds;
    pond::renderer render; // stops (joins its thread) before the ponds go
};

// What a handler answered: every response, in order, from any thread.
class recorder {
  public:
    pond::responder responder() {
        return {[this](pond::http_response&& res) {
                    std::lock_guard lk(mu_);
                    got_.push_back(std::move(res));
                    cv_.notify_all();
                },
                [](std::function<void()> f) { f(); }};
    }
    // The k-th answer, waiting up to 60 s for it (a render answers later).
    pond::http_response at(std::size_t k) {
        std::unique_lock lk(mu_);
        bool came = cv_.wait_for(lk, 60s, [&] { return got_.size() > k; });
        INFO("waited 60 s for answer " << k);
        REQUIRE(came);
        return got_[k];
    }
    std::size_t count() {
        std::lock_guard lk(mu_);
        return got_.size();
    }

  private:
    std::mutex mu_;
    std::condition_variable cv_;
    std::vector<pond::http_response> got_;
};

pond::http_request make(http::verb verb, std::string target, std::string body = {}) {
    pond::http_request req{verb, target, 11};
    req.set(http::field::host, "127.0.0.1:8080");
    req.body() = std::move(body);
    req.prepare_payload();
    return req;
}

// One request, one answer.
pond::http_response ask(offline_server& s, const pond::http_request& req) {
    recorder rec;
    auto grant = pond::handle_request({s.state, "127.0.0.1:5555"}, req, rec.responder());
    REQUIRE_FALSE(grant);
    return rec.at(0);
}

nlohmann::json json_of(const pond::http_response& res) {
    REQUIRE(res[http::field::content_type] == "application/json");
    return nlohmann::json::parse(res.body());
}

} // namespace

TEST_CASE("health, methods and unknown paths", "[handlers]") {
    offline_server s;
    auto live = ask(s, make(http::verb::get, "/livez"));
    CHECK(live.result() == http::status::ok);
    CHECK(json_of(live)["status"] == "ok");
    auto ready = ask(s, make(http::verb::get, "/readyz"));
    CHECK(json_of(ready)["backend"] == "cpu");

    auto put = ask(s, make(http::verb::put, "/livez"));
    CHECK(put.result() == http::status::method_not_allowed);
    CHECK(put[http::field::allow] == "GET, HEAD");
    CHECK(json_of(put)["error"]["field"] == "method");

    auto none = ask(s, make(http::verb::get, "/api/v2/render"));
    CHECK(none.result() == http::status::not_found);
    auto bad_query = ask(s, make(http::verb::get, "/api/v1/render?grid=%g0"));
    CHECK(json_of(bad_query)["error"]["field"] == "query");
}

TEST_CASE("a token guards the API and the metrics, not the probes", "[handlers]") {
    pond::server_config cfg;
    cfg.token = "s3cret";
    offline_server s(cfg);
    auto no = ask(s, make(http::verb::get, "/metrics"));
    CHECK(no.result() == http::status::unauthorized);
    CHECK(no[http::field::www_authenticate] == "Bearer");
    auto wrong = make(http::verb::get, "/api/v1/ponds");
    wrong.set(http::field::authorization, "Bearer s3creT");
    CHECK(ask(s, wrong).result() == http::status::unauthorized);
    auto bearer = make(http::verb::get, "/metrics");
    bearer.set(http::field::authorization, "bearer s3cret");
    CHECK(ask(s, bearer).result() == http::status::ok);
    CHECK(ask(s, make(http::verb::get, "/api/v1/ponds?token=s3cret")).result() == http::status::ok);
    CHECK(ask(s, make(http::verb::get, "/livez")).result() == http::status::ok);
}

TEST_CASE("a REST render answers later, from the render thread, with the frame's facts", "[handlers]") {
    offline_server s;
    auto png = ask(s, make(http::verb::get, "/api/v1/render?grid=32&elevation=60"));
    REQUIRE(png.result() == http::status::ok);
    CHECK(png[http::field::content_type] == "image/png");
    CHECK(png["X-Pond-Backend"] == "cpu");
    CHECK(png["X-Pond-Grid"] == "32");
    CHECK(png["X-Pond-Method"] == "splat");
    pond::png_image img = pond::decode_png(png.body());
    CHECK(img.width == 32);
    CHECK(img.channels == 3);

    // HEAD: the checks and the cost estimate, nothing rendered (no body; the session sends no body either).
    auto head = ask(s, make(http::verb::head, "/api/v1/render?grid=32&format=png16"));
    CHECK(head.result() == http::status::ok);
    CHECK(head[http::field::content_type] == "image/png");
    CHECK(head["X-Pond-Format"] == "png16");
    CHECK(head["X-Pond-Work"].starts_with("sources="));
    CHECK(head["X-Pond-Render-Ms"].empty());
    CHECK(head.body().empty());

    auto npy = make(http::verb::post, "/api/v1/render", R"({"grid": 24, "view": "height"})");
    npy.set(http::field::accept, "application/x-npy");
    auto h = ask(s, npy);
    REQUIRE(h.result() == http::status::ok);
    CHECK(h["X-Pond-View"] == "height");
    CHECK(pond::decode_npy(h.body()).n == 24);
}

TEST_CASE("render arguments are refused field by field, in the order a client reads them", "[handlers]") {
    pond::server_limits lim;
    auto refusal = [&](bool post, std::string body, std::vector<pond::query_param> q = {}) -> std::string {
        try {
            pond::parse_render_args({post, body, "", &q}, lim);
        } catch (const pond::proto_error& e) {
            return e.field() + " | " + e.what();
        }
        return "accepted";
    };
    CHECK(refusal(true, "[1]") == "body | body: must be a JSON object (a scene)");
    CHECK(refusal(true, R"({"format": 3})") == "format | format: must be a string");
    CHECK(refusal(true, R"({"format": "jpeg", "view": "side"})") ==
          "format | format: must be png, png-index, png16 or npy, got 'jpeg'");
    CHECK(refusal(true, R"({"view": "scene", "format": "png-index"})") ==
          "format | format: the scene view is an 8-bit colour image, only png; got png-index");
    CHECK(refusal(true, R"({"view": "scene", "format": "npy"})").starts_with("format | "));
    CHECK(refusal(true, R"({"view": "scene", "size": "9x9"})").starts_with("size | size: must be WxH"));
    CHECK(refusal(true, R"({"grid": 4096})") == "grid | grid: REST renders allow at most 2048, got 4096");
    CHECK(refusal(true, R"({"grid": 64, "water": {"ior": -1}})").starts_with("water.ior | "));
    CHECK(refusal(false, "", {{"ior", "nan"}}) == "water.ior | water.ior: must be a number, got string");
    CHECK(refusal(false, "", {{"light", "1"}}).starts_with("light | light: "));
    CHECK(refusal(false, "", {{"grid", "64"}, {"elevation", "45"}, {"token", "x"}}) == "accepted");

    std::vector<pond::query_param> q{{"elevation", "45"}, {"format", "png16"}};
    pond::render_args a = pond::parse_render_args({false, "", "", &q}, lim);
    CHECK(a.s.light.elevation == Approx(45));
    CHECK(a.fmt == pond::format::png16);
    pond::render_args n = pond::parse_render_args({true, "{}", "image/png, application/x-npy", nullptr}, lim);
    CHECK(n.fmt == pond::format::npy);
}

TEST_CASE("the ponds API finds ponds, never creates one, and adds impulses", "[handlers]") {
    offline_server s;
    CHECK(json_of(ask(s, make(http::verb::get, "/api/v1/ponds")))["ponds"].empty());
    CHECK(ask(s, make(http::verb::get, "/api/v1/ponds/lake")).result() == http::status::not_found);
    CHECK(s.ponds.all().empty());
    s.ponds.get_or_create("lake");
    auto one = json_of(ask(s, make(http::verb::get, "/api/v1/ponds/lake")));
    CHECK(one["name"] == "lake");
    auto added = ask(s, make(http::verb::post, "/api/v1/ponds/lake/impulses", R"({"x": 0.25, "y": 0.5})"));
    CHECK(added.result() == http::status::created);
    CHECK(json_of(added)["x"] == 0.25);
    auto bad = ask(s, make(http::verb::post, "/api/v1/ponds/lake/impulses", R"({"x": 2, "y": 0.5})"));
    CHECK(bad.result() == http::status::bad_request);
    CHECK(json_of(bad)["error"]["field"] == "x");
    CHECK(json_of(ask(s, make(http::verb::get, "/api/v1/ponds/a%20b")))["error"]["field"] == "pond");
    CHECK(ask(s, make(http::verb::get, "/api/v1/ponds/lake/impulses")).result() ==
          http::status::method_not_allowed);
}

TEST_CASE("static files stay under the web root; HEAD has the length and no body", "[handlers]") {
    fs::path root = fs::temp_directory_path() / ("pond-handlers-" + std::to_string(::getpid()));
    fs::create_directories(root / "js");
    std::ofstream(root / "index.html") << "<!doctype html><title>pond</title>";
    std::ofstream(root / "js" / "app.js") << "console.log(1);";
    std::ofstream(root / ".secret") << "no";
    offline_server s;
    s.state.web_dir = fs::canonical(root).string();

    auto index = ask(s, make(http::verb::get, "/"));
    CHECK(index.result() == http::status::ok);
    CHECK(index[http::field::content_type] == "text/html; charset=utf-8");
    CHECK(index.body().find("<title>pond</title>") != std::string::npos);
    auto js = ask(s, make(http::verb::head, "/js/app.js"));
    CHECK(js.result() == http::status::ok);
    CHECK(js[http::field::content_type] == "text/javascript; charset=utf-8");
    CHECK(js[http::field::content_length] == "15");
    CHECK(js.body().empty());
    CHECK(ask(s, make(http::verb::get, "/js/../../etc/passwd")).result() == http::status::bad_request);
    CHECK(ask(s, make(http::verb::get, "/.secret")).result() == http::status::bad_request);
    CHECK(ask(s, make(http::verb::get, "/nothing.css")).result() == http::status::not_found);
    CHECK(ask(s, make(http::verb::post, "/")).result() == http::status::method_not_allowed);
    fs::remove_all(root);
}

TEST_CASE("a /ws request is granted an upgrade only past its checks", "[handlers]") {
    pond::server_config cfg;
    cfg.token = "t0ken";
    cfg.limits.max_viewers = 1;
    offline_server s(cfg);
    auto ws = [](std::string target, std::string origin = {}) {
        auto req = make(http::verb::get, std::move(target));
        req.set(http::field::upgrade, "websocket");
        req.set(http::field::connection, "Upgrade");
        req.set(http::field::sec_websocket_key, "dGhlIHNhbXBsZSBub25jZQ==");
        req.set(http::field::sec_websocket_version, "13");
        if (!origin.empty()) req.set(http::field::origin, origin);
        return req;
    };
    auto refused = [&](const pond::http_request& req) {
        recorder rec;
        auto grant = pond::handle_request({s.state, "127.0.0.1:5555"}, req, rec.responder());
        CHECK_FALSE(grant);
        return rec.count() == 1 ? json_of(rec.at(0))["error"]["code"].get<std::string>() : std::string("no answer");
    };
    CHECK(refused(make(http::verb::get, "/ws")) == "upgrade_required");
    CHECK(refused(ws("/ws", "http://evil.example")) == "forbidden_origin");
    CHECK(refused(ws("/ws?pond=a%20b")) == "bad_request");
    CHECK(refused(ws("/ws?token=nope")) == "unauthorized");

    recorder rec;
    auto grant = pond::handle_request({s.state, "127.0.0.1:5555"}, ws("/ws?pond=lake&token=t0ken", "http://127.0.0.1:8080"),
                                      rec.responder());
    REQUIRE(grant);
    CHECK(rec.count() == 0);
    CHECK(grant->pond == "lake");
    CHECK(grant->token == "t0ken");
    CHECK(s.state.viewers == 1);
    CHECK(refused(ws("/ws")) == "too_many_viewers");
    CHECK(s.state.viewers == 1);
}

namespace {
// png's pixels against png-index's samples through a ramp of 768 bytes.
void check_ramp_gives(const pond::png_image& rgb, const pond::png_image& index, const std::string& ramp) {
    REQUIRE(ramp.size() == 768);
    REQUIRE(rgb.channels == 3);
    REQUIRE(index.channels == 1);
    REQUIRE(index.bit_depth == 8);
    REQUIRE(index.width == rgb.width);
    REQUIRE(index.height == rgb.height);
    std::size_t wrong = 0, distinct = 0;
    std::vector<bool> seen(256);
    for (std::size_t k = 0; k < index.samples.size(); ++k) {
        const auto i = index.samples[k];
        if (!seen[i]) seen[i] = true, ++distinct;
        for (std::size_t c = 0; c < 3; ++c)
            wrong += static_cast<unsigned char>(ramp[3 * i + c]) != rgb.samples[3 * k + c];
    }
    CHECK(wrong == 0);
    CHECK(distinct > 20); // a frame with something in it, not one colour
}
} // namespace

TEST_CASE("REST png-index: the ramp index as 8-bit grey, and X-Pond-Ramp colours it into png's pixels", "[handlers]") {
    offline_server s;
    for (std::string view : {"caustics", "height"}) {
        INFO("view " << view);
        const std::string q = "/api/v1/render?grid=48&time=0.9&view=" + view;
        auto png = ask(s, make(http::verb::get, q));
        auto idx = ask(s, make(http::verb::get, q + "&format=png-index"));
        REQUIRE(png.result() == http::status::ok);
        REQUIRE(idx.result() == http::status::ok);
        CHECK(idx[http::field::content_type] == "image/png");
        CHECK(idx["X-Pond-Format"] == "png-index");
        CHECK(png["X-Pond-Ramp"].empty());
        check_ramp_gives(pond::decode_png(png.body()), pond::decode_png(idx.body()),
                         pond::base64_decode(std::string(idx["X-Pond-Ramp"])));
        auto head = ask(s, make(http::verb::head, q + "&format=png-index"));
        CHECK(head["X-Pond-Ramp"] == idx["X-Pond-Ramp"]);
    }
    auto scene = ask(s, make(http::verb::get, "/api/v1/render?grid=32&view=scene&format=png-index"));
    CHECK(scene.result() == http::status::bad_request);
    CHECK(json_of(scene)["error"]["field"] == "format");
}

TEST_CASE("hello's encoding: rgb or ramp8, anything else refused naming the field", "[handlers]") {
    auto hello = [](const std::string& extra) {
        return pond::parse_client_message(R"({"type": "hello", "version": 1)" + extra + "}", 60);
    };
    CHECK_FALSE(hello("").encoding);
    CHECK(hello(R"(, "encoding": "ramp8")").encoding == pond::frame_encoding::ramp8);
    CHECK(hello(R"(, "encoding": "rgb")").encoding == pond::frame_encoding::rgb);
    for (std::string bad : {R"("jpeg")", "8", R"("RAMP8")"}) {
        try {
            hello(R"(, "encoding": )" + bad);
            FAIL("accepted encoding " << bad);
        } catch (const pond::proto_error& e) {
            CHECK(e.code() == "bad_request");
            CHECK(e.field() == "encoding");
            CHECK(std::string(e.what()).starts_with("encoding: must be \"rgb\" or \"ramp8\", got "));
        }
    }
    // Only the hello chooses it.
    CHECK_THROWS_AS(pond::parse_client_message(R"({"type": "view", "encoding": "rgb"})", 60), pond::proto_error);
}

TEST_CASE("a live frame in rgb is its ramp8 frame through the hello's ramps, at every size", "[handlers]") {
    auto b = pond::make_cpu_backend();
    pond::render_request rq;
    rq.s = pond::parse_scene(nlohmann::json{{"grid", 64}, {"time", 0.8}});
    const pond::frame f = b->render(rq);
    const nlohmann::json ramps = pond::ramps_json();
    auto split = [](const pond::shared_msg& m) {
        std::uint32_t n = 0;
        for (int i = 0; i < 4; ++i) n |= static_cast<std::uint32_t>(static_cast<unsigned char>((*m)[i])) << (8 * i);
        return std::pair{nlohmann::json::parse(m->substr(4, n)), m->substr(4 + n)};
    };
    for (pond::view v : {pond::view::caustics, pond::view::height})
        for (int size : {64, 100, 48}) {
            INFO(to_string(v) << " at " << size);
            auto [mr, rgb] = split(pond::encode_frame(*b, f, rq.s, v, size, {}, pond::frame_encoding::rgb, {}));
            auto [mi, idx] = split(pond::encode_frame(*b, f, rq.s, v, size, {}, pond::frame_encoding::ramp8, {}));
            CHECK(mr["encoding"] == "rgb");
            CHECK(mi["encoding"] == "ramp8");
            CHECK(mi["width"] == size);
            check_ramp_gives(pond::decode_png(rgb), pond::decode_png(idx),
                             pond::base64_decode(ramps[std::string(to_string(v))].get<std::string>()));
            if (size == 64) // the grid's size: rgb is REST's png, byte for byte
                CHECK(rgb == pond::encode_view(f, v, pond::format::png));
        }
    // The scene view stays rgb whatever was asked.
    auto [ms, png] = split(pond::encode_frame(*b, f, rq.s, pond::view::scene, 128, {}, pond::frame_encoding::ramp8, {}));
    CHECK(ms["encoding"] == "rgb");
    CHECK(pond::decode_png(png).channels == 3);
}
