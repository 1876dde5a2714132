// ws_message.cpp: fuzz target for a WebSocket text message from a client, as
// websocket_session::handle sees it: parse_client_message (protocol.cpp), and
// for a "scene" message the patch applied to the pond's scene the way
// pond::apply_patch does. Only the exceptions the server catches there
// (proto_error, scene_error) are expected; anything else escaping is a crash.
#include "fuzz_check.h"

#include "core/scene.h"
#include "protocol.h"

#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size > 4096) return 0; // server_limits::ws_max_message: longer messages never reach the parser
    std::string_view text(reinterpret_cast<const char*>(data), size);
    constexpr int max_fps = 60;
    pond::client_message m;
    try {
        m = pond::parse_client_message(text, max_fps);
    } catch (const pond::proto_error& e) {
        FUZZ_CHECK(!e.code().empty());
        // The error goes back to the client as JSON: it must serialise.
        FUZZ_CHECK(!nlohmann::json::parse(pond::ws_error_json(e.code(), e.what(), e.field()), nullptr, false)
                        .is_discarded());
        return 0;
    }
    switch (m.type) {
    case pond::client_type::impulse:
        FUZZ_CHECK(m.imp.x >= 0 && m.imp.x <= 1 && m.imp.y >= 0 && m.imp.y <= 1);
        FUZZ_CHECK(m.imp.strength >= -10 && m.imp.strength <= 10);
        break;
    case pond::client_type::hello:
    case pond::client_type::view:
        if (m.view.size) FUZZ_CHECK(*m.view.size >= pond::min_live_frame_side && *m.view.size <= pond::max_live_frame_side);
        if (m.view.fps) FUZZ_CHECK(*m.view.fps >= 1 && *m.view.fps <= max_fps);
        break;
    case pond::client_type::scene: {
        FUZZ_CHECK(m.scene_patch.is_object());
        pond::scene base; // the pond's scene, as pond::apply_patch takes it
        try {
            pond::scene next = pond::apply_scene_patch(base, m.scene_patch, pond::parse_options{});
            // A network client never names a file.
            FUZZ_CHECK(next.light.pattern == "none" || next.light.pattern == "spot" ||
                       next.light.pattern == "leaves");
            FUZZ_CHECK(next.grid >= 1 && next.grid <= pond::scene_limits::max_grid);
        } catch (const pond::scene_error&) {
        }
        break;
    }
    default:
        break;
    }
    return 0;
}
