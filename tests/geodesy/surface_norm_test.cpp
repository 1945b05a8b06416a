// SPDX-License-Identifier: MPL-2.0
/// @file surface_norm_test.cpp
/// @brief Tensor norms from direction fields (loop metric 5.1.4) and from curvature.
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "io/raw_geometry.h"
#include "io/synthetic.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>

namespace quadcrust::geodesy {
namespace {

TEST(SurfaceNorm, FieldNormIsTheLoopMeasure)
{
    const auto g = test::makePlaneGrid(3);
    SurfaceMesh m(g);
    const Vec3 u = normalized(Vec3{1, 1, 0});
    const double gamma = 30;
    const TensorNorm n = directionFieldNorm(m, projectedConstantField(m, u), gamma);
    EXPECT_DOUBLE_EQ(n.maxAnisotropy(), gamma);
    for (double theta : {0.0, 0.3, 1.0, 1.5707963267948966}) {
        const Vec3 b = cross(Vec3{0, 0, 1}, u);
        const Vec3 v = 2.0 * (std::cos(theta) * u + std::sin(theta) * b);
        const double expect = 2.0 * std::sqrt(std::cos(theta) * std::cos(theta) +
                                              gamma * gamma * std::sin(theta) * std::sin(theta));
        EXPECT_NEAR(n.faceNorm(0, v), expect, 1e-12 * expect);
        EXPECT_NEAR(n.edgeNorm(0, v), expect, 1e-12 * expect);
        EXPECT_NEAR(n.vertexNorm(4, v), expect, 1e-12 * expect);
    }
}

TEST(SurfaceNorm, GammaOneIsTheStandardNorm)
{
    const auto g = io::makeSphere(1.0, 12, 6);
    SurfaceMesh m(g);
    const TensorNorm n = directionFieldNorm(m, projectedConstantField(m, {0, 0, 1}), 1.0);
    const Vec3 v{0.3, -0.2, 0.7};
    for (std::uint32_t f = 0; f < m.faceCount(); ++f) EXPECT_NEAR(n.faceNorm(f, v), norm(v), 1e-12);
}

TEST(SurfaceNorm, CurvatureDirectionsOnCylinder)
{
    // Open cylinder of radius 0.5 along z: minimal |κ| along the axis, maximal 1/r around it.
    io::RawGeometry g;
    const int nu = 48, nz = 10;
    for (int j = 0; j <= nz; ++j)
        for (int i = 0; i < nu; ++i) {
            const double a = 2 * 3.14159265358979323846 * i / nu;
            g.positions.push_back({0.5 * std::cos(a), 0.5 * std::sin(a), 0.1 * j});
        }
    for (int j = 0; j < nz; ++j)
        for (int i = 0; i < nu; ++i) {
            const std::uint32_t a = j * nu + i, b = j * nu + (i + 1) % nu;
            g.addTriangle(a, b, b + nu);
            g.addTriangle(a, b + nu, a + nu);
        }
    SurfaceMesh m(g);
    const auto pc = faceCurvatures(m);
    const TensorNorm n = curvatureNorm(m, 10.0);
    int checked = 0;
    for (std::uint32_t f = 0; f < m.faceCount(); ++f) {
        const auto& t = m.triangle(f);
        const double zc = (m.position(t[0])[2] + m.position(t[1])[2] + m.position(t[2])[2]) / 3;
        if (zc < 0.15 || zc > 0.85) continue; // boundary rows have one-sided vertex normals
        EXPECT_GT(std::abs(pc[f].minDir[2]), 0.99) << f;
        EXPECT_NEAR(std::abs(pc[f].kMax), 2.0, 0.05) << f;
        EXPECT_LT(std::abs(pc[f].kMin), 0.05) << f;
        // Cheap along the axis, close to γ times more expensive around it.
        EXPECT_NEAR(n.faceNorm(f, {0, 0, 1}), 1.0, 0.05);
        EXPECT_GT(n.faceNorm(f, pc[f].maxDir), 9.0);
        ++checked;
    }
    EXPECT_GT(checked, 300);
}

TEST(SurfaceNorm, SphereCurvatureNormIsNearlyIsotropic)
{
    const auto g = io::makeSphere(2.0, 64, 32);
    SurfaceMesh m(g);
    const TensorNorm n = curvatureNorm(m, 20.0);
    const auto pc = faceCurvatures(m);
    std::size_t nearIso = 0;
    for (std::uint32_t f = 0; f < m.faceCount(); ++f) {
        EXPECT_NEAR(std::abs(pc[f].kMax), 0.5, 0.1);
        const double ratio = n.faceNorm(f, pc[f].maxDir) / n.faceNorm(f, pc[f].minDir);
        if (ratio < 3.0) ++nearIso;
    }
    EXPECT_GT(nearIso, m.faceCount() * 9 / 10);
}

TEST(SurfaceNorm, FunctionNormDefaultsAverageFaces)
{
    const auto g = test::makePlaneGrid(2, 1.0, 0.0);
    SurfaceMesh m(g);
    // A non-elliptic (L1-like) norm.
    FunctionNorm n(m, [](std::uint32_t, const Vec3& v) { return std::abs(v[0]) + std::abs(v[1]); }, 2.0);
    EXPECT_DOUBLE_EQ(n.edgeNorm(0, {0.5, -0.25, 0}), 0.75);
    EXPECT_DOUBLE_EQ(n.vertexNorm(4, {0.5, -0.25, 0}), 0.75);
    Sym3 t;
    EXPECT_FALSE(n.edgeTensor(0, t));
}

TEST(SurfaceNorm, RejectsBadParameters)
{
    const auto g = test::makePlaneGrid(2);
    SurfaceMesh m(g);
    EXPECT_THROW(directionFieldNorm(m, projectedConstantField(m, {1, 0, 0}), 0.5), InputError);
    EXPECT_THROW(directionFieldNorm(m, projectedConstantField(m, {1, 0, 0}), std::nan("")), InputError);
    EXPECT_THROW(directionFieldNorm(m, std::vector<Vec3>(3, Vec3{1, 0, 0}), 2.0), InputError);
    EXPECT_THROW(curvatureNorm(m, 0.0), InputError);
    EXPECT_THROW(vertexFieldToFaces(m, std::vector<Vec3>(2)), InputError);
}

} // namespace
} // namespace quadcrust::geodesy
