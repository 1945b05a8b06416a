// SPDX-License-Identifier: MPL-2.0
/// @file dual_loops.h
/// @brief Loop construction for dual-loops quad layouts (thesis 5.1.4, 5.2.1; Campen, Bommes,
/// Kobbelt, "Dual Loops Meshing", SIGGRAPH 2012 [CBK12]): c_α-minimal admissible loops found by
/// anisotropic front propagation (STVD on the k-disc meta-graph) on the covering M4, never
/// crossing previously accepted loops on M2 but free to run along them ("whiskers"), with local
/// self-intersections on M2 resolved by cut-and-reconnect.
///
/// A loop is a closed cycle of mesh vertices, consecutive ones joined by a mesh edge, lifted to
/// M4: each vertex carries the M4 vertex (and its M2 image) it passes through, which fixes the
/// cross direction the loop follows there. The cost of a step at angle φ to the lifted direction
/// is length·√(cos²φ + α² sin²φ), and only steps with |φ| ≤ maxDeviationDeg are admissible.
/// Loops avoid branch points (singular vertices) of the covering.
#pragma once

#include "layout/covering.h"
#include "layout/surface_domain.h"

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::geodesy {
class SurfaceMesh;
}

namespace quadcrust::layout {

struct CrossField;
class TriangleMeshDomain;

/// @brief Options for DualLoopBuilder.
struct DualLoopOptions {
    /// Anisotropy of the loop measure c_α (≥ 1): 1 gives field-oblivious geodesics, ∞ pure
    /// field tracing; the thesis finds about 30 a good balance.
    double alpha = 30;
    /// STVD chain depth of the meta-graph (thesis: 4 suffices for loops).
    int k = 4;
    /// Half-angle of the admissible sector around the lifted direction (degrees, (0, 90)).
    double maxDeviationDeg = 45;
    /// Forbid crossing accepted loops on M2 (the whisker flags). Off only to show in tests that
    /// the constraint is what keeps loops apart.
    bool forbidCrossings = true;
    /// Cost factor (≥ 1) of steps over mesh edges that accepted loops already run along (on
    /// M): such a step costs this many times its c_α. Running along a loop stays allowed
    /// (5.1.4), but where the field makes loops converge, the cheapest loop would share edges
    /// with an accepted one, and the thin strip between them becomes a region without faces
    /// (a layout node with no face, extra patches). 1 = the plain c_α measure (the default).
    /// Measured with 2 on the shared models (table test of layout_stage2_test, against 1):
    /// rocker-arm 195 → 132 patches and 50 → 4 faceless nodes, fertility 3 → 0 faceless at 97
    /// patches, joint 49 → 20 patches, 3holes, block, joint_42k unchanged, casting 456 → 348;
    /// but 10–95% more propagations (candidates along a newly accepted loop are rebuilt), and
    /// casting.off needs a refinement with it (1355 propagations on 40K faces against 693 on
    /// 10K): stage 2 took 0.1–1.5x the time of factor 1 on joint, fandisk, fertility,
    /// rocker-arm, but 7–9x on casting, so it is not the default yet. 3 gave more patches on
    /// fertility (119).
    double alongLoopCostFactor = 1;
    /// Sharp feature curves (thesis 5.3): mesh edges whose dihedral angle reaches this many
    /// degrees (sharpFeatureLinks()) are lifted to the M4 sheets whose direction runs along
    /// them, and no loop may cross those lifts on M2, as if they were accepted loops. Loops on
    /// the other sheet cross features (at right angles), loops on this one may run along them
    /// but not pass over them at a grazing angle, so every feature keeps to a dual corridor
    /// where a separatrix can follow it. The cross field must align to the same features
    /// (CrossFieldOptions::featureAngleDeg). 0 = none.
    double featureAngleDeg = 0;
    /// Closing meta-edges tried, cheapest first, until one gives a valid loop.
    int maxClosingCandidates = 256;
    ProgressSink* progress = nullptr;
};

/// @brief One vertex of a loop.
struct LoopVertex {
    std::uint32_t cell = kNoIndex;   ///< base mesh vertex (TriangleMeshDomain cell)
    std::uint32_t m4Vertex = kNoIndex; ///< vertex of the M4 covering mesh
    std::uint32_t m2Vertex = kNoIndex; ///< its image on the M2 covering mesh
    Vec3 position{};                 ///< model units
};

/// @brief A closed loop (vertices[0] is the start, the edge back to it is implied) or, on a
/// surface with boundary, an open boundary-to-boundary curve (thesis 5.3): vertices[0] and
/// vertices.back() are boundary vertices, every other vertex is interior, and no edge joins
/// the ends. Curves and loops never pass a boundary vertex otherwise, and no two curves end at
/// the same boundary vertex.
struct DualLoop {
    std::vector<LoopVertex> vertices;
    bool found = false;              ///< false: no admissible loop through the start
    bool open = false;               ///< a boundary-to-boundary curve
    /// @brief Mesh edges of the loop: n for a closed loop (the last back to the first), n − 1 open.
    std::size_t edgeCount() const { return open ? (vertices.empty() ? 0 : vertices.size() - 1) : vertices.size(); }
    /// @brief The vertex after @p i along edge i (i < edgeCount()).
    const LoopVertex& edgeEnd(std::size_t i) const { return vertices[i + 1 == vertices.size() ? 0 : i + 1]; }
    /// What the propagation minimised (model units): c_α, with steps along accepted loops
    /// scaled by DualLoopOptions::alongLoopCostFactor.
    double cost = std::numeric_limits<double>::infinity();
    /// c_α of the propagation's meta-edges without that factor (model units).
    double alphaCost = std::numeric_limits<double>::infinity();
    /// Edges of the loop (on M) that loops accepted before it was built already run along.
    int sharedEdges = 0;
    double length = 0;               ///< Euclidean length of the polyline (model units)
    int reconnections = 0;           ///< self-intersections on M2 resolved by cut-and-reconnect
    int lassosRemoved = 0;           ///< repeated M4 vertices cut out
    /// Closing meta-edges tried before this loop was valid (1: the propagation's own answer;
    /// more: cheaper closings were rejected by the final checks on M2).
    int closingsTried = 0;
};

/// @brief The feature curves a builder keeps loops from crossing (DualLoopOptions::featureAngleDeg).
struct FeatureCurveStats {
    std::size_t edges = 0;          ///< sharp mesh edges
    /// Sharp edges along no direction of the field on either side (within 20°): not lifted.
    std::size_t unalignedEdges = 0;
    /// Curves on M2: maximal chains of lifted edges, ending where the lift turns to another
    /// sheet (a corner of the feature), branches, or meets a branch point.
    std::size_t curves = 0;
};

/// @brief Builds loops one after the other on one domain and field ("prepare once, query
/// many": the coverings, the M4 meta-graph and its static constraints are built once).
///
/// Thread safety: build() is const and may run concurrently; accept() may not.
class DualLoopBuilder {
public:
    /// @param domain, field must outlive the builder
    /// @throw InputError for invalid options (alpha < 1, k < 1, deviation outside (0, 90))
    DualLoopBuilder(const TriangleMeshDomain& domain, const CrossField& field, const DualLoopOptions& opts = {});
    ~DualLoopBuilder();
    DualLoopBuilder(const DualLoopBuilder&) = delete;
    DualLoopBuilder& operator=(const DualLoopBuilder&) = delete;

    /// @brief The M4 vertex over @p cell carrying sheet @p sheet of sample @p sample (a
    /// triangle incident to the cell); kNoIndex if the sample does not touch the cell.
    std::uint32_t m4Vertex(std::uint32_t cell, std::uint32_t sample, int sheet) const;
    /// @brief The M4 vertex over the same mesh vertex with the opposite direction (sheet + 2).
    std::uint32_t reversedM4Vertex(std::uint32_t m4Vertex) const;
    /// @brief Whether an M4 vertex is a branch point (over a singularity).
    bool isBranchPoint(std::uint32_t m4Vertex) const;

    /// @brief The c_α-minimal admissible loop from M4 vertex @p start back to it that crosses
    /// no accepted loop on M2 and has no transversal self-intersection on M2.
    DualLoop build(std::uint32_t start) const;

    /// @brief Lifts a closed cycle of mesh vertices (consecutive ones adjacent, the last one
    /// adjacent to the first) to M4 starting at M4 vertex @p start over cells[0]; not found if
    /// the lift does not close (the cycle has non-trivial monodromy) or runs into a branch point.
    DualLoop liftCycle(std::uint32_t start, const std::vector<std::uint32_t>& cells) const;

    /// @brief The local repairs build() applies to a propagated loop, on their own: sub-loops
    /// between two visits of the same M4 vertex are cut out (keeping the part through the first
    /// vertex), then transversal self-crossings on M2 are resolved by cut-and-reconnect: the part
    /// between the two passes is reversed, on the opposite M4 sheets, so the passes only graze.
    /// The M2 image keeps its edges. Not found if the result is not a closed cycle.
    DualLoop repairOnM2(const DualLoop& loop) const;

    /// @brief Adds a loop to the arrangement: later loops may run along it but not cross it on M2.
    /// Meta-edges whose chains cross it are forbidden from then on; chains that start on it
    /// are checked against the side the front arrived from (two whisker flags per loop).
    /// Steps over its mesh edges cost DualLoopOptions::alongLoopCostFactor times more.
    /// @throw InputError if the loop is not found, not a closed cycle of adjacent M4 vertices,
    /// or repeats an M4 vertex; RuntimeError if more than 32 loops would pass one M4 vertex
    /// (the flags of a front vertex are 64 bits)
    void accept(const DualLoop& loop);
    const std::vector<DualLoop>& accepted() const;

    /// @brief Transversal crossings on M2 between two loops: shared stretches (the loops may
    /// run along each other) count once if the second loop enters and leaves on different
    /// sides of the first. @p a may graze itself on M2 (pass a vertex twice): each pass counts
    /// as a curve of its own.
    int crossingsOnM2(const DualLoop& a, const DualLoop& b) const;
    /// @brief Transversal crossings of @p loop with the lifted feature curves on M2 (0 for every
    /// loop build() returns).
    int featureCrossingsOnM2(const DualLoop& loop) const;
    const FeatureCurveStats& featureCurves() const;

    /// @name Lifted paths (the additional loops of thesis 5.3)
    /// @{
    /// @brief The two lifts to M2 of a path of mesh vertices (consecutive ones adjacent, none a
    /// branch point or on the boundary): M2 vertex sequences, one from each M2 vertex over
    /// cells[0]. Both empty if the path is empty or the lift breaks off.
    std::array<std::vector<std::uint32_t>, 2> liftPathToM2(const std::vector<std::uint32_t>& cells) const;
    /// @brief Transversal crossings of @p loop across an open path on M2 (from liftPathToM2()).
    int crossingsOnM2(const std::vector<std::uint32_t>& m2Path, const DualLoop& loop) const;
    /// @brief The M4 vertices over M2 vertex @p m2Vertex (two; one over a branch point).
    std::vector<std::uint32_t> m4VerticesOver(std::uint32_t m2Vertex) const;
    /// @}
    /// @brief Edges of @p loop (on M) that accepted loops run along.
    int sharedEdges(const DualLoop& loop) const;
    /// @brief Transversal self-crossings of a loop on M2 (passes through the same M2 vertex).
    int selfCrossingsOnM2(const DualLoop& loop) const;

    const BranchedCovering& m4() const;
    const BranchedCovering& m2() const;
    /// @brief Number of meta-edges of the M4 meta-graph, and how many are forbidden
    /// (branch points, the sector constraint, and crossings of accepted loops).
    std::size_t metaEdgeCount() const;
    std::size_t forbiddenMetaEdgeCount() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

namespace detail {
/// @brief Side of neighbour @p y of vertex @p x with respect to a curve running
/// prev → x → next on a consistently oriented mesh (counter-clockwise ring order): +1 left,
/// −1 right, 0 if y is prev or next or not a neighbour. Shared by the loop and indicator
/// crossing counts.
int sideOfCurve(const geodesy::SurfaceMesh& mesh, std::uint32_t x, std::uint32_t prev, std::uint32_t next,
                std::uint32_t y);
} // namespace detail

} // namespace quadcrust::layout
