// SPDX-License-Identifier: MPL-2.0
/// @file mesh_fast_marching.h
/// @brief Fast Marching on triangle meshes (R. Kimmel, J. A. Sethian, PNAS 95, 1998) driven only
/// by intrinsic edge lengths, i.e. on the discrete metric of an anisotropic norm (thesis 9.4.1,
/// 9.5 "Fast Marching"), optionally after triangle-inequality repair (problem 9.3).
#pragma once

#include "geodesy/discrete_metric.h"
#include "geodesy/surface_distance.h"

namespace quadcrust::geodesy {

/// @brief Options for meshFastMarching().
struct MeshFastMarchingOptions {
    bool repair = true;                 ///< fix violated triangle inequalities first
    TriangleRepairOptions repairOptions; ///< how
    ProgressSink* progress = nullptr;
};

/// @brief Distances plus what the repair did.
struct MeshFastMarchingResult : SurfaceDistanceResult {
    std::size_t violatedBefore = 0; ///< triangles violating the triangle inequality (ε slack)
    std::size_t violatedAfter = 0;
    std::size_t edgeFallbacks = 0;  ///< updates that fell back to edge (Dijkstra) propagation
};

/// @brief Fast Marching on given intrinsic edge lengths (one per mesh edge). Triangles whose
/// lengths still violate the triangle inequality, whose virtual source does not exist, or whose
/// update is not upwind, propagate along their edges only; obtuse triangles get no virtual
/// edges (thesis Figure 9.5 left), so accuracy suffers on them.
/// @throw InputError for bad sources or a length count that differs from the edge count
MeshFastMarchingResult meshFastMarching(const SurfaceMesh& mesh, const std::vector<double>& edgeLengths,
                                        const std::vector<std::uint32_t>& sources,
                                        ProgressSink* progress = nullptr);

/// @brief Discrete metric of @p norm, optional repair, then Fast Marching.
MeshFastMarchingResult meshFastMarching(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                        const MeshFastMarchingOptions& opts = {});

} // namespace quadcrust::geodesy
