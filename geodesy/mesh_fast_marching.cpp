// SPDX-License-Identifier: MPL-2.0
/// @file mesh_fast_marching.cpp
/// @brief Kimmel–Sethian Fast Marching on intrinsic edge lengths (thesis 9.5).
#include "geodesy/mesh_fast_marching.h"

#include "geodesy/detail/label_setting.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"

#include <cmath>
#include <limits>
#include <string>

namespace quadcrust::geodesy {

namespace {

/// @brief Value at C of the planar wave through A (time ta) and B (time tb) in the triangle with
/// side lengths c = |AB|, b = |AC|, a = |BC|; NaN if the update is not valid (no real triangle,
/// no virtual source, or the wave reaches C from outside the edge AB).
double triangleUpdate(double ta, double tb, double a, double b, double c)
{
    const double xc = (b * b + c * c - a * a) / (2 * c);
    const double yc2 = b * b - xc * xc;
    if (!(yc2 > 0)) return std::numeric_limits<double>::quiet_NaN();
    const double yc = std::sqrt(yc2);
    const double xs = (ta * ta + c * c - tb * tb) / (2 * c);
    const double ys2 = ta * ta - xs * xs;
    if (!(ys2 >= 0)) return std::numeric_limits<double>::quiet_NaN();
    const double ys = -std::sqrt(ys2); // the source lies on the other side of AB than C
    const double t = -ys / (yc - ys);
    const double xi = xs + t * (xc - xs);
    if (xi < 0 || xi > c) return std::numeric_limits<double>::quiet_NaN();
    return std::hypot(xc - xs, yc - ys);
}

} // namespace

MeshFastMarchingResult meshFastMarching(const SurfaceMesh& mesh, const std::vector<double>& len,
                                        const std::vector<std::uint32_t>& sources, ProgressSink* progress)
{
    detail::checkSources(mesh, sources);
    if (len.size() != mesh.edgeCount())
        throw InputError("", "fast marching: " + std::to_string(len.size()) + " lengths for " +
                                 std::to_string(mesh.edgeCount()) + " edges");
    const std::size_t nv = mesh.vertexCount();
    MeshFastMarchingResult r;
    detail::LabelSetting search(nv);
    const std::vector<char>& final = search.final;
    search.run(sources, progress, "fast marching", [&](std::uint32_t v, double d, auto& offer) {
        // Edge updates keep every vertex reachable even where no triangle update is valid.
        for (std::uint32_t s = mesh.slotBegin(v); s < mesh.slotEnd(v); ++s) {
            const std::uint32_t w = mesh.slotTarget(s);
            if (!final[w]) offer(w, d + len[mesh.slotEdge(s)], v);
        }
        for (std::uint32_t i = mesh.vertexFaceBegin(v); i < mesh.vertexFaceEnd(v); ++i) {
            const std::uint32_t f = mesh.vertexFace(i);
            const auto& t = mesh.triangle(f);
            const auto& fe = mesh.faceEdges(f);
            const int p = t[0] == v ? 0 : t[1] == v ? 1 : 2;
            // Corners v, p1, p2; face edge p joins v–p1, (p+1)%3 joins p1–p2, (p+2)%3 joins p2–v.
            const std::uint32_t p1 = t[(p + 1) % 3], p2 = t[(p + 2) % 3];
            const double lv1 = len[fe[p]], l12 = len[fe[(p + 1) % 3]], l2v = len[fe[(p + 2) % 3]];
            for (int side = 0; side < 2; ++side) {
                const std::uint32_t other = side == 0 ? p1 : p2, target = side == 0 ? p2 : p1;
                if (!final[other] || final[target]) continue;
                // A = v, B = other, C = target.
                const double c = side == 0 ? lv1 : l2v;
                const double b = side == 0 ? l2v : lv1; // |v, target|
                const double a = l12;
                const double u = triangleUpdate(d, search.distance[other], a, b, c);
                if (std::isnan(u)) ++r.edgeFallbacks;
                else offer(target, u, v);
            }
        }
    });
    search.moveInto(r);
    return r;
}

MeshFastMarchingResult meshFastMarching(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                        const MeshFastMarchingOptions& opts)
{
    const SurfaceMesh& mesh = norm.mesh();
    detail::checkSources(mesh, sources);
    std::vector<double> len = discreteEdgeLengths(norm);
    std::size_t before = 0, after = 0;
    if (opts.repair) {
        TriangleRepairResult rep = repairTriangleInequality(mesh, len, opts.repairOptions);
        before = rep.violatedBefore;
        after = rep.violatedAfter;
        len = std::move(rep.lengths);
    } else {
        before = after = countTriangleViolations(mesh, len);
    }
    MeshFastMarchingResult r = meshFastMarching(mesh, len, sources, opts.progress);
    r.violatedBefore = before;
    r.violatedAfter = after;
    return r;
}

} // namespace quadcrust::geodesy
