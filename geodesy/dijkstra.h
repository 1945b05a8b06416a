// SPDX-License-Identifier: MPL-2.0
/// @file dijkstra.h
/// @brief Dijkstra's algorithm on the edge graph of a SurfaceMesh with edge lengths measured by
/// the edge norms (thesis 9.5, "Dijkstra"): the baseline that STVD with k = 1 reproduces.
#pragma once

#include "geodesy/surface_distance.h"

namespace quadcrust::geodesy {

/// @brief Edge-graph distances from @p sources; ties are broken by vertex index (deterministic).
/// @throw InputError if a source is out of range or none is given
SurfaceDistanceResult edgeDijkstra(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                   ProgressSink* progress = nullptr);

} // namespace quadcrust::geodesy
