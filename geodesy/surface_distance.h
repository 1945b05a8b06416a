// SPDX-License-Identifier: MPL-2.0
/// @file surface_distance.h
/// @brief One interface for the anisotropic surface distance algorithms of thesis chapter 9:
/// Dijkstra on the edge graph, Short-Term Vector Dijkstra (plain and on a meta-graph),
/// Lanthier's edge subdivision and Fast Marching on the discrete metric.
#pragma once

#include "geodesy/surface_mesh.h"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::geodesy {

class SurfaceNorm;

/// @brief A distance field on the vertices of a SurfaceMesh.
struct SurfaceDistanceResult {
    /// Distance per vertex in norm units (model units for the standard norm); +inf if unreached.
    std::vector<double> distance;
    /// Predecessor vertex on the propagation tree; kNone for sources and unreached vertices
    /// (and for every vertex with Lanthier, whose tree runs through Steiner points).
    std::vector<std::uint32_t> predecessor;
    std::size_t reached = 0;  ///< vertices with a finite distance
    double maxDistance = 0;   ///< largest finite distance
};

/// @brief The algorithms behind surfaceDistance().
enum class SurfaceDistanceMethod {
    Dijkstra,      ///< edge graph, edge lengths under the edge norms (9.5)
    Stvd,          ///< Short-Term Vector Dijkstra with depth k on the polygons' edges (9.6, 9.6.2)
    StvdMetaGraph, ///< Dijkstra on the precomputed k-disc meta-graph (5.2.1)
    Lanthier,      ///< Steiner points on edges, face-crossing edges under face norms (9.5)
    FastMarching,  ///< Fast Marching on the discrete metric (9.4.1, 9.5)
};

/// @brief Options for surfaceDistance().
struct SurfaceDistanceOptions {
    SurfaceDistanceMethod method = SurfaceDistanceMethod::Stvd;
    int k = 8;              ///< STVD memory depth (edges per chain), ≥ 1
    int steiner = 5;        ///< Lanthier: Steiner points per edge, ≥ 0
    /// Fast Marching: repair violated triangle inequalities first (0 none, 1 least squares with
    /// Ipopt as in (9.3), 2 the iterative per-triangle fix).
    int repair = 1;
    ProgressSink* progress = nullptr;
};

/// @brief Name used by the CLI ("dijkstra", "stvd", "stvd-meta", "lanthier", "fmm").
std::string methodName(SurfaceDistanceMethod m);

/// @brief Distances from @p sources under @p norm (which knows its mesh).
/// @throw InputError if a source is out of range, there are no sources or an option is invalid
SurfaceDistanceResult surfaceDistance(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                      const SurfaceDistanceOptions& opts = {});

namespace detail {

/// @brief Validates sources against the vertex count (InputError naming the bad index).
void checkSources(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& sources);
/// @brief Fills reached and maxDistance from distance.
void summarize(SurfaceDistanceResult& r);

} // namespace detail

} // namespace quadcrust::geodesy
