// SPDX-License-Identifier: MPL-2.0
/// @file stvd.cpp
/// @brief Short-Term Vector Dijkstra on surface meshes (thesis 9.6, [CHK13]): the STVD core on
/// the edge graph of a SurfaceMesh.
#include "geodesy/stvd.h"

#include "geodesy/detail/chain_measure.h"
#include "geodesy/detail/label_setting.h"
#include "geodesy/detail/stvd_core.h"
#include "io/errors.h"

#include <string>

namespace quadcrust::geodesy {

namespace {

/// @brief The StvdCore graph adaptor of a surface: nodes are vertices, steps are slots
/// (half-edges v → w), a node's link is the slot back to its predecessor, chains are unfolded
/// into the plane by ChainUnfolder and measured with the surface norm.
class SurfaceStvdGraph {
public:
    using Node = std::uint32_t;
    using Step = std::uint32_t;
    using Link = std::uint32_t;
    static constexpr Link kNoLink = kNone;

    SurfaceStvdGraph(const detail::SlotMetric& metric, StvdEdges edges)
        : mMetric(metric), mMesh(metric.mesh),
          mSidesOnly(edges == StvdEdges::Polygons && metric.mesh.diagonalCount() > 0),
          mRing(edges == StvdEdges::Polygons ? detail::UnfoldRing::Polygons : detail::UnfoldRing::Triangles)
    {
    }

    template <class F>
    void forEachStep(Node v, F&& f) const
    {
        for (std::uint32_t s = mMesh.slotBegin(v); s < mMesh.slotEnd(v); ++s)
            if (!mSidesOnly || mMesh.isPolygonEdge(mMesh.slotEdge(s))) f(mMesh.slotTarget(s), s);
    }
    double stepLength(Step s) const { return mMetric.weight[s]; }
    Link link(Step s) const { return mMesh.slotTwin(s); }
    Node linkOrigin(Link l) const { return mMesh.slotTarget(l); }

    /// @brief The chain is walked against its travel direction: a link is the half-edge
    /// c_{j-1} → c_j, the unfolder wants the travel half-edge c_j → c_{j-1}.
    class Chain {
    public:
        Chain(const SurfaceStvdGraph& g, int k) : mMesh(g.mMesh), mUnfold(g.mMetric, k, g.mRing) {}
        void start(Step s) { mUnfold.start(s); }
        void extend(Link l) { mUnfold.extend(mMesh.slotTwin(l)); }
        double measure() const { return mUnfold.measure(); }

    private:
        const SurfaceMesh& mMesh;
        detail::ChainUnfolder mUnfold;
    };
    Chain chain(int k) const { return Chain(*this, k); }

private:
    const detail::SlotMetric& mMetric;
    const SurfaceMesh& mMesh;
    bool mSidesOnly;
    detail::UnfoldRing mRing;
};

} // namespace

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

    const SurfaceStvdGraph graph(metric, opts.edges);
    detail::StvdCore<SurfaceStvdGraph> core(graph, nv, opts.k);
    detail::LabelSetting search(nv);
    auto isFinal = [&](std::uint32_t w) { return search.final[w] != 0; };
    auto dist = [&](std::uint32_t n) { return search.distance[n]; };
    search.run(sources, opts.progress, "stvd", [&](std::uint32_t v, double d, auto& offer) {
        core.relax(v, d, isFinal, dist, offer);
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
