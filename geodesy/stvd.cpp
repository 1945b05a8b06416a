// SPDX-License-Identifier: MPL-2.0
/// @file stvd.cpp
/// @brief Short-Term Vector Dijkstra on surface meshes (thesis 9.6, [CHK13]).
#include "geodesy/stvd.h"

#include "geodesy/detail/chain_measure.h"
#include "geodesy/detail/label_setting.h"
#include "io/errors.h"

#include <string>

namespace quadcrust::geodesy {

StvdSolver::StvdSolver(const SurfaceNorm& norm) : mMetric(std::make_unique<detail::SlotMetric>(norm)) {}

StvdSolver::~StvdSolver() = default;

SurfaceDistanceResult StvdSolver::distance(const std::vector<std::uint32_t>& sources,
                                           const StvdOptions& opts) const
{
    const detail::SlotMetric& metric = *mMetric;
    const SurfaceMesh& mesh = metric.mesh;
    if (opts.k < 1) throw InputError("", "STVD depth k must be >= 1, got " + std::to_string(opts.k));
    detail::checkSources(mesh, sources);
    const std::size_t nv = mesh.vertexCount();
    const int k = opts.k;

    // The implicit memory variant of 9.6: the chain is gathered by a short back-trace over the
    // predecessor half-edges, which only ever run through final vertices.
    std::vector<std::uint32_t> predSlot(nv, kNone); // slot v → v.pred
    detail::ChainUnfolder chain(metric, k);
    detail::LabelSetting search(nv);
    search.run(sources, opts.progress, "stvd", [&](std::uint32_t v, double d, auto& offer) {
        for (std::uint32_t s = mesh.slotBegin(v); s < mesh.slotEnd(v); ++s) {
            const std::uint32_t w = mesh.slotTarget(s);
            if (search.final[w]) continue;
            // === update_dist(v, w) with w.pred temporarily v
            // i = 1 is the edge (v, w) itself: use its exact edge weight, so k = 1 is Dijkstra.
            double best = d + metric.weight[s];
            if (k > 1 && predSlot[v] != kNone) {
                // The chain runs w = c_0 ← c_1 = v ← c_2 = v.pred ← …; travel half-edges c_j → c_{j-1}.
                chain.start(s);
                std::uint32_t cur = v;
                for (int i = 2; i <= k; ++i) {
                    const std::uint32_t ps = predSlot[cur];
                    if (ps == kNone) break;
                    chain.extend(mesh.slotTwin(ps));
                    cur = mesh.slotTarget(ps);
                    const double cand = search.distance[cur] + chain.measure();
                    if (cand < best) best = cand;
                }
            }
            if (offer(w, best, v)) predSlot[w] = mesh.slotTwin(s);
        }
    });
    SurfaceDistanceResult r;
    search.moveInto(r);
    return r;
}

SurfaceDistanceResult stvdDistance(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                   const StvdOptions& opts)
{
    return StvdSolver(norm).distance(sources, opts);
}

} // namespace quadcrust::geodesy
