// commands.h: the subcommands of `pond`, each a function of its arguments.
// Exit codes: 0 success, 1 failure, 2 bad input (message on stderr).
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace pond::cli {

using args = std::vector<std::string>;

int render_command(const args& a);
int plan_command(const args& a);
int bench_command(const args& a);

// Thrown for bad command-line input; main() prints it and exits 2.
struct usage_error : std::runtime_error {
    using std::runtime_error::runtime_error;
};

} // namespace pond::cli
