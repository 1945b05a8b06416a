// SPDX-License-Identifier: MPL-2.0
/// @file stvd_test.cpp
/// @brief Short-Term Vector Dijkstra: k = 1 is Dijkstra, large k is exact on convex planar
/// meshes, and the error under a constant anisotropic metric falls with k.
#include "geodesy/dijkstra.h"
#include "geodesy/stvd.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace quadcrust::geodesy {
namespace {

using test::makePlaneGrid;
using test::nearestVertex;
using test::relativeError;

TEST(Stvd, DepthOneEqualsDijkstraExactly)
{
    // Standard metric on a sphere, anisotropic field metric on a torus and on a jittered plane.
    const auto sphere = io::makeSphere(1.0, 32, 16);
    const auto torus = io::makeTorus(2.0, 0.7, 48, 24);
    const auto plane = makePlaneGrid(20);
    for (const auto* g : {&sphere, &torus, &plane}) {
        SurfaceMesh mesh(*g);
        StandardNorm standard(mesh);
        const TensorNorm field = directionFieldNorm(mesh, projectedConstantField(mesh, {1, 0.3, 0.2}), 20.0);
        for (const SurfaceNorm* n : {static_cast<const SurfaceNorm*>(&standard),
                                     static_cast<const SurfaceNorm*>(&field)}) {
            const auto dj = edgeDijkstra(*n, {3});
            StvdOptions o;
            o.k = 1;
            const auto st = stvdDistance(*n, {3}, o);
            ASSERT_EQ(dj.distance.size(), st.distance.size());
            for (std::size_t v = 0; v < dj.distance.size(); ++v) {
                ASSERT_EQ(dj.distance[v], st.distance[v]) << "vertex " << v; // bitwise
                ASSERT_EQ(dj.predecessor[v], st.predecessor[v]) << "vertex " << v;
            }
            EXPECT_EQ(st.reached, mesh.vertexCount());
        }
    }
}

TEST(Stvd, LargeDepthIsEuclideanOnConvexPlanarMesh)
{
    const auto g = makePlaneGrid(24);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    const std::uint32_t src = nearestVertex(g, 0.3, 0.4);
    StvdOptions o;
    o.k = 60; // more than the hop distance to every vertex
    const auto r = stvdDistance(n, {src}, o);
    const double h = mesh.meanEdgeLength();
    double maxErr = 0;
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const double exact = norm(mesh.position(v) - mesh.position(src));
        maxErr = std::max(maxErr, std::abs(r.distance[v] - exact));
    }
    // Chains reach back to the source, so the unfolded sum is the exact planar vector.
    EXPECT_LT(maxErr, 1e-9 * h);
    // Negative check: Dijkstra on the same mesh is far off, so the tolerance means something.
    const auto dj = edgeDijkstra(n, {src});
    double djErr = 0;
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        djErr = std::max(djErr, dj.distance[v] - norm(mesh.position(v) - mesh.position(src)));
    EXPECT_GT(djErr, 0.1 * h);
}

/// Analytic distance of a constant Riemannian metric on the plane (straight lines are geodesics
/// in a convex domain): |d|·√(cos²θ + γ² sin²θ) with θ measured from the field direction u.
std::vector<double> analyticAnisotropic(const SurfaceMesh& mesh, std::uint32_t src, const Vec3& u,
                                        double gamma)
{
    const Vec3 b = cross(Vec3{0, 0, 1}, u);
    std::vector<double> d(mesh.vertexCount());
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const Vec3 e = mesh.position(v) - mesh.position(src);
        d[v] = std::sqrt(dot(e, u) * dot(e, u) + gamma * gamma * dot(e, b) * dot(e, b));
    }
    return d;
}

TEST(Stvd, ErrorFallsWithDepthUnderConstantAnisotropicMetric)
{
    const auto g = makePlaneGrid(30);
    SurfaceMesh mesh(g);
    const Vec3 u = normalized(Vec3{1, 0.35, 0});
    const double gamma = 10;
    const TensorNorm n = directionFieldNorm(mesh, projectedConstantField(mesh, u), gamma);
    const std::uint32_t src = nearestVertex(g, 0.5, 0.5);
    const auto exact = analyticAnisotropic(mesh, src, u, gamma);
    const double minExact = 2 * mesh.meanEdgeLength();
    StvdSolver solver(n);
    std::vector<double> errors;
    for (int k : {1, 2, 4, 8, 16}) {
        StvdOptions o;
        o.k = k;
        const auto r = solver.distance({src}, o);
        errors.push_back(relativeError(r.distance, exact, minExact).mean);
    }
    for (std::size_t i = 1; i < errors.size(); ++i)
        EXPECT_LT(errors[i], errors[i - 1]) << "k index " << i;
    EXPECT_GT(errors.front(), 0.10); // Dijkstra is badly wrong at γ = 10 ...
    EXPECT_LT(errors.back(), 0.02);  // ... STVD with k = 16 is close
}

TEST(Stvd, IsDeterministic)
{
    const auto g = io::makeTorus(2.0, 0.7, 40, 20);
    SurfaceMesh mesh(g);
    const TensorNorm n = curvatureNorm(mesh, 20.0);
    StvdOptions o;
    o.k = 6;
    const auto a = stvdDistance(n, {0, 17}, o);
    const auto b = stvdDistance(n, {0, 17}, o);
    EXPECT_EQ(a.distance, b.distance);
    EXPECT_EQ(a.predecessor, b.predecessor);
    EXPECT_EQ(a.distance[0], 0.0);
    EXPECT_EQ(a.distance[17], 0.0);
}

TEST(Stvd, UnreachedComponentIsInfinite)
{
    // Two disjoint planes: the second is unreached (inf), and counts say so.
    auto g = makePlaneGrid(6);
    const auto nv = static_cast<std::uint32_t>(g.vertexCount());
    auto h = makePlaneGrid(6);
    for (auto& p : h.positions) g.positions.push_back({p[0] + 5, p[1], p[2]});
    for (std::size_t f = 0; f < h.faceCount(); ++f) {
        const auto* c = h.faceBegin(f);
        g.addTriangle(c[0] + nv, c[1] + nv, c[2] + nv);
    }
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    const auto r = stvdDistance(n, {0});
    EXPECT_EQ(r.reached, nv);
    EXPECT_TRUE(std::isinf(r.distance[nv + 3]));
    EXPECT_NEAR(r.maxDistance, std::sqrt(2.0), 1e-9);
}

TEST(Stvd, RejectsBadArguments)
{
    const auto g = makePlaneGrid(4);
    SurfaceMesh mesh(g);
    StandardNorm n(mesh);
    StvdOptions o;
    o.k = 0;
    EXPECT_THROW(stvdDistance(n, {0}, o), InputError);
    try {
        stvdDistance(n, {25});
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "source vertex 25 out of range [0, 25)");
    }
    EXPECT_THROW(stvdDistance(n, {}), InputError);
}

} // namespace
} // namespace quadcrust::geodesy
