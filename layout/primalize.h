// SPDX-License-Identifier: MPL-2.0
/// @file primalize.h
/// @brief Layout primalisation (thesis 5.2.3, [CBK12]): the regions of a dual loop arrangement
/// become layout nodes, the loop segments between crossings become arcs (with a chain of mesh
/// faces crossing the segment once), the crossings become patches; with the rotation system
/// and a validity check of conditions (D1)–(D4) of 5.1.1, the four corners of every patch and
/// |N| − |A| + |P| = χ (definitions of 2.1).
///
/// The discrete arrangement: loops run along mesh edges through mesh vertices. Where several
/// loops pass one vertex they are read as chords of the vertex's ring, perturbed apart into
/// general position: two passes cross there if their ends interleave round the ring, and the
/// faces between two passes that only graze stay connected through the vertex. Loops that share mesh edges (running along each other, which the loop builder allows)
/// are ordered side by side from where they part: the thin strips between them are regions of
/// their own or parts of the neighbouring ones. Strands that part on opposite sides at the two
/// ends of a shared run cross once, at the end where their order flips.
///
/// Surfaces with boundary (thesis 2.1, 5.3): open curves end at boundary vertices, one curve
/// per vertex. An open curve's segments include the two from its ends to its first and last
/// crossing; their arcs are boundary arcs. A region on the boundary becomes a boundary node on
/// it; around it the rotation continues across the hole, so the rotation system's faces are
/// the patches and one hole per boundary loop, and |N| − |A| + |P| = χ holds as before.
#pragma once

#include "layout/dual_loops.h"
#include "layout/singularities.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace quadcrust::layout {

class TriangleMeshDomain;

/// @brief A stretch of the surface boundary between two consecutive curve ends along one
/// boundary loop, or a whole boundary loop no curve ends on; it lies in one region.
struct BoundarySegment {
    std::uint32_t region = kNoIndex;
    /// Boundary vertices in order (the surface on the left): from one curve end to the next,
    /// both included; for a whole loop every vertex once.
    std::vector<std::uint32_t> cells;
    bool wholeLoop = false;
    /// Geodesic curvature summed along it (radians; π − the vertex's angle sum per vertex, half
    /// of it at each curve end): how far the boundary turns.
    double turning = 0;
};

/// @brief Regions of a loop arrangement: mesh faces (samples) connected across edges no loop
/// runs along and, at loop vertices, between passes that do not separate them.
struct ArrangementRegions {
    std::vector<std::uint32_t> sampleRegion;  ///< region of every sample (mesh face)
    /// Regions: first those with faces, then thin ones without faces: between loops that run
    /// along each other over whole mesh edges, or at a vertex where bundles of such loops cross.
    std::size_t count = 0;
    std::size_t facedCount = 0;
    /// Per region: indices into the singularity list given, ascending.
    std::vector<std::vector<std::uint32_t>> singularities;
    /// Per region: Euler characteristic of the open region (faces, edges no loop runs along,
    /// vertices no loop passes, and the pieces of loop vertices' discs between passes):
    /// 1 exactly for a disc, 0 for an annulus, less with handles. Boundary edges and vertices
    /// of the surface count as part of the region.
    std::vector<long> euler;
    /// The surface boundary cut at the curve ends (empty on a closed surface), and per region
    /// how many of these segments it holds.
    std::vector<BoundarySegment> boundarySegments;
    std::vector<std::uint32_t> boundarySegmentCount;
    /// Why the arrangement cannot be read (empty if it can): a loop that is not a cycle of
    /// adjacent vertices, passes a singularity, or shares an edge with another pass.
    std::string failure;
};

/// @brief One layout node (a region of the arrangement).
struct LayoutNode {
    std::uint32_t region = kNoIndex;
    /// Representative mesh vertex ν(h): the singularity's cell where the region holds one
    /// (the first if it holds several, which are then merged), else a vertex no loop passes
    /// whose faces all lie in the region; kNoIndex if the region has no such vertex.
    std::uint32_t cell = kNoIndex;
    /// A face of the region next to the representative; kNoIndex for a thin region without
    /// faces (ArrangementRegions::facedCount), whose position is then the middle of an edge
    /// its loops run along or the vertex where they cross.
    std::uint32_t sample = kNoIndex;
    Vec3 position{};                    ///< model units
    std::vector<std::uint32_t> singularities; ///< indices into the singularity list
    /// The region touches the surface boundary: the node lies on it (a corner of the trimmed or
    /// boundary patches there), and singularities in the region are not at the node.
    bool boundary = false;
    int valence = 0;                    ///< arcs at the node (an arc can count twice)
    /// Valence Theorem 5.1.1 predicts for a disc region: 4 − Σ indexQuarters inside.
    int expectedValence = 4;
    /// Rotation system: half-arcs (2·arc + side) at the node, counter-clockwise.
    std::vector<std::uint32_t> rotation;
};

/// @brief One layout arc, dual to a loop segment between two consecutive crossings.
struct LayoutArc {
    std::array<std::uint32_t, 2> nodes{kNoIndex, kNoIndex}; ///< left and right of the segment
    std::uint32_t loop = kNoIndex;
    /// Dual to a segment of an open curve that ends on the surface boundary: a boundary arc,
    /// between two boundary nodes along the boundary (one patch side, the hole on the other).
    bool boundary = false;
    /// Face chain γ(a) from nodes[0]'s representative face to nodes[1]'s, consecutive faces
    /// sharing an edge (or, at a grazing contact, a vertex), crossing the segment once. Empty
    /// when every edge of the segment carries other loops too, or a node has no face.
    std::vector<std::uint32_t> faceChain;
};

/// @brief One layout patch, dual to a crossing of two loop passes.
struct LayoutPatch {
    std::uint32_t cell = kNoIndex;                 ///< mesh vertex where the passes cross
    std::array<std::uint32_t, 2> loops{kNoIndex, kNoIndex};
    std::array<std::uint32_t, 4> corners{};        ///< nodes, counter-clockwise
    std::array<std::uint32_t, 4> arcs{};           ///< arc between corners[k] and corners[k+1]
    /// Whether going from corners[k] to corners[k+1] runs along arcs[k] from its nodes[0] to its
    /// nodes[1] (needed where an arc starts and ends at one node).
    std::array<bool, 4> forward{};
};

/// @brief Result of the validity checks; @c failure names the first failing condition.
struct LayoutValidity {
    bool valid = false;
    std::string failure;
    bool d1Transversal = false;   ///< every crossing is transversal on M and not on M2
    bool d2NoTripleCrossing = false;
    bool d3Valence = false;       ///< every node has an arc, every loop a crossing
    bool d4Discs = false;         ///< every region is a disc (one boundary cycle, Euler)
    bool allPatchesQuads = false; ///< the rotation system's faces are the patches, 4 sides each
    long euler = 0;               ///< |N| − |A| + |P|
    long expectedEuler = 0;       ///< χ of the surface
    /// Nodes whose valence differs from 4 − Σ indexQuarters (Theorem 5.1.1); 0 for an
    /// admissible M2-simple arrangement. Not part of `valid`.
    int valenceMismatches = 0;
};

/// @brief The primal layout graph with its discrete embedding (ν, γ).
struct QuadLayoutGraph {
    ArrangementRegions regions;
    std::vector<LayoutNode> nodes;   ///< one per region, same order
    std::vector<LayoutArc> arcs;
    std::vector<LayoutPatch> patches;
    int mergedSingularities = 0;     ///< singularities sharing a node with another one
    int boundarySingularities = 0;   ///< singularities in regions of boundary nodes
    /// Inner nodes by valence: irregular[v] for v = 0..7 (v = 4 regular; 7 stands for ≥ 7).
    std::array<int, 8> valenceHistogram{};
    /// Boundary nodes by valence (3 is regular there: a straight stretch of boundary; 2 a convex
    /// corner, 4 a concave one); they are not in valenceHistogram.
    std::array<int, 8> boundaryValenceHistogram{};
    LayoutValidity validity;
};

/// @brief The regions of an arrangement of loops on a closed triangle mesh.
ArrangementRegions arrangementRegions(const TriangleMeshDomain& domain, const std::vector<DualLoop>& loops,
                                      const std::vector<Singularity>& singularities);

/// @brief Primalises an arrangement of loops into a layout graph and checks its validity.
/// Never throws on a bad arrangement: the result says what is wrong.
/// @throw InputError if the domain has a boundary (not supported yet)
QuadLayoutGraph primalize(const TriangleMeshDomain& domain, const std::vector<DualLoop>& loops,
                          const std::vector<Singularity>& singularities);

} // namespace quadcrust::layout
