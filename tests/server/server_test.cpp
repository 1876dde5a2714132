// server_test.cpp: the server tested through a Beast client against the real
// binary (pond-server, the entry point of `pond serve`) on an ephemeral port:
// live frames, REST byte-identical to `pond render`, bad inputs, static
// files, origins, tokens, pond REST API, metrics and a clean SIGTERM.
#include "io/image.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;

namespace {

// The real server as a child process; the port comes from its "listening on" line.
class server_process {
  public:
    explicit server_process(std::vector<std::string> args) {
        int fds[2];
        REQUIRE(pipe(fds) == 0);
        pid_ = fork();
        REQUIRE(pid_ >= 0);
        if (pid_ == 0) {
            dup2(fds[1], 2);
            close(fds[0]);
            std::vector<std::string> all = {POND_SERVER_BIN, "--listen", "127.0.0.1:0"};
            all.insert(all.end(), args.begin(), args.end());
            std::vector<char*> argv;
            for (auto& a : all) argv.push_back(a.data());
            argv.push_back(nullptr);
            execv(POND_SERVER_BIN, argv.data());
            _exit(127);
        }
        close(fds[1]);
        err_ = fdopen(fds[0], "r");
        std::regex re("listening on http://127\\.0\\.0\\.1:([0-9]+)");
        char line[4096];
        while (fgets(line, sizeof line, err_)) {
            log_ += line;
            std::cmatch m;
            if (std::regex_search(line, m, re)) {
                port_ = static_cast<unsigned short>(std::stoi(m[1]));
                break;
            }
        }
        INFO(log_);
        REQUIRE(port_ != 0);
        drain_ = std::thread([this] {
            char l[4096];
            while (fgets(l, sizeof l, err_)) {
            }
        });
        for (int i = 0; i < 200; ++i) { // ready once the backend is up
            try {
                if (get("/readyz").result() == http::status::ok) break;
            } catch (...) {
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }
    ~server_process() {
        if (pid_ > 0) stop();
        if (drain_.joinable()) drain_.join();
        if (err_) fclose(err_);
    }
    // SIGTERM; returns {exit status, seconds to exit}.
    std::pair<int, double> stop() {
        auto t0 = std::chrono::steady_clock::now();
        kill(pid_, SIGTERM);
        int status = 0;
        for (int i = 0; i < 1000; ++i) {
            if (waitpid(pid_, &status, WNOHANG) == pid_) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
            if (i == 999) {
                kill(pid_, SIGKILL);
                waitpid(pid_, &status, 0);
            }
        }
        pid_ = -1;
        double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), dt};
    }
    unsigned short port() const { return port_; }

    http::response<http::string_body> request(http::verb verb, const std::string& target,
                                              const std::string& body = "",
                                              std::vector<std::pair<std::string, std::string>> headers = {}) {
        net::io_context ioc;
        beast::tcp_stream s(ioc);
        s.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_));
        http::request<http::string_body> req{verb, target, 11};
        req.set(http::field::host, "127.0.0.1:" + std::to_string(port_));
        for (auto& [k, v] : headers) req.set(k, v);
        if (!body.empty()) {
            req.set(http::field::content_type, "application/json");
            req.body() = body;
        }
        req.prepare_payload();
        beast::error_code wec; // a server that refuses a body answers before it is all sent
        http::write(s, req, wec);
        beast::flat_buffer buf;
        http::response_parser<http::string_body> p;
        p.body_limit(256u << 20);
        http::read(s, buf, p);
        beast::error_code ec;
        s.socket().shutdown(tcp::socket::shutdown_both, ec);
        return p.release();
    }
    http::response<http::string_body> get(const std::string& target) { return request(http::verb::get, target); }

  private:
    pid_t pid_ = -1;
    unsigned short port_ = 0;
    FILE* err_ = nullptr;
    std::string log_;
    std::thread drain_;
};

struct ws_client {
    net::io_context ioc;
    websocket::stream<tcp::socket> ws{ioc};
    explicit ws_client(unsigned short port, const std::string& target = "/ws",
                       const std::string& origin = "") {
        net::connect(ws.next_layer(), std::vector{tcp::endpoint(net::ip::make_address("127.0.0.1"), port)});
        ws.read_message_max(64u << 20);
        if (!origin.empty())
            ws.set_option(websocket::stream_base::decorator(
                [origin](websocket::request_type& r) { r.set(http::field::origin, origin); }));
        ws.handshake("127.0.0.1:" + std::to_string(port), target);
    }
    void send(const json& j) {
        ws.text(true);
        ws.write(net::buffer(j.dump()));
    }
    // Next message: {true, meta, png} for a frame, {false, json, ""} for text.
    struct msg {
        bool frame;
        json j;
        std::string png;
    };
    msg read() {
        beast::flat_buffer b;
        ws.read(b);
        std::string s = beast::buffers_to_string(b.data());
        if (!ws.got_binary()) return {false, json::parse(s), ""};
        REQUIRE(s.size() >= 4);
        std::uint32_t n = static_cast<unsigned char>(s[0]) | static_cast<unsigned char>(s[1]) << 8 |
                          static_cast<unsigned char>(s[2]) << 16 | static_cast<std::uint32_t>(static_cast<unsigned char>(s[3])) << 24;
        REQUIRE(4 + n <= s.size());
        return {true, json::parse(s.substr(4, n)), s.substr(4 + n)};
    }
    json text(const std::string& type) {
        for (;;) {
            auto m = read();
            if (!m.frame && m.j["type"] == type) return m.j;
        }
    }
    template <class Pred> msg frame(Pred p) {
        for (;;) {
            auto m = read();
            if (m.frame && p(m.j)) return m;
        }
    }
};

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
    server_process srv({"--backend", "auto"});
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
                             "pond_errors_total"}) {
        INFO(name);
        CHECK(m.body().find(std::string(name)) != std::string::npos);
    }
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
    for (std::string t : {"/../secret.txt", "/%2e%2e/secret.txt", "/js/..%2f..%2fsecret.txt", "/%2E%2E%2Fsecret.txt",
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
