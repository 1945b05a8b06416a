// SPDX-License-Identifier: MPL-2.0
/// @file layout_domain.h
/// @brief The surface domain `quadcrust layout` runs on (`--domain auto|mesh|points`): the
/// triangle-mesh domain for clean manifold triangle meshes (closed ones by default, open ones with
/// `--domain mesh`), else the point domain over
/// the input's vertices (layout::PointDomain: local tangent-plane Delaunay rings, Gopi,
/// Krishnan & Silva 2000), whose triangle complex stages 1–3 then run on unchanged.
#pragma once

#include "tools/field_options.h"
#include "tools/memory_budget.h"

#include <cstdint>
#include <string>

namespace quadcrust::io {
struct MeshStats;
}

namespace quadcrust::tools {

/// @brief How `layout` builds its domain (`--domain`, and the crust options of the point domain).
struct LayoutDomainArgs {
    std::string choice = "auto"; ///< auto, mesh, points or crust
    /// Samples the crust should give the domain (sets the voxel size when neither voxelSize nor
    /// resolution is given); 0 = twice the input's vertices, between 200 and 6000.
    std::int64_t samples = 0;
    double voxelSize = 0;        ///< --voxel-size (0 = from samples or resolution)
    std::int64_t resolution = 0; ///< --resolution (0 = from samples)
    std::string closeGaps;       ///< --close-gaps W|W%|auto (empty: the layout default)
    RunBudget budget; ///< --memory-budget, else the machine's memory, for the crust
};

/// @brief Whether @p s describes a clean closed manifold mesh the mesh domain takes: faces,
/// not a soup, no non-manifold vertex, no boundary edge, consistently oriented, no degenerate
/// face; with @p allowBoundary boundary edges are accepted.
bool isCleanClosedMesh(const io::MeshStats& s, bool allowBoundary = false);

/// @brief Stage 1 of `layout` on the domain @p d.choice selects for @p geom:
/// - "mesh": the triangle-mesh domain (clean manifold meshes, closed or with boundary: stages 2
///   and 3 treat boundaries, thesis 5.3 and 6.3);
/// - "points": the point domain over the input's vertices; where that complex stays open, the
///   domain over the crust (see "crust");
/// - "crust": over the crust (gaps closed by bridges, voxel size for about d.samples samples):
///   point input the point domain over the crust's samples (layout::sampleCrust: the input
///   points plus samples on the bridges), polygon input the crust's hull (layout::crustHull),
///   a closed triangle mesh on the input;
/// - "auto": "mesh" when isCleanClosedMesh(), else "points" (which closes an open mesh's holes).
/// Adds the JSON keys of the crust where one was built (`bridge_cells`, `crust` {kind,
/// voxel_size, close_gaps, solid_cells, bridge_cells, and input_points, bridge_samples or
/// hull_vertices, hull_faces, cavity_cells, held_back}); Stage1::overCrust tells.
/// @throw InputError (one line naming geom.sourcePath) when "mesh" is forced on input that is
/// not a clean manifold mesh, or when the domain cannot be built (too few or degenerate
/// points, a crust too small or too large for the hull), or a point domain stays open
/// (boundary loops and edges are named).
Stage1 runLayoutStage1(Context& ctx, const io::RawGeometry& geom, const FieldArgs& a, const LayoutDomainArgs& d);

} // namespace quadcrust::tools
