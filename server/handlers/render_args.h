// render_args.h: the arguments of a REST render (POST /api/v1/render with a
// JSON scene, or GET with the scene in the query), parsed and checked field
// by field. No Beast and no socket: the fuzzer (tests/fuzz/http_request.cpp)
// calls this very function.
#pragma once

#include "core/scene.h"
#include "core/view.h"
#include "io/image.h"
#include "protocol.h"
#include "server.h"

#include <optional>
#include <string_view>
#include <vector>

namespace pond {

struct render_args {
    scene s;
    format fmt = format::png;
    view v = view::caustics;
    std::optional<field> heightfield; // replaces the wave model; its side sets the grid
    view_size size;                   // the scene view's WxH
};

struct render_inputs {
    bool post = false;
    std::string_view body;   // POST: the JSON scene, plus format, view, size, heightfield
    std::string_view accept; // the Accept header: application/x-npy asks for npy
    const std::vector<query_param>* query = nullptr; // GET: the scene as key=value (aliases: elevation, ior, ...)
};

// Throws proto_error naming the field; its code's status (status_of) is the answer's.
render_args parse_render_args(const render_inputs& in, const server_limits& lim);

} // namespace pond
