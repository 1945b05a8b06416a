// SPDX-License-Identifier: MPL-2.0
/// @file stvd_meta_graph_test.cpp
/// @brief The meta-graph variant of STVD (5.2.1): equal to plain STVD where both are exact,
/// close elsewhere, and its exposed graph supports forbidden edges and per-vertex flags.
#include "geodesy/dijkstra.h"
#include "geodesy/stvd.h"
#include "geodesy/stvd_meta_graph.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace quadcrust::geodesy {
namespace {

using test::makePlaneGrid;
using test::nearestVertex;
using test::relativeError;

TEST(StvdMetaGraph, DepthOneEqualsPlainStvdAndDijkstraExactly)
{
    const auto g = io::makeTorus(2.0, 0.7, 32, 16);
    SurfaceMesh mesh(g);
    const TensorNorm n = directionFieldNorm(mesh, projectedConstantField(mesh, {1, 0.2, 0.4}), 30.0);
    StvdMetaGraph graph(n, 1);
    EXPECT_EQ(graph.metaEdgeCount(), 2 * mesh.edgeCount());
    const auto meta = graph.distance({5});
    StvdOptions o;
    o.k = 1;
    const auto st = stvdDistance(n, {5}, o);
    const auto dj = edgeDijkstra(n, {5});
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        ASSERT_EQ(meta.distance[v], st.distance[v]) << v;
        ASSERT_EQ(meta.distance[v], dj.distance[v]) << v;
    }
}

TEST(StvdMetaGraph, EqualsPlainStvdOnPlaneWhereBothAreExact)
{
    // Standard metric, convex planar mesh, k beyond every hop distance: both are Euclidean.
    const auto g = makePlaneGrid(10);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    const std::uint32_t src = nearestVertex(g, 0.2, 0.7);
    const int k = 20;
    StvdMetaGraph graph(n, k);
    const auto meta = graph.distance({src});
    StvdOptions o;
    o.k = k;
    const auto st = stvdDistance(n, {src}, o);
    const double h = mesh.meanEdgeLength();
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
        EXPECT_NEAR(meta.distance[v], st.distance[v], 1e-9 * h) << v;
        EXPECT_NEAR(meta.distance[v], norm(mesh.position(static_cast<std::uint32_t>(v)) - mesh.position(src)),
                    1e-9 * h);
    }
}

TEST(StvdMetaGraph, CloseToPlainStvdAtSameDepthUnderAnisotropy)
{
    // At moderate k the two differ by construction (plain STVD measures the chain along its own
    // predecessor tree, the meta-graph takes the lightest ring-monotone chain), but both
    // approximate the same analytic distance about equally well.
    const auto g = makePlaneGrid(20);
    SurfaceMesh mesh(g);
    const Vec3 u = normalized(Vec3{1, 0.35, 0});
    const double gamma = 10;
    const TensorNorm n = directionFieldNorm(mesh, projectedConstantField(mesh, u), gamma);
    const std::uint32_t src = nearestVertex(g, 0.5, 0.5);
    std::vector<double> exact(mesh.vertexCount());
    const Vec3 b = cross(Vec3{0, 0, 1}, u);
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const Vec3 e = mesh.position(v) - mesh.position(src);
        exact[v] = std::hypot(dot(e, u), gamma * dot(e, b));
    }
    const double minExact = 2 * mesh.meanEdgeLength();
    for (int k : {3, 6}) {
        StvdMetaGraph graph(n, k);
        StvdOptions o;
        o.k = k;
        const auto meta = graph.distance({src});
        const auto st = stvdDistance(n, {src}, o);
        const double eMeta = relativeError(meta.distance, exact, minExact).mean;
        const double eStvd = relativeError(st.distance, exact, minExact).mean;
        const double diff = relativeError(meta.distance, st.distance, minExact).mean;
        EXPECT_LT(diff, 0.05) << "k " << k;
        // The lightest of many chains is never worse here than the single tree chain.
        EXPECT_LE(eMeta, eStvd + 0.002) << "k " << k;
        std::printf("k=%d mean rel. error: meta %.4f, stvd %.4f, meta vs stvd %.4f\n", k, eMeta,
                    eStvd, diff);
    }
}

TEST(StvdMetaGraph, ForbiddenMeshEdgesBlockPropagation)
{
    // Forbid every mesh edge crossing the vertical line x = 0.55 (grid with n = 8, no jitter):
    // the right half can no longer be reached from the left.
    const auto g = makePlaneGrid(8, 1.0, 0.0);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    StvdMetaGraph graph(n, 4);
    std::vector<char> mask(mesh.edgeCount(), 0);
    for (std::uint32_t e = 0; e < mesh.edgeCount(); ++e) {
        const double xa = mesh.position(mesh.edge(e)[0])[0], xb = mesh.position(mesh.edge(e)[1])[0];
        if ((xa - 0.55) * (xb - 0.55) < 0) mask[e] = 1;
    }
    EXPECT_GT(graph.forbidMeshEdges(mask), 0u);
    const std::uint32_t src = nearestVertex(g, 0, 0);
    const auto r = graph.distance({src});
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const double x = mesh.position(v)[0];
        if (x > 0.55) EXPECT_TRUE(std::isinf(r.distance[v])) << v;
        else EXPECT_TRUE(std::isfinite(r.distance[v])) << v;
    }
    graph.clearForbidden();
    EXPECT_EQ(graph.distance({src}).reached, mesh.vertexCount());
}

TEST(StvdMetaGraph, FlagsAreCarriedAndTransitionsCanForbid)
{
    // Flag bit 0 is set by any step whose chain touches the column x = 0.5; steps from flagged
    // vertices into x > 0.75 are forbidden. Reached vertices right of 0.5 must carry the flag,
    // and nothing beyond 0.75 is reached.
    const auto g = makePlaneGrid(8, 1.0, 0.0);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    StvdMetaGraph graph(n, 3);
    MetaGraphQuery q;
    q.transition = [&](std::uint32_t e, VertexFlags from, VertexFlags& to) {
        bool touches = false;
        for (const std::uint32_t* s = graph.chainBegin(e); s != graph.chainEnd(e); ++s)
            if (std::abs(mesh.position(mesh.slotTarget(*s))[0] - 0.5) < 1e-9) touches = true;
        to = from | (touches ? 1u : 0u);
        return !((to & 1u) && mesh.position(graph.target(e))[0] > 0.75 + 1e-9);
    };
    const std::uint32_t src = nearestVertex(g, 0, 0.5);
    q.sourceFlags = {0};
    const auto r = graph.distance({src}, q);
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const double x = mesh.position(v)[0];
        if (x > 0.75 + 1e-9) {
            EXPECT_TRUE(std::isinf(r.distance[v])) << v;
        } else if (x > 0.5 + 1e-9) {
            ASSERT_TRUE(std::isfinite(r.distance[v])) << v;
            EXPECT_EQ(r.flags[v] & 1u, 1u) << v;
        } else if (x < 0.5 - 1e-9) {
            EXPECT_EQ(r.flags[v], 0u) << v;
        }
    }
    // The tree is consistent: each reached non-source vertex's meta-edge ends there.
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        if (v != src && std::isfinite(r.distance[v])) {
            const std::uint32_t e = r.predecessorMetaEdge[v];
            ASSERT_NE(e, kNone);
            EXPECT_EQ(graph.target(e), v);
            EXPECT_EQ(graph.origin(e), r.predecessor[v]);
            EXPECT_EQ(mesh.slotTarget(*(graph.chainEnd(e) - 1)), v);
        }
}

TEST(StvdMetaGraph, RefusesOversizedGraphs)
{
    const auto g = makePlaneGrid(10);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    EXPECT_THROW(StvdMetaGraph(n, 8, 1000), RuntimeError);
    EXPECT_THROW(StvdMetaGraph(n, 0), InputError);
}

} // namespace
} // namespace quadcrust::geodesy
