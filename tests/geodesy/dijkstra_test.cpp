// SPDX-License-Identifier: MPL-2.0
/// @file dijkstra_test.cpp
/// @brief Edge-graph Dijkstra with anisotropic edge lengths.
#include "geodesy/dijkstra.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace quadcrust::geodesy {
namespace {

TEST(Dijkstra, ExactAlongGridLinesAndNeverBelowEuclidean)
{
    const auto g = test::makePlaneGrid(10, 1.0, 0.0);
    SurfaceMesh m(g);
    StandardNorm n(m);
    const auto r = edgeDijkstra(n, {0});
    EXPECT_EQ(r.reached, m.vertexCount());
    for (std::uint32_t v = 0; v < m.vertexCount(); ++v) {
        const Vec3& p = m.position(v);
        const double exact = norm(p);
        EXPECT_GE(r.distance[v], exact - 1e-12);
        if (p[1] == 0 || p[0] == 0) { // straight edge paths
            EXPECT_NEAR(r.distance[v], exact, 1e-12);
        }
    }
    // (1, 0.5) lies off the edge directions: the edge path (at best 5 diagonals + 5 axis edges,
    // 1.207) is longer than the segment (1.118).
    const std::uint32_t v = test::nearestVertex(g, 1.0, 0.5);
    EXPECT_GT(r.distance[v], 0.5 * std::sqrt(2.0) + 0.5 - 1e-12);
    EXPECT_GT(r.distance[v], std::sqrt(1.25) + 0.08);
}

TEST(Dijkstra, AnisotropicEdgeWeights)
{
    // Along the field an edge costs its length, across it γ times its length.
    const auto g = test::makePlaneGrid(4, 1.0, 0.0);
    SurfaceMesh m(g);
    const TensorNorm n = directionFieldNorm(m, projectedConstantField(m, {1, 0, 0}), 5.0);
    const auto r = edgeDijkstra(n, {0});
    EXPECT_NEAR(r.distance[4], 1.0, 1e-12);       // (1, 0)
    EXPECT_NEAR(r.distance[5 * 4], 5.0, 1e-12);   // (0, 1)
    EXPECT_EQ(r.predecessor[0], kNone);
    EXPECT_EQ(r.predecessor[1], 0u);
}

TEST(Dijkstra, RejectsBadSources)
{
    const auto g = test::makePlaneGrid(2);
    SurfaceMesh m(g);
    StandardNorm n(m);
    EXPECT_THROW(edgeDijkstra(n, {9}), InputError);
    EXPECT_THROW(edgeDijkstra(n, {}), InputError);
}

} // namespace
} // namespace quadcrust::geodesy
