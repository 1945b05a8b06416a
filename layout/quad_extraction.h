// SPDX-License-Identifier: MPL-2.0
/// @file quad_extraction.h
/// @brief Patch charts and the semi-regular quad mesh of a parameterised layout (thesis 6.4.2,
/// 6.7).
///
/// Every patch is read in one chart of the global parameterisation: its seed is a face at the
/// vertex where its two dual loops cross; each corner node's vertex is reached from there by a
/// breadth-first chain of faces inside the corner's region, composing the transitions crossed,
/// which gives the patch's four corners in the seed chart (a rectangle when every arc is
/// constrained). The faces of the patch are then conquered breadth first from the seed,
/// transferring each face's corners into the seed chart (the FIFO transfer of 6.4.2) and
/// keeping the faces whose parametric triangle overlaps the patch's quadrilateral with positive
/// area, which stops the conquest at the patch's iso-line boundaries and keeps it on the
/// patch's sheet round singular corners.
///
/// Quad mesh (6.7): patch p gets m × n quads with m = ⌈w/q⌉, n = ⌈h/q⌉; opposite sides of a
/// patch and so whole chords of patches share their count (the largest extent along the chord),
/// so neighbouring patches conform. Grid points are mapped to the surface through the face of
/// the patch chart that contains them; points on arcs and at nodes are shared between patches.
#pragma once

#include "layout/aligned_param.h"
#include "layout/dual_loops.h"
#include "layout/surface_domain.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadcrust::layout {

struct QuadLayoutGraph;
class TriangleMeshDomain;

/// @brief One patch read in one chart.
struct PatchChart {
    std::uint32_t seed = kNoIndex;          ///< face the chart is that of
    std::array<Vec2, 4> corners{};          ///< corner nodes' (u, v), counter-clockwise as in LayoutPatch
    bool found = false;                     ///< all four corners were reached
    std::vector<std::uint32_t> faces;       ///< faces overlapping the patch
    std::vector<std::array<Vec2, 3>> uv;    ///< their corners in the seed chart
    int m = 0, n = 0;                       ///< quads along corners[0]→[1] and [1]→[2]
};

/// @brief A quad mesh.
struct QuadMesh {
    std::vector<Vec3> positions;                      ///< model units
    std::vector<std::array<std::uint32_t, 4>> quads;  ///< counter-clockwise seen from outside
    std::vector<std::uint32_t> quadPatch;             ///< per quad: its layout patch
};

/// @brief Options for extractLayout().
struct ExtractionOptions {
    /// Target quad edge length q (parametric units = model units at scale 1); 0: no quad mesh.
    double quadSize = 0;
};

/// @brief Patch charts, the face → patch map and the quad mesh.
struct LayoutExtraction {
    std::vector<PatchChart> patches;
    /// Per face: the patch whose quadrilateral holds the face's centroid; kNoIndex if none.
    std::vector<std::uint32_t> facePatch;
    std::size_t uncoveredFaces = 0;      ///< faces no patch holds (0 for an injective map)
    std::size_t multiplyCoveredFaces = 0; ///< faces whose centroid lies in several patches
    std::size_t patchesWithoutCorners = 0;
    QuadMesh quads;
    /// Grid points no face of their patch contains (projected to the nearest face instead).
    std::size_t gridPointsOutside = 0;
    /// Largest distance between the two surface points a shared arc point gets from the two
    /// patches beside it (model units; 0 for a consistent parameterisation).
    double maxSeamGap = 0;
};

/// @brief Reads the patches of @p graph in @p param and builds the quad mesh.
/// @param loops the dual loops the layout was primalised from (they split the patches' crossings)
/// @param nodeCell per node: its vertex (after node optimisation), kNoIndex for nodes without one
LayoutExtraction extractLayout(const TriangleMeshDomain& domain, const AlignedParam& param,
                               const QuadLayoutGraph& graph, const std::vector<DualLoop>& loops,
                               const std::vector<std::uint32_t>& nodeCell,
                               const ExtractionOptions& opts = {});

} // namespace quadcrust::layout
