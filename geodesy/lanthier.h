// SPDX-License-Identifier: MPL-2.0
/// @file lanthier.h
/// @brief Edge subdivision with Steiner points (M. Lanthier, A. Maheshwari, J.-R. Sack,
/// "Approximating weighted shortest paths on polyhedral surfaces", 1997/1999), adapted to
/// anisotropic norms as in thesis 9.5: segments across a face are measured with that face's
/// norm, segments along an edge with the edge's norm. The high-accuracy reference.
#pragma once

#include "geodesy/surface_distance.h"

namespace quadcrust::geodesy {

/// @brief Options for lanthierDistance().
struct LanthierOptions {
    /// Steiner points per edge (≥ 0; 0 is Dijkstra on the edge graph plus nothing else).
    /// Work grows like faces·(3s+3)², so s = 50 suits meshes of a few thousand faces.
    int steiner = 5;
    ProgressSink* progress = nullptr;
};

/// @brief Distances at the mesh vertices from @p sources over the Steiner graph.
/// @throw InputError if steiner < 0 or too large for 32-bit node ids, or for bad sources
SurfaceDistanceResult lanthierDistance(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                       const LanthierOptions& opts = {});

} // namespace quadcrust::geodesy
