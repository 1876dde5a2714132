// bench_accuracy.cpp: `pond bench accuracy` (issue 6): error against the
// reference and time, for every method, side by side.
#include "commands.h"

#include <cstdio>

namespace pond::cli {

int accuracy_command(const args&) {
    std::fprintf(stderr, "pond bench accuracy: not built yet\n");
    return 1;
}

} // namespace pond::cli
