// SPDX-License-Identifier: MPL-2.0
/// @file stvd_meta_graph.h
/// @brief STVD on a precomputed meta-graph of k-disc edge chains (thesis 5.2.1): every chain of
/// up to k mesh edges becomes one meta-edge weighted by the STVD chain measurement, and the
/// propagation reduces to Dijkstra on that graph. The graph is exposed so that callers (the dual
/// loops of stage 2) can forbid meta-edges, scale their costs, and carry per-vertex flags such
/// as loop whiskers.
#pragma once

#include "geodesy/surface_distance.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace quadcrust::geodesy {

/// @brief Bit flags a front vertex carries (e.g. two whisker flags per existing loop).
using VertexFlags = std::uint64_t;

/// @brief Hooks of one meta-graph propagation.
struct MetaGraphQuery {
    /// Called before relaxing meta-edge @p metaEdge out of a final vertex whose flags are
    /// @p from; returns false to forbid the step. @p to starts as @p from and becomes the flags
    /// of the target if the step improves it. Empty: every non-forbidden step is allowed.
    std::function<bool(std::uint32_t metaEdge, VertexFlags from, VertexFlags& to)> transition;
    /// Flags of the sources (empty: all zero; else one per source).
    std::vector<VertexFlags> sourceFlags;
    /// Called once per vertex as it is settled, in settling order (before its meta-edges are
    /// relaxed), with its final distance, predecessor meta-edge (kNone for a source) and flags;
    /// returns true to stop the propagation there, e.g. once the caller has what it searched for.
    /// After a stop only the vertices settled up to then hold final values in the result.
    /// Empty: the propagation settles every reachable vertex.
    std::function<bool(std::uint32_t v, double distance, std::uint32_t predecessorMetaEdge, VertexFlags flags)> settled;
};

/// @brief Distances plus the meta-graph propagation tree and the flags each vertex ended with.
struct MetaGraphResult : SurfaceDistanceResult {
    std::vector<std::uint32_t> predecessorMetaEdge; ///< kNone for sources and unreached vertices
    std::vector<VertexFlags> flags;
};

/// @brief The meta-graph of all k-disc edge chains of a SurfaceMesh under a norm.
///
/// Which chains: for each end vertex d, every chain d = c_0 ← c_1 ← … ← c_i (i ≤ k) whose
/// vertex c_j lies in the j-th ring of d, i.e. hop-shortest chains; these are the "k-disc
/// edges" of thesis Figure 5.7, and they keep the graph size polynomial in k (all simple chains
/// grow like 5^k). Between two vertices only the chain with the smallest measured length is
/// kept, together with its mesh half-edges so a path can be mapped back to mesh edges. For
/// k = 1 the graph is the edge graph with Dijkstra's weights exactly.
class StvdMetaGraph {
public:
    /// @param maxChainEntries refuse (RuntimeError) graphs whose chains would hold more
    ///        half-edge entries than this (4 bytes each), instead of exhausting memory
    /// @throw InputError if k < 1
    StvdMetaGraph(const SurfaceNorm& norm, int k, std::size_t maxChainEntries = std::size_t(1) << 27);

    int k() const { return mK; }
    const SurfaceMesh& mesh() const { return *mMesh; }
    std::size_t metaEdgeCount() const { return mTarget.size(); }

    /// @name Outgoing meta-edges of vertex @p v: ids [edgeBegin(v), edgeEnd(v)), sorted by target.
    /// @{
    std::uint32_t edgeBegin(std::uint32_t v) const { return mOffsets[v]; }
    std::uint32_t edgeEnd(std::uint32_t v) const { return mOffsets[v + 1]; }
    std::uint32_t origin(std::uint32_t e) const { return mOrigin[e]; }
    std::uint32_t target(std::uint32_t e) const { return mTarget[e]; }
    double weight(std::uint32_t e) const { return mWeight[e]; }
    /// @brief Mesh half-edges (SurfaceMesh slots) of the chain in travel order origin → target.
    const std::uint32_t* chainBegin(std::uint32_t e) const { return mChain.data() + mChainOffsets[e]; }
    const std::uint32_t* chainEnd(std::uint32_t e) const { return mChain.data() + mChainOffsets[e + 1]; }
    /// @}

    /// @name Forbidden meta-edges (persist across queries until cleared).
    /// @{
    void setForbidden(std::uint32_t e, bool forbidden)
    {
        mAllowedValid = mAllowedValid && (mForbidden[e] != 0) == forbidden;
        mForbidden[e] = forbidden ? 1 : 0;
    }
    bool forbidden(std::uint32_t e) const { return mForbidden[e] != 0; }
    /// @brief Forbids every meta-edge whose chain uses a mesh edge with a non-zero mask entry.
    /// @param meshEdgeMask one entry per mesh edge (SurfaceMesh edge ids)
    /// @return number of meta-edges newly forbidden
    std::size_t forbidMeshEdges(const std::vector<char>& meshEdgeMask);
    void clearForbidden();
    /// @brief Lists the meta-edges not forbidden, so that propagations scan only those (the
    /// same steps in the same order, hence the same results). Any later change of the
    /// forbidden set drops the list, and propagations scan every meta-edge again until the
    /// next call. Worth it when most meta-edges are forbidden and many propagations follow.
    void listAllowed();
    /// @}

    /// @name Cost factors (persist across queries until cleared): the propagation steps along
    /// meta-edge e at cost(e) = weight(e) · costFactor(e) instead of weight(e), e.g. so that a
    /// caller can make paths along curves it already has dearer without forbidding them.
    /// @{
    /// @brief Sets every meta-edge's factor to the length-weighted mean of @p meshEdgeFactor
    /// over the mesh edges of its chain (Euclidean edge lengths), so a chain that runs along
    /// marked edges for half its length gets half the extra cost.
    /// Repeated calls recompute only the meta-edges over mesh edges whose factor changed.
    /// @param meshEdgeFactor one positive finite entry per mesh edge (SurfaceMesh edge ids);
    ///        1 leaves an edge as it is
    /// @throw InputError for a wrong size or an entry that is not positive and finite
    void setMeshEdgeCostFactors(const std::vector<double>& meshEdgeFactor);
    /// @brief Back to weight(e) for every meta-edge.
    void clearCostFactors();
    double costFactor(std::uint32_t e) const { return mFactor.empty() ? 1.0 : double(mFactor[e]); }
    /// @brief What a propagation step along @p e costs: weight(e) · costFactor(e).
    double cost(std::uint32_t e) const { return mFactor.empty() ? mWeight[e] : mWeight[e] * double(mFactor[e]); }
    /// @}

    /// @brief Dijkstra on the meta-graph from @p sources with step costs cost(e).
    /// @throw InputError for bad sources or a sourceFlags count that differs from the sources
    MetaGraphResult distance(const std::vector<std::uint32_t>& sources, const MetaGraphQuery& query = {},
                             ProgressSink* progress = nullptr) const;

private:
    const SurfaceMesh* mMesh;
    int mK;
    std::vector<std::uint32_t> mOffsets, mOrigin, mTarget, mChainOffsets, mChain;
    std::vector<double> mWeight;
    std::vector<char> mForbidden;
    std::vector<std::uint32_t> mAllowedOffsets, mAllowed; ///< CSR by origin, see listAllowed()
    bool mAllowedValid = false;
    std::vector<float> mFactor; ///< empty: all 1 (no memory for graphs that never set factors)
    std::vector<double> mMeshEdgeFactor; ///< what mFactor was computed from
};

} // namespace quadcrust::geodesy
