// SPDX-License-Identifier: MPL-2.0
/// @file dijkstra.cpp
/// @brief Edge-graph Dijkstra (E. W. Dijkstra 1959) with anisotropic edge lengths.
#include "geodesy/dijkstra.h"

#include "geodesy/detail/chain_measure.h"
#include "geodesy/detail/label_setting.h"

namespace quadcrust::geodesy {

SurfaceDistanceResult edgeDijkstra(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                   ProgressSink* progress)
{
    const SurfaceMesh& mesh = norm.mesh();
    detail::checkSources(mesh, sources);
    const detail::SlotMetric metric(norm);
    const std::size_t nv = mesh.vertexCount();

    detail::LabelSetting search(nv);
    search.run(sources, progress, "dijkstra", [&](std::uint32_t v, double d, auto& offer) {
        for (std::uint32_t s = mesh.slotBegin(v); s < mesh.slotEnd(v); ++s) {
            const std::uint32_t w = mesh.slotTarget(s);
            if (!search.final[w]) offer(w, d + metric.weight[s], v);
        }
    });
    SurfaceDistanceResult r;
    search.moveInto(r);
    return r;
}

} // namespace quadcrust::geodesy
