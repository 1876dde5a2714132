// protocol.h: protocol v1 of the live pond (proto/ws/README.md): the client
// messages, parsed and validated field by field, and the helpers that build
// the server's replies. No networking here, so it is tested on its own.
#pragma once

#include "core/field.h"
#include "core/view.h"
#include "io/image.h"
#include "server.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pond {

inline constexpr int protocol_version = 1;
// A live viewer's frame side in pixels (hello and view `size`); the scene
// view's own WxH limits are min_view_side and max_view_side (core/view.h).
inline constexpr int min_live_frame_side = 64, max_live_frame_side = 1024;

// A user error: `code` is machine-readable (bad_request, rate_limited, ...),
// `field` names the offending field ("x", "scene.water.scattering"), the
// message reads "x: must be in [0, 1], got 3".
class proto_error : public std::runtime_error {
  public:
    proto_error(std::string code, std::string field, const std::string& message)
        : std::runtime_error(message), code_(std::move(code)), field_(std::move(field)) {}
    const std::string& code() const { return code_; }
    const std::string& field() const { return field_; }

  private:
    std::string code_;
    std::string field_;
};

enum class client_type { hello, impulse, scene, view, ack, pause, resume };

// How a live caustics or height frame's pixels travel (hello `encoding`):
// rgb, an 8-bit RGB PNG (the default, what v1 clients always got); ramp8, an
// 8-bit grey PNG of the tone ramp's index that the hello's `ramps` colour
// (docs/frames.md). The scene view is always rgb.
enum class frame_encoding { rgb, ramp8 };
std::string_view to_string(frame_encoding e);

struct view_request {
    std::optional<view> v;
    std::optional<camera_desc> camera; // the scene view's camera (on top of the default camera)
    std::optional<int> size;
    std::optional<int> fps;
};

struct impulse_request {
    double x = 0.5, y = 0.5; // pond coordinates, 0..1
    double strength = 1.0;
    std::optional<std::int64_t> tag;
};

struct client_message {
    client_type type = client_type::hello;
    std::optional<std::string> token;  // hello
    std::optional<frame_encoding> encoding; // hello
    view_request view;                  // hello, view
    impulse_request imp;                // impulse
    nlohmann::json scene_patch;         // scene
    std::uint64_t frame = 0;            // ack
};

// JSON from the network nests at most this deep (arrays and objects): the
// parser is iterative, but nlohmann's dump() and copies recurse once a level.
inline constexpr int max_json_depth = 64;
// True when `text` opens more than `max_depth` arrays/objects at once (a
// lexical scan that skips strings; it does not validate the JSON).
bool json_too_deep(std::string_view text, int max_depth = max_json_depth);
// Parses JSON from a client. Throws proto_error("bad_json", field, ...) when
// the text is not JSON or nests deeper than max_json_depth; the message names
// `what` ("body", "message") and the reason.
nlohmann::json parse_client_json(std::string_view text, const std::string& what, const std::string& field);
// True when `s` is well-formed UTF-8 (no overlong forms, no surrogates, at
// most U+10FFFF).
bool valid_utf8(std::string_view s);
// At most `max` bytes of `s`, cut on a UTF-8 character boundary (a lead byte
// is never separated from its continuation bytes); "..." appended when cut.
std::string clip_utf8(std::string_view s, std::size_t max);
// A JSON value for an error message: strings quoted and clipped, numbers as
// written, arrays and objects by their type ("an array of 3"), never dumped
// whole (they may nest deeply); never throws on invalid UTF-8.
std::string shown_json(const nlohmann::json& v);

// Throws proto_error. `max_fps` bounds hello.fps and view.fps.
client_message parse_client_message(std::string_view text, int max_fps);
// The impulse fields of an object (a WS impulse or a REST POST body); `allowed`
// lists the keys besides x, y, strength, tag that the caller accepts.
impulse_request parse_impulse_fields(const nlohmann::json& j,
                                     std::initializer_list<std::string_view> allowed = {});

// {"type":"error","code","message","field"}; bytes that are not UTF-8 become
// U+FFFD (the message may quote what the client sent), so these never throw.
std::string ws_error_json(const std::string& code, const std::string& message,
                          const std::string& field);
// {"error":{"code","message","field"}}
std::string rest_error_json(const std::string& code, const std::string& message,
                            const std::string& field);

// The frame message: 4-byte little-endian length L, L bytes of JSON, the PNG.
std::string pack_frame(const nlohmann::json& meta, std::string_view png);

// REST helpers.
std::string base64_decode(std::string_view in); // throws proto_error (field "heightfield")
std::string base64_encode(std::string_view bytes); // RFC 4648, with padding
// "heightfield": base64 of a .npy file, or a nested N x N array of numbers.
field parse_heightfield(const nlohmann::json& j, int max_grid);

// Percent-decodes a URL path or query component; false on a malformed escape.
bool percent_decode(std::string_view in, std::string& out, bool plus_is_space);

// A URL's query: key=value pairs, percent-decoded ('+' is a space). False on
// a malformed escape, or a key or value that is not UTF-8 once decoded.
struct query_param {
    std::string key, value;
};
bool parse_query(std::string_view q, std::vector<query_param>& out);
const query_param* find_param(const std::vector<query_param>& q, std::string_view key);

// A number as printf's %.Ng writes it: `significant` digits, no trailing zeros.
std::string shown_number(double v, int significant = 6);

// ASCII letters to lower case (header values, schemes, file extensions).
std::string ascii_lower(std::string_view s);

// A static file's URL path, decoded into `path`; "" when it may be looked up
// under the web root, else why not ("path: ..."): a bad escape, no leading
// '/', a NUL or a backslash, a ".." or a hidden segment.
std::string static_path_error(const std::string& raw_path, std::string& path);

} // namespace pond
