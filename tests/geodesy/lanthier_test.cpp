// SPDX-License-Identifier: MPL-2.0
/// @file lanthier_test.cpp
/// @brief Lanthier's Steiner-point reference: converges as s grows, Euclidean at γ = 1 on a plane,
/// analytic under a constant anisotropic metric, and a cross-check against STVD on a sphere.
#include "geodesy/dijkstra.h"
#include "geodesy/lanthier.h"
#include "geodesy/stvd.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace quadcrust::geodesy {
namespace {

using test::makePlaneGrid;
using test::nearestVertex;
using test::relativeError;

TEST(Lanthier, ZeroSteinerPointsIsDijkstra)
{
    const auto g = makePlaneGrid(8);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    LanthierOptions o;
    o.steiner = 0;
    const auto l = lanthierDistance(n, {4}, o);
    const auto d = edgeDijkstra(n, {4});
    for (std::size_t v = 0; v < mesh.vertexCount(); ++v) EXPECT_DOUBLE_EQ(l.distance[v], d.distance[v]);
}

TEST(Lanthier, ConvergesToEuclideanOnPlaneAsSteinerPointsGrow)
{
    const auto g = makePlaneGrid(12);
    SurfaceMesh mesh(g);
    // γ = 1 through the field constructor: must be the standard norm exactly.
    const TensorNorm n = directionFieldNorm(mesh, projectedConstantField(mesh, {1, 0, 0}), 1.0);
    const std::uint32_t src = nearestVertex(g, 0.1, 0.2);
    std::vector<double> exact(mesh.vertexCount());
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) exact[v] = norm(mesh.position(v) - mesh.position(src));
    std::vector<double> errs;
    for (int s : {0, 2, 5, 10, 20}) {
        LanthierOptions o;
        o.steiner = s;
        errs.push_back(relativeError(lanthierDistance(n, {src}, o).distance, exact, 0.0).mean);
    }
    for (std::size_t i = 1; i < errs.size(); ++i) EXPECT_LT(errs[i], errs[i - 1]) << i;
    EXPECT_LT(errs.back(), 1e-3); // s = 20: well below 0.1% mean relative error
}

TEST(Lanthier, ConvergesUnderConstantAnisotropicMetric)
{
    const auto g = makePlaneGrid(10);
    SurfaceMesh mesh(g);
    const Vec3 u = normalized(Vec3{1, 0.35, 0});
    const double gamma = 20;
    const TensorNorm n = directionFieldNorm(mesh, projectedConstantField(mesh, u), gamma);
    const std::uint32_t src = nearestVertex(g, 0.5, 0.5);
    const Vec3 b = cross(Vec3{0, 0, 1}, u);
    std::vector<double> exact(mesh.vertexCount());
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const Vec3 e = mesh.position(v) - mesh.position(src);
        exact[v] = std::hypot(dot(e, u), gamma * dot(e, b));
    }
    double prev = 1e9;
    for (int s : {2, 5, 10, 20}) {
        LanthierOptions o;
        o.steiner = s;
        const double e = relativeError(lanthierDistance(n, {src}, o).distance, exact, 0.0).mean;
        EXPECT_LT(e, prev) << "s " << s;
        prev = e;
    }
    EXPECT_LT(prev, 0.01);
}

TEST(Lanthier, AgreesWithStvdOnSphereGreatCircles)
{
    // Standard metric on a sphere: both approximate great-circle distances; the reference with
    // s = 10 is the closer one, and both are within a few percent.
    const auto g = io::makeSphere(1.0, 48, 24);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    const std::uint32_t src = 30;
    const Vec3 ps = normalized(mesh.position(src));
    std::vector<double> exact(mesh.vertexCount());
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        exact[v] = std::acos(std::clamp(dot(ps, normalized(mesh.position(v))), -1.0, 1.0));
    LanthierOptions lo;
    lo.steiner = 10;
    StvdOptions so;
    so.k = 8;
    const double eL = relativeError(lanthierDistance(n, {src}, lo).distance, exact, 0.2).mean;
    const double eS = relativeError(stvdDistance(n, {src}, so).distance, exact, 0.2).mean;
    const double eD = relativeError(edgeDijkstra(n, {src}).distance, exact, 0.2).mean;
    EXPECT_LT(eL, 0.01);
    EXPECT_LT(eS, 0.03);
    EXPECT_LT(eL, eD);
    EXPECT_LT(eS, eD);
}

TEST(Lanthier, RejectsBadArguments)
{
    const auto g = makePlaneGrid(3);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    LanthierOptions o;
    o.steiner = -1;
    EXPECT_THROW(lanthierDistance(n, {0}, o), InputError);
    o.steiner = 2000000000;
    EXPECT_THROW(lanthierDistance(n, {0}, o), InputError);
}

} // namespace
} // namespace quadcrust::geodesy
