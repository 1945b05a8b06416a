// SPDX-License-Identifier: MPL-2.0
/// @file parameterization_test.cpp
/// @brief Center-point parameterisation (thesis 10.4) and its distortion measures: the 2×2
/// singular values, an isometry on a plane (and its orientation options), distortion growing
/// with the decal size on a sphere as the exponential map predicts, continuity across a bridged
/// gap, point-set distortion from neighbourhoods, and the error contracts.
#include "geodesy/parameterization.h"

#include "geodesy/crust_distance.h"
#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/geodesy/crust_fixture.h"
#include "tests/geodesy/test_meshes.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

namespace quadcrust::test {
namespace {

using geodesy::CenterParamOptions;
using geodesy::CrustDistanceSolver;
using geodesy::Vec3;

using CrustSolver = CrustFixture;

/// Two coplanar halves of the unit square (z = 0) with a gap of @p gap around x = 0.5.
io::RawGeometry splitPlane(std::uint32_t n, double gap)
{
    io::RawGeometry g;
    const double w = 0.5 - gap / 2;
    for (int side = 0; side < 2; ++side) {
        const std::uint32_t base = std::uint32_t(g.vertexCount());
        const double x0 = side == 0 ? 0.0 : 0.5 + gap / 2;
        for (std::uint32_t j = 0; j <= n; ++j)
            for (std::uint32_t i = 0; i <= n / 2; ++i)
                g.positions.push_back({x0 + w * i / (n / 2), double(j) / n, 0.0});
        const std::uint32_t row = n / 2 + 1;
        for (std::uint32_t j = 0; j < n; ++j)
            for (std::uint32_t i = 0; i < n / 2; ++i) {
                const std::uint32_t a = base + j * row + i;
                g.addTriangle(a, a + 1, a + row + 1);
                g.addTriangle(a, a + row + 1, a + row);
            }
    }
    g.fileFaces = g.faceCount();
    return g;
}

TEST(SingularValues2, MatchRotationTimesScaling)
{
    // R(0.7) · diag(3, 0.5) · R(−0.2) has singular values 3 and 0.5; a reflection keeps them.
    const double a = 0.7, b = -0.2;
    const double r[2][2] = {{std::cos(a), -std::sin(a)}, {std::sin(a), std::cos(a)}};
    const double q[2][2] = {{std::cos(b), -std::sin(b)}, {std::sin(b), std::cos(b)}};
    double m[2][2];
    for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) m[i][j] = r[i][0] * 3.0 * q[0][j] + r[i][1] * 0.5 * q[1][j];
    auto s = geodesy::detail::singularValues2(m[0][0], m[0][1], m[1][0], m[1][1]);
    EXPECT_NEAR(s[0], 3.0, 1e-12);
    EXPECT_NEAR(s[1], 0.5, 1e-12);
    s = geodesy::detail::singularValues2(m[0][0], m[0][1], -m[1][0], -m[1][1]);
    EXPECT_NEAR(s[0], 3.0, 1e-12);
    EXPECT_NEAR(s[1], 0.5, 1e-12);
    s = geodesy::detail::singularValues2(0, 0, 0, 0);
    EXPECT_EQ(s[0], 0.0);
    EXPECT_EQ(s[1], 0.0);
}

TEST(CenterPointParam, PlaneIsAnIsometryInTheGivenFrame)
{
    const io::RawGeometry g = makePlaneGrid(32, 1.0, 0.25);
    CrustSolver s(g, 128);
    const double S = 0.6, lambda = s.voxelSize();
    const Vec3 c{0.5, 0.45, 0};
    CenterParamOptions po;
    po.tangent = {1, 0, 0};
    po.normal = {0, 0, 1};
    po.size = S;
    const auto p = geodesy::centerPointParam(*s.solver, c, po);
    EXPECT_NEAR(geodesy::dot(p.uAxis, {1, 0, 0}), 1.0, 1e-9);
    EXPECT_NEAR(geodesy::dot(p.vAxis, {0, 1, 0}), 1.0, 1e-9);
    // (u, v) = 0.5 + (p − c) / S, up to a voxel.
    double worst = 0;
    std::size_t inside = 0;
    for (std::size_t i = 0; i < g.vertexCount(); ++i) {
        const auto& x = g.positions[i];
        const double eu = 0.5 + (x[0] - c[0]) / S, ev = 0.5 + (x[1] - c[1]) / S;
        if (eu < 0 || eu > 1 || ev < 0 || ev > 1) continue;
        ++inside;
        worst = std::max(worst, std::hypot(p.uv[i][0] - eu, p.uv[i][1] - ev) * S);
    }
    std::printf("plane: %zu vertices in the square, worst position error %.4f (voxel %.4f)\n", inside, worst,
                lambda);
    EXPECT_LT(worst, lambda);
    EXPECT_NEAR(double(p.coveredVertices), double(inside), 0.05 * double(inside));

    const auto d = geodesy::parameterizationDistortion(g, p.uv);
    std::printf("plane: %llu faces, angle distortion mean %.4f max %.4f, area mean %.4f max %.4f\n",
                static_cast<unsigned long long>(d.elements), d.angle.mean, d.angle.max, d.area.mean, d.area.max);
    ASSERT_TRUE(d.available);
    EXPECT_FALSE(d.fromPoints);
    EXPECT_GT(d.elements, 500u);
    EXPECT_LT(d.angle.mean, 1.02);
    EXPECT_LT(d.area.mean, 1.02);
    EXPECT_LT(d.angle.max, 1.3);
}

TEST(CenterPointParam, UpTangentAndRotationAgree)
{
    const io::RawGeometry g = makePlaneGrid(24, 1.0, 0.25);
    CrustSolver s(g, 96);
    const Vec3 c{0.5, 0.5, 0};
    CenterParamOptions po;
    po.normal = {0, 0, 1};
    po.size = 0.5;
    po.tangent = {1, 0, 0};
    const auto byTangent = geodesy::centerPointParam(*s.solver, c, po);
    po.tangent = {0, 0, 0};
    po.up = {0, 1, 0.3}; // projected into the plane: +y
    const auto byUp = geodesy::centerPointParam(*s.solver, c, po);
    // Rotating by 90° counter-clockwise turns the image's +u to +y.
    po.up = {0, 0, 0};
    po.tangent = {1, 0, 0};
    po.rotationDeg = 90;
    const auto rotated = geodesy::centerPointParam(*s.solver, c, po);
    EXPECT_NEAR(geodesy::dot(rotated.uAxis, {0, 1, 0}), 1.0, 1e-9);
    const double tol = s.voxelSize() / po.size;
    for (std::size_t i = 0; i < g.vertexCount(); ++i) {
        EXPECT_NEAR(byUp.uv[i][0], byTangent.uv[i][0], 1e-6);
        EXPECT_NEAR(byUp.uv[i][1], byTangent.uv[i][1], 1e-6);
        // u' = 0.5 + (y − cy)/S, v' = 0.5 − (x − cx)/S
        const auto& x = g.positions[i];
        if (std::abs(x[0] - c[0]) > 0.25 || std::abs(x[1] - c[1]) > 0.25) continue;
        EXPECT_NEAR(rotated.uv[i][0], 0.5 + (x[1] - c[1]) / po.size, tol);
        EXPECT_NEAR(rotated.uv[i][1], 0.5 - (x[0] - c[0]) / po.size, tol);
    }
}

TEST(ParamDistortion, DetectsAStretchedMap)
{
    // Negative test: a map stretched by 2 along u has angle distortion 2 everywhere.
    const io::RawGeometry g = makePlaneGrid(16, 1.0, 0.25);
    std::vector<std::array<double, 2>> uv(g.vertexCount());
    for (std::size_t i = 0; i < uv.size(); ++i) uv[i] = {0.5 * g.positions[i][0], 0.25 * g.positions[i][1]};
    auto d = geodesy::parameterizationDistortion(g, uv);
    ASSERT_TRUE(d.available);
    EXPECT_NEAR(d.angle.mean, 2.0, 1e-9);
    EXPECT_NEAR(d.angle.max, 2.0, 1e-9);
    EXPECT_NEAR(d.angle.median, 2.0, 1e-9);
    EXPECT_NEAR(d.area.mean, 1.0, 1e-9);
    // Area: (u, v) = (x², y) scales the area by 2x, so it varies across the square.
    for (std::size_t i = 0; i < uv.size(); ++i) uv[i] = {g.positions[i][0] * g.positions[i][0], g.positions[i][1]};
    d = geodesy::parameterizationDistortion(g, uv);
    EXPECT_GT(d.area.max, 3.0);
    // Nothing covered: no measure.
    for (auto& t : uv) t = {2.0, 2.0};
    EXPECT_FALSE(geodesy::parameterizationDistortion(g, uv).available);
}

TEST(CenterPointParam, SphereDistortionGrowsWithSizeAsTheExponentialMapPredicts)
{
    // The inverse exponential map of the unit sphere stretches circles of geodesic radius d by
    // d / sin d and keeps radii: angle distortion d / sin d at distance d from the centre.
    const io::RawGeometry g = io::makeSphere(1.0, 128, 64);
    CrustSolver s(g, 128);
    double measured[2], predicted[2];
    const double sizes[2] = {0.5, 1.5};
    for (int k = 0; k < 2; ++k) {
        CenterParamOptions po;
        po.tangent = {1, 0, 0};
        po.size = sizes[k];
        const auto p = geodesy::centerPointParam(*s.solver, {0, 0, 1}, po);
        const auto d = geodesy::parameterizationDistortion(g, p.uv);
        ASSERT_TRUE(d.available);
        // The prediction over the same faces (all three corners covered), at their centroids.
        double sum = 0;
        std::size_t n = 0;
        for (std::size_t f = 0; f < g.faceCount(); ++f) {
            const std::uint32_t* c = g.faceBegin(f);
            bool in = true;
            Vec3 m{0, 0, 0};
            for (int q = 0; q < 3; ++q) {
                const auto& t = p.uv[c[q]];
                in = in && t[0] >= 0 && t[0] <= 1 && t[1] >= 0 && t[1] <= 1;
                m = geodesy::operator+(m, g.positions[c[q]]);
            }
            if (!in) continue;
            const double dist = std::acos(std::clamp(geodesy::normalized(m)[2], -1.0, 1.0));
            sum += dist > 1e-9 ? dist / std::sin(dist) : 1.0;
            ++n;
        }
        measured[k] = d.angle.mean;
        predicted[k] = sum / double(n);
        std::printf("sphere size %.1f: %llu faces, angle distortion mean %.4f (predicted %.4f) max %.4f, "
                    "area mean %.4f\n",
                    sizes[k], static_cast<unsigned long long>(d.elements), d.angle.mean, predicted[k], d.angle.max,
                    d.area.mean);
        EXPECT_EQ(d.elements, n);
    }
    EXPECT_GT(measured[1], measured[0] + 0.5 * (predicted[1] - predicted[0]));
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(measured[k], predicted[k], 0.02 + 0.25 * (predicted[k] - 1));
}

/// Per pair of vertices facing each other across the gap of splitPlane(40, gap) (same y,
/// x = 0.5 ∓ gap/2) with |y − 0.5| ≤ 0.2: how far (u, v)·S jumps beyond the gap width.
std::vector<double> jumpsAcrossGap(const io::RawGeometry& g, const geodesy::VertexParam& p, double gap, double S)
{
    const std::uint32_t row = 21, perSide = 41 * row;
    std::vector<double> out;
    for (std::uint32_t j = 0; j <= 40; ++j) {
        const std::uint32_t left = j * row + 20, right = perSide + j * row;
        EXPECT_NEAR(g.positions[right][0] - g.positions[left][0], gap, 1e-12);
        if (std::abs(g.positions[left][1] - 0.5) > 0.2) continue;
        const double du = (p.uv[right][0] - p.uv[left][0]) * S, dv = (p.uv[right][1] - p.uv[left][1]) * S;
        out.push_back(std::isfinite(du) && std::isfinite(dv) ? std::hypot(du - gap, dv)
                                                             : std::numeric_limits<double>::infinity());
    }
    return out;
}

TEST(CenterPointParam, ContinuousAcrossABridgedSlot)
{
    // The two halves joined only at their ends (y < 0.1, y > 0.9, by separate patches): the
    // gap between them is a hole, which the crust closes with a sheet (thesis 10.2), and the
    // decal runs straight across it.
    const double gap = 0.02, S = 0.5;
    io::RawGeometry g = splitPlane(40, gap);
    for (double y0 : {0.0, 0.9}) {
        const std::uint32_t b = std::uint32_t(g.vertexCount());
        for (double y : {y0, y0 + 0.1})
            for (double x : {0.49, 0.51}) g.positions.push_back({x, y, 0.0});
        g.addTriangle(b, b + 1, b + 3);
        g.addTriangle(b, b + 3, b + 2);
    }
    g.fileFaces = g.faceCount();
    CenterParamOptions po;
    po.tangent = {1, 0, 0};
    po.normal = {0, 0, 1};
    po.size = S;
    CrustSolver s(g, 128, 0.05);
    const double lambda = s.voxelSize();
    const auto p = geodesy::centerPointParam(*s.solver, {0.4, 0.5, 0}, po);
    const auto jumps = jumpsAcrossGap(g, p, gap, S);
    const double worst = *std::max_element(jumps.begin(), jumps.end());
    std::printf("slot: %llu bridge cells, %zu pairs, worst jump beyond the gap width %.4f (voxel %.4f)\n",
                static_cast<unsigned long long>(s.vox.crust.bridgeCount()), jumps.size(), worst, lambda);
    EXPECT_GT(jumps.size(), 10u);
    EXPECT_LT(worst, 2 * lambda);
}

TEST(CenterPointParam, ReachesALooseHalfThroughItsBridge)
{
    // Two separate halves: without --close-gaps the far one is not reached; with it the crust
    // joins them by a thin thread of bridge cells (the topology-preserving erosion of 10.2 keeps
    // only what connectivity needs), so the map is continuous at that thread and bends around
    // it elsewhere: measured, not asserted, beyond the thread.
    const double gap = 0.02, S = 0.5;
    const io::RawGeometry g = splitPlane(40, gap);
    const Vec3 c{0.4, 0.5, 0};
    CenterParamOptions po;
    po.tangent = {1, 0, 0};
    po.normal = {0, 0, 1};
    po.size = S;
    {
        CrustSolver open(g, 128, 0.0);
        const auto p = geodesy::centerPointParam(*open.solver, c, po);
        std::size_t farReached = 0;
        for (std::size_t i = 0; i < g.vertexCount(); ++i)
            if (g.positions[i][0] > 0.5 && std::isfinite(p.uv[i][0])) ++farReached;
        EXPECT_EQ(farReached, 0u);
    }
    CrustSolver s(g, 128, 0.05);
    ASSERT_GT(s.vox.crust.bridgeCount(), 0u);
    const double lambda = s.voxelSize();
    const auto p = geodesy::centerPointParam(*s.solver, c, po);
    std::size_t farReached = 0;
    for (std::size_t i = 0; i < g.vertexCount(); ++i)
        if (g.positions[i][0] > 0.5 && std::isfinite(p.uv[i][0])) ++farReached;
    EXPECT_EQ(farReached, g.vertexCount() / 2);
    const auto jumps = jumpsAcrossGap(g, p, gap, S);
    const double best = *std::min_element(jumps.begin(), jumps.end());
    const double worst = *std::max_element(jumps.begin(), jumps.end());
    std::printf("split: %llu bridge cells, jump beyond the gap width %.4f at the thread, %.4f worst (voxel %.4f)\n",
                static_cast<unsigned long long>(s.vox.crust.bridgeCount()), best, worst, lambda);
    EXPECT_LT(best, 2 * lambda);
}

TEST(ParamDistortion, PointSetFromNeighbourhoods)
{
    // The plane's vertices without faces: the least-squares Jacobians are isometries too.
    io::RawGeometry g = makePlaneGrid(40, 1.0, 0.2);
    g.faceOffsets = {0};
    g.faceIndices.clear();
    g.fileFaces = 0;
    CrustSolver s(g, 64, 0.05); // points 0.025 apart: their cells touch only with bridging
    CenterParamOptions po;
    po.tangent = {1, 0, 0};
    po.normal = {0, 0, 1};
    po.size = 0.6;
    const auto p = geodesy::centerPointParam(*s.solver, {0.5, 0.5, 0}, po);
    const auto d = geodesy::parameterizationDistortion(g, p.uv);
    std::printf("points: %llu points, angle distortion mean %.4f max %.4f, area mean %.4f max %.4f\n",
                static_cast<unsigned long long>(d.elements), d.angle.mean, d.angle.max, d.area.mean, d.area.max);
    ASSERT_TRUE(d.available);
    EXPECT_TRUE(d.fromPoints);
    EXPECT_GT(d.elements, 400u);
    EXPECT_LT(d.angle.mean, 1.03);
    EXPECT_LT(d.area.mean, 1.03);
    // The same points stretched along u are detected.
    auto stretched = p.uv;
    for (auto& t : stretched) t[0] = 0.5 + 0.5 * (t[0] - 0.5);
    EXPECT_GT(geodesy::parameterizationDistortion(g, stretched).angle.mean, 1.9);
}

TEST(CenterPointParam, RejectsBadOrientationAndFarCentres)
{
    const io::RawGeometry g = makePlaneGrid(16, 1.0, 0.25);
    CrustSolver s(g, 64);
    CenterParamOptions po;
    po.size = 0.3;
    po.up = {0.01, 0, 1}; // within 5° of the normal ±z
    EXPECT_THROW(geodesy::centerPointParam(*s.solver, {0.5, 0.5, 0}, po), std::invalid_argument);
    po.tangent = {1, 0, 0};
    EXPECT_THROW(geodesy::centerPointParam(*s.solver, {0.5, 0.5, 0}, po), std::invalid_argument);
    po.up = {0, 0, 0};
    po.size = 0;
    EXPECT_THROW(geodesy::centerPointParam(*s.solver, {0.5, 0.5, 0}, po), std::invalid_argument);
    po.size = 0.3;
    EXPECT_THROW(geodesy::centerPointParam(*s.solver, {0.5, 0.5, 3.0}, po), InputError);
}

} // namespace
} // namespace quadcrust::test
