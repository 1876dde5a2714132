// pattern.h: the spatially varying light Ls(x, y) in [0, 1] of MODEL.md
// section 3 (the seed's Fig. 3): built-in procedural patterns by name.
#pragma once

#include "field.h"
#include "scene.h"

#include <string_view>

namespace pond {

bool is_builtin_pattern(std::string_view name); // none, spot, leaves
// Ls on the N x N grid; an empty field means "1 everywhere".
field make_pattern(const scene& s);
// Resamples a pattern of any size to N x N (nearest), clamping to [0, 1].
field resample_pattern(const field& src, int n);

} // namespace pond
