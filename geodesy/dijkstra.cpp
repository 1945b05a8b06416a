// SPDX-License-Identifier: MPL-2.0
/// @file dijkstra.cpp
/// @brief Edge-graph Dijkstra (E. W. Dijkstra 1959) with anisotropic edge lengths.
#include "geodesy/dijkstra.h"

#include "geodesy/detail/chain_measure.h"
#include "io/progress.h"

#include <functional>
#include <limits>
#include <queue>

namespace quadcrust::geodesy {

SurfaceDistanceResult edgeDijkstra(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                   ProgressSink* progress)
{
    const SurfaceMesh& mesh = norm.mesh();
    detail::checkSources(mesh, sources);
    const detail::SlotMetric metric(norm);
    const std::size_t nv = mesh.vertexCount();

    SurfaceDistanceResult r;
    r.distance.assign(nv, std::numeric_limits<double>::infinity());
    r.predecessor.assign(nv, kNone);
    std::vector<char> final(nv, 0);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    for (std::uint32_t s : sources) {
        r.distance[s] = 0;
        queue.push({0.0, s});
    }
    ::quadcrust::detail::ProgressPhase phase(progress, "dijkstra", nv);
    std::uint64_t settled = 0;
    while (!queue.empty()) {
        const auto [d, v] = queue.top();
        queue.pop();
        if (final[v]) continue;
        final[v] = 1;
        if ((++settled & 4095) == 0) phase.update(settled);
        for (std::uint32_t s = mesh.slotBegin(v); s < mesh.slotEnd(v); ++s) {
            const std::uint32_t w = mesh.slotTarget(s);
            if (final[w]) continue;
            const double cand = d + metric.weight[s];
            if (cand < r.distance[w]) {
                r.distance[w] = cand;
                r.predecessor[w] = v;
                queue.push({cand, w});
            }
        }
    }
    detail::summarize(r);
    return r;
}

} // namespace quadcrust::geodesy
