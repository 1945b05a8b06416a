// SPDX-License-Identifier: MPL-2.0
/// @file stvd_core.h
/// @brief Internal: the one Short-Term Vector Dijkstra (thesis 9.6; Campen, Heistermann,
/// Kobbelt, "Practical Anisotropic Geodesy", SGP 2013) that surface STVD (stvd.cpp, on the edge
/// graph of a polygon mesh) and the crust's 3D STVD (crust_distance.cpp, on a regular grid of
/// voxel corners, 9.6.2) both run: the distance update over the chain of a node's last k
/// predecessor edges, and the relaxation of a settled node's neighbours.
///
/// The core is a template over a graph adaptor; what differs between the domains lives there.
/// A type G models the adaptor when, for `const G g`:
/// - `G::Node`: node index (unsigned integer); `G::Step`: a directed edge v → w as the graph
///   names it (cheap to copy); `G::Link`: what a node keeps of the edge it was reached by, with
///   the sentinel `G::kNoLink` ("a source, or not reached yet").
/// - `g.forEachStep(v, f)`: calls `f(Node w, const Step& s)` for every neighbour w of v.
/// - `g.stepLength(s)`: ℓ_g of the single edge s (Dijkstra's weight; the i = 1 candidate, so
///   k = 1 is exactly Dijkstra).
/// - `g.link(s)`: the link stored at w when w's distance comes from s = (v → w);
///   `g.linkOrigin(l)`: the predecessor node it names.
/// - `g.chain(k)`: a `G::Chain` of capacity k that holds an edge chain c_0 ← c_1 ← … ← c_i
///   unfolded into a common frame (the plane for surfaces, lengths and 1-ring angles preserved;
///   ℝ³ itself for grids) and measures its sum vector E with the graph's norm:
///   `start(const Step& s)` begins the chain w = c_0 ← c_1 = v, `extend(Link l)` appends the edge
///   from c_j to c_{j-1} given by c_{j-1}'s link l, `measure()` returns ℓ_g(E).
///
/// The driver (priority queue, seeds, progress) stays with each caller: the surface one shares
/// it with edge Dijkstra so that k = 1 reproduces Dijkstra bit for bit, the crust one with Fast
/// Marching. Both settle nodes in (distance, node index) order, so the core sees the same
/// sequence either way.
#pragma once

#include <cassert>
#include <cstddef>
#include <vector>

namespace quadcrust::geodesy::detail {

/// @brief Per-search STVD state over graph adaptor @p Graph (see file comment): the
/// predecessor links (the implicit short-term memory of 9.6: chains are gathered by a short
/// back-trace) and the chain being measured.
template <class Graph>
class StvdCore {
public:
    using Node = typename Graph::Node;
    using Step = typename Graph::Step;
    using Link = typename Graph::Link;

    /// @param nodeCount number of nodes of @p g; @param k memory depth (edges per chain, ≥ 1)
    StvdCore(const Graph& g, std::size_t nodeCount, int k)
        : mGraph(g), mK(k), mLink(nodeCount, Graph::kNoLink), mChain(g.chain(k))
    {
        assert(k >= 1);
    }

    /// @brief update_dist(v, w) of 9.6 for the step @p s = (v → w), v settled at @p dv:
    /// min over i = 1..k of dist(w.pred^i) + ℓ_g(Σ_{j ≤ i} e_j) with w.pred = v, the chain
    /// ending early at a source. @p dist is `double(Node)`, the (final) distance of a chain node.
    template <class Dist>
    double updateDist(Node v, double dv, const Step& s, const Dist& dist)
    {
        double best = dv + mGraph.stepLength(s);
        if (mK == 1 || mLink[v] == Graph::kNoLink) return best;
        mChain.start(s);
        Node cur = v;
        for (int i = 2; i <= mK; ++i) {
            // Chain nodes are all final: a link only ever names a node settled before.
            const Link l = mLink[cur];
            if (l == Graph::kNoLink) break;
            mChain.extend(l);
            cur = mGraph.linkOrigin(l);
            const double cand = dist(cur) + mChain.measure();
            if (cand < best) best = cand;
        }
        return best;
    }

    /// @brief Relaxes the neighbours of the just settled node @p v (distance @p dv): for each
    /// neighbour w with `!isFinal(w)`, `offer(w, updateDist(...), v)` proposes the candidate and
    /// returns whether it lowered w's distance; if so w's predecessor becomes v.
    template <class IsFinal, class Dist, class Offer>
    void relax(Node v, double dv, const IsFinal& isFinal, const Dist& dist, Offer&& offer)
    {
        mGraph.forEachStep(v, [&](Node w, const Step& s) {
            if (isFinal(w)) return;
            if (offer(w, updateDist(v, dv, s, dist), v)) mLink[w] = mGraph.link(s);
        });
    }

private:
    const Graph& mGraph;
    int mK;
    std::vector<Link> mLink;
    typename Graph::Chain mChain;
};

} // namespace quadcrust::geodesy::detail
