// server_test.cpp: the server tested through a Beast client against the real
// binary (pond-server, the entry point of `pond serve`) on an ephemeral port:
// live frames, REST byte-identical to `pond render`, bad inputs, static
// files, origins, tokens, pond REST API, metrics and a clean SIGTERM.
#include "io/image.h"

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "clients.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

using namespace test_clients; // the clients, and the beast, http, websocket, net, tcp and json names

namespace {

double mean_abs_diff(const pond::png_image& a, const pond::png_image& b, int x0, int y0, int x1, int y1) {
    double s = 0;
    int n = 0;
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (int c = 0; c < 3; ++c) {
                std::size_t k = (static_cast<std::size_t>(y) * a.width + x) * 3 + c;
                s += std::abs(static_cast<int>(a.samples[k]) - static_cast<int>(b.samples[k]));
                ++n;
            }
    return s / n;
}

std::string read_file(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

} // namespace

TEST_CASE("a Beast viewer's impulse comes back in frames that change near it", "[server][ws]") {
    server_process srv({"--backend", "cpu"});
    ws_client c(srv.port(), "/ws?pond=beast");
    c.send({{"type", "hello"}, {"version", 1}, {"size", 256}, {"fps", 30}});
    json hello = c.text("hello");
    CHECK(hello["pond"] == "beast");
    CHECK(hello["renderer"]["backend"] == "cpu");
    auto first = c.frame([](const json&) { return true; });
    pond::png_image before = pond::decode_png(first.png);
    REQUIRE(before.width == 256);
    REQUIRE(before.channels == 3);

    c.send({{"type", "impulse"}, {"x", 0.75}, {"y", 0.25}, {"tag", 9}});
    json imp = c.text("impulse");
    CHECK(imp["tag"] == 9);
    std::uint64_t id = imp["id"];
    double t0 = imp["t"];
    auto with = c.frame([&](const json& m) {
        for (auto& i : m["impulses"])
            if (i == id) return true;
        return false;
    });
    CHECK(with.j["plan"]["flat"] == false);
    CHECK(with.j["width"] == 256);
    auto later = c.frame([&](const json& m) { return m["time"].get<double>() - t0 > 0.25; });
    pond::png_image after = pond::decode_png(later.png);
    // Impulse at pixel (192, 64); the ring has radius ~0.15 m = 38 px.
    double near = mean_abs_diff(before, after, 192 - 50, 64 - 50, 192 + 50, 64 + 50);
    double far = mean_abs_diff(before, after, 0, 216, 40, 256);
    INFO("near " << near << " far " << far);
    CHECK(near > 1.0);
    CHECK(near > 5 * far);

    // A second viewer of the same pond gets the same frame numbers.
    ws_client d(srv.port(), "/ws?pond=beast");
    d.send({{"type", "hello"}, {"version", 1}, {"size", 256}});
    d.text("hello");
    auto fd = d.frame([](const json&) { return true; });
    std::uint64_t n = fd.j["frame"];
    auto fc = c.frame([&](const json& m) { return m["frame"] >= n; });
    if (fc.j["frame"] == n) CHECK(fc.png == fd.png);
    auto [rc, dt] = srv.stop();
    CHECK(rc == 0);
    CHECK(dt < 5);
}

TEST_CASE("the auto backend serves live frames", "[server][ws][auto]") {
    // The pond stays in the live lane, whose backend the hello names (a slow,
    // sanitized build's frames would move it to the background lane, which
    // renders with the CPU backend on llvmpipe).
    std::string cfg = "/tmp/pond-server-test-" + std::to_string(::getpid()) + ".json";
    std::ofstream(cfg) << R"({"limits": {"live_slice_ms": 1000000}})";
    server_process srv({"--backend", "auto", "--config", cfg});
    std::filesystem::remove(cfg);
    ws_client c(srv.port());
    c.send({{"type", "hello"}, {"version", 1}, {"size", 128}});
    json hello = c.text("hello");
    std::string b = hello["renderer"]["backend"];
    CHECK((b == "gl" || b == "cpu"));
    c.send({{"type", "impulse"}, {"x", 0.5}, {"y", 0.5}});
    std::uint64_t id = c.text("impulse")["id"];
    auto f = c.frame([&](const json& m) { return !m["impulses"].empty() && m["impulses"][0] == id; });
    CHECK(f.j["backend"] == b);
    CHECK(pond::decode_png(f.png).width == 128);
    auto ready = json::parse(srv.get("/readyz").body());
    CHECK(ready["backend"] == b);
}

#ifdef POND_CLI_BIN
TEST_CASE("a REST render is byte-identical to pond render of the same scene", "[server][rest]") {
    server_process srv({"--backend", "cpu"});
    auto dir = std::filesystem::temp_directory_path() / ("pond_rest_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    json scene = {{"grid", 96}, {"time", 1.1}, {"method", "exact"}, {"impulses", {{{"x", 0.4}, {"y", 0.6}, {"t", 0.3}}}}};
    std::ofstream(dir / "scene.json") << scene.dump();
    for (std::string fmt : {"png", "png16", "npy"}) {
        std::string out = (dir / ("out." + fmt)).string();
        std::string cmd = std::string(POND_CLI_BIN) + " render --backend cpu --scene " + (dir / "scene.json").string() +
                          " --out " + out + " --format " + fmt + " 2>/dev/null";
        REQUIRE(std::system(cmd.c_str()) == 0);
        json body = scene;
        body["format"] = fmt;
        auto res = srv.request(http::verb::post, "/api/v1/render", body.dump());
        REQUIRE(res.result() == http::status::ok);
        CHECK(res["X-Pond-Method"] == "exact");
        CHECK(res["X-Pond-Backend"] == "cpu");
        CHECK(res[http::field::content_type] == (fmt == "npy" ? "application/x-npy" : "image/png"));
        CHECK(res.body() == read_file(out));
    }
    // The GET form of the same scene's defaults, and Accept choosing .npy.
    auto g = srv.request(http::verb::get, "/api/v1/render?grid=64&method=paper&elevation=60", "",
                         {{"Accept", "application/x-npy"}});
    REQUIRE(g.result() == http::status::ok);
    CHECK(g[http::field::content_type] == "application/x-npy");
    CHECK(g["X-Pond-Method"] == "paper");
    CHECK(pond::decode_npy(g.body()).n == 64);
    std::filesystem::remove_all(dir);
}
#endif

TEST_CASE("bad REST requests each get their error and the server keeps serving", "[server][rest]") {
    server_process srv({"--backend", "cpu"});
    struct bad {
        http::verb verb;
        std::string target, body;
        int status;
        std::string field;
    };
    std::vector<bad> table = {
        {http::verb::post, "/api/v1/render", "{", 400, "body"},
        {http::verb::post, "/api/v1/render", "[1]", 400, "body"},
        {http::verb::post, "/api/v1/render", R"({"grid":3000})", 400, "grid"},
        {http::verb::post, "/api/v1/render", R"({"water":{"scattering":-1}})", 400, "water.scattering"},
        {http::verb::post, "/api/v1/render", R"({"format":"gif"})", 400, "format"},
        {http::verb::post, "/api/v1/render", R"({"light":{"pattern":"/etc/x.npy"}})", 400, "light.pattern"},
        {http::verb::post, "/api/v1/render", R"({"heightfield":[[1,2],[3]]})", 400, "heightfield[1]"},
        {http::verb::post, "/api/v1/render", R"({"heightfield":"@@@"})", 400, "heightfield"},
        {http::verb::post, "/api/v1/render", R"({"bogus":1})", 400, "bogus"},
        {http::verb::get, "/api/v1/render?elevation=100", "", 400, "light.elevation"},
        {http::verb::get, "/api/v1/render?method=magic", "", 400, "method"},
        {http::verb::get, "/api/v1/render?grid=%zz", "", 400, "query"},
        {http::verb::delete_, "/api/v1/render", "", 405, "method"},
        {http::verb::get, "/api/v1/nothing", "", 404, "path"},
        {http::verb::get, "/api/v1/ponds/nosuch", "", 404, "pond"},
        {http::verb::get, "/api/v1/ponds/bad%20name", "", 400, "pond"},
        {http::verb::post, "/api/v1/ponds/nosuch/impulses", R"({"x":0.5,"y":0.5})", 404, "pond"},
        {http::verb::get, "/ws", "", 400, ""},
        {http::verb::post, "/api/v1/render", std::string(1100000, ' '), 413, "body"},
    };
    for (auto& b : table) {
        auto res = srv.request(b.verb, b.target, b.body);
        INFO(b.target << " " << b.body.substr(0, 60) << " -> " << res.result_int() << " " << res.body());
        CHECK(static_cast<int>(res.result_int()) == b.status);
        auto j = json::parse(res.body(), nullptr, false);
        REQUIRE(j.is_object());
        CHECK(j["error"]["field"] == b.field);
        CHECK(!j["error"]["message"].get<std::string>().empty());
    }
    // A heightfield given as a nested array renders at its own size.
    json hf = json::array();
    for (int r = 0; r < 8; ++r) hf.push_back(std::vector<double>(8, 0.0));
    auto ok = srv.request(http::verb::post, "/api/v1/render", json{{"heightfield", hf}}.dump());
    CHECK(ok.result() == http::status::ok);
    CHECK(ok["X-Pond-Grid"] == "8");
    CHECK(srv.get("/livez").result() == http::status::ok);
}

TEST_CASE("ponds over REST: list, inspect, add an impulse that viewers see", "[server][rest]") {
    server_process srv({"--backend", "cpu"});
    ws_client c(srv.port(), "/ws?pond=lake");
    c.send({{"type", "hello"}, {"version", 1}, {"size", 64}});
    c.text("hello");
    auto list = json::parse(srv.get("/api/v1/ponds").body());
    REQUIRE(list["ponds"].size() == 1);
    CHECK(list["ponds"][0]["name"] == "lake");
    auto res = srv.request(http::verb::post, "/api/v1/ponds/lake/impulses", R"({"x":0.2,"y":0.3,"strength":-2})");
    REQUIRE(res.result() == http::status::created);
    auto imp = json::parse(res.body());
    auto seen = c.text("impulse");
    CHECK(seen["id"] == imp["id"]);
    CHECK(seen["strength"] == -2.0);
    c.frame([](const json&) { return true; }); // a frame was rendered and timed
    auto one = json::parse(srv.get("/api/v1/ponds/lake").body());
    CHECK(one["viewers"] == 1);
    CHECK(one["scene"]["grid"] == 256);
    auto bad = srv.request(http::verb::post, "/api/v1/ponds/lake/impulses", R"({"x":2,"y":0.3})");
    CHECK(bad.result() == http::status::bad_request);
    CHECK(json::parse(bad.body())["error"]["message"] == "x: must be in [0, 1], got 2");
    auto m = srv.get("/metrics");
    CHECK(m[http::field::content_type].starts_with("text/plain; version=0.0.4"));
    for (const char* name : {"pond_frames_rendered_total", "pond_frame_seconds_bucket", "pond_pass_seconds_bucket",
                             "pond_encode_seconds_bucket", "pond_viewers 1", "pond_frames_dropped_total",
                             "pond_errors_total", "pond_viewer_stalls_total 0"}) {
        INFO(name);
        CHECK(m.body().find(std::string(name)) != std::string::npos);
    }
}

TEST_CASE("a viewer that has its hello gets every impulse after it, even one sent at once", "[server][ws][race]") {
    // The fault switch holds the session 1.5 s right after it writes the
    // hello. A REST impulse sent the moment the hello arrives lands in that
    // time: before the fix the viewer joined the pond only then, after the
    // impulse had been broadcast, and never heard of it (issue 12).
    server_process srv({"--backend", "cpu"}, {{"POND_FAULT_HELLO_DELAY_MS", "1500"}});
    ws_client c(srv.port(), "/ws?pond=race");
    c.send({{"type", "hello"}, {"version", 1}, {"size", 64}});
    json hello = c.text("hello");
    CHECK(hello["scene"]["impulses"].empty());
    auto res = srv.request(http::verb::post, "/api/v1/ponds/race/impulses", R"({"x":0.4,"y":0.6})");
    REQUIRE(res.result() == http::status::created);
    std::uint64_t id = json::parse(res.body())["id"];
    CHECK(c.text("impulse", 10)["id"] == id);
    c.frame([&](const json& m) { return std::find(m["impulses"].begin(), m["impulses"].end(), id) != m["impulses"].end(); },
            10, "a frame with the impulse");
}

TEST_CASE("the watchdog finds a frame that nothing sends, counts it and sends it", "[server][ws][watchdog]") {
    // The fault switch makes a frame put in a viewer's slot start no write:
    // without the watchdog this viewer would get its first frame never.
    server_process srv({"--backend", "cpu"}, {{"POND_FAULT_LOSE_WRITE_KICK", "1"}});
    ws_client c(srv.port(), "/ws?pond=watched");
    c.send({{"type", "hello"}, {"version", 1}, {"size", 64}});
    c.text("hello");
    c.frame([](const json&) { return true; }, 5, "the frame the watchdog sends");
    std::string m = srv.get("/metrics").body();
    std::smatch got;
    REQUIRE(std::regex_search(m, got, std::regex("pond_viewer_stalls_total ([0-9]+)")));
    CHECK(std::stoi(got[1]) >= 1);
}

TEST_CASE("static files: index, MIME types, no path traversal", "[server][static]") {
    auto root = std::filesystem::temp_directory_path() / ("pond_web_" + std::to_string(getpid()));
    std::filesystem::create_directories(root / "web" / "js");
    std::ofstream(root / "web" / "index.html") << "<html>pond</html>";
    std::ofstream(root / "web" / "js" / "app.js") << "console.log(1)";
    std::ofstream(root / "web" / "style.css") << "body{}";
    std::ofstream(root / "web" / ".secret") << "TOPSECRET-IN";
    std::ofstream(root / "secret.txt") << "TOPSECRET-OUT";
    server_process srv({"--backend", "cpu", "--web", (root / "web").string()});
    auto idx = srv.get("/");
    CHECK(idx.result() == http::status::ok);
    CHECK(idx.body() == "<html>pond</html>");
    CHECK(idx[http::field::content_type] == "text/html; charset=utf-8");
    CHECK(srv.get("/js/app.js")[http::field::content_type] == "text/javascript; charset=utf-8");
    CHECK(srv.get("/style.css")[http::field::content_type] == "text/css; charset=utf-8");
    CHECK(srv.get("/js/").result() == http::status::not_found);
    std::string abs_secret = "/" + (root / "secret.txt").string(); // "//tmp/...": absolute after the first '/'
    for (std::string t : std::vector<std::string>{abs_secret, "/../secret.txt", "/%2e%2e/secret.txt", "/js/..%2f..%2fsecret.txt", "/%2E%2E%2Fsecret.txt",
                          "/.secret", "/js/%2e%2e%5c..%5csecret.txt", "/%00index.html", "/nothing.html"}) {
        auto r = srv.get(t);
        INFO(t << " -> " << r.result_int() << " " << r.body());
        CHECK(static_cast<int>(r.result_int()) >= 400);
        CHECK(r.body().find("TOPSECRET") == std::string::npos);
    }
    std::filesystem::remove_all(root);
}

TEST_CASE("origins and the shared token", "[server][auth]") {
    server_process srv({"--backend", "cpu", "--token", "s3cret"});
    CHECK(srv.get("/api/v1/ponds").result() == http::status::unauthorized);
    CHECK(srv.get("/metrics").result() == http::status::unauthorized);
    CHECK(srv.request(http::verb::get, "/api/v1/ponds", "", {{"Authorization", "Bearer s3cret"}}).result() ==
          http::status::ok);
    CHECK(srv.request(http::verb::get, "/api/v1/ponds", "", {{"Authorization", "Bearer wrong"}}).result() ==
          http::status::unauthorized);
    CHECK(srv.get("/livez").result() == http::status::ok); // health stays open

    std::string port = std::to_string(srv.port());
    // Foreign Origin: refused before the upgrade.
    CHECK_THROWS(ws_client(srv.port(), "/ws?token=s3cret", "http://evil.example"));
    // Same host Origin and the token in the query: joins.
    {
        ws_client c(srv.port(), "/ws?token=s3cret", "http://127.0.0.1:" + port);
        c.send({{"type", "hello"}, {"version", 1}});
        CHECK(c.text("hello")["version"] == 1);
    }
    // Token in hello: joins; missing: unauthorized and closed.
    {
        ws_client c(srv.port());
        c.send({{"type", "hello"}, {"version", 1}, {"token", "s3cret"}});
        CHECK(c.text("hello")["version"] == 1);
    }
    {
        ws_client c(srv.port());
        c.send({{"type", "hello"}, {"version", 1}});
        auto e = c.read();
        CHECK(e.j["code"] == "unauthorized");
        CHECK_THROWS(c.read());
        CHECK(c.ws.reason().code == websocket::close_code::policy_error);
    }
}

TEST_CASE("SIGTERM closes viewers with going_away and exits 0 within 5 s", "[server][shutdown]") {
    server_process srv({"--backend", "cpu"});
    ws_client c(srv.port());
    c.send({{"type", "hello"}, {"version", 1}, {"size", 64}});
    c.text("hello");
    c.frame([](const json&) { return true; });
    auto [rc, dt] = srv.stop();
    CHECK(rc == 0);
    CHECK(dt < 5);
    for (;;) {
        try {
            c.read();
        } catch (const std::exception&) {
            break;
        }
    }
    CHECK(c.ws.reason().code == websocket::close_code::going_away);
}

// ---------------------------------------------------------------------------
// Hostile input (docs/reliability.md, "Hostile input"): each case against the
// real server, which must answer it and keep serving.

namespace {

std::vector<std::filesystem::path> files_in(const std::filesystem::path& dir) {
    std::vector<std::filesystem::path> out;
    for (auto& e : std::filesystem::directory_iterator(dir))
        if (e.is_regular_file() && e.path().filename().string()[0] != '.') out.push_back(e.path());
    std::sort(out.begin(), out.end());
    return out;
}

// The status and JSON error of the first response in raw bytes.
std::pair<int, json> first_response(const std::string& raw) {
    auto sp = raw.find(' ');
    if (raw.rfind("HTTP/1.", 0) != 0 || sp == std::string::npos) return {0, json()};
    int status = std::stoi(raw.substr(sp + 1, 3));
    auto body = raw.find("\r\n\r\n");
    auto cl = raw.find("Content-Length: ");
    json j;
    if (body != std::string::npos && cl != std::string::npos && cl < body) {
        std::size_t n = std::stoul(raw.substr(cl + 16));
        j = json::parse(raw.substr(body + 4, n), nullptr, false);
    }
    return {status, j};
}

} // namespace

#ifdef POND_FUZZ_REGRESSIONS
TEST_CASE("the fuzzers' regression inputs, sent to the real server, are answered and it keeps serving",
          "[server][hostile][fuzz]") {
    server_process srv({"--backend", "cpu"});
    // deep-nesting-impulse-x posts to pond "default": make it live.
    ws_client viewer(srv.port());
    viewer.send({{"type", "hello"}, {"version", 1}, {"size", 64}});
    viewer.text("hello");
    for (auto& f : files_in(std::filesystem::path(POND_FUZZ_REGRESSIONS) / "http_request")) {
        std::string raw = raw_exchange(srv.port(), read_file(f.string()));
        auto [status, err] = first_response(raw);
        INFO(f.filename().string() << " -> " << raw.substr(0, 300));
        CHECK(status >= 400);
        CHECK(status < 500);
        REQUIRE(err.is_object());
        CHECK(!err["error"]["message"].get<std::string>().empty());
        if (f.filename().string().starts_with("deep-nesting"))
            CHECK(err["error"]["message"] == "body: JSON nested deeper than 64 levels");
        CHECK(srv.get("/livez").result() == http::status::ok);
    }
    for (auto& f : files_in(std::filesystem::path(POND_FUZZ_REGRESSIONS) / "ws_message")) {
        INFO(f.filename().string());
        viewer.send_raw(read_file(f.string()));
        json e = viewer.text("error");
        CHECK(e["code"] == "bad_request");
        CHECK(e["field"] == "view");
        CHECK(!e["message"].get<std::string>().empty());
    }
    viewer.send({{"type", "impulse"}, {"x", 0.5}, {"y", 0.5}});
    CHECK(viewer.text("impulse")["type"] == "impulse");
    auto [rc, dt] = srv.stop();
    CHECK(rc == 0);
}
#endif

TEST_CASE("hostile REST input: each gets a 4xx naming the field and the server keeps serving",
          "[server][hostile][rest]") {
    server_process srv({"--backend", "cpu"});
    std::string deep = std::string(100000, '[') + std::string(100000, ']');
    std::string million = "{\"impulses\":[";
    for (int i = 0; i < 1000000; ++i) million += i ? ",{\"x\":0,\"y\":0}" : "{\"x\":0,\"y\":0}";
    million += "]}";
    std::string many = "{\"impulses\":[";
    for (int i = 0; i < 20000; ++i) many += i ? ",{\"x\":0,\"y\":0}" : "{\"x\":0,\"y\":0}";
    many += "]}";
    struct hostile {
        std::string what;
        http::verb verb;
        std::string target, body;
        int status;
        std::string field, message_has;
    };
    std::vector<hostile> table = {
        {"number as a string", http::verb::post, "/api/v1/render", R"({"grid":"256"})", 400, "grid", "integer"},
        {"number as a string (query)", http::verb::get, "/api/v1/render?grid=abc", "", 400, "grid", ""},
        {"NaN", http::verb::post, "/api/v1/render", R"({"time":NaN})", 400, "body", "not valid JSON"},
        {"Infinity", http::verb::post, "/api/v1/render", R"({"time":Infinity})", 400, "body", "not valid JSON"},
        {"1e308", http::verb::post, "/api/v1/render", R"({"time":1e308})", 400, "time", "1e+308"},
        {"1e999 (out of double range)", http::verb::post, "/api/v1/render", R"({"time":1e999})", 400, "body",
         "not valid JSON"},
        {"nan (query)", http::verb::get, "/api/v1/render?time=nan", "", 400, "time", ""},
        {"inf (query)", http::verb::get, "/api/v1/render?elevation=inf", "", 400, "light.elevation", ""},
        {"negative grid", http::verb::post, "/api/v1/render", R"({"grid":-5})", 400, "grid", ""},
        {"zero grid", http::verb::get, "/api/v1/render?grid=0", "", 400, "grid", ""},
        {"huge grid", http::verb::post, "/api/v1/render", R"({"grid":1000000000})", 400, "grid", ""},
        {"huge grid (over the REST limit)", http::verb::get, "/api/v1/render?grid=4096", "", 400, "grid", "2048"},
        {"impulse x 1e308", http::verb::post, "/api/v1/ponds/default/impulses", R"({"x":1e308,"y":0.5})", 400, "x", ""},
        {"impulse x as a string", http::verb::post, "/api/v1/ponds/default/impulses", R"({"x":"0.5","y":0.5})", 400,
         "x", "must be a number"},
        {"20000 impulses", http::verb::post, "/api/v1/render", many, 400, "impulses", "at most 16384"},
        {"a million impulses (13 MB)", http::verb::post, "/api/v1/render", million, 413, "body", ""},
        {"deep nesting", http::verb::post, "/api/v1/render", deep, 400, "body", "nested deeper than 64"},
        {"deep nesting of a heightfield", http::verb::post, "/api/v1/render",
         "{\"heightfield\":" + std::string(70, '[') + std::string(70, ']') + "}", 400, "body", "nested deeper"},
        {"array where a number goes", http::verb::post, "/api/v1/render", R"({"heightfield":[[[[1]]]]})", 400,
         "heightfield[0][0]", "an array of 1"},
        {"invalid UTF-8 in the query", http::verb::get, "/api/v1/render?format=%FF", "", 400, "query", "UTF-8"},
        {"invalid UTF-8 in a JSON string", http::verb::post, "/api/v1/render", "{\"format\":\"\xff\"}", 400, "body",
         "not valid JSON"},
        {"a character cut by the 40-byte quote", http::verb::post, "/api/v1/render",
         "{\"format\":\"" + std::string(36, 'a') + "\xc3\xa9\xc3\xa9\xc3\xa9\xc3\xa9\"}", 400, "format",
         "'" + std::string(36, 'a') + "...'"},
        {"invalid UTF-8 pond name", http::verb::get, "/api/v1/ponds/%FF%FE", "", 400, "pond", ""},
    };
    // An impulse needs a live pond; viewers keep "default" alive.
    ws_client viewer(srv.port());
    viewer.send({{"type", "hello"}, {"version", 1}, {"size", 64}});
    viewer.text("hello");
    for (auto& h : table) {
        auto res = srv.request(h.verb, h.target, h.body);
        INFO(h.what << ": " << h.target << " -> " << res.result_int() << " " << res.body().substr(0, 300));
        CHECK(static_cast<int>(res.result_int()) == h.status);
        auto j = json::parse(res.body(), nullptr, false);
        REQUIRE(j.is_object());
        CHECK(j["error"]["field"] == h.field);
        std::string msg = j["error"]["message"];
        CHECK(msg.find(h.message_has) != std::string::npos);
        CHECK(res.body().find("root:") == std::string::npos);
    }
    CHECK(srv.get("/livez").result() == http::status::ok);
    auto ok = srv.get("/api/v1/render?grid=32");
    CHECK(ok.result() == http::status::ok);
    auto [rc, dt] = srv.stop();
    CHECK(rc == 0);
}

TEST_CASE("hostile WebSocket input: errors or a close with a reason, the server keeps serving",
          "[server][hostile][ws]") {
    server_process srv({"--backend", "cpu"});
    auto join = [&] {
        auto c = std::make_unique<ws_client>(srv.port(), "/ws?pond=hostile");
        c->send({{"type", "hello"}, {"version", 1}, {"size", 64}});
        c->text("hello");
        return c;
    };
    auto c = join();
    struct hostile {
        std::string what, text, code, field, message_has;
    };
    std::string imp257 = R"({"type":"scene","scene":{"impulses":[)";
    for (int i = 0; i < 257; ++i) imp257 += i ? ",{\"x\":0,\"y\":0}" : "{\"x\":0,\"y\":0}";
    imp257 += "]}}";
    REQUIRE(imp257.size() <= 4096);
    std::vector<hostile> table = {
        {"number as a string", R"({"type":"impulse","x":"0.5","y":0.5})", "bad_request", "x", "must be a number"},
        {"NaN", R"({"type":"impulse","x":NaN,"y":0.5})", "bad_json", "", "not valid JSON"},
        {"Infinity", R"({"type":"impulse","x":Infinity,"y":0.5})", "bad_json", "", "not valid JSON"},
        {"1e308", R"({"type":"impulse","x":1e308,"y":0.5})", "bad_request", "x", "1e+308"},
        {"-1e308 strength", R"({"type":"impulse","x":0.5,"y":0.5,"strength":-1e308})", "bad_request", "strength", ""},
        {"negative grid", R"({"type":"scene","scene":{"grid":-1}})", "bad_request", "scene.grid", ""},
        {"huge grid", R"({"type":"scene","scene":{"grid":100000}})", "bad_request", "scene.grid", ""},
        {"grid as a string", R"({"type":"scene","scene":{"grid":"64"}})", "bad_request", "scene.grid", "integer"},
        {"257 impulses in one message", imp257, "bad_request", "scene.impulses", "at most 256"},
        {"deep nesting", std::string(4000, '['), "bad_json", "", "nested deeper than 64"},
        {"an array where a string goes", R"({"type":"view","view":[[[[]]]]})", "bad_request", "view", "an array"},
        {"a cut UTF-8 character", "{\"type\":\"view\",\"view\":\"" + std::string(34, 'a') + "\xc3\xa9\xc3\xa9\xc3\xa9\"}",
         "bad_request", "view", "\"" + std::string(34, 'a') + "...\""},
        {"5000 bytes (over 4 KiB)", std::string(5000, ' '), "message_too_large", "", "4096"},
    };
    for (auto& h : table) {
        c->send_raw(h.text);
        json e = c->text("error");
        INFO(h.what << " -> " << e.dump());
        CHECK(e["code"] == h.code);
        CHECK(e["field"] == h.field);
        CHECK(e["message"].get<std::string>().find(h.message_has) != std::string::npos);
    }
    // Binary where text is expected: an error, the connection stays.
    c->send_raw(std::string("\x00\x01\x02", 3), true);
    CHECK(c->text("error")["message"] == "message: binary messages are not accepted, send JSON text");
    c->send({{"type", "impulse"}, {"x", 0.5}, {"y", 0.5}});
    CHECK(c->text("impulse")["type"] == "impulse");

    // Invalid UTF-8 in a text frame: Beast closes with 1007 (invalid payload).
    {
        auto d = join();
        d->send_raw("{\"type\":\"view\",\"view\":\"\xff\xfe\"}");
        CHECK_THROWS(d->text("never"));
        CHECK(d->ws.reason().code == websocket::close_code::bad_payload);
    }
    // Over the hard limit (64 KiB): closed with 1009 (too big).
    {
        auto d = join();
        beast::error_code ec;
        d->send_raw(std::string(70000, ' '), false, &ec);
        CHECK_THROWS(d->text("never"));
        CHECK(d->ws.reason().code == websocket::close_code::too_big);
    }
    // A wrong token in the query: 401 before the upgrade; a missing one is asked for in hello
    // (the "origins and the shared token" case).
    // The first viewer was never disturbed.
    c->send({{"type", "impulse"}, {"x", 0.25}, {"y", 0.5}});
    CHECK(c->text("impulse")["x"] == 0.25);
    auto [rc, dt] = srv.stop();
    CHECK(rc == 0);
}

TEST_CASE("a wrong token, a wrong Origin, too many viewers, too many REST requests", "[server][hostile][auth]") {
    auto dir = std::filesystem::temp_directory_path() / ("pond_limits_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / "cfg.json") << R"({"limits":{"max_viewers":3,"impulse_rate":5}})";
    server_process srv({"--backend", "cpu", "--token", "s3cret", "--config", (dir / "cfg.json").string()});
    std::string port = std::to_string(srv.port());
    auto status_of_upgrade = [&](const std::string& target, const std::string& origin) {
        std::string req = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1:" + port +
                          "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\nSec-WebSocket-Version: 13\r\n"
                          "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\n" +
                          (origin.empty() ? "" : "Origin: " + origin + "\r\n") + "\r\n";
        return first_response(raw_exchange(srv.port(), req, std::chrono::milliseconds(500)));
    };
    auto [s1, e1] = status_of_upgrade("/ws?token=wrong", "");
    CHECK(s1 == 401);
    CHECK(e1["error"]["field"] == "token");
    auto [s2, e2] = status_of_upgrade("/ws?token=s3cret", "http://evil.example");
    CHECK(s2 == 403);
    CHECK(e2["error"]["code"] == "forbidden_origin");
    auto [s3, e3] = status_of_upgrade("/ws?token=s3cret", "http://127.0.0.1:" + port + ".evil.example");
    CHECK(s3 == 403);
    CHECK(srv.request(http::verb::get, "/api/v1/ponds", "", {{"Authorization", "Bearer s3cre"}}).result() ==
          http::status::unauthorized);
    CHECK(srv.request(http::verb::get, "/api/v1/ponds", "", {{"Authorization", "Basic s3cret"}}).result() ==
          http::status::unauthorized);
    CHECK(srv.get("/api/v1/render?grid=16&token=wrong").result() == http::status::unauthorized);

    // Three viewers fit; the fourth gets 503 too_many_viewers; when one leaves, one more fits.
    std::vector<std::unique_ptr<ws_client>> v;
    for (int i = 0; i < 3; ++i) {
        v.push_back(std::make_unique<ws_client>(srv.port(), "/ws?pond=full&token=s3cret"));
        v.back()->send({{"type", "hello"}, {"version", 1}, {"size", 64}});
        v.back()->text("hello");
    }
    auto [s4, e4] = status_of_upgrade("/ws?pond=full&token=s3cret", "");
    CHECK(s4 == 503);
    CHECK(e4["error"]["code"] == "too_many_viewers");
    v.back()->close();
    v.pop_back();
    bool joined = false;
    for (int i = 0; i < 50 && !joined; ++i) { // the server counts the leave when the session ends
        try {
            ws_client w(srv.port(), "/ws?pond=full&token=s3cret");
            joined = true;
        } catch (const std::exception&) {
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
    }
    CHECK(joined);

    // REST impulses above the rate (5/s per client address here, low enough that a slow
    // sanitizer build still outruns it): 429 with Retry-After.
    int created = 0, limited = 0;
    std::string retry;
    auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < 60; ++i) {
        auto r = srv.request(http::verb::post, "/api/v1/ponds/full/impulses", R"({"x":0.5,"y":0.5})",
                             {{"Authorization", "Bearer s3cret"}});
        if (r.result() == http::status::created) ++created;
        if (r.result() == http::status::too_many_requests) {
            ++limited;
            retry = std::string(r[http::field::retry_after]);
            CHECK(json::parse(r.body())["error"]["code"] == "rate_limited");
        }
    }
    double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    INFO("created " << created << " limited " << limited << " in " << took << " s");
    CHECK(created >= 5);                  // the bucket starts full: one second's worth
    CHECK(created <= 5 + 5 * took + 1);   // then 5 a second
    CHECK(limited >= 1);
    CHECK(created + limited == 60);
    CHECK(retry == "1");
    CHECK(srv.get("/livez").result() == http::status::ok);
    auto [rc, dt] = srv.stop();
    CHECK(rc == 0);
    std::filesystem::remove_all(dir);
}
