// SPDX-License-Identifier: MPL-2.0
/// @file dual_loop_layout.h
/// @brief Stage 2 driver (thesis 5.1.5, 5.2.2, 5.2.3; [CBK12]): greedy singularity separation
/// with lazy candidates and maximum-first selection, post-validation by flood fill,
/// primalisation into a layout graph, and removal of loops the valid layout does not need.
///
/// Separation indicators (SIs) are of two kinds here:
/// - pair SIs: a mesh path between two singularities, or from one back to itself
///   (SeparationIndicators, heuristic I). The initial set has, on genus g, 2g + 1 per pair (the
///   shortest path and the classes of the adapted homotopy basis [EW05]) and 2g self-pairs
///   H(A, a, a) per singularity (heuristic II; DualLoopLayoutOptions::indicators), so that
///   singularities close to each other only through a handle are separated too and regions
///   become discs in the greedy steps; post-validation adds a path inside a region that still
///   holds two singularities;
/// - cycle SIs: a closed chain of faces inside a region that is not a disc (a generator of the
///   region's first homology from a tree–cotree decomposition, after Erickson and Whittlesey
///   [EW05]), added by post-validation; a loop cuts it if it crosses it an odd number of times.
///   With the self-pairs they are rarely needed; they are what reaches the disc condition (D4)
///   on a surface without singularities (e.g. a torus).
/// Singularities that no loop can separate (e.g. two on one mesh edge: their SI has no inner
/// vertex to start a loop from) end up merged in one node (QuadLayoutGraph::mergedSingularities);
/// the layout stays valid. The thesis splits such edges first; here the mesh is refined only
/// when the arrangement on the input does not give a valid layout (a mesh too coarse for the
/// loops it needs, e.g. joint.off with 446 faces): 1-to-4 splits with the field carried over
/// (refinement.h), then the stage runs again on the finer mesh.
/// Loops running along accepted loops: the thesis allows it, but where the field makes loops
/// converge the cheapest loop shares mesh edges with an accepted one, and the thin strip
/// between them becomes a region without faces (a node with no face, which stage 3 cannot
/// place, and extra patches). DualLoopOptions::alongLoopCostFactor makes such steps dearer;
/// candidates and cached propagations that run along a newly accepted loop are rebuilt with
/// the new costs, and the maximum-first choice compares plain c_α. If the last attempt is not
/// valid with the factor, it runs once more with plain c_α (DualLoopLayoutStats::plainRetry).
/// @see DualLoopOptions::alongLoopCostFactor for the measured effect on the shared models.
/// Surfaces with boundary (thesis 5.3): loops and boundary-to-boundary curves (DualLoop::open)
/// together; boundary SIs join every pair of boundary loops, and post-validation adds SIs so
/// that every region touches the boundary in one segment at most, turning by about a quarter
/// turn at most. Sharp feature curves (DualLoopOptions::featureAngleDeg) are never crossed on
/// M2; the additional loops of 5.3 are not built.
#pragma once

#include "layout/dual_loops.h"
#include "layout/primalize.h"
#include "layout/separation.h"
#include "layout/singularities.h"

#include <cstddef>
#include <memory>
#include <vector>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::layout {

struct CrossField;
class TriangleMeshDomain;

/// @brief Options for buildDualLoopLayout().
struct DualLoopLayoutOptions {
    DualLoopOptions loops;
    /// The initial pair SIs: with SeparationOptions::homotopyBasis (heuristic II, the default),
    /// 2g + 1 per pair and 2g self-pairs per singularity on genus g, else one shortest path per
    /// pair. Measured on the shared models (patches without → with): joint 49 → 29, bob_small
    /// 11 → 10, casting (genus 9, 120 120 SIs) 456 → 481; block, 3holes, fertility,
    /// rocker-arm unchanged; eight reaches disc regions without post-validation (no cycle SIs).
    /// Stage 2 takes up to 1.7x as long (casting), mostly the cut tests of the extra SIs. The
    /// self-pairs changed no arrangement there (the loops that cut the pair classes cut them).
    SeparationOptions indicators;
    /// Candidate search: front propagations per SI at most (two M4 pre-images per vertex,
    /// the vertices evenly spaced along the SI). 0 = every vertex. On the shared models 16
    /// gives the same layouts as 48 (3holes, block, fertility, rocker-arm) in about 2/3 of
    /// the time: the cheapest cutting loop passes near every vertex of a short SI.
    std::size_t maxStartsPerIndicator = 16;
    /// Post-validation rounds (flood fill, new SIs, further greedy steps); 0 disables it.
    int maxPostValidationRounds = 16;
    /// Step 3 of the greedy algorithm: drop candidates that cross an accepted loop on M2.
    /// Off only to show in tests that M2-simplicity is what makes layouts valid (together
    /// with DualLoopOptions::forbidCrossings = false).
    bool keepArrangementM2Simple = true;
    /// Step 4: an SI no candidate cuts first takes the cheapest loop already propagated (from
    /// the starts of other SIs) that cuts it, and gets its own propagations only if there is none.
    bool reuseCachedLoops = false;
    /// After separation: drop loops (latest first) without which the layout stays valid with no
    /// further merged singularities (fewer patches; see DualLoopLayoutStats::removedLoops).
    bool removeRedundantLoops = true;
    /// On a surface with boundary: one more SI per singularity, its shortest path to the
    /// boundary, and no redundant loop removed that would put a singularity into a boundary
    /// region. Off (the thesis): singularities near the boundary may fall into boundary regions
    /// and become corners on the boundary (QuadLayoutGraph::boundarySingularities). Measured
    /// (patches, singularities in boundary regions, off → on): hemisphere 1, 4 → 5, 0 (the disc
    /// as a centre quad and four round it); block.off with three 5% holes 71, 12 → 115, 3;
    /// 3holes.off with holes 43, 16 → 72, 5; fertility.off with holes 88, 27 → 148, 7.
    bool separateFromBoundary = false;
    /// Additional loops (thesis 5.3), after the redundant ones are removed: at most this many
    /// loops, each cutting on M2 the second lift of a pair SI so far cut on one sheet only, so
    /// that the SI can no longer appear as a separatrix and the irregular nodes connect
    /// differently. 0 (the thesis' default): the layout stays topologically minimal.
    int maxExtraLoops = 0;
    /// Per round, loops are propagated for this many singly-cut SIs (the shortest), from 4
    /// vertices along each one's uncut lift, on both sheets.
    std::size_t extraLoopIndicators = 32;
    /// Upper bound on accepted loops (a guard, not a tuning knob).
    std::size_t maxLoops = 400;
    /// When the arrangement on the input mesh does not give a valid layout (on coarse meshes
    /// admissible loops may not exist between close singularities), the mesh is refined by
    /// 1-to-4 splits with the field carried over (refineForLayout(), same singularities) and
    /// the whole stage runs again, up to this many times. 0 = never refine.
    int maxRefinements = 2;
    /// No refinement that would give more samples (faces) than this: a fine mesh that fails
    /// is not helped by splitting, and every split quadruples the stage's cost.
    std::size_t maxRefinedSamples = 60000;
    /// Bytes the stage may take beyond what the process holds already, 0 = no limit. Before the
    /// coverings and the indicators are built their size is estimated (estimateLoopSearchBytes(),
    /// SeparationOptions::memoryBudget gets the rest); a refinement that would not fit is not
    /// made (DualLoopLayoutStats::refinementOverBudget).
    std::uint64_t memoryBudget = 0;
    /// Progress of the loop phase: separation indicators cut so far out of those known (the
    /// total grows when post-validation adds indicators). Null = none.
    ProgressSink* progress = nullptr;
};

/// @brief Counters and timings of one run (seconds are wall clock).
struct DualLoopLayoutStats {
    std::size_t pairIndicators = 0;     ///< initial pair SIs (all classes)
    std::size_t homotopyIndicators = 0; ///< of these: classes 1..2g of pairs a ≠ b
    std::size_t selfPairIndicators = 0; ///< of these: self-pairs
    std::size_t addedPairIndicators = 0; ///< pair SIs from post-validation
    /// Boundary SIs (thesis 5.3): between pairs of boundary loops, and from post-validation
    /// between two boundary segments of a region or across one that turns too far.
    std::size_t boundaryIndicators = 0;
    std::size_t cycleIndicators = 0;    ///< cycle SIs from post-validation
    /// SIs left uncut because no loop cuts them (of these, how many join two singularities
    /// on one mesh edge: no inner vertex to start a loop from).
    std::size_t hopelessIndicators = 0, adjacentPairIndicators = 0;
    std::size_t candidatesComputed = 0;
    std::size_t propagations = 0;
    int postValidationRounds = 0;
    int refinements = 0;                ///< 1-to-4 refinements of the input before success
    std::size_t removedLoops = 0;       ///< accepted loops dropped as redundant at the end
    /// Additional loops (DualLoopLayoutOptions::maxExtraLoops), and at the end the pair SIs whose
    /// two M2 lifts the loops cut on one sheet only and on both (counted only when extra loops are
    /// asked for and the layout is valid).
    std::size_t extraLoops = 0, singlyCutIndicators = 0, doublyCutIndicators = 0;
    /// The run with DualLoopOptions::alongLoopCostFactor gave no valid layout and the stage
    /// ran once more on the same domain with plain c_α (the result is that run's if it is valid).
    bool plainRetry = false;
    /// A refinement was due but its estimate exceeded DualLoopLayoutOptions::memoryBudget.
    bool refinementOverBudget = false;
    /// Sharp feature curves the loops keep from crossing (DualLoopOptions::featureAngleDeg), and
    /// the crossings of the final loops with them on M2 (0: each feature keeps to a corridor).
    FeatureCurveStats features;
    int featureCrossings = 0;
    /// Over every attempt (refinements included); coverings include the refinement itself,
    /// primalise the redundant-loop pass.
    double secondsCoverings = 0, secondsIndicators = 0, secondsLoops = 0, secondsPrimalise = 0;
};

/// @brief The result: the loop arrangement and its primal layout graph.
///
/// Loops, nodes, arcs and patches refer to the mesh of domain(): the input domain, or its
/// refinement when the input was too coarse (stats.refinements > 0). Singularity indices keep
/// the order of the list given; their cells on the refined mesh are in `singularities`.
struct DualLoopLayout {
    std::vector<DualLoop> loops;       ///< in the order accepted
    QuadLayoutGraph graph;
    DualLoopLayoutStats stats;
    /// Post-validation found every region a disc holding at most one singularity.
    bool separated = false;
    /// The refined domain the layout was built on; null when built on the input domain.
    std::shared_ptr<const TriangleMeshDomain> refined;
    /// The singularities on domain() (the input list, cells moved to the refined mesh).
    std::vector<Singularity> singularities;

    /// @brief The domain the loops and the graph refer to.
    const TriangleMeshDomain& domain(const TriangleMeshDomain& input) const { return refined ? *refined : input; }
};

/// @brief Estimated peak bytes of stage 2 on @p faces faces apart from the separation
/// indicators: the coverings M2 and M4, the meta-graph of the loop search and the propagations
/// the greedy driver keeps. Measured, not derived: peak resident size of
/// `layout --stage connectivity` minus that of `field` on block, fertility, rocker-arm and
/// casting gave 13.6–17 KiB per face once their indicators are taken off.
std::uint64_t estimateLoopSearchBytes(std::size_t faces);

/// @brief Builds the dual loop arrangement for @p singularities (from findSingularities on
/// the same field) and primalises it.
/// @throw InputError for invalid options or a domain with boundary; MemoryBudgetError if the
/// unrefined run's estimate exceeds DualLoopLayoutOptions::memoryBudget
DualLoopLayout buildDualLoopLayout(const TriangleMeshDomain& domain, const CrossField& field,
                                   const std::vector<Singularity>& singularities,
                                   const DualLoopLayoutOptions& opts = {});

} // namespace quadcrust::layout
