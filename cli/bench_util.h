// bench_util.h: what the three benchmarks of `pond bench` share (the table of
// methods, `bench accuracy`, `bench --live`): list options, the median and
// the clock, so that they read and time alike. The full frame they time is
// backend::render_rgb8: the passes, the tone map to RGB8 and its read back.
#pragma once

#include "commands.h"
#include "core/backend.h"
#include "scene_args.h"

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace pond::cli {

// "a,b,,c" -> {"a", "b", "c"}.
std::vector<std::string> split(const std::string& s);

// The middle value; the mean of the two middle values of an even count; 0 when empty.
double median(std::vector<double> v);

double ms_since(std::chrono::steady_clock::time_point t0);

// The value of option `key`, or `def` when it was not given.
std::string option(const scene_args& sa, const std::string& key, const std::string& def);

// A comma-separated list of whole numbers in [lo, hi]; a usage_error naming `key` otherwise.
std::vector<int> whole_numbers(const std::string& list, const std::string& key, int lo, int hi);

// The option as a number > 0; a usage_error naming `key` otherwise.
double positive_number(const scene_args& sa, const std::string& key, const std::string& def);

std::vector<method> parse_methods(const std::string& list);

} // namespace pond::cli
