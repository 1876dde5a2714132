// clients.h: the C++ server tests' clients of the real server: the server as
// a child process, an HTTP request, a WebSocket viewer and raw bytes. Every
// read and write has a deadline and fails the test with what it was waiting
// for and for how long, so a stuck server fails in seconds, not at the CTest
// timeout (issue 12). Include after <catch2/catch.hpp>.
#pragma once

#include "frame_message.h"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <map>
#include <optional>
#include <poll.h>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <utility>
#include <vector>

namespace test_clients {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using json = nlohmann::json;
using steady = std::chrono::steady_clock;

// Generous for a sanitizer build, far below CTest's 180 s.
constexpr double wait_s = 30;
constexpr double http_wait_s = 60;

inline steady::time_point after(double s) {
    return steady::now() + std::chrono::duration_cast<steady::duration>(std::chrono::duration<double>(s));
}
inline double since(steady::time_point t0) { return std::chrono::duration<double>(steady::now() - t0).count(); }

// Runs `ioc` until `done` or `until`. Past `until` it cancels the socket's
// operations, lets their handlers run, and returns false.
inline bool run_until(net::io_context& ioc, tcp::socket& sock, const bool& done, steady::time_point until) {
    ioc.restart();
    while (!done && ioc.run_one_until(until)) {
    }
    if (done) return true;
    beast::error_code ec;
    sock.cancel(ec);
    ioc.restart();
    ioc.run();
    return false;
}

// What a probe throws where a test would fail: a deadline passed.
struct timed_out : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Runs one asynchronous operation to completion within `s` seconds, or fails
// the test naming `what` (a probe, `probe` true, gets timed_out thrown
// instead: its caller retries). Returns the operation's error code.
template <class Start>
beast::error_code within(net::io_context& ioc, tcp::socket& sock, double s, const std::string& what, Start start,
                         bool probe = false) {
    beast::error_code ec;
    bool done = false;
    start([&](beast::error_code e, auto&&...) {
        ec = e;
        done = true;
    });
    auto t0 = steady::now();
    if (!run_until(ioc, sock, done, after(s))) {
        std::ostringstream m;
        m << "waited " << since(t0) << " s for " << what << ": nothing came";
        if (probe) throw timed_out(m.str());
        FAIL(m.str());
    }
    return ec;
}

inline tcp::endpoint loopback(unsigned short port) { return {net::ip::make_address("127.0.0.1"), port}; }

inline void connect(net::io_context& ioc, tcp::socket& sock, unsigned short port, double s = wait_s,
                    bool probe = false) {
    auto ec = within(
        ioc, sock, s, "a TCP connection to 127.0.0.1:" + std::to_string(port),
        [&](auto h) { sock.async_connect(loopback(port), h); }, probe);
    if (ec) throw beast::system_error(ec);
}

// One HTTP request on a fresh connection; the whole exchange within `s`
// seconds, or the test fails (a probe throws timed_out instead).
inline http::response<http::string_body> request(unsigned short port, http::verb verb, const std::string& target,
                                                 const std::string& body = "",
                                                 const std::vector<std::pair<std::string, std::string>>& headers = {},
                                                 double s = http_wait_s, bool probe = false) {
    net::io_context ioc;
    tcp::socket sock(ioc);
    auto until = after(s);
    connect(ioc, sock, port, s, probe);
    http::request<http::string_body> req{verb, target, 11};
    req.set(http::field::host, "127.0.0.1:" + std::to_string(port));
    for (auto& [k, v] : headers) req.set(k, v);
    if (!body.empty()) {
        req.set(http::field::content_type, "application/json");
        req.body() = body;
    }
    req.prepare_payload();
    std::string what = std::string(http::to_string(verb)) + " " + target.substr(0, 80);
    auto left = [&] { return std::max(0.0, std::chrono::duration<double>(until - steady::now()).count()); };
    // A server that refuses a body answers before it is all sent: a write error is not the answer.
    within(
        ioc, sock, left(), "the server to take the request " + what, [&](auto h) { http::async_write(sock, req, h); },
        probe);
    beast::flat_buffer buf;
    http::response_parser<http::string_body> p;
    p.body_limit(256u << 20);
    auto ec = within(
        ioc, sock, left(), "the response to " + what, [&](auto h) { http::async_read(sock, buf, p, h); }, probe);
    if (ec) throw beast::system_error(ec);
    sock.shutdown(tcp::socket::shutdown_both, ec);
    return p.release();
}

// Raw bytes to the server on a fresh connection; everything it sends back
// until it closes or `quiet` passes without a byte.
inline std::string raw_exchange(unsigned short port, const std::string& bytes,
                                std::chrono::milliseconds quiet = std::chrono::milliseconds(3000)) {
    net::io_context ioc;
    tcp::socket sock(ioc);
    connect(ioc, sock, port);
    within(ioc, sock, wait_s, "the server to take " + std::to_string(bytes.size()) + " raw bytes",
           [&](auto h) { net::async_write(sock, net::buffer(bytes), h); });
    beast::error_code ec;
    sock.shutdown(tcp::socket::shutdown_send, ec); // the server closes after its answer
    std::string got;
    char buf[65536];
    for (;;) {
        std::size_t n = 0;
        bool done = false;
        sock.async_read_some(net::buffer(buf), [&](beast::error_code e, std::size_t k) {
            ec = e;
            n = k;
            done = true;
        });
        if (!run_until(ioc, sock, done, steady::now() + quiet)) break; // quiet for `quiet`: that is all
        got.append(buf, n);
        if (ec) break;
    }
    return got;
}

// The real server as a child process; the port comes from its "listening on" line.
class server_process {
  public:
    explicit server_process(std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
        int fds[2];
        REQUIRE(pipe(fds) == 0);
        pid_ = fork();
        REQUIRE(pid_ >= 0);
        if (pid_ == 0) {
            dup2(fds[1], 2);
            close(fds[0]);
            for (auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
            std::vector<std::string> all = {POND_SERVER_BIN, "--listen", "127.0.0.1:0"};
            all.insert(all.end(), args.begin(), args.end());
            std::vector<char*> argv;
            for (auto& a : all) argv.push_back(a.data());
            argv.push_back(nullptr);
            execv(POND_SERVER_BIN, argv.data());
            _exit(127);
        }
        close(fds[1]);
        fd_ = fds[0];
        std::regex re("listening on http://127\\.0\\.0\\.1:([0-9]+)");
        auto t0 = steady::now();
        auto until = after(wait_s);
        std::string line;
        while (port_ == 0 && read_line(line, until)) {
            log_ += line;
            std::smatch m;
            if (std::regex_search(line, m, re)) port_ = static_cast<unsigned short>(std::stoi(m[1]));
        }
        INFO(log_);
        if (port_ == 0) {
            int status = 0;
            if (waitpid(pid_, &status, WNOHANG) == pid_) {
                pid_ = -1;
                FAIL("the server exited (status " << status << ") after " << since(t0)
                                                  << " s, before its 'listening on' line");
            }
            kill(pid_, SIGKILL); // the destructor does not run after a failed constructor
            waitpid(pid_, &status, 0);
            pid_ = -1;
            FAIL("waited " << since(t0) << " s for the server's 'listening on' line");
        }
        drain_ = std::thread([this] {
            std::string l;
            while (read_line(l, steady::time_point::max())) {
            }
        });
        std::string last = "no answer";
        for (auto until = after(wait_s);;) { // ready once the backend is up
            try {
                auto r = test_clients::request(port_, http::verb::get, "/readyz", "", {}, 2, true);
                if (r.result() == http::status::ok) break;
                last = r.body();
            } catch (const std::exception& e) {
                last = e.what();
            }
            if (steady::now() > until) FAIL("waited " << wait_s << " s for /readyz to say ready; its last answer: " << last);
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
    }
    ~server_process() {
        if (pid_ > 0) stop();
        if (drain_.joinable()) drain_.join();
        if (fd_ >= 0) close(fd_);
    }
    server_process(const server_process&) = delete;
    server_process& operator=(const server_process&) = delete;

    // SIGTERM; returns {exit status, seconds to exit}. SIGKILL after 10 s.
    std::pair<int, double> stop() {
        auto t0 = steady::now();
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
        return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), since(t0)};
    }
    unsigned short port() const { return port_; }

    http::response<http::string_body> request(http::verb verb, const std::string& target,
                                              const std::string& body = "",
                                              std::vector<std::pair<std::string, std::string>> headers = {}) {
        return test_clients::request(port_, verb, target, body, headers);
    }
    http::response<http::string_body> get(const std::string& target) { return request(http::verb::get, target); }

  private:
    // One line of the server's stderr (with its '\n'), or false at EOF or `until`.
    bool read_line(std::string& line, steady::time_point until) {
        line.clear();
        for (;;) {
            auto nl = pending_.find('\n');
            if (nl != std::string::npos) {
                line = pending_.substr(0, nl + 1);
                pending_.erase(0, nl + 1);
                return true;
            }
            int ms = -1;
            if (until != steady::time_point::max()) {
                auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - steady::now()).count();
                if (left <= 0) return false;
                ms = static_cast<int>(left);
            }
            pollfd p{fd_, POLLIN, 0};
            if (poll(&p, 1, ms) <= 0) return false;
            char buf[4096];
            ssize_t n = ::read(fd_, buf, sizeof buf);
            if (n <= 0) return false;
            pending_.append(buf, static_cast<std::size_t>(n));
        }
    }

    pid_t pid_ = -1;
    unsigned short port_ = 0;
    int fd_ = -1;
    std::string pending_, log_;
    std::thread drain_;
};

// A viewer. read(), text() and frame() wait at most `s` seconds in all and
// then fail, naming what they waited for and what came instead.
struct ws_client {
    net::io_context ioc;
    websocket::stream<tcp::socket> ws{ioc};

    explicit ws_client(unsigned short port, const std::string& target = "/ws", const std::string& origin = "") {
        connect(ioc, ws.next_layer(), port);
        ws.read_message_max(64u << 20);
        if (!origin.empty())
            ws.set_option(websocket::stream_base::decorator(
                [origin](websocket::request_type& r) { r.set(http::field::origin, origin); }));
        auto ec = within(ioc, ws.next_layer(), wait_s, "the WebSocket handshake on " + target,
                         [&](auto h) { ws.async_handshake("127.0.0.1:" + std::to_string(port), target, h); });
        if (ec) throw beast::system_error(ec);
    }

    // A text (or binary) message as it is, within `s` seconds. A write error
    // throws unless `ec` is given.
    void send_raw(const std::string& data, bool binary = false, beast::error_code* ec = nullptr) {
        ws.binary(binary);
        auto e = within(ioc, ws.next_layer(), wait_s, "the server to take a " + std::to_string(data.size()) +
                                                          "-byte message",
                        [&](auto h) { ws.async_write(net::buffer(data), h); });
        if (ec) *ec = e;
        else if (e) throw beast::system_error(e);
    }
    void send(const json& j) { send_raw(j.dump()); }

    void close(websocket::close_code code = websocket::close_code::normal) {
        within(ioc, ws.next_layer(), wait_s, "the close handshake", [&](auto h) { ws.async_close(code, h); });
    }

    // Next message: {true, meta, png} for a frame, {false, json, ""} for text.
    struct msg {
        bool frame;
        json j;
        std::string png;
    };
    // The next message before `until`, or nullopt. A closed connection throws.
    // After a nullopt the stream may be mid-message: callers fail the test then.
    std::optional<msg> read_until(steady::time_point until) {
        beast::flat_buffer b;
        beast::error_code ec;
        bool done = false;
        ws.async_read(b, [&](beast::error_code e, std::size_t) {
            ec = e;
            done = true;
        });
        if (!run_until(ioc, ws.next_layer(), done, until)) return std::nullopt;
        if (ec) throw beast::system_error(ec);
        std::string s = beast::buffers_to_string(b.data());
        if (!ws.got_binary()) return msg{false, json::parse(s), ""};
        auto f = split_frame(s);
        return msg{true, std::move(f.meta), std::move(f.png)};
    }
    msg read(double s = wait_s) {
        auto t0 = steady::now();
        auto m = read_until(after(s));
        if (!m) FAIL("waited " << since(t0) << " s for any message: nothing came");
        return std::move(*m);
    }
    json text(const std::string& type, double s = wait_s) {
        return wait_for([&](const msg& m) { return !m.frame && m.j["type"] == type; },
                        "a text message of type '" + type + "'", s)
            .j;
    }
    template <class Pred> msg frame(Pred p, double s = wait_s, const std::string& what = "a frame") {
        return wait_for([&](const msg& m) { return m.frame && p(m.j); }, what, s);
    }

  private:
    // The first message `accept` takes within `s` seconds, or the test fails
    // naming `what` and what came instead.
    template <class Accept> msg wait_for(Accept accept, const std::string& what, double s) {
        auto t0 = steady::now();
        auto until = after(s);
        for (;;) {
            auto m = read_until(until);
            if (!m) FAIL("waited " << since(t0) << " s for " << what << "; got " << seen());
            note(*m);
            if (accept(*m)) return std::move(*m);
        }
    }

    // What came while text() or frame() waited, for their failure message.
    void note(const msg& m) {
        if (m.frame) ++frames_seen_;
        else ++texts_seen_[m.j.value("type", std::string("?"))];
    }
    std::string seen() const {
        std::ostringstream o;
        o << frames_seen_ << " frames and texts:";
        for (auto& [t, n] : texts_seen_) o << " " << t << " x" << n;
        o << " (since this viewer connected)";
        return o.str();
    }
    int frames_seen_ = 0;
    std::map<std::string, int> texts_seen_;
};

} // namespace test_clients
