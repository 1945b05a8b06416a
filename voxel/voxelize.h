// SPDX-License-Identifier: MPL-2.0
/// @file voxelize.h
/// @brief One call from RawGeometry to a finished crust — grid placement, exact rasterisation,
/// gap closing — with the counts and timings `quadcrust voxelize --json` reports
/// (thesis 10.2, 10.5.1).
#pragma once

#include "voxel/crust.h"
#include "voxel/grid_spec.h"
#include "voxel/morphology.h"

#include <cstdint>

namespace quadcrust {
class ProgressSink;
}
namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::voxel {

/// @brief What voxelize() builds. Defaults match the CLI defaults.
struct VoxelizeOptions {
    /// Cells along the longest bounding-box side (`--resolution N`); used when voxelSize is 0.
    std::int64_t resolution = 256;
    /// λ in model units (`--voxel-size S`); > 0 overrides resolution.
    double voxelSize = 0;
    /// Gap width W in model units (`--close-gaps W`); 0 = none. The CLI converts `W%` with
    /// gapWidthFromPercent() and `auto` with autoGapWidth().
    double closeGaps = 0;
    /// Tile side T in cells for gap closing (`--tile-size T`); 0 = untiled. Same result either way.
    std::int64_t tileSize = 0;
    /// Fill VoxelizeResult::nodes (one extra pass over the crust).
    bool countNodes = true;
    /// Records, loose vertices, clip box (CrustOptions::progress is replaced by @ref progress).
    CrustOptions crust;
    /// Phases "rasterise", "dilate", "erode"; null = none.
    ProgressSink* progress = nullptr;
};

/// @brief Wall-clock seconds per phase (the JSON `seconds` object, without `write`).
struct VoxelizeSeconds {
    double rasterise = 0;
    double dilate = 0;
    double erode = 0;
};

/// @brief The crust and everything `voxelize --json` reports about it.
struct VoxelizeResult {
    Crust crust;
    std::int64_t resolution = 0;   ///< cells along the longest bbox side (grid without padding)
    double voxelSize = 0;          ///< λ, model units
    std::uint64_t solidCells = 0;
    std::uint64_t bridgeCells = 0;
    std::uint64_t nodes = 0;       ///< 0 unless VoxelizeOptions::countNodes
    int gamma = 0;                 ///< dilation steps
    double closeGaps = 0;          ///< W used, model units
    int tiles = 1;                 ///< tiles of gap closing (1 = untiled)
    VoxelizeSeconds seconds;
    CloseGapsResult gaps;          ///< dilation / erosion details
};

/// @brief The grid voxelize() uses for @p geom: voxel size or resolution over the bounding box.
/// @throw InputError for empty geometry, non-finite positions, a zero-extent box with a
/// resolution, or a resolution / voxel size outside the supported range.
GridSpec gridFor(const io::RawGeometry& geom, const VoxelizeOptions& opts);

/// @brief Gap width for `--close-gaps P%`: P percent of the bounding-box diagonal.
/// @throw InputError if @p percent is negative or not finite.
double gapWidthFromPercent(const BoundingBox& box, double percent);

/// @brief Gap width for `--close-gaps auto` (the default for point clouds): @p factor times the
/// median nearest-neighbour distance of the points, over a deterministic sample of at most
/// 20000 points (coincident points are skipped). With factor 2 the gaps a sampling leaves
/// between neighbours — up to about twice the typical spacing in a uniform-ish scan — close,
/// so a point cloud gives a connected crust without tuning. 0 for fewer than 2 distinct points.
/// @throw InputError for non-finite positions.
double autoGapWidth(const io::RawGeometry& geom, double factor = 2.0);

/// @brief Rasterises @p geom and closes gaps.
/// @throw InputError as gridFor(), Crust::rasterize() and closeGaps().
VoxelizeResult voxelize(const io::RawGeometry& geom, const VoxelizeOptions& opts = {});

} // namespace quadcrust::voxel
