// main.cpp: `pond`, the command-line front door of the project.
#include "commands.h"

#include "core/scene.h"
#include "io/image.h"
#include "select.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <nlohmann/json.hpp>

#ifdef POND_HAVE_SERVER
#include "server.h"
#endif

namespace {

const char* usage =
    "usage: pond <command> [options]\n"
    "\n"
    "  render  [--scene FILE] [--set key.path=value ...] [--heightfield H.npy]\n"
    "          [--method M] [--time T] [--view caustics|height|scene] [--size WxH] [--format png|png16|png-index|npy]\n"
    "          [--backend gl|cpu|auto] [--exposure X] [--gamma G] [--stretch] --out FILE\n"
    "  plan    [--scene FILE] [--set ...]              print the render plan as JSON\n"
    "  bench   [--grids 128,256] [--methods splat,exact] [--backends cpu,gl] [--runs 7]\n"
    "          [--csv FILE]                          time every method; markdown on stdout\n"
    "  bench accuracy [--grids ...] [--csv FILE] ...  error against reference, and time\n"
    "  bench --live [--grids 256] [--pebbles 3,32,128,256] [--scenes pebbles,drag] ...\n"
    "                                                live ponds: k pebbles and a pointer drag\n"
    "  devices                                       list the EGL devices\n"
    "  serve   [--config FILE] [--listen 127.0.0.1:8080] [--backend auto] ...\n";

int devices_command() {
    for (const std::string& d : pond::list_devices()) std::printf("%s\n", d.c_str());
    return 0;
}

} // namespace

int main(int argc, char** argv) {
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::fputs(usage, argc < 2 ? stderr : stdout);
        return argc < 2 ? 2 : 0;
    }
    std::string cmd = argv[1];
    pond::cli::args rest(argv + 2, argv + argc);
    try {
        if (cmd == "render") return pond::cli::render_command(rest);
        if (cmd == "plan") return pond::cli::plan_command(rest);
        if (cmd == "bench") return pond::cli::bench_command(rest);
        if (cmd == "devices") return devices_command();
        if (cmd == "serve") {
#ifdef POND_HAVE_SERVER
            return pond::run_server(pond::load_server_config(argc - 2, argv + 2));
#else
            std::fprintf(stderr, "pond: this build has no server\n");
            return 1;
#endif
        }
        std::fprintf(stderr, "pond: unknown command '%s'\n\n%s", cmd.c_str(), usage);
        return 2;
    } catch (const pond::scene_error& e) {
        std::fprintf(stderr, "pond: %s\n", e.what());
        return 2;
    } catch (const pond::cli::usage_error& e) {
        std::fprintf(stderr, "pond: %s\n", e.what());
        return 2;
    } catch (const nlohmann::json::exception& e) {
        std::fprintf(stderr, "pond: invalid JSON: %s\n", e.what());
        return 2;
    } catch (const pond::io_error& e) {
        std::fprintf(stderr, "pond: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "pond: %s\n", e.what());
        return 1;
    }
}
