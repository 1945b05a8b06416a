// SPDX-License-Identifier: MPL-2.0
/// @file separation.h
/// @brief Separation indicators for singularity pairs and heuristic I (thesis 5.1.5, 5.2.2,
/// [CBK12]): one shortest mesh-edge path per pair of singularities stands for the homotopy
/// class of its connections; a loop is taken to cut the class if it crosses the path an odd
/// number of times, or an even number (≥ 2) of times on more than one of the path's four
/// pre-images on M4.
///
/// Scope: on genus 0 (sphere or disc) the one class per pair is all there is. On higher genus
/// the 2g further classes per pair from the adapted homotopy basis [EW05] are not built here
/// (SeparationIndicators::complete is false there), nor are the self-pairs; the stage 2 driver
/// (dual_loop_layout.h) reaches disc regions through post-validation instead.
#pragma once

#include "layout/dual_loops.h"
#include "layout/singularities.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace quadcrust::layout {

class TriangleMeshDomain;

/// @brief A path of mesh vertices (cells) from singularity @p a to singularity @p b.
struct SeparationIndicator {
    std::uint32_t a = kNoIndex, b = kNoIndex; ///< cells of the two singularities
    std::vector<std::uint32_t> cells;         ///< a, …, b; inner vertices are regular
};

/// @brief Heuristic I's view of one loop against one indicator.
struct CutEstimate {
    int crossings = 0;         ///< transversal crossings on the surface
    int preimagesCrossed = 0;  ///< distinct M4 pre-images of the indicator the loop crosses
    bool cut = false;          ///< odd crossings, or even with more than one pre-image crossed
};

/// @brief The indicators of a set of singularities, with the base-mesh connectivity needed to
/// count crossings.
class SeparationIndicators {
public:
    /// @brief One indicator per unordered pair of @p nodes: a shortest path (Euclidean edge
    /// lengths, Dijkstra) that passes no other singularity.
    SeparationIndicators(const TriangleMeshDomain& domain, const std::vector<Singularity>& nodes);
    ~SeparationIndicators();
    SeparationIndicators(const SeparationIndicators&) = delete;
    SeparationIndicators& operator=(const SeparationIndicators&) = delete;

    const std::vector<SeparationIndicator>& indicators() const;
    /// @brief True if the indicators cover every homotopy class they should (genus 0).
    bool complete() const;

    /// @brief Heuristic I for @p loop (built by @p builder on the same domain) against
    /// indicator @p i. A hand-made indicator can be given instead of an index.
    CutEstimate estimateCut(const DualLoopBuilder& builder, const DualLoop& loop, std::size_t i) const;
    CutEstimate estimateCut(const DualLoopBuilder& builder, const DualLoop& loop,
                            const SeparationIndicator& indicator) const;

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
