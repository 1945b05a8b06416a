// SPDX-License-Identifier: MPL-2.0
/// @file mesh_fast_marching_test.cpp
/// @brief Fast Marching on the discrete metric, and the triangle-inequality repair (9.3).
#include "geodesy/dijkstra.h"
#include "geodesy/discrete_metric.h"
#include "geodesy/mesh_fast_marching.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace quadcrust::geodesy {
namespace {

using test::makePlaneGrid;
using test::nearestVertex;
using test::relativeError;

std::vector<double> euclidean(const SurfaceMesh& m, std::uint32_t src)
{
    std::vector<double> d(m.vertexCount());
    for (std::uint32_t v = 0; v < m.vertexCount(); ++v) d[v] = norm(m.position(v) - m.position(src));
    return d;
}

TEST(MeshFastMarching, IsotropicPlaneBeatsDijkstra)
{
    const auto g = makePlaneGrid(24, 1.0, 0.15);
    SurfaceMesh m(g);
    StandardNorm n(m);
    const std::uint32_t src = nearestVertex(g, 0.5, 0.5);
    const auto exact = euclidean(m, src);
    const auto fm = meshFastMarching(n, {src});
    const auto dj = edgeDijkstra(n, {src});
    EXPECT_EQ(fm.reached, m.vertexCount());
    EXPECT_EQ(fm.violatedBefore, 0u);
    const double eF = relativeError(fm.distance, exact, 0.1).mean;
    const double eD = relativeError(dj.distance, exact, 0.1).mean;
    EXPECT_LT(eF, 0.5 * eD);
    EXPECT_LT(eF, 0.02);
    EXPECT_EQ(fm.distance[src], 0.0);
}

TEST(MeshFastMarching, TriangleUpdateIsExactForAPointSourceInTheUnfolding)
{
    // Two triangles in the plane sharing edge (0, 1); the source 3 lies across that edge from
    // vertex 2. With exact times at 0 and 1 the virtual source is vertex 3 itself, so the
    // triangle update gives the straight-line distance, shorter than any edge path.
    io::RawGeometry g;
    g.positions = {{0, 0, 0}, {1, 0, 0}, {0.4, 0.8, 0}, {0.5, -1, 0}};
    g.addTriangle(0, 1, 2);
    g.addTriangle(0, 3, 1);
    SurfaceMesh m(g);
    StandardNorm n(m);
    const auto r = meshFastMarching(n, {3});
    const double exact = norm(m.position(2) - m.position(3));
    EXPECT_NEAR(r.distance[2], exact, 1e-12);
}

TEST(DiscreteMetric, AnisotropyViolatesTriangleInequalityAndIpoptRepairsIt)
{
    const auto g = makePlaneGrid(12, 1.0, 0.3);
    SurfaceMesh m(g);
    const TensorNorm n = directionFieldNorm(m, projectedConstantField(m, {1, 0.2, 0}), 30.0);
    // Edge norms are face averages, so on the plane the lengths are a constant metric's and
    // cannot violate; perturb the field per face to create the typical violations of 9.4.1.
    std::vector<Vec3> field(m.faceCount());
    for (std::uint32_t f = 0; f < m.faceCount(); ++f)
        field[f] = {std::cos(0.7 * f), std::sin(0.7 * f), 0};
    const TensorNorm wild = directionFieldNorm(m, field, 30.0);
    const auto len = discreteEdgeLengths(wild);
    ASSERT_EQ(len.size(), m.edgeCount());
    const std::size_t bad = countTriangleViolations(m, len);
    EXPECT_GT(bad, 0u);
    EXPECT_EQ(countTriangleViolations(m, discreteEdgeLengths(n)), 0u);

    TriangleRepairOptions lsq;
    const auto a = repairTriangleInequality(m, len, lsq);
    EXPECT_TRUE(a.solverSucceeded);
    EXPECT_GE(a.violatedBefore, bad);
    EXPECT_EQ(a.violatedAfter, 0u);
    EXPECT_EQ(countTriangleViolations(m, a.lengths), 0u);
    TriangleRepairOptions it;
    it.method = TriangleRepairMethod::Iterative;
    const auto b = repairTriangleInequality(m, len, it);
    EXPECT_EQ(b.violatedAfter, 0u);
    // The least-squares repair is the closest one: its L2 change is not larger.
    double ca = 0, cb = 0;
    for (std::size_t e = 0; e < len.size(); ++e) {
        ca += (a.lengths[e] - len[e]) * (a.lengths[e] - len[e]);
        cb += (b.lengths[e] - len[e]) * (b.lengths[e] - len[e]);
    }
    EXPECT_LE(ca, cb * (1 + 1e-6));
    // With repair Fast Marching uses triangle updates again where it had to fall back before.
    MeshFastMarchingOptions with, without;
    without.repair = false;
    const auto fw = meshFastMarching(wild, {0}, with);
    const auto fo = meshFastMarching(wild, {0}, without);
    EXPECT_EQ(fw.violatedAfter, 0u);
    EXPECT_EQ(fo.violatedAfter, fo.violatedBefore);
    EXPECT_EQ(fw.reached, m.vertexCount());
    EXPECT_EQ(fo.reached, m.vertexCount());
}

TEST(DiscreteMetric, RepairLeavesValidLengthsUntouched)
{
    const auto g = makePlaneGrid(5);
    SurfaceMesh m(g);
    StandardNorm n(m);
    const auto len = discreteEdgeLengths(n);
    const auto r = repairTriangleInequality(m, len);
    EXPECT_EQ(r.violatedBefore, 0u);
    EXPECT_EQ(r.lengths, len);
    EXPECT_THROW(repairTriangleInequality(m, std::vector<double>(3, 1.0)), InputError);
    EXPECT_THROW(meshFastMarching(m, std::vector<double>(3, 1.0), {0}), InputError);
}

} // namespace
} // namespace quadcrust::geodesy
