// server.h: the entry point of the render server (`pond serve`): its
// configuration and run_server(). Everything else in server/ is private.
//
// Usage (cli/ calls exactly this):
//   pond::server_config cfg = pond::load_server_config(argc, argv); // args after "serve"
//   if (cfg.show_help) { std::cout << pond::server_usage(); return 0; }
//   return pond::run_server(cfg);
//
// Precedence: built-in defaults < JSON config file (--config FILE or
// POND_CONFIG) < environment (POND_*) < command-line flags.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace pond {

struct server_limits {
    std::size_t ws_max_message = 4096;        // text message from a client, bytes
    std::size_t rest_max_body = 1u << 20;     // REST request body, bytes
    int rest_max_grid = 2048;                 // N of a REST render
    int live_max_grid = 1024;                 // N of a shared pond
    int max_viewers = 256;                    // WebSocket viewers, all ponds together
    double impulse_rate = 100;                // impulses per second per connection (and per REST client)
    int max_pond_impulses = 256;              // live impulses in one pond
    int max_fps = 60;                         // fps a viewer may ask for
    int default_fps = 30;
    int rest_queue = 16;                      // REST renders waiting; more get 503
    int rest_threads = 1;                     // the background lane: REST renders beside the live ponds
    double rest_deadline_s = 30;              // a REST render still running after this is abandoned (503)
    // A frame's work, estimated before it runs (render_cost.h): more is refused.
    double rest_max_source_cells = 2e10;      // REST: wave sources x cells of the heightfield
    double rest_max_pairs = 5e8;              // REST: exact / reference cell x floor-point pairs
    double live_max_source_cells = 1.5e9;     // a live pond's scene (scene messages)
    double live_max_pairs = 1e8;
    double live_slice_ms = 25;                // a live pond whose frames cost more renders in the background lane
    int error_burst = 20;                     // this many invalid messages ...
    double error_window_s = 10;               // ... within this window close the connection
    double pond_linger_s = 60;                // a pond without viewers lives this long
    double shutdown_grace_s = 4.5;            // SIGTERM: hard stop after this
    double http_timeout_s = 30;               // a whole HTTP request (or response) must move within this
    double ws_idle_timeout_s = 300;           // a viewer silent this long (no pong either) is closed
};

struct server_config {
    std::string host = "127.0.0.1";
    unsigned short port = 8080;  // 0 picks a free port (printed on stderr)
    std::string backend = "auto"; // auto | gl | cpu
    std::string token;            // empty: none given (beyond loopback, run_server makes one)
    bool no_auth = false;         // --no-auth: a bind beyond loopback without a token stays open
    std::string web_dir;          // static client; empty: ./web if it exists
    std::vector<std::string> allowed_origins; // empty: same host only; "*": any
    int threads = 2;              // network threads
    server_limits limits;
    bool show_help = false;
};

// Throws std::runtime_error naming the flag, variable or key that is wrong.
server_config load_server_config(int argc, char** argv);
std::string server_usage();
// Runs until SIGINT/SIGTERM; returns the process exit code (0 on a clean stop).
int run_server(const server_config& cfg);

} // namespace pond
