// SPDX-License-Identifier: MPL-2.0
/// @file separation.cpp
/// @brief Separation indicators (shortest paths between singularities) and heuristic I of
/// thesis 5.2.2: crossing parity, then the number of M4 pre-images crossed.
#include "layout/separation.h"

#include "geodesy/surface_mesh.h"
#include "io/raw_geometry.h"
#include "layout/detail/vec.h"
#include "layout/triangle_mesh_domain.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <set>
#include <unordered_map>

namespace quadcrust::layout {

struct SeparationIndicators::Impl {
    const TriangleMeshDomain* domain = nullptr;
    std::unique_ptr<geodesy::SurfaceMesh> mesh; // base mesh: vertex = cell, face = sample
    std::vector<SeparationIndicator> indicators;
    bool complete = true;

    /// Side of neighbour y of path vertex path[p] (+1 left, −1 right, 0 undefined or at an end).
    int side(const std::vector<std::uint32_t>& path, std::size_t p, std::uint32_t y) const
    {
        if (p == 0 || p + 1 >= path.size()) return 0;
        return detail::sideOfCurve(*mesh, path[p], path[p - 1], path[p + 1], y);
    }

    /// A triangle (sample) containing the mesh edge u–w.
    std::uint32_t edgeSample(std::uint32_t u, std::uint32_t w) const
    {
        const std::uint32_t s = mesh->findSlot(u, w);
        if (s == geodesy::kNone) return kNoIndex;
        const std::uint32_t e = mesh->slotEdge(s);
        return mesh->edgeFace(mesh->edgeFaceBegin(e));
    }
};

SeparationIndicators::SeparationIndicators(const TriangleMeshDomain& d, const std::vector<Singularity>& nodes)
    : mImpl(std::make_unique<Impl>())
{
    Impl& m = *mImpl;
    m.domain = &d;
    io::RawGeometry g;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) g.positions.push_back(d.cell(c).position);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        g.addTriangle(c[0], c[1], c[2]);
    }
    g.fileFaces = g.faceCount();
    m.mesh = std::make_unique<geodesy::SurfaceMesh>(g);
    m.complete = d.eulerCharacteristic() >= 1; // sphere (2) or disc (1)

    // === One Dijkstra per singularity over the edge graph; other singularities end paths.
    const geodesy::SurfaceMesh& mesh = *m.mesh;
    const std::size_t nv = mesh.vertexCount();
    std::vector<char> singular(nv, 0);
    for (const Singularity& s : nodes) singular[s.cell] = 1;
    std::vector<double> dist;
    std::vector<std::uint32_t> pred;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const std::uint32_t a = nodes[i].cell;
        dist.assign(nv, std::numeric_limits<double>::infinity());
        pred.assign(nv, kNoIndex);
        using Item = std::pair<double, std::uint32_t>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
        dist[a] = 0;
        heap.push({0.0, a});
        while (!heap.empty()) {
            const auto [du, u] = heap.top();
            heap.pop();
            if (du > dist[u]) continue;
            if (u != a && singular[u]) continue; // a path may end at a singularity, not pass it
            for (std::uint32_t s = mesh.slotBegin(u); s < mesh.slotEnd(u); ++s) {
                const std::uint32_t w = mesh.slotTarget(s);
                const double dw = du + detail::norm(detail::sub(mesh.position(w), mesh.position(u)));
                if (dw < dist[w]) {
                    dist[w] = dw;
                    pred[w] = u;
                    heap.push({dw, w});
                }
            }
        }
        for (std::size_t j = i + 1; j < nodes.size(); ++j) {
            const std::uint32_t b = nodes[j].cell;
            if (!std::isfinite(dist[b])) continue;
            SeparationIndicator si;
            si.a = a;
            si.b = b;
            for (std::uint32_t v = b; v != kNoIndex; v = pred[v]) si.cells.push_back(v);
            std::reverse(si.cells.begin(), si.cells.end());
            m.indicators.push_back(std::move(si));
        }
    }
}

SeparationIndicators::~SeparationIndicators() = default;

const std::vector<SeparationIndicator>& SeparationIndicators::indicators() const { return mImpl->indicators; }
bool SeparationIndicators::complete() const { return mImpl->complete; }

CutEstimate SeparationIndicators::estimateCut(const DualLoopBuilder& builder, const DualLoop& loop, std::size_t i) const
{
    return estimateCut(builder, loop, mImpl->indicators.at(i));
}

CutEstimate SeparationIndicators::estimateCut(const DualLoopBuilder& builder, const DualLoop& loop,
                                              const SeparationIndicator& si) const
{
    const Impl& m = *mImpl;
    CutEstimate out;
    const std::vector<std::uint32_t>& path = si.cells;
    const std::size_t nb = loop.vertices.size(), np = path.size();
    if (np < 3 || nb < 3) return out;
    std::unordered_map<std::uint32_t, std::size_t> pos;
    for (std::size_t p = 0; p < np; ++p) pos.emplace(path[p], p);
    auto cellAt = [&](std::size_t i) { return loop.vertices[i % nb].cell; };
    auto posOf = [&](std::uint32_t c) {
        const auto it = pos.find(c);
        return it == pos.end() ? long(-1) : long(it->second);
    };
    auto shared = [&](std::size_t i) { // loop edge i → i+1 runs along the path
        const long p = posOf(cellAt(i)), q = posOf(cellAt(i + 1));
        return p >= 0 && q >= 0 && std::abs(p - q) == 1;
    };

    // === Lifts of the path's inner vertices to M4: which of the four pre-images an M4
    // vertex belongs to (the inner part avoids branch points, so the four are disjoint).
    // Only needed at a crossing, and most loops never meet most paths.
    std::unordered_map<std::uint32_t, int> preimage;
    bool lifted = false;
    auto liftPath = [&] {
        lifted = true;
        const std::uint32_t t0 = m.edgeSample(path[0], path[1]);
        for (int j = 0; j < 4 && t0 != kNoIndex; ++j) {
            std::uint32_t v = builder.m4Vertex(path[1], t0, j);
            for (std::size_t p = 1; p + 1 < np && v != kNoIndex; ++p) {
                preimage.emplace(v, j);
                // Step along edge path[p] → path[p+1] inside a triangle holding both.
                const std::uint32_t t = m.edgeSample(path[p], path[p + 1]);
                std::uint32_t next = kNoIndex;
                for (int sheet = 0; sheet < 4 && t != kNoIndex; ++sheet)
                    if (builder.m4Vertex(path[p], t, sheet) == v) next = builder.m4Vertex(path[p + 1], t, sheet);
                v = next;
            }
        }
    };

    // === Transversal crossings: runs of the loop along the path, entered and left on
    // different sides.
    std::size_t s = 0;
    while (s < nb && shared((s + nb - 1) % nb)) ++s;
    if (s == nb) return out;
    std::set<int> crossed;
    for (std::size_t t = 0; t < nb;) {
        const std::size_t i0 = (s + t) % nb;
        const long p0 = posOf(cellAt(i0));
        if (p0 < 0) {
            ++t;
            continue;
        }
        std::size_t len = 0;
        while (len + 1 < nb && shared(i0 + len)) ++len;
        const std::size_t i1 = (i0 + len) % nb;
        const int in = m.side(path, std::size_t(p0), cellAt(i0 + nb - 1));
        const int outSide = m.side(path, std::size_t(posOf(cellAt(i1))), cellAt(i1 + 1));
        if (in != 0 && outSide != 0 && in != outSide) {
            ++out.crossings;
            if (!lifted) liftPath();
            const auto it = preimage.find(loop.vertices[i0].m4Vertex);
            if (it != preimage.end()) crossed.insert(it->second);
        }
        t += len + 1;
    }
    out.preimagesCrossed = int(crossed.size());
    out.cut = out.crossings % 2 == 1 || (out.crossings >= 2 && out.preimagesCrossed > 1);
    return out;
}

DualLoop SeparationIndicators::candidate(const DualLoopBuilder& builder, std::size_t i) const
{
    const Impl& m = *mImpl;
    const SeparationIndicator& si = m.indicators.at(i);
    const std::vector<std::uint32_t>& path = si.cells;
    if (path.size() < 3) return {};
    // === Starts: two pre-images of every inner vertex.
    std::vector<std::uint32_t> starts;
    for (std::size_t p = 1; p + 1 < path.size(); ++p) {
        const std::uint32_t t = m.edgeSample(path[p], path[p + 1]);
        if (t == kNoIndex) continue;
        for (int sheet : {0, 1}) {
            const std::uint32_t v = builder.m4Vertex(path[p], t, sheet);
            if (v != kNoIndex && !builder.isBranchPoint(v)) starts.push_back(v);
        }
    }
    std::vector<DualLoop> loops(starts.size());
    tbb::parallel_for(std::size_t(0), starts.size(), [&](std::size_t k) {
        DualLoop l = builder.build(starts[k]);
        if (l.found && estimateCut(builder, l, si).cut) loops[k] = std::move(l);
    });
    std::size_t best = loops.size();
    for (std::size_t k = 0; k < loops.size(); ++k)
        if (loops[k].found && (best == loops.size() || loops[k].cost < loops[best].cost)) best = k;
    return best == loops.size() ? DualLoop{} : loops[best];
}

} // namespace quadcrust::layout
