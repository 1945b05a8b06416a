// SPDX-License-Identifier: MPL-2.0
/// @file quad_extraction.h
/// @brief The semi-regular quad mesh of a layout (thesis 6.7): m × n quads per patch,
/// conforming between neighbours, placed on the surface.
///
/// Connectivity comes from the layout graph alone, so it is right by construction: every
/// patch is an m × n grid; opposite arcs of a patch, and so whole chords of patches, share one
/// count m = round(mean arc length of the chord / q) ≥ 1 (6.7, with the chord's mean where the
/// thesis rounds each patch's parametric size up); grid points on an arc and at a node belong
/// to every patch that meets there. The mesh is all quads, closed where the surface is, and
/// has the Euler characteristic N − A + P = χ of the layout.
///
/// Geometry: nodes at their vertices; every arc's face chain (node → face centres → node)
/// straightened on the surface by curve shortening with its ends held (coarse to fine, each
/// point moved to its neighbours' midpoint and projected back), its grid points at equal arc
/// length. Patch interiors by transfinite (Coons) interpolation of their four arcs, projected,
/// then smoothed by Laplacian steps with projection. Projection descends from the face of a
/// neighbouring or previous point over faces sharing a vertex, so points keep to their
/// patch's sheet. Arcs whose loop segment runs along other loops over its whole length have no
/// face chain; they get one through a crossing edge of their loop.
///
/// Surfaces with boundary: a boundary arc's polyline is the mesh boundary between its two
/// nodes' vertices, through the end of its curve (not straightened: it must stay on the
/// boundary), so the grid points of a patch side on the boundary lie on the mesh boundary and
/// the quad mesh has one boundary loop per boundary loop of the surface. A patch beside the
/// boundary may hold far more area than its arcs suggest (a bowl whose rim is the boundary):
/// its flood fill is checked for leaks in its chart (interior parametric area against the
/// corners' rectangle) instead of by area. Boundary vertices of the input get their patch and
/// (u, v) from the patch beside them whose chart holds them.
///
/// Limits: this does not read the patches from the global parameterisation (6.4.2) — on our
/// meshes that map still folds on most models — so quads are aligned only through the layout's
/// arcs; large patches that wrap round a bend get quads facing the wrong way where the
/// smoothing pulls them across (counted in LayoutQuadMesh::flippedQuads).
#pragma once

#include "layout/surface_domain.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace quadcrust::layout {

struct AlignedParam;
struct DualLoop;
struct QuadLayoutGraph;
class TriangleMeshDomain;

/// @brief A quad mesh.
struct QuadMesh {
    std::vector<Vec3> positions;                      ///< model units
    std::vector<std::array<std::uint32_t, 4>> quads;  ///< counter-clockwise seen from outside
    std::vector<std::uint32_t> quadPatch;             ///< per quad: its layout patch
};

/// @brief The default quad edge length of a mesh: √(area / 4000), about 4000 quads.
double defaultQuadSize(const TriangleMeshDomain& domain);

/// @brief Options for extractQuadMesh().
struct QuadMeshOptions {
    /// Target quad edge length q (model units); 0 = √(area / 4000), about 4000 quads.
    double quadSize = 0;
    /// Laplacian smoothing steps of the patch interiors (each followed by projection).
    int smoothingSteps = 20;
    /// Curve-shortening steps of every arc per resolution level (its face chain straightened
    /// on the surface).
    int arcSmoothingSteps = 32;
    /// > 0: a chord's quad count is the side of its patches in the parameterisation's charts
    /// divided by this (parametric units), rounded (at least 1), where a chart holds it; else
    /// from the arcs' lengths on the surface. The quad size in parametric units with
    /// LayoutEmbeddingOptions::integerSize, whose sizes are whole multiples of it.
    double parametricUnit = 0;
};

/// @brief The quad mesh and what it took.
struct LayoutQuadMesh {
    QuadMesh mesh;
    double quadSize = 0;            ///< q used
    std::string failure;            ///< why there is no mesh (empty on success): an invalid layout
    /// Quads facing against the surface beneath them (diagonals' normal · face normal < 0).
    std::size_t flippedQuads = 0;
    std::size_t degenerateQuads = 0; ///< quads of zero area (thin regions of the layout)
    /// Arcs without a face chain (their segment runs along other loops), routed through a
    /// crossing edge of their loop found here.
    std::size_t arcsWithoutChain = 0;
    std::size_t patchesFromParameterisation = 0; ///< patches whose interior came from their chart
    /// Patches whose transfinite grid left quads facing against the surface and a Tutte map of
    /// their faces onto the square left fewer.
    std::size_t patchesFromTutte = 0;
    std::size_t arcsFromParameterisation = 0;    ///< arcs whose points came from a patch chart
    /// Boundary arcs whose polyline is the mesh boundary between their nodes (the others of
    /// them, whose nodes are not boundary vertices round their curve's end, use their chain).
    std::size_t arcsAlongBoundary = 0;
    /// Per mesh vertex: its patch (the patch whose faces between the arcs hold it, else the
    /// nearest such vertex's; kNoIndex only on a mesh without patches).
    std::vector<std::uint32_t> vertexPatch;
    /// Per mesh vertex: (u, v) ∈ [0, 1]² in its patch (u along the patch's first arc): from the
    /// patch's chart where its grid came from it, else (transfinite or Tutte grids, and faces
    /// along arcs) by inverting the bilinear map of the grid quad nearest to the vertex;
    /// (−1, −1) only on a mesh without patches.
    std::vector<std::array<double, 2>> vertexUV;
};

/// @brief Builds the quad mesh of a valid layout.
/// @param domain the mesh the layout lives on (DualLoopLayout::domain())
/// @param loops the dual loops the layout was primalised from (for arcs without a face chain)
/// @param nodeCell per node its vertex (LayoutEmbedding::nodeCell), or empty for stage 2's
/// @param arcChain per arc its face chain (LayoutEmbedding::arcChain; an empty entry or an empty
/// list: the stage-2 chain)
/// @param param the layout-constrained parameterisation (LayoutEmbedding::param), or null
LayoutQuadMesh extractQuadMesh(const TriangleMeshDomain& domain, const QuadLayoutGraph& graph,
                               const std::vector<DualLoop>& loops, const std::vector<std::uint32_t>& nodeCell = {},
                               const std::vector<std::vector<std::uint32_t>>& arcChain = {},
                               const AlignedParam* param = nullptr, const QuadMeshOptions& opts = {});

/// @brief The polyline of an arc: its first node, the centres of its chain's faces, its second
/// node (node positions as extractQuadMesh() places them); with @p loops, a boundary arc's is
/// the mesh boundary between its nodes, as extractQuadMesh() uses it (O(mesh) per call).
std::vector<Vec3> arcPolyline(const TriangleMeshDomain& domain, const QuadLayoutGraph& graph, std::size_t arc,
                              const std::vector<std::uint32_t>& nodeCell = {},
                              const std::vector<std::vector<std::uint32_t>>& arcChain = {},
                              const std::vector<DualLoop>* loops = nullptr);

} // namespace quadcrust::layout
