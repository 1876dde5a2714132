// server.cpp: run_server(): wires the renderer, the pond registry, the
// listener and the network threads together, and stops cleanly on
// SIGINT/SIGTERM (stop accepting, close viewers with going_away, finish
// in-flight REST renders, exit 0; a hard stop after shutdown_grace_s).
#include "listener.h"
#include "log.h"
#include "server.h"
#include "server_state.h"

#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/signal_set.hpp>

#include <atomic>
#include <condition_variable>
#include <csignal>
#include <filesystem>
#include <iostream>
#include <random>
#include <thread>

#include <unistd.h>

namespace pond {
namespace {

// 128 bits from the OS's random source, as 32 hex digits.
std::string random_token() {
    std::random_device rd; // libstdc++ on Linux: getrandom / /dev/urandom
    std::string t;
    static const char* hex = "0123456789abcdef";
    for (int i = 0; i < 4; ++i) {
        std::uint32_t w = rd();
        for (int k = 0; k < 8; ++k, w >>= 4) t.push_back(hex[w & 15]);
    }
    return t;
}

// No open server on a network by default (docs/server.md "Who may connect"):
// a bind beyond loopback without a token gets a random one, unless --no-auth.
// Says how the server is guarded, for the "listening on" line.
std::string decide_auth(server_config& c, const net::ip::address& addr) {
    if (!c.token.empty()) return "token on";
    if (addr.is_loopback()) return "token off (loopback)";
    if (c.no_auth) {
        log_line("warning: --no-auth on " + addr.to_string() +
                 ": no token; anyone who reaches this port may render and join any pond");
        return "token off (--no-auth)";
    }
    c.token = random_token();
    return "token on (generated)";
}

std::string url_host(const net::ip::address& a) {
    if (a.is_unspecified()) { // every address of the machine: name it
        char name[256] = {};
        if (gethostname(name, sizeof name - 1) == 0 && name[0]) return name;
        return "localhost";
    }
    return a.is_v6() ? "[" + a.to_string() + "]" : a.to_string();
}

} // namespace

int run_server(const server_config& given) {
    if (given.show_help) {
        std::cout << server_usage();
        return 0;
    }
    server_config cfg = given;
    boost::system::error_code aec;
    const auto bind_addr = net::ip::make_address(cfg.host, aec);
    if (aec) {
        log_line("error: --listen: '" + cfg.host + "' is not an IP address");
        return 1;
    }
    const std::string auth = decide_auth(cfg, bind_addr);
    const bool token_generated = given.token.empty() && !cfg.token.empty();
    net::io_context ioc{cfg.threads};
    auto state = std::make_shared<server_state>(cfg);

    std::error_code fec;
    std::string web = cfg.web_dir.empty() ? "web" : cfg.web_dir;
    auto canon = std::filesystem::canonical(web, fec);
    if (!fec && std::filesystem::is_directory(canon)) {
        state->web_dir = canon.string();
        log_line("web client: " + state->web_dir);
    } else if (!cfg.web_dir.empty()) {
        log_line("error: --web " + cfg.web_dir + ": not a directory");
        return 1;
    } else {
        log_line("web client: none (no ./web; pass --web DIR)");
    }

    renderer rend(cfg.backend, cfg.limits);
    pond_registry ponds(cfg.limits, [&rend] { rend.wake(); });
    rend.attach(&ponds);
    state->render = &rend;
    state->ponds = &ponds;

    std::shared_ptr<listener> lst;
    try {
        lst = std::make_shared<listener>(ioc, tcp::endpoint{bind_addr, cfg.port}, state);
    } catch (const std::exception& e) {
        log_line("error: cannot listen on " + cfg.host + ":" + std::to_string(cfg.port) + ": " + e.what());
        return 1;
    }
    auto ep = lst->local_endpoint();
    std::string shown_host = ep.address().is_v6() ? "[" + ep.address().to_string() + "]" : ep.address().to_string();
    // Tests and scripts parse this line for the port (--listen HOST:0).
    log_line("listening on http://" + shown_host + ":" + std::to_string(ep.port()) + " (backend " + cfg.backend +
             ", " + auth + ", " + std::to_string(cfg.threads) + " threads)");
    if (token_generated)
        log_line("token: none was given and the address is not loopback, so one was made; open http://" +
                 url_host(ep.address()) + ":" + std::to_string(ep.port()) + "/?token=" + cfg.token +
                 " (or send 'Authorization: Bearer " + cfg.token + "'; set --token or POND_TOKEN to choose it)");

    std::atomic<int> exit_code{0};
    std::mutex stop_mu;
    std::condition_variable stop_cv;
    bool stop_done = false;
    std::thread watchdog;
    net::signal_set signals(ioc, SIGINT, SIGTERM);

    auto begin_shutdown = [&](const std::string& why) {
        if (state->stopping.exchange(true)) return;
        log_line("stopping: " + why);
        signals.cancel();
        lst->stop();
        state->shutdown_all();
        watchdog = std::thread([&] {
            std::unique_lock lk(stop_mu);
            if (!stop_cv.wait_for(lk, std::chrono::duration<double>(cfg.limits.shutdown_grace_s),
                                  [&] { return stop_done; })) {
                log_line("stopping: grace period over, closing what is left");
                // A render still in flight (a heavy REST job, a costly pond)
                // ends at its next check instead of holding the exit.
                rend.stop_renders("server: stopping (the SIGTERM grace of " +
                                  std::to_string(cfg.limits.shutdown_grace_s).substr(0, 4) + " s is over)");
                // A moment for the stopped renders' 503 answers to be written.
                if (!stop_cv.wait_for(lk, std::chrono::milliseconds(300), [&] { return stop_done; })) ioc.stop();
            }
        });
    };

    signals.async_wait([&](const boost::system::error_code& ec, int sig) {
        if (ec) return;
        net::post(ioc, [&, sig] { begin_shutdown(sig == SIGTERM ? "SIGTERM" : "SIGINT"); });
    });
    rend.start([&](const std::string& why) {
        exit_code = 1;
        net::post(ioc, [&, why] { begin_shutdown("no renderer: " + why); });
    });
    lst->run();

    // An exception that escapes a handler leaves run(); log it and go on
    // serving (the sessions catch what they can themselves, this is the net).
    auto run_network = [&] {
        for (;;) {
            try {
                ioc.run();
                return;
            } catch (const std::exception& e) {
                log_line(std::string("error: unhandled exception in a network thread: ") + e.what());
            }
        }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < cfg.threads; ++i) pool.emplace_back(run_network);
    run_network();
    for (auto& t : pool) t.join();
    {
        std::lock_guard lk(stop_mu);
        stop_done = true;
    }
    stop_cv.notify_all();
    if (watchdog.joinable()) watchdog.join();
    // The stop is under way: a repeated SIGTERM (a supervisor asking again)
    // must not turn it into death by signal once `signals` is gone, which
    // hands the signals back to their default action.
    signals.clear();
    std::signal(SIGINT, SIG_IGN);
    std::signal(SIGTERM, SIG_IGN);
    rend.stop();
    log_line("stopped");
    return exit_code;
}

} // namespace pond
