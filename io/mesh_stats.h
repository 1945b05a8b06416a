// SPDX-License-Identifier: MPL-2.0
/// @file mesh_stats.h
/// @brief Connectivity statistics of RawGeometry as `quadcrust info` reports them.
#pragma once

#include "io/raw_geometry.h"

#include <array>
#include <cstdint>
#include <map>

namespace quadcrust::io {

/// @brief Statistics over the file's own faces [0, fileFaces). Definitions (the README repeats
/// them): components = connected components of the used vertices joined by faces sharing vertex
/// indices; an edge is an unordered pair of consecutive face corners; boundary edge = used by
/// exactly one face; non-manifold edge = used by more than two; boundary loops = connected
/// components of the boundary-edge graph; duplicate faces = extra faces with the vertex set of an
/// earlier face; degenerate = fewer than three distinct vertices; inconsistent edges = directed
/// edges occurring more than once (each extra occurrence counts); non-manifold vertex = incident
/// faces form more than one edge-connected fan; Euler = used vertices − edges + faces.
struct MeshStats {
    GeometryKind kind = GeometryKind::Points;
    std::uint64_t vertices = 0;
    std::uint64_t faces = 0;
    std::map<std::uint32_t, std::uint64_t> facesByDegree;
    std::uint64_t unreferencedVertices = 0;
    std::uint64_t duplicatePositionVertices = 0; ///< used vertices at an already used position
    std::uint64_t components = 0;
    std::uint64_t edges = 0;
    std::uint64_t boundaryEdges = 0;
    std::uint64_t boundaryLoops = 0;
    std::uint64_t nonmanifoldEdges = 0;
    std::uint64_t nonmanifoldVertices = 0;
    std::uint64_t duplicateFaces = 0;
    std::uint64_t degenerateFaces = 0;
    std::uint64_t inconsistentEdges = 0;
    std::int64_t eulerCharacteristic = 0;
    std::array<double, 3> bboxMin{0, 0, 0};
    std::array<double, 3> bboxMax{0, 0, 0};
    double diagonal = 0;
};

/// @brief Computes all statistics in O(corners log corners).
MeshStats computeStats(const RawGeometry& geom);

/// @brief "points", "mesh" or "soup".
const char* kindName(GeometryKind kind);

} // namespace quadcrust::io
