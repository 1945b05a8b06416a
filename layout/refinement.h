// SPDX-License-Identifier: MPL-2.0
/// @file refinement.h
/// @brief 1-to-4 refinement of a triangle-mesh domain with its cross field and singularities
/// carried over, for stage 2 on meshes too coarse for admissible loops (thesis 5.2: "we assume
/// no two singularities are directly adjacent [...] this can easily be ensured by splitting
/// the edge"; one 1-to-4 split puts a vertex on every edge at once).
///
/// The split keeps the geometry (midpoints, no smoothing), so every child face is coplanar
/// with its parent and takes over the parent's cross as the same 3D directions. Period jumps
/// are chosen so that every link's residual equals the parent's (0 inside a parent face): the
/// field is as smooth as before, the old vertices keep their indices and the new ones (edge
/// midpoints, face-interior edges) are regular. The singularities are thus the same, on the
/// same points.
#pragma once

#include "layout/cross_field.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace quadcrust::layout {

/// @brief A domain refined by refineForLayout(), with what lives on it.
struct RefinedDomain {
    std::shared_ptr<const TriangleMeshDomain> domain;
    /// theta, periodJump, constraint, target, alignTurns and gaugeFixed on the refined samples
    /// and links (treeLink all 0, no curvature).
    CrossField field;
    /// The input singularities in the same order, cells moved to the refined mesh.
    std::vector<Singularity> singularities;
    std::vector<std::uint32_t> parentSample; ///< per refined sample: the input sample it lies in
    std::vector<std::uint32_t> cellOfParentCell; ///< per input cell: the refined cell at its position
};

/// @brief Splits every triangle of @p domain into four at its edge midpoints and carries
/// @p field and @p singularities over (see the file comment).
/// @throw InputError if the field does not match the domain or a singularity cell is out of range
RefinedDomain refineForLayout(const TriangleMeshDomain& domain, const CrossField& field,
                              const std::vector<Singularity>& singularities);

} // namespace quadcrust::layout
