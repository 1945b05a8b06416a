// SPDX-License-Identifier: MPL-2.0
/// @file voxelize.h
/// @brief One call from RawGeometry to a finished crust — grid placement, exact rasterisation,
/// gap closing — with the counts and timings `quadcrust voxelize --json` reports
/// (thesis 10.2, 10.5.1).
#pragma once

#include "io/errors.h"
#include "voxel/crust.h"
#include "voxel/grid_spec.h"
#include "voxel/memory_estimate.h"
#include "voxel/morphology.h"

#include <cstdint>
#include <stdexcept>
#include <string>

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
    /// Peak memory allowed (bytes, whole process; `--memory-budget`); 0 = no limit. Chooses
    /// tileSize when that is 0, checks it otherwise (see planCrustMemory()).
    std::uint64_t memoryBudget = 0;
    /// What the caller does after voxelize(), for the memory plan: builds node normals and
    /// writes them (`voxelize` without --no-normals), draws a preview of the cells.
    bool planNodeNormals = true;
    bool planPreview = false;
    /// Peak RSS of the process so far (bytes), the floor of the memory plan; 0 = unknown.
    std::uint64_t memoryInUse = 0;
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
    /// With VoxelizeOptions::memoryBudget: the plan (counts, estimate); otherwise empty.
    CrustCounts memoryCounts;
    MemoryEstimate memoryEstimate;
};

/// @brief A crust budget that cannot be met: thrown before the big allocations.
class MemoryBudgetError : public quadcrust::MemoryBudgetError {
public:
    MemoryBudgetError(const std::string& what, std::uint64_t needed, std::int64_t tileSize, bool lowerBound)
        : quadcrust::MemoryBudgetError(what, needed), mTileSize(tileSize), mLowerBound(lowerBound) {}
    /// needed(): the smallest estimated peak (bytes) over the tile sizes tried.
    /// @brief The tile size of that estimate (0 = untiled).
    std::int64_t tileSize() const { return mTileSize; }
    /// @brief True if needed() is only a lower bound (refused from the input alone, before the
    /// count pass); the run needs more than that.
    bool lowerBound() const { return mLowerBound; }

private:
    std::int64_t mTileSize;
    bool mLowerBound;
};

/// @brief The memory plan of a crust build: tile size and estimate.
struct MemoryPlan {
    CrustCounts counts;
    std::int64_t tileSize = 0;      ///< chosen (or given) tile side; 0 = untiled
    int tiles = 1;                  ///< tiles of gap closing with that size
    MemoryEstimate estimate;        ///< for tileSize
    bool fits = false;              ///< estimate.peak <= budget
    std::uint64_t minimumPeak = 0;  ///< smallest estimate over the tile sizes tried
    std::int64_t minimumTile = 0;   ///< its tile size (0 = untiled)
    /// True if the plan stopped before the count pass: minimumPeak is then only a lower bound.
    bool lowerBound = false;
};

/// @brief Plans the memory of voxelize(@p geom, @p opts) for @p opts.memoryBudget: counts the
/// crust once without records (a rasterisation that keeps only the cell set), bounds the
/// (cell, face) records per face (min of the triangle's cell box and the volume of the
/// triangle swept by a 2λ cube), bounds the dilated 8³ blocks by dilating the block set by
/// ⌈γ/8⌉ blocks, and evaluates estimateCrustMemory() untiled and for tile sides from the
/// crust's extent down to max(32, 4γ + 4) (smaller tiles are mostly overlap). The largest
/// fitting choice wins (tiles cost time: each is grown by about 3γ + 2 cells per side). With
/// @p opts.tileSize > 0 only that size is evaluated. Node counts for normals come from the
/// solid crust (bridge cells are not known yet; voxelize callers re-check with the exact
/// counts, see checkNormalsMemory()).
/// @param threads worker threads (tiles processed at once).
MemoryPlan planCrustMemory(const io::RawGeometry& geom, const VoxelizeOptions& opts, int threads);

/// @brief The estimate for building and writing node normals of a finished @p crust with
/// @p nodes nodes, replacing the node counts in @p counts by exact ones.
MemoryEstimate checkNormalsMemory(const Crust& crust, std::uint64_t nodes, CrustCounts& counts);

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
/// @throw InputError as gridFor(), Crust::rasterize() and closeGaps(); MemoryBudgetError when
/// VoxelizeOptions::memoryBudget cannot be met (before the crust is built).
VoxelizeResult voxelize(const io::RawGeometry& geom, const VoxelizeOptions& opts = {});

} // namespace quadcrust::voxel
