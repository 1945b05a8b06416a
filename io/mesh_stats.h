// SPDX-License-Identifier: MPL-2.0
/// @file mesh_stats.h
/// @brief Connectivity statistics of RawGeometry as `quadcrust info` reports them.
#pragma once

#include "io/raw_geometry.h"

#include <array>
#include <cstdint>
#include <map>

namespace quadcrust::io {

/// @brief Statistics over the file's own faces [0, fileFaces); faces after them are derived by
/// the reader (range-grid triangles) and are not counted. The definitions are those of
/// ../shared/data/stats.jsonl (its key in brackets), which was computed independently:
/// - used vertex: referenced by at least one face corner; unreferenced = vertices − used [unref_v];
/// - duplicate-position vertex: a used vertex whose position equals exactly (+0 == −0) that of
///   an earlier used vertex [dup_pos_v];
/// - components: of the used vertices, joined by faces sharing vertex indices [comps];
/// - edge: unordered pair {a, b}, a ≠ b, of consecutive corners of a face (last → first
///   included); a self-pair (a, a) of a degenerate face is no edge. Each occurrence in a face
///   is one use. Boundary edge: one use [bnd_edges]; non-manifold edge: more than two uses
///   [nonmanif_edges];
/// - boundary loops: connected components of the graph of boundary edges [bnd_loops];
/// - duplicate face: a face whose sorted corner list (vertex multiset) equals an earlier face's,
///   so [0,1,2] and [2,1,0] are duplicates but degenerate [a,a,b] and [a,b,b] are not [dup_faces];
/// - degenerate face: fewer than three distinct vertices [degen_faces];
/// - inconsistent edges: directed edges (a → b of consecutive corners) used more than once;
///   each such directed edge counts once, however often it repeats [same_dir_halfedges];
/// - non-manifold vertex: a used vertex whose incident faces form more than one fan, two faces
///   at v being in one fan when they share an edge {v, w} [nonmanif_verts];
/// - Euler characteristic = used vertices − edges + faces [euler];
/// - bounding box and diagonal over all positions, used or not (so a point set has one too).
///
/// A geometry without file faces is a point set: only vertices and the bounding box are set
/// (unreferencedVertices and components stay 0).
///
/// kind: Points if fileFaces == 0; Soup if duplicatePositionVertices > 0 or
/// nonmanifoldEdges > 0 or (components > 1 and boundaryEdges > 0); Mesh otherwise.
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

/// @brief Computes all statistics: O(corners) expected, plus sorting each vertex's few
/// neighbours; about 0.5–1.2 s and 200 MB of scratch for 5M triangles on one thread.
/// @throw std::invalid_argument if @p geom breaks RawGeometry's invariants (offsets not
/// increasing, an index >= vertexCount(), fileFaces > faceCount()) or has more than 2^31
/// vertices.
MeshStats computeStats(const RawGeometry& geom);

/// @brief "points", "mesh" or "soup".
const char* kindName(GeometryKind kind);

} // namespace quadcrust::io
