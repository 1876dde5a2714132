// main.cpp: `pond-server`, the server alone (the same entry point as `pond
// serve`), used by the tests and the benchmark.
#include "server.h"

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
    try {
        pond::server_config cfg = pond::load_server_config(argc - 1, argv + 1);
        return pond::run_server(cfg);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "pond serve: %s\n", e.what());
        return 2;
    }
}
