// SPDX-License-Identifier: MPL-2.0
/// @file separation.h
/// @brief Separation indicators (SIs) for singularity pairs and heuristic I (thesis 5.1.5,
/// 5.2.2, [CBK12]), with the homotopy classes of heuristic II from the adapted greedy homotopy
/// basis of Erickson and Whittlesey ("Greedy optimal homotopy and homology generators", SODA
/// 2005, [EW05]).
///
/// An SI is a mesh-edge path between two singularities that stands for its homotopy class of
/// connections. Heuristic I: a loop cuts the class if it crosses the path an odd number of
/// times, or an even number (≥ 2) of times on more than one of the path's four pre-images on M4.
///
/// Heuristic II: on genus g the classes of paths a → b are infinitely many; the thesis keeps
/// 2g + 1 per pair and 2g per singularity (the self-pairs H(A, a, a), whose cutting makes
/// regions discs), on the grounds that loops which cut these also cut the classes winding
/// around handles several times. Per pair (a, b), a ≠ b:
/// - class 0: the shortest path (Dijkstra);
/// - classes 1..2g: the tree T of the pair is the shortest-path forest of {a, b} (each vertex
///   hangs in the tree of the nearer singularity) joined along class 0; every edge e = u–v
///   outside T gives the path T(a, u) · e · T(v, b), of length d_a(u) + |e| + d_b(v) where u is
///   on a's side and v on b's, and whose class relative to class 0 is the fundamental cycle of
///   e in T. As in [EW05] (there for loops at one base point, here with the two distance fields
///   of the path ends), the 2g edges left over by a maximum spanning tree of the dual graph
///   weighted by these lengths give the shortest such paths whose classes, relative to class
///   0, are independent (they generate the fundamental group). The spanning tree is found as
///   its matroid dual: edges in increasing length, kept while their cycles are independent in
///   Z/2 homology (the cohomology basis comes from one tree–cotree decomposition per model).
/// Self-pairs: [EW05] itself, rooted at the singularity (2g closed paths a → a).
/// Paths never pass other singularities; where a path would pass through its own end point
/// (a loop at a, then on to b) it steps around it through the 1-ring, which keeps its class.
/// A few classes are missing where a singularity has another one next to it (the step around,
/// or the edges a class needs, would pass the other; the thesis splits such edges first):
/// 31 of 11 448 on fertility.off, all at pairs with such a singularity.
#pragma once

#include "layout/dual_loops.h"
#include "layout/singularities.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace quadcrust::layout {

class TriangleMeshDomain;

/// @brief Which classes SeparationIndicators builds.
struct SeparationOptions {
    /// Heuristic II's classes: 2g per pair from the adapted homotopy basis besides the shortest
    /// path, and 2g per singularity for the self-pairs. Off: one shortest path per pair only
    /// (complete() is then false on genus > 0).
    bool homotopyBasis = true;
    /// The self-pair classes (only with homotopyBasis).
    bool selfPairs = true;
    /// Bytes the indicators may take (the shortest-path trees, then the paths and what the
    /// greedy driver keeps per path), 0 = no limit; the constructor throws MemoryBudgetError
    /// from its estimates before the trees and before the paths are built.
    std::uint64_t memoryBudget = 0;
};

/// @brief A path of mesh vertices (cells) from singularity @p a to singularity @p b.
struct SeparationIndicator {
    std::uint32_t a = kNoIndex, b = kNoIndex; ///< cells of the two singularities (a == b: self-pair)
    std::vector<std::uint32_t> cells;         ///< a, …, b; inner vertices are regular
    /// 0: the shortest path of the pair; k in 1..2g: the path through the k-th generator of the
    /// pair's (or, for a self-pair, the singularity's) greedy homotopy basis, shortest first.
    std::uint32_t homotopyClass = 0;
};

/// @brief Heuristic I's view of one loop against one indicator.
struct CutEstimate {
    int crossings = 0;         ///< transversal crossings on the surface
    /// Distinct M4 pre-images of the indicator the loop crosses, counted where they decide (an
    /// even number of crossings), over crossings alone at their loop vertex: where the path
    /// passes one spot twice (out to a handle and back) the loop crosses both strands at once,
    /// on two sheets, without travelling around anything in between. 0 where not counted.
    int preimagesCrossed = 0;
    bool cut = false;          ///< odd crossings, or even with more than one pre-image crossed
};

/// @brief Where a loop passes, for many SeparationIndicators::estimateCut() calls with one loop:
/// per mesh vertex the loop indices there (a loop may pass a vertex on two sheets).
class LoopCells {
public:
    LoopCells(const DualLoop& loop, std::size_t cellCount);
    const DualLoop& loop() const { return *mLoop; }
    /// @brief First loop index at @p cell, or kNoIndex; next(i) gives the following ones.
    std::uint32_t first(std::uint32_t cell) const { return mFirst[cell]; }
    std::uint32_t next(std::uint32_t i) const { return mNext[i]; }

private:
    const DualLoop* mLoop;
    std::vector<std::uint32_t> mFirst, mNext;
};

/// @brief The indicators of a set of singularities, with the base-mesh connectivity needed to
/// count crossings.
class SeparationIndicators {
public:
    /// @brief The indicators of every unordered pair of @p nodes (and self-pairs, see the file
    /// comment); none passes another singularity. Costs one Dijkstra per singularity, one
    /// tree–cotree decomposition, and O(E log E) per pair.
    /// @throw MemoryBudgetError if the estimate exceeds SeparationOptions::memoryBudget
    SeparationIndicators(const TriangleMeshDomain& domain, const std::vector<Singularity>& nodes,
                         const SeparationOptions& opts = {});
    ~SeparationIndicators();
    SeparationIndicators(const SeparationIndicators&) = delete;
    SeparationIndicators& operator=(const SeparationIndicators&) = delete;

    /// @brief Per pair (in the order of @p nodes, i < j) class 0 then classes 1..2g, then the
    /// self-pairs per singularity.
    const std::vector<SeparationIndicator>& indicators() const;
    /// @brief True if the indicators cover every class heuristic II keeps (2g + 1 per pair and
    /// the self-pairs; on genus 0 the one shortest path per pair).
    bool complete() const;
    /// @brief Genus of the surface (of its components, summed) from the tree–cotree count.
    std::size_t genus() const;

    /// @brief Z/2 homology class of a closed path of mesh vertices (consecutive ones joined by
    /// mesh edges, the last back to the first): its intersection numbers with the 2g cocycles
    /// of the tree–cotree decomposition, bit k of word k / 64. All zero iff the path bounds.
    std::vector<std::uint64_t> homology(const std::vector<std::uint32_t>& closedPath) const;

    /// @brief Heuristic I for @p loop (built by @p builder on the same domain) against
    /// indicator @p i. A hand-made indicator can be given instead of an index, and a prepared
    /// LoopCells instead of the loop (faster for many indicators).
    CutEstimate estimateCut(const DualLoopBuilder& builder, const DualLoop& loop, std::size_t i) const;
    CutEstimate estimateCut(const DualLoopBuilder& builder, const DualLoop& loop,
                            const SeparationIndicator& indicator) const;
    CutEstimate estimateCut(const DualLoopBuilder& builder, const LoopCells& loop,
                            const SeparationIndicator& indicator) const;
    /// @brief Whether @p loop passes a vertex of @p indicator: without that it cannot cut it.
    bool touches(const LoopCells& loop, const SeparationIndicator& indicator) const;

    /// @brief The candidate of indicator @p i (thesis 5.2.2): the c_α-smallest loop through
    /// an inner vertex of the indicator that heuristic I says cuts it, against the builder's
    /// current arrangement. Each vertex is tried on two of its four M4 pre-images (the other two
    /// give the same loops reversed); the propagations run in parallel, the choice (cost, then
    /// vertex order) does not depend on the thread count. Not found if no loop cuts it.
    DualLoop candidate(const DualLoopBuilder& builder, std::size_t i) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace quadcrust::layout
