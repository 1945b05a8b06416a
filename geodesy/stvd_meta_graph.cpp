// SPDX-License-Identifier: MPL-2.0
/// @file stvd_meta_graph.cpp
/// @brief Meta-graph variant of Short-Term Vector Dijkstra (thesis 5.2.1 on top of 9.6).
#include "geodesy/stvd_meta_graph.h"

#include "geodesy/detail/chain_measure.h"
#include "geodesy/detail/label_setting.h"
#include "io/errors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace quadcrust::geodesy {

StvdMetaGraph::StvdMetaGraph(const SurfaceNorm& norm, int k, std::size_t maxChainEntries)
    : mMesh(&norm.mesh()), mK(k)
{
    if (k < 1) throw InputError("", "STVD depth k must be >= 1, got " + std::to_string(k));
    const SurfaceMesh& mesh = *mMesh;
    const std::size_t nv = mesh.vertexCount();
    // Chain offsets are 32-bit.
    maxChainEntries = std::min<std::size_t>(maxChainEntries, std::numeric_limits<std::uint32_t>::max() - 1);
    const detail::SlotMetric metric(norm);
    detail::ChainUnfolder chain(metric, k);

    struct Candidate {
        std::uint32_t origin;
        double weight;
        std::vector<std::uint32_t> slots; // travel order origin → end
    };
    struct Record {
        std::uint32_t origin, target, chainOffset, chainLength;
        double weight;
    };
    std::vector<Record> records;
    std::vector<std::uint32_t> chainTmp;
    std::vector<int> ring(nv, -1);
    std::vector<std::uint32_t> local(nv, kNone), touched, frontier, nextFrontier;
    std::vector<Candidate> cands;

    for (std::uint32_t d = 0; d < nv; ++d) {
        // === Rings 0..k around d (hop distance)
        touched.assign(1, d);
        ring[d] = 0;
        frontier.assign(1, d);
        for (int r = 1; r <= k && !frontier.empty(); ++r) {
            nextFrontier.clear();
            for (std::uint32_t u : frontier)
                for (std::uint32_t s = mesh.slotBegin(u); s < mesh.slotEnd(u); ++s) {
                    const std::uint32_t x = mesh.slotTarget(s);
                    if (ring[x] >= 0) continue;
                    ring[x] = r;
                    touched.push_back(x);
                    nextFrontier.push_back(x);
                }
            frontier.swap(nextFrontier);
        }

        // === Enumerate ring-monotone chains ending at d, keep the lightest per origin
        cands.clear();
        auto record = [&](std::uint32_t x, double w) {
            if (local[x] == kNone) {
                local[x] = static_cast<std::uint32_t>(cands.size());
                cands.push_back({x, std::numeric_limits<double>::infinity(), {}});
            }
            Candidate& c = cands[local[x]];
            if (!(w < c.weight)) return;
            c.weight = w;
            c.slots.clear();
            for (int j = chain.size() - 1; j >= 0; --j) c.slots.push_back(chain.slot(j));
        };
        auto dfs = [&](auto&& self, std::uint32_t cur, int depth) -> void {
            for (std::uint32_t s = mesh.slotBegin(cur); s < mesh.slotEnd(cur); ++s) {
                const std::uint32_t x = mesh.slotTarget(s);
                if (ring[x] != depth + 1) continue;
                const std::uint32_t travel = mesh.slotTwin(s); // x → cur
                if (depth == 0) chain.start(travel);
                else chain.extend(travel);
                // One edge: Dijkstra's weight exactly, as in plain STVD.
                record(x, depth == 0 ? metric.weight[travel] : chain.measure());
                if (depth + 1 < k) self(self, x, depth + 1);
                chain.pop();
            }
        };
        dfs(dfs, d, 0);

        for (const Candidate& c : cands) {
            if (chainTmp.size() + c.slots.size() > maxChainEntries)
                throw RuntimeError("", "STVD meta-graph with k = " + std::to_string(k) +
                                           " needs more than " + std::to_string(maxChainEntries) +
                                           " chain entries; use a smaller k or plain STVD");
            records.push_back({c.origin, d, static_cast<std::uint32_t>(chainTmp.size()),
                               static_cast<std::uint32_t>(c.slots.size()), c.weight});
            chainTmp.insert(chainTmp.end(), c.slots.begin(), c.slots.end());
        }
        for (std::uint32_t x : touched) {
            ring[x] = -1;
            local[x] = kNone;
        }
    }

    // === CSR by origin; a counting sort keeps targets ascending within each origin
    mOffsets.assign(nv + 1, 0);
    for (const Record& r : records) ++mOffsets[r.origin + 1];
    for (std::size_t v = 0; v < nv; ++v) mOffsets[v + 1] += mOffsets[v];
    const std::size_t ne = records.size();
    mOrigin.resize(ne);
    mTarget.resize(ne);
    mWeight.resize(ne);
    mChainOffsets.assign(ne + 1, 0);
    std::vector<std::uint32_t> order(ne);
    {
        std::vector<std::uint32_t> fill(mOffsets.begin(), mOffsets.end() - 1);
        for (std::uint32_t i = 0; i < ne; ++i) order[fill[records[i].origin]++] = i;
    }
    mChain.reserve(chainTmp.size());
    for (std::size_t e = 0; e < ne; ++e) {
        const Record& r = records[order[e]];
        mOrigin[e] = r.origin;
        mTarget[e] = r.target;
        mWeight[e] = r.weight;
        mChain.insert(mChain.end(), chainTmp.begin() + r.chainOffset,
                      chainTmp.begin() + r.chainOffset + r.chainLength);
        mChainOffsets[e + 1] = static_cast<std::uint32_t>(mChain.size());
    }
    mForbidden.assign(ne, 0);
}

std::size_t StvdMetaGraph::forbidMeshEdges(const std::vector<char>& meshEdgeMask)
{
    if (meshEdgeMask.size() != mMesh->edgeCount())
        throw InputError("", "meta-graph: edge mask has " + std::to_string(meshEdgeMask.size()) +
                                 " entries for " + std::to_string(mMesh->edgeCount()) + " edges");
    std::size_t count = 0;
    for (std::uint32_t e = 0; e < mTarget.size(); ++e) {
        if (mForbidden[e]) continue;
        for (const std::uint32_t* s = chainBegin(e); s != chainEnd(e); ++s)
            if (meshEdgeMask[mMesh->slotEdge(*s)]) {
                setForbidden(e, true);
                ++count;
                break;
            }
    }
    return count;
}

void StvdMetaGraph::clearForbidden()
{
    std::fill(mForbidden.begin(), mForbidden.end(), 0);
    mAllowedValid = false;
}

void StvdMetaGraph::listAllowed()
{
    const std::size_t nv = mOffsets.size() - 1;
    mAllowedOffsets.assign(nv + 1, 0);
    mAllowed.clear();
    for (std::size_t v = 0; v < nv; ++v) {
        for (std::uint32_t e = mOffsets[v]; e < mOffsets[v + 1]; ++e)
            if (!mForbidden[e]) mAllowed.push_back(e);
        mAllowedOffsets[v + 1] = static_cast<std::uint32_t>(mAllowed.size());
    }
    mAllowedValid = true;
}

void StvdMetaGraph::setMeshEdgeCostFactors(const std::vector<double>& meshEdgeFactor)
{
    const SurfaceMesh& mesh = *mMesh;
    if (meshEdgeFactor.size() != mesh.edgeCount())
        throw InputError("", "meta-graph: " + std::to_string(meshEdgeFactor.size()) + " cost factors for " +
                                 std::to_string(mesh.edgeCount()) + " edges");
    bool all1 = true;
    for (std::size_t i = 0; i < meshEdgeFactor.size(); ++i) {
        const double f = meshEdgeFactor[i];
        if (!(f > 0) || !std::isfinite(f))
            throw InputError("", "meta-graph: cost factor of edge " + std::to_string(i) + " is " + std::to_string(f) +
                                     ", not a positive finite number");
        all1 = all1 && f == 1;
    }
    if (all1) {
        clearCostFactors();
        return;
    }
    // Only meta-edges over mesh edges whose factor changed since the last call are recomputed.
    const bool update = !mFactor.empty() && mMeshEdgeFactor.size() == meshEdgeFactor.size();
    mFactor.resize(mTarget.size());
    for (std::uint32_t e = 0; e < mTarget.size(); ++e) {
        if (update && std::none_of(chainBegin(e), chainEnd(e), [&](std::uint32_t s) {
                const std::uint32_t edge = mesh.slotEdge(s);
                return meshEdgeFactor[edge] != mMeshEdgeFactor[edge];
            }))
            continue;
        double len = 0, scaled = 0;
        std::uint32_t x = mOrigin[e];
        for (const std::uint32_t* s = chainBegin(e); s != chainEnd(e); ++s) {
            const std::uint32_t y = mesh.slotTarget(*s);
            const double l = norm(mesh.position(y) - mesh.position(x));
            len += l;
            scaled += l * meshEdgeFactor[mesh.slotEdge(*s)];
            x = y;
        }
        mFactor[e] = float(len > 0 ? scaled / len : 1.0);
    }
    mMeshEdgeFactor = meshEdgeFactor;
}

void StvdMetaGraph::clearCostFactors()
{
    std::vector<float>().swap(mFactor);
    std::vector<double>().swap(mMeshEdgeFactor);
}

MetaGraphResult StvdMetaGraph::distance(const std::vector<std::uint32_t>& sources,
                                        const MetaGraphQuery& query, ProgressSink* progress) const
{
    detail::checkSources(*mMesh, sources);
    if (!query.sourceFlags.empty() && query.sourceFlags.size() != sources.size())
        throw InputError("", "meta-graph: " + std::to_string(query.sourceFlags.size()) +
                                 " source flags for " + std::to_string(sources.size()) + " sources");
    const std::size_t nv = mMesh->vertexCount();
    MetaGraphResult r;
    r.predecessorMetaEdge.assign(nv, kNone);
    r.flags.assign(nv, 0);
    if (!query.sourceFlags.empty())
        for (std::size_t i = 0; i < sources.size(); ++i) r.flags[sources[i]] = query.sourceFlags[i];
    detail::LabelSetting search(nv);
    // A stop drains the queue without relaxing anything more.
    bool stopped = false;
    search.run(sources, progress, "stvd meta-graph", [&](std::uint32_t v, double d, auto& offer) {
        if (stopped) return;
        if (query.settled && query.settled(v, d, r.predecessorMetaEdge[v], r.flags[v])) {
            stopped = true;
            return;
        }
        auto step = [&](std::uint32_t e) {
            const std::uint32_t w = mTarget[e];
            if (search.final[w]) return;
            VertexFlags to = r.flags[v];
            if (query.transition && !query.transition(e, r.flags[v], to)) return;
            if (offer(w, d + cost(e), v)) {
                r.predecessorMetaEdge[w] = e;
                r.flags[w] = to;
            }
        };
        if (mAllowedValid) {
            for (std::uint32_t i = mAllowedOffsets[v]; i < mAllowedOffsets[v + 1]; ++i) step(mAllowed[i]);
        } else {
            for (std::uint32_t e = mOffsets[v]; e < mOffsets[v + 1]; ++e)
                if (!mForbidden[e]) step(e);
        }
    });
    search.moveInto(r);
    return r;
}

} // namespace quadcrust::geodesy
