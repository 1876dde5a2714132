// scene.cpp: fuzz target for scene JSON as a network client sends it (a REST
// body, a WebSocket "scene" patch): nlohmann::json::parse, then parse_scene
// with the network's parse_options (no pattern files). The input may hold a
// second document after a NUL byte: a patch, applied with apply_scene_patch
// on top of the first scene (or the default one when the first is refused).
// Invariants: an accepted scene is inside the published limits, names no
// file, and survives to_json -> parse_scene unchanged.
#include "fuzz_check.h"

#include "core/scene.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string_view>

namespace {

void check_accepted(const pond::scene& s) {
    using lim = pond::scene_limits;
    FUZZ_CHECK(s.grid >= 1 && s.grid <= lim::max_grid);
    FUZZ_CHECK(s.kernel >= 1 && s.kernel <= lim::max_kernel && s.kernel % 2 == 1);
    FUZZ_CHECK(s.waves.reflection_order >= 0 && s.waves.reflection_order <= lim::max_reflection_order);
    FUZZ_CHECK(s.impulses.size() <= lim::max_impulses);
    FUZZ_CHECK(std::isfinite(s.width) && s.width > 0 && std::isfinite(s.depth) && s.depth > 0);
    FUZZ_CHECK(s.light.elevation > 0 && s.light.elevation <= 90);
    for (const auto& im : s.impulses) FUZZ_CHECK(im.x >= 0 && im.x <= s.width && im.y >= 0 && im.y <= s.width);
    FUZZ_CHECK(s.light.pattern == "none" || s.light.pattern == "spot" || s.light.pattern == "leaves");
    // Round trip: what the server echoes (to_json) parses back to the same scene.
    nlohmann::json j = pond::to_json(s);
    pond::scene again = pond::parse_scene(j, pond::parse_options{}); // must not throw
    FUZZ_CHECK(pond::to_json(again) == j);
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size > (1u << 20)) return 0; // server_limits::rest_max_body
    std::string_view all(reinterpret_cast<const char*>(data), size);
    auto nul = all.find('\0');
    std::string_view first = all.substr(0, nul);
    std::string_view second = nul == std::string_view::npos ? std::string_view{} : all.substr(nul + 1);

    const pond::parse_options net{}; // allow_pattern_files = false, as the server passes
    pond::scene base;
    nlohmann::json j = nlohmann::json::parse(first, nullptr, false);
    if (!j.is_discarded()) {
        try {
            base = pond::parse_scene(j, net);
            check_accepted(base);
        } catch (const pond::scene_error& e) {
            FUZZ_CHECK(std::string_view(e.what()).size() > 0);
        }
    }
    if (nul == std::string_view::npos) return 0;
    nlohmann::json patch = nlohmann::json::parse(second, nullptr, false);
    if (patch.is_discarded() || !patch.is_object()) return 0; // parse_client_message refuses these
    try {
        check_accepted(pond::apply_scene_patch(base, patch, net));
    } catch (const pond::scene_error&) {
    }
    return 0;
}
