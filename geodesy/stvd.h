// SPDX-License-Identifier: MPL-2.0
/// @file stvd.h
/// @brief Short-Term Vector Dijkstra (thesis 9.6; Campen, Heistermann, Kobbelt, "Practical
/// Anisotropic Geodesy", SGP 2013): Dijkstra whose distance update measures the unfolded sum of
/// up to k preceding edges instead of a single edge, on the edge graph of a polygon mesh. The
/// algorithm itself is detail::StvdCore, which the crust's 3D variant runs as well.
#pragma once

#include "geodesy/surface_distance.h"

#include <memory>

namespace quadcrust::geodesy {

namespace detail {
struct SlotMetric;
}

/// @brief The edge graph surface STVD walks.
enum class StvdEdges {
    /// The sides of the input polygons, chains unfolded in the polygons' 1-rings (9.6.2: STVD
    /// needs no triangulation). The same graph as Triangulated on a triangle mesh.
    Polygons,
    /// Every edge of SurfaceMesh's fan triangulation, diagonals included.
    Triangulated,
};

/// @brief Options for StvdSolver / stvdDistance().
struct StvdOptions {
    /// Memory depth: number of edges per chain (≥ 1). k = 1 is Dijkstra; the thesis finds about
    /// 5 good at low anisotropy and about 10 at γ = 50, and uses 4 for dual loops.
    int k = 8;
    StvdEdges edges = StvdEdges::Polygons;
    ProgressSink* progress = nullptr;
};

/// @brief Prepares the per-half-edge metric data once; runs any number of queries.
class StvdSolver {
public:
    /// @param norm the metric; it and its mesh must outlive the solver
    explicit StvdSolver(const SurfaceNorm& norm);
    ~StvdSolver();
    StvdSolver(const StvdSolver&) = delete;
    StvdSolver& operator=(const StvdSolver&) = delete;

    /// @brief Distances from @p sources.
    /// @throw InputError if k < 1, no source is given or a source is out of range
    SurfaceDistanceResult distance(const std::vector<std::uint32_t>& sources,
                                   const StvdOptions& opts = {}) const;

private:
    std::unique_ptr<detail::SlotMetric> mMetric;
};

/// @brief One-call wrapper around StvdSolver.
SurfaceDistanceResult stvdDistance(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                   const StvdOptions& opts = {});

} // namespace quadcrust::geodesy
