// frame_message.h: the binary frame message of proto/ws split into its parts
// (a uint32 little-endian length L, L bytes of JSON metadata, then the PNG),
// for the C++ server tests. Include after <catch2/catch.hpp>.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>

struct frame_message {
    nlohmann::json meta;
    std::string png;
};

inline frame_message split_frame(const std::string& s) {
    REQUIRE(s.size() >= 4);
    std::uint32_t n = 0;
    for (int i = 3; i >= 0; --i)
        n = (n << 8) | static_cast<unsigned char>(s[i]);
    REQUIRE(4 + std::size_t(n) <= s.size());
    return {nlohmann::json::parse(s.substr(4, n)), s.substr(4 + n)};
}
