// scene_args.h: the scene options every rendering subcommand shares
// (--scene, --set, --method, --time, --heightfield, --backend).
#pragma once

#include "commands.h"

#include "core/backend.h"
#include "core/scene.h"

#include <map>
#include <optional>
#include <set>

namespace pond::cli {

struct scene_args {
    scene s;
    std::string backend = "auto";
    std::string heightfield_path;
    std::optional<field> heightfield;
    std::optional<field> pattern;
    std::set<std::string> flags;
    std::map<std::string, std::string> options;
    render_request request() const;
};

scene_args parse_scene_args(const args& a, const std::vector<std::string>& extra_flags,
                            const std::vector<std::string>& extra_options);

} // namespace pond::cli
