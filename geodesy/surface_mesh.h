// SPDX-License-Identifier: MPL-2.0
/// @file surface_mesh.h
/// @brief SurfaceMesh: a light, read-only adjacency structure over the triangles of a
/// RawGeometry, with the 1-ring polar angles that edge-chain unfolding (thesis 9.6) needs.
///
/// Written here rather than using OpenMesh because (1) OpenMesh refuses faces with complex
/// (non-manifold) edges, and quadcrust never drops a face silently, (2) the distance
/// algorithms only need vertex adjacency, edge-face incidence and per-half-edge angles, which a
/// CSR layout holds compactly and cache-friendly, and (3) the header stays free of OpenMesh's
/// templates, so every user compiles fast.
#pragma once

#include "geodesy/vec3.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::geodesy {

/// @brief Marks "no vertex / edge / face / slot".
inline constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

/// @brief Triangle mesh with CSR vertex adjacency ("slots" = outgoing half-edges).
///
/// Polygons of degree > 3 are fan-triangulated; faces of degree < 3 and triangles with a
/// repeated corner index contribute no triangle (they span no area and no new edge). Slot s of
/// vertex v is the half-edge v → slotTarget(s) for s in [slotBegin(v), slotEnd(v)).
///
/// The polygon edge graph: algorithms that only walk edges (STVD, thesis 9.6.2) can run on the
/// input polygons themselves. Every side of an input polygon is an edge here; the diagonals the
/// fan triangulation adds are marked (isPolygonEdge() false), and polygonSlotAngle() gives the
/// polar angles of the 1-ring made of the polygons' corners. A polygon with a repeated corner
/// index counts as its fan triangles. On a triangle mesh both graphs are the same.
///
/// Polar angles: around a vertex whose incident triangles form one consistently oriented fan,
/// the angle of each outgoing half-edge is the running sum of triangle corner angles
/// (counter-clockwise w.r.t. the face orientation); for an interior vertex the sum is scaled to
/// 2π (the angle defect is spread evenly, straight lines through flat vertices stay straight),
/// for a boundary vertex the true angles are kept. Other vertices (non-manifold, inconsistent
/// orientation, several fans) fall back to projecting the neighbours onto the tangent plane of
/// the area-weighted vertex normal.
class SurfaceMesh {
public:
    /// @brief Builds the adjacency from the polygons of @p geom.
    /// @throw InputError if a face index is out of range or a coordinate is not finite.
    explicit SurfaceMesh(const io::RawGeometry& geom);

    std::size_t vertexCount() const { return mPositions.size(); }
    std::size_t faceCount() const { return mTriangles.size(); }
    std::size_t edgeCount() const { return mEdges.size(); }
    std::size_t slotCount() const { return mSlotTarget.size(); }

    const Vec3& position(std::uint32_t v) const { return mPositions[v]; }
    const std::vector<Vec3>& positions() const { return mPositions; }
    /// @brief Corner vertices of triangle @p f (orientation as in the input).
    const std::array<std::uint32_t, 3>& triangle(std::uint32_t f) const { return mTriangles[f]; }
    /// @brief Index of the input polygon triangle @p f was cut from.
    std::uint32_t sourceFace(std::uint32_t f) const { return mSourceFace[f]; }
    /// @brief Edges of triangle @p f: edge i joins corners i and (i+1)%3.
    const std::array<std::uint32_t, 3>& faceEdges(std::uint32_t f) const { return mFaceEdges[f]; }
    /// @brief Unit face normal (zero for a degenerate triangle).
    const Vec3& faceNormal(std::uint32_t f) const { return mFaceNormals[f]; }
    /// @brief Area-weighted unit vertex normal (zero if all incident faces are degenerate).
    const Vec3& vertexNormal(std::uint32_t v) const { return mVertexNormals[v]; }
    /// @brief Unit normal of edge @p e (mean of its faces' normals).
    const Vec3& edgeNormal(std::uint32_t e) const { return mEdgeNormals[e]; }

    /// @brief Endpoints of undirected edge @p e (first < second).
    const std::array<std::uint32_t, 2>& edge(std::uint32_t e) const { return mEdges[e]; }
    /// @brief Triangles incident to edge @p e: [edgeFaceBegin(e), edgeFaceEnd(e)) into edgeFaces().
    std::uint32_t edgeFaceBegin(std::uint32_t e) const { return mEdgeFaceOffsets[e]; }
    std::uint32_t edgeFaceEnd(std::uint32_t e) const { return mEdgeFaceOffsets[e + 1]; }
    std::uint32_t edgeFace(std::uint32_t i) const { return mEdgeFaces[i]; }
    /// @brief Triangles incident to vertex @p v.
    std::uint32_t vertexFaceBegin(std::uint32_t v) const { return mVertexFaceOffsets[v]; }
    std::uint32_t vertexFaceEnd(std::uint32_t v) const { return mVertexFaceOffsets[v + 1]; }
    std::uint32_t vertexFace(std::uint32_t i) const { return mVertexFaces[i]; }

    /// @name Outgoing half-edges ("slots") of a vertex.
    /// @{
    std::uint32_t slotBegin(std::uint32_t v) const { return mSlotOffsets[v]; }
    std::uint32_t slotEnd(std::uint32_t v) const { return mSlotOffsets[v + 1]; }
    std::uint32_t slotTarget(std::uint32_t s) const { return mSlotTarget[s]; }
    std::uint32_t slotEdge(std::uint32_t s) const { return mSlotEdge[s]; }
    /// @brief The opposite half-edge (target → origin).
    std::uint32_t slotTwin(std::uint32_t s) const { return mSlotTwin[s]; }
    /// @brief Polar angle of the half-edge in its origin's 1-ring, radians (see class doc).
    double slotAngle(std::uint32_t s) const { return mSlotAngle[s]; }
    /// @brief Total polar angle around the origin of the slots of @p v (2π unless boundary).
    double ringAngle(std::uint32_t v) const { return mRingAngle[v]; }
    /// @brief Slot of the half-edge a → b, or kNone if they are not adjacent.
    std::uint32_t findSlot(std::uint32_t a, std::uint32_t b) const;
    /// @}

    /// @name The polygon edge graph (see class doc).
    /// @{
    /// @brief False only for a diagonal of the fan triangulation that is no input polygon's side.
    bool isPolygonEdge(std::uint32_t e) const { return mEdgeIsSide.empty() || mEdgeIsSide[e] != 0; }
    /// @brief Number of edges that are diagonals only (0 for a triangle mesh).
    std::size_t diagonalCount() const { return mDiagonals; }
    /// @brief Polar angle of slot @p s in its origin's polygon 1-ring, radians, built from the
    /// polygons' corner angles by the same rules as slotAngle() (equal to it on a triangle
    /// mesh); NaN for the slots of a diagonal.
    double polygonSlotAngle(std::uint32_t s) const { return mPolySlotAngle.empty() ? mSlotAngle[s] : mPolySlotAngle[s]; }
    /// @brief Total polar angle of the polygon 1-ring of @p v (2π unless boundary).
    double polygonRingAngle(std::uint32_t v) const { return mPolyRingAngle.empty() ? mRingAngle[v] : mPolyRingAngle[v]; }
    /// @}

    /// @brief Mean edge length (model units); 0 for a mesh without edges.
    double meanEdgeLength() const;

private:
    std::vector<Vec3> mPositions;
    std::vector<std::array<std::uint32_t, 3>> mTriangles;
    std::vector<std::uint32_t> mSourceFace;
    std::vector<std::array<std::uint32_t, 3>> mFaceEdges;
    std::vector<Vec3> mFaceNormals, mVertexNormals, mEdgeNormals;
    std::vector<std::array<std::uint32_t, 2>> mEdges;
    std::vector<std::uint32_t> mEdgeFaceOffsets, mEdgeFaces;
    std::vector<std::uint32_t> mVertexFaceOffsets, mVertexFaces;
    std::vector<std::uint32_t> mSlotOffsets, mSlotTarget, mSlotEdge, mSlotTwin;
    std::vector<double> mSlotAngle, mRingAngle;
    // Polygon edge graph; all empty when no input polygon has a diagonal.
    std::vector<std::uint8_t> mEdgeIsSide;
    std::size_t mDiagonals = 0;
    std::vector<double> mPolySlotAngle, mPolyRingAngle;
};

} // namespace quadcrust::geodesy
