// SPDX-License-Identifier: MPL-2.0
/// @file singularities.h
/// @brief Singularities of a cross field as irregular layout nodes (thesis 4.2, 4.4): index
/// per cell from the period jumps, Poincaré–Hopf check, splitting of index ≥ 1, and merging of
/// the one genus-1 configuration that admits no quad layout (a valence-3/valence-5 pair).
#pragma once

#include "layout/cross_field.h"
#include "layout/surface_domain.h"

#include <cstdint>
#include <vector>

namespace quadcrust::layout {

/// @brief Options for findSingularities().
struct SingularityOptions {
    /// Split singularities of index ≥ 1 into index-1/4 ones on neighbouring cells [BZK09].
    bool splitHighIndex = true;
    /// Merge a lone valence-3/valence-5 pair on a closed genus-1 surface [JT73, MPZ14].
    bool mergeGenus1Pair = true;
};

/// @brief One irregular node.
struct Singularity {
    std::uint32_t cell = kNoIndex;
    Vec3 position{};
    int indexQuarters = 0;  ///< index in units of 1/4 (index = indexQuarters / 4)
    int valence = 4;        ///< 4 (1 − index) = 4 − indexQuarters
};

/// @brief The irregular nodes of a field and their bookkeeping.
struct SingularityReport {
    std::vector<Singularity> nodes;     ///< interior nodes, sorted by cell
    /// Boundary cells of non-zero index (e.g. +1/4 at a convex 90° corner of a field aligned
    /// to the boundary); `valence` there counts the layout arcs into the interior, 2 − indexQuarters.
    std::vector<Singularity> boundaryNodes;
    long boundaryIndexSumQuarters = 0;  ///< Σ indexQuarters over boundary cells
    std::vector<int> cellIndexQuarters; ///< per cell; 0 for boundary cells
    long indexSumQuarters = 0;          ///< Σ indexQuarters over interior cells
    long eulerCharacteristic = 0;       ///< of the domain
    bool closed = true;                 ///< no boundary cells (Poincaré–Hopf applies as is)
    int splitNodes = 0;                 ///< nodes created by splitting index ≥ 1
    bool mergedGenus1Pair = false;
    /// Largest distance of (angle defect + Σ transport) of an interior cell from a multiple of
    /// 2π (radians): a check of the domain's connection; should be ~1e-12.
    double connectionError = 0;
    /// Largest distance of a boundary cell's index from a quarter (radians); 0 up to rounding
    /// when every boundary sample is aligned to all its boundary edges.
    double boundaryRoundingError = 0;
};

/// @brief Index of every interior cell in quarters: (angleDefect + Σ ±(transport + jump·π/2)) / (π/2).
/// Boundary cells get 0 here; see boundaryCellIndices().
std::vector<int> cellIndices(const SurfaceDomain& domain, const CrossField& field,
                             double* connectionError = nullptr);

/// @brief Index in quarters of every boundary cell (0 for interior cells):
/// (geodesic curvature + Σ ±link residual) / (π/2), where the residuals measure how the field
/// turns against parallel transport along the open chain of links. Exact quarters when the field
/// is aligned to the boundary in the chain's end samples; @p roundingError reports the largest
/// distance from a quarter (a sample with two boundary edges at a non-right angle is aligned to
/// only one of them).
std::vector<int> boundaryCellIndices(const SurfaceDomain& domain, const CrossField& field,
                                     double* roundingError = nullptr);

/// @brief Finds the irregular nodes; splitting and merging edit the period jumps and
/// re-solve the angles, so @p field is updated to stay consistent with the nodes.
SingularityReport findSingularities(const SurfaceDomain& domain, CrossField& field,
                                    const CrossFieldOptions& fieldOpts = {},
                                    const SingularityOptions& opts = {});

} // namespace quadcrust::layout
