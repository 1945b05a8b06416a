// SPDX-License-Identifier: MPL-2.0
/// @file layout_domain.h
/// @brief The surface domain `quadcrust layout` runs on (`--domain auto|mesh|points`): the
/// triangle-mesh domain for clean closed manifold triangle meshes, else the point domain over
/// the input's vertices (layout::PointDomain: local tangent-plane Delaunay rings, Gopi,
/// Krishnan & Silva 2000), whose triangle complex stages 1–3 then run on unchanged.
#pragma once

#include "tools/field_options.h"

#include <string>

namespace quadcrust::io {
struct MeshStats;
}

namespace quadcrust::tools {

/// @brief Whether @p s describes a clean closed manifold mesh the mesh domain takes: faces,
/// not a soup, no non-manifold vertex, no boundary edge, consistently oriented, no degenerate face.
bool isCleanClosedMesh(const io::MeshStats& s);

/// @brief Stage 1 of `layout` on the domain @p choice ("auto", "mesh" or "points") selects for
/// @p geom; "auto" takes the mesh domain when isCleanClosedMesh(), else the point domain.
/// @throw InputError (one line naming geom.sourcePath) when "mesh" is forced on input that is
/// not a clean closed manifold mesh, when the point domain cannot be built (too few or
/// degenerate points), or when its complex is open (boundary loops and edges are named):
/// stage 2 needs a closed surface.
Stage1 runLayoutStage1(Context& ctx, const io::RawGeometry& geom, const FieldArgs& a, const std::string& choice);

} // namespace quadcrust::tools
