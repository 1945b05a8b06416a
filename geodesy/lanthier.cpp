// SPDX-License-Identifier: MPL-2.0
/// @file lanthier.cpp
/// @brief Lanthier's Steiner-point graph, implicit (edges generated per face when a node settles).
#include "geodesy/lanthier.h"

#include "geodesy/detail/label_setting.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"

#include <string>

namespace quadcrust::geodesy {

SurfaceDistanceResult lanthierDistance(const SurfaceNorm& norm, const std::vector<std::uint32_t>& sources,
                                       const LanthierOptions& opts)
{
    const SurfaceMesh& mesh = norm.mesh();
    detail::checkSources(mesh, sources);
    if (opts.steiner < 0)
        throw InputError("", "Steiner points per edge must be >= 0, got " + std::to_string(opts.steiner));
    const std::uint64_t nv = mesh.vertexCount(), ne = mesh.edgeCount();
    const std::uint64_t s = static_cast<std::uint64_t>(opts.steiner);
    const std::uint64_t nodes64 = nv + ne * s;
    if (nodes64 >= kNone)
        throw InputError("", std::to_string(opts.steiner) + " Steiner points per edge give " +
                                 std::to_string(nodes64) + " nodes, more than 32-bit ids allow");
    const auto nodes = static_cast<std::uint32_t>(nodes64);

    // Node ids: mesh vertices first, then Steiner point i of edge e at nv + e·s + i, placed at
    // edge(e)[0] + (i+1)/(s+1)·(edge(e)[1] − edge(e)[0]).
    auto position = [&](std::uint32_t n) -> Vec3 {
        if (n < nv) return mesh.position(n);
        const std::uint64_t e = (n - nv) / s, i = (n - nv) % s;
        const auto& ed = mesh.edge(static_cast<std::uint32_t>(e));
        const double t = static_cast<double>(i + 1) / static_cast<double>(s + 1);
        return mesh.position(ed[0]) + t * (mesh.position(ed[1]) - mesh.position(ed[0]));
    };

    // No predecessors: the tree runs through Steiner points, which the result does not show.
    detail::LabelSetting search(nodes, false);
    const std::vector<char>& final = search.final;

    // Boundary nodes of a face with the face-edge(s) they lie on (bit i = face edge i).
    struct BoundaryNode {
        std::uint32_t id;
        unsigned edges;
    };
    std::vector<BoundaryNode> boundary;
    auto gatherBoundary = [&](std::uint32_t f) {
        boundary.clear();
        const auto& tri = mesh.triangle(f);
        const auto& fe = mesh.faceEdges(f);
        for (unsigned c = 0; c < 3; ++c) boundary.push_back({tri[c], (1u << c) | (1u << ((c + 2) % 3))});
        for (unsigned i = 0; i < 3; ++i)
            for (std::uint64_t j = 0; j < s; ++j)
                boundary.push_back({static_cast<std::uint32_t>(nv + fe[i] * s + j), 1u << i});
    };
    auto relaxFace = [&](std::uint32_t f, std::uint32_t x, double dx, auto& offer) {
        gatherBoundary(f);
        unsigned xEdges = 0;
        for (const auto& b : boundary)
            if (b.id == x) xEdges = b.edges;
        const Vec3 px = position(x);
        const auto& fe = mesh.faceEdges(f);
        for (const auto& b : boundary) {
            if (b.id == x || final[b.id]) continue;
            const Vec3 d = position(b.id) - px;
            const unsigned common = xEdges & b.edges;
            double w;
            if (common) { // along an edge: that edge's norm
                const unsigned i = common & 1u ? 0 : common & 2u ? 1 : 2;
                w = norm.edgeNorm(fe[i], d);
            } else {
                w = norm.faceNorm(f, d);
            }
            offer(b.id, dx + w, x);
        }
    };

    search.run(sources, opts.progress, "lanthier", [&](std::uint32_t x, double d, auto& offer) {
        if (x < nv) {
            for (std::uint32_t i = mesh.vertexFaceBegin(x); i < mesh.vertexFaceEnd(x); ++i)
                relaxFace(mesh.vertexFace(i), x, d, offer);
        } else {
            const auto e = static_cast<std::uint32_t>((x - nv) / s);
            for (std::uint32_t i = mesh.edgeFaceBegin(e); i < mesh.edgeFaceEnd(e); ++i)
                relaxFace(mesh.edgeFace(i), x, d, offer);
        }
    });

    SurfaceDistanceResult r;
    r.distance.assign(search.distance.begin(), search.distance.begin() + static_cast<std::ptrdiff_t>(nv));
    r.predecessor.assign(nv, kNone);
    detail::summarize(r);
    return r;
}

} // namespace quadcrust::geodesy
