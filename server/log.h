// log.h: one line per event that matters (start, renderer, viewer join and
// leave, errors) on stderr, with a UTC timestamp; safe from any thread.
#pragma once

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>
#include <string>

namespace pond {

inline void log_line(const std::string& msg) {
    static std::mutex mu;
    auto now = std::chrono::system_clock::now();
    std::time_t t = std::chrono::system_clock::to_time_t(now);
    auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
    std::tm tm{};
    gmtime_r(&t, &tm);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &tm);
    std::lock_guard lk(mu);
    std::fprintf(stderr, "%s.%03dZ pond serve: %s\n", stamp, static_cast<int>(ms), msg.c_str());
    std::fflush(stderr);
}

} // namespace pond
