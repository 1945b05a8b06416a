// SPDX-License-Identifier: MPL-2.0
/// @file polyline_obj.h
/// @brief Polylines (`l` elements) and per-vertex texture coordinates (`vt`) from OBJ files,
/// for `param --curves`, `render --polyline` and `render --uv`. io::read() keeps faces only;
/// this reads what the CLI itself writes (`path -o P.obj`, `param -o UV.obj`).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace quadcrust::tools {

/// @brief What readObjPolylines() found.
struct ObjPolylines {
    /// One per `l` element, in file order: its points (model units).
    std::vector<std::vector<std::array<double, 3>>> lines;
    /// All `vt` lines in file order (u, v; a third coordinate is ignored).
    std::vector<std::array<double, 2>> texcoords;
    std::size_t vertices = 0; ///< `v` lines
    std::size_t faces = 0;    ///< `f` lines (counted, not kept)
};

/// @brief Reads `v`, `vt` and `l` lines of the OBJ file @p path. Indices are 1-based or
/// negative (relative to the vertices so far); `l 1/1 2/2` forms are accepted. Other
/// statements and `#` comments are skipped.
/// @throw InputError (file = @p path) if it cannot be opened, or a `v`/`vt` line has too few or
/// non-finite numbers, or an `l` index is malformed or out of range (naming the line).
ObjPolylines readObjPolylines(const std::string& path);

} // namespace quadcrust::tools
