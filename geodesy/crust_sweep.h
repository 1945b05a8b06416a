// SPDX-License-Identifier: MPL-2.0
/// @file crust_sweep.h
/// @brief Sweeping (out-of-core) crust distances (thesis 10.5.2): Fast Marching on the crust's
/// nodes for resolutions whose crust does not fit in memory. The crust is never built whole:
/// cells are rasterised when the front reaches them and released once the front has passed,
/// so memory follows the front, not the crust.
///
/// Pieces, in the order a solve uses them:
/// - Element index (built once): the input's fan triangles, segments and points in buckets of
///   32³ cells. A cell's membership is decided on demand, 8³ cells at a time, by the rasteriser's
///   own exact predicate (voxel::appendTriangleCells clipped to the block; points by their
///   half-open cell), with the faces per cell the in-memory crust records.
/// - Bridge cells (built once, only with gap closing): the existing morphology (dilation and
///   topology-preserving erosion, tiled with CrustSweepOptions::tileSize) run on a crust without
///   records, whose bridge cells are kept as a sparse set of 8³ bit masks before it is dropped.
///   With closeGaps = 0 there are none and no crust is ever built.
/// - Live blocks: cell data (states and face lists of 8³ cells) and node data (position,
///   value, state) in hash maps keyed by block. A node (the cell it is identified with, see
///   voxel/node_complex.h) is created when a finalised neighbour first looks at it; it is placed
///   exactly as CrustDistanceSolver places it and updated with the same kernel
///   (geodesy/detail/crust_kernel.h). A finalised node is released once all its neighbours are
///   finalised (no update can read it again); a block of cell data is released once every node
///   of its crust cells is finalised, or when it has not been used for two collection periods
///   (cell data is a pure function of the input, so a block needed again is rasterised again).
/// - Transposed interpolation (10.3.3): query points are grouped by the cell containing them;
///   each node, when finalised, scatters its trilinear weight and value to the queries of its 8
///   cells. The result equals CrustDistanceSolver::interpolate() up to rounding.
///
/// The propagation is sequential and ordered by (distance, node cell), so results do not depend
/// on the thread count; they equal the in-memory solver's up to the order in which nodes of
/// exactly equal value are finalised (relative differences at the 1e-12 level).
#pragma once

#include "geodesy/crust_distance.h"
#include "voxel/grid_spec.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::geodesy {

/// @brief Options of CrustSweepSolver.
struct CrustSweepOptions {
    /// Update rule, node placement, seeding and progress as for CrustDistanceSolver;
    /// CrustUpdate::Stvd is not supported by the sweep (its chains reach released nodes).
    CrustDistanceOptions distance;
    /// Gap width W (model units) closed by the bridge precomputation; 0 = none.
    double closeGaps = 0;
    /// Tile side (cells) of that gap closing; 0 = untiled (same result).
    std::int64_t tileSize = 0;
};

/// @brief Values at the query points of one sweep, with what the sweep held in memory.
struct CrustSweepField {
    std::vector<double> values;       ///< per query point; +inf where unreached
    std::uint64_t sourceNodes = 0;    ///< nodes initialised from the sources
    std::uint64_t reachedNodes = 0;   ///< nodes finalised with a finite value
    std::uint64_t updates = 0;        ///< candidate evaluations (node updates)
    double maxDistance = 0;           ///< largest finite node value
    std::uint64_t peakLiveCells = 0;  ///< largest number of crust cells held at once
    std::uint64_t peakLiveNodes = 0;  ///< largest number of created, not yet released nodes
    std::uint64_t peakLiveBlocks = 0; ///< largest number of 8³ cell blocks held at once
    std::uint64_t blockBuilds = 0;    ///< 8³ cell blocks rasterised (re-rasterisations included)
    std::uint64_t projectedNodes = 0; ///< nodes moved onto the input (NodePlacement::Projected)
};

/// @brief Sweeping Fast Marching on the crust of an input that is never built whole (thesis
/// 10.5.2); construct once (element index, bridge cells), solve many times.
class CrustSweepSolver {
public:
    struct Impl; ///< index, bridge set and options; defined in crust_sweep.cpp

    /// @brief Indexes @p geom on @p grid and, if opts.closeGaps > 0, precomputes the bridge
    /// cells. @p geom must outlive the solver.
    /// @throw InputError (file = geom.sourcePath) as voxel::Crust::rasterize() and
    /// voxel::closeGaps(), or for CrustUpdate::Stvd.
    CrustSweepSolver(const io::RawGeometry& geom, const voxel::GridSpec& grid, const CrustSweepOptions& opts = {});
    ~CrustSweepSolver();
    CrustSweepSolver(CrustSweepSolver&&) noexcept;
    CrustSweepSolver& operator=(CrustSweepSolver&&) = delete;

    /// @brief Distances from @p sources interpolated at @p queries (model units).
    /// @throw InputError as CrustDistanceSolver::solve().
    CrustSweepField solve(const CrustSources& sources, const std::vector<Vec3>& queries) const;
    /// @brief solve() at every input vertex / point, in input order.
    CrustSweepField solveAtVertices(const CrustSources& sources) const;

    /// @brief Bridge cells of the gap closing (0 without it).
    std::uint64_t bridgeCells() const;
    /// @brief Bytes held between solves: element index and bridge set (not the input).
    std::uint64_t indexBytes() const;
    const voxel::GridSpec& grid() const;

private:
    std::unique_ptr<Impl> mImpl;
};

/// @brief Estimated peak bytes of a sweep (on top of the process and the input) before it is
/// built: the element index from the input's extent in buckets, the front as a band of 8³
/// blocks along a section of the grid (8 blocks per 8 cells of the longest side, about three
/// times what a CAD soup needed at 4096³), and, with gap closing, the record-free crust the
/// bridges are computed from (@p bridgePhaseBytes, from voxel::planCrustMemory(); the larger
/// of the two phases counts).
std::uint64_t estimateSweepMemory(const io::RawGeometry& geom, const voxel::GridSpec& grid,
                                  std::uint64_t bridgePhaseBytes);

} // namespace quadcrust::geodesy
