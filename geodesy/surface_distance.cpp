// SPDX-License-Identifier: MPL-2.0
/// @file surface_distance.cpp
/// @brief Dispatch of surfaceDistance() to the individual algorithms.
#include "geodesy/surface_distance.h"

#include "geodesy/dijkstra.h"
#include "geodesy/lanthier.h"
#include "geodesy/mesh_fast_marching.h"
#include "geodesy/stvd.h"
#include "geodesy/stvd_meta_graph.h"
#include "io/errors.h"

#include <cmath>

namespace quadcrust::geodesy {

std::string methodName(SurfaceDistanceMethod m)
{
    switch (m) {
    case SurfaceDistanceMethod::Dijkstra: return "dijkstra";
    case SurfaceDistanceMethod::Stvd: return "stvd";
    case SurfaceDistanceMethod::StvdMetaGraph: return "stvd-meta";
    case SurfaceDistanceMethod::Lanthier: return "lanthier";
    case SurfaceDistanceMethod::FastMarching: return "fmm";
    }
    return "unknown";
}

SurfaceDistanceResult surfaceDistance(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                      const SurfaceDistanceOptions& opts)
{
    switch (opts.method) {
    case SurfaceDistanceMethod::Dijkstra: return edgeDijkstra(norm, sources, opts.progress);
    case SurfaceDistanceMethod::Stvd: {
        StvdOptions so;
        so.k = opts.k;
        so.progress = opts.progress;
        return stvdDistance(norm, sources, so);
    }
    case SurfaceDistanceMethod::StvdMetaGraph: {
        StvdMetaGraph graph(norm, opts.k);
        return graph.distance(sources, {}, opts.progress);
    }
    case SurfaceDistanceMethod::Lanthier: {
        LanthierOptions lo;
        lo.steiner = opts.steiner;
        lo.progress = opts.progress;
        return lanthierDistance(norm, sources, lo);
    }
    case SurfaceDistanceMethod::FastMarching: {
        MeshFastMarchingOptions fo;
        if (opts.repair < 0 || opts.repair > 2)
            throw InputError("", "fast marching repair must be 0, 1 or 2, got " + std::to_string(opts.repair));
        fo.repair = opts.repair != 0;
        fo.repairOptions.method =
            opts.repair == 2 ? TriangleRepairMethod::Iterative : TriangleRepairMethod::LeastSquares;
        fo.progress = opts.progress;
        return meshFastMarching(norm, sources, fo);
    }
    }
    throw InputError("", "unknown distance method");
}

namespace detail {

void checkSources(const SurfaceMesh& mesh, const std::vector<std::uint32_t>& sources)
{
    if (sources.empty()) throw InputError("", "no source vertex given");
    for (std::uint32_t s : sources)
        if (s >= mesh.vertexCount())
            throw InputError("", "source vertex " + std::to_string(s) + " out of range [0, " +
                                     std::to_string(mesh.vertexCount()) + ")");
}

void summarize(SurfaceDistanceResult& r)
{
    r.reached = 0;
    r.maxDistance = 0;
    for (double d : r.distance)
        if (std::isfinite(d)) {
            ++r.reached;
            if (d > r.maxDistance) r.maxDistance = d;
        }
}

} // namespace detail
} // namespace quadcrust::geodesy
