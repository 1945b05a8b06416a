// SPDX-License-Identifier: MPL-2.0
/// @file parameterization_test.cpp
/// @brief Center-point parameterisation (thesis 10.4) and its distortion measures: the 2×2
/// singular values, an isometry on a plane (and its orientation options), distortion growing
/// with the decal size on a sphere as the exponential map predicts, continuity across a bridged
/// gap, point-set distortion from neighbourhoods, and the error contracts; the boundary-curve
/// and corner-point parameterisations: the affine map of a planar rectangle (inside and, unfolded,
/// outside it), corners to the unit-square corners on a plane and a sphere, continuity across a
/// bridged slot, and the quadrilaterals they refuse.
#include "geodesy/parameterization.h"

#include "geodesy/crust_distance.h"
#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/geodesy/crust_fixture.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/support/test_data.h"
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
using geodesy::QuadParamOptions;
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

/// The split plane with its halves joined only at their ends (y < 0.1 and y > 0.9, by two
/// small patches across the gap): between them runs a slot of width @p gap.
io::RawGeometry slottedPlane(double gap)
{
    io::RawGeometry g = splitPlane(40, gap);
    for (double y0 : {0.0, 0.9}) {
        const std::uint32_t b = std::uint32_t(g.vertexCount());
        for (double y : {y0, y0 + 0.1})
            for (double x : {0.49, 0.51}) g.positions.push_back({x, y, 0.0});
        g.addTriangle(b, b + 1, b + 3);
        g.addTriangle(b, b + 3, b + 2);
    }
    g.fileFaces = g.faceCount();
    return g;
}

TEST(CenterPointParam, ContinuousAcrossABridgedSlot)
{
    // The two halves joined only at their ends (y < 0.1, y > 0.9, by separate patches): the
    // gap between them is a hole, which the crust closes with a sheet (thesis 10.2), and the
    // decal runs straight across it.
    const double gap = 0.02, S = 0.5;
    const io::RawGeometry g = slottedPlane(gap);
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

// === Boundary curves and corner points

/// Straight polyline from @p a to @p b with @p n segments.
std::vector<Vec3> segmentLine(const Vec3& a, const Vec3& b, int n = 8)
{
    std::vector<Vec3> out;
    for (int i = 0; i <= n; ++i) out.push_back(geodesy::operator+(a, geodesy::operator*(double(i) / n, geodesy::operator-(b, a))));
    return out;
}

/// The rectangle [x0, x1] × [y0, y1] as curves u0, v0, u1, v1 (u0 and v1 given backwards, to
/// check that the curves are oriented by their shared ends).
std::array<std::vector<Vec3>, 4> rectangleCurves(double x0, double y0, double x1, double y1)
{
    return {segmentLine({x0, y0, 0}, {x0, y1, 0}), segmentLine({x0, y0, 0}, {x1, y0, 0}),
            segmentLine({x1, y0, 0}, {x1, y1, 0}), segmentLine({x0, y1, 0}, {x1, y1, 0})};
}

TEST(BoundaryCurveParam, PlanarRectangleIsTheAffineMapAndUnfoldsOutside)
{
    const io::RawGeometry g = makePlaneGrid(40, 1.0, 0.25);
    CrustSolver s(g, 128);
    const double lambda = s.voxelSize();
    const double x0 = 0.2, y0 = 0.3, x1 = 0.8, y1 = 0.7, W = x1 - x0, H = y1 - y0;
    const auto q = geodesy::boundaryCurveParam(*s.solver, rectangleCurves(x0, y0, x1, y1), g);
    EXPECT_NEAR(q.curveLength[0], H, 1e-9);
    EXPECT_NEAR(q.curveLength[1], W, 1e-9);
    const Vec3 expectCorners[4] = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
    for (int k = 0; k < 4; ++k) EXPECT_LT(geodesy::norm(geodesy::operator-(q.corners[k], expectCorners[k])), 1e-9) << k;
    EXPECT_NEAR(q.param.normal[2], 1.0, 1e-9);
    // Inside: u = (x − x0)/W, v = (y − y0)/H up to a voxel. Outside, beyond the 2-voxel kink
    // zone: outside [0,1]² and continued affinely (the fold undone) up to a few voxels.
    double worstIn = 0, worstOut = 0;
    std::size_t inside = 0, coveredOutside = 0, outsideChecked = 0;
    for (std::size_t i = 0; i < g.vertexCount(); ++i) {
        const auto& x = g.positions[i];
        const double eu = (x[0] - x0) / W, ev = (x[1] - y0) / H;
        const auto& t = q.param.uv[i];
        ASSERT_TRUE(std::isfinite(t[0])) << i;
        const double err = std::max(std::abs(t[0] - eu) * W, std::abs(t[1] - ev) * H);
        const bool in = eu >= 0 && eu <= 1 && ev >= 0 && ev <= 1;
        if (in) {
            ++inside;
            worstIn = std::max(worstIn, err);
            continue;
        }
        // Distance outside the rectangle (model units).
        const double out = std::hypot(std::max({x0 - x[0], x[0] - x1, 0.0}), std::max({y0 - x[1], x[1] - y1, 0.0}));
        if (out < 3 * lambda) continue;
        ++outsideChecked;
        if (t[0] >= 0 && t[0] <= 1 && t[1] >= 0 && t[1] <= 1) ++coveredOutside;
        // The unfolded continuation is affine only along a side, away from the corners (near
        // them the nearest point of the other pair's curves is their end); it is first order,
        // off by 2a²/(W + 2a) at distance a, so only the first 6 voxels are checked.
        const double mu = 6 * lambda / W, mv = 6 * lambda / H;
        const bool alongSide = (eu >= mu && eu <= 1 - mu) || (ev >= mv && ev <= 1 - mv);
        if (alongSide && out < 6 * lambda) worstOut = std::max(worstOut, err);
    }
    std::printf("rectangle: %zu vertices inside, %llu covered; worst error inside %.4f, outside along the sides "
                "%.4f (voxel %.4f); %zu of %zu outside vertices covered\n",
                inside, static_cast<unsigned long long>(q.param.coveredVertices), worstIn, worstOut, lambda,
                coveredOutside, outsideChecked);
    EXPECT_LT(worstIn, lambda);
    EXPECT_LT(worstOut, 3 * lambda);
    EXPECT_EQ(coveredOutside, 0u);
    EXPECT_GT(outsideChecked, 500u);
    EXPECT_NEAR(double(q.param.coveredVertices), double(inside), 0.06 * double(inside));

    const auto d = geodesy::parameterizationDistortion(g, q.param.uv);
    std::printf("rectangle: %llu faces, angle distortion mean %.4f median %.4f max %.4f, area mean %.4f\n",
                static_cast<unsigned long long>(d.elements), d.angle.mean, d.angle.median, d.angle.max, d.area.mean);
    ASSERT_TRUE(d.available);
    // The affine map of a 0.6 × 0.4 rectangle onto the unit square has σ1/σ2 = 1.5 exactly.
    EXPECT_NEAR(d.angle.median, 1.5, 0.03);
    EXPECT_NEAR(d.angle.mean, 1.5, 0.05);
    EXPECT_LT(d.area.mean, 1.03);
}

TEST(BoundaryCurveParam, SquareHasNearlyNoDistortion)
{
    const io::RawGeometry g = makePlaneGrid(40, 1.0, 0.25);
    CrustSolver s(g, 128);
    const auto q = geodesy::boundaryCurveParam(*s.solver, rectangleCurves(0.25, 0.25, 0.75, 0.75), g);
    const auto d = geodesy::parameterizationDistortion(g, q.param.uv);
    std::printf("square: %llu faces, angle distortion mean %.4f max %.4f, area mean %.4f\n",
                static_cast<unsigned long long>(d.elements), d.angle.mean, d.angle.max, d.area.mean);
    ASSERT_TRUE(d.available);
    EXPECT_LT(d.angle.mean, 1.03);
    EXPECT_LT(d.area.mean, 1.03);
}

/// |uv(vertex nearest to p) − expected| in model units of a quadrilateral with sides ≈ @p side.
double cornerError(const io::RawGeometry& g, const geodesy::VertexParam& p, const Vec3& at,
                   const std::array<double, 2>& expected, double side)
{
    const auto v = nearestVertex(g, at[0], at[1], at[2]);
    const double vertexOffset = geodesy::norm(geodesy::operator-(g.positions[v], at));
    EXPECT_LT(vertexOffset, 1e-9) << "the test needs a vertex at each corner";
    return std::hypot(p.uv[v][0] - expected[0], p.uv[v][1] - expected[1]) * side;
}

TEST(CornerPointParam, CornersMapToTheUnitSquareCornersOnAPlane)
{
    const io::RawGeometry g = makePlaneGrid(40, 1.0, 0.0); // vertices every 0.025
    CrustSolver s(g, 128);
    const double lambda = s.voxelSize();
    // A general convex quadrilateral, counter-clockwise seen from +z.
    const std::array<Vec3, 4> c{{{0.2, 0.2, 0}, {0.8, 0.25, 0}, {0.75, 0.8, 0}, {0.2, 0.7, 0}}};
    const auto q = geodesy::cornerPointParam(*s.solver, c, g, s.vox.crust);
    const std::array<std::array<double, 2>, 4> unit{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
    double worst = 0;
    for (int k = 0; k < 4; ++k) worst = std::max(worst, cornerError(g, q.param, c[k], unit[k], 0.5));
    std::printf("plane quad: corners within %.4f of the unit square corners (voxel %.4f); sides %.4f %.4f %.4f %.4f\n",
                worst, lambda, q.curveLength[0], q.curveLength[1], q.curveLength[2], q.curveLength[3]);
    EXPECT_LT(worst, 1.5 * lambda);
    // Straight sides on a plane: the paths are the chords.
    EXPECT_NEAR(q.curveLength[1], std::hypot(0.6, 0.05), 0.5 * lambda);
    EXPECT_NEAR(q.curveLength[0], 0.5, 0.5 * lambda);
    EXPECT_GT(q.param.normal[2], 0.99);
    // The corners' order decides the orientation: the image is not mirrored (u × v = +z).
    const auto uc = geodesy::cross(q.param.uAxis, q.param.vAxis);
    EXPECT_GT(uc[2], 0.9);
    // The mid-points of the sides map to the mid-points of the square's sides.
    const Vec3 mid{0.5, 0.225, 0}; // on v0, halfway
    const auto v = nearestVertex(g, mid[0], mid[1]);
    EXPECT_NEAR(q.param.uv[v][1], 0.0, 2 * lambda / 0.5);
    EXPECT_NEAR(q.param.uv[v][0], 0.5, 0.05);
    const auto d = geodesy::parameterizationDistortion(g, q.param.uv);
    ASSERT_TRUE(d.available);
    std::printf("plane quad: angle distortion mean %.4f median %.4f max %.4f, area mean %.4f\n", d.angle.mean,
                d.angle.median, d.angle.max, d.area.mean);
    EXPECT_LT(d.angle.median, 1.3);
}

TEST(CornerPointParam, CornersMapToTheUnitSquareCornersOnASphere)
{
    const io::RawGeometry g = io::makeSphere(1.0, 96, 48);
    CrustSolver s(g, 128);
    const double lambda = s.voxelSize();
    // Four existing vertices around the north pole, counter-clockwise seen from outside.
    std::array<Vec3, 4> c;
    const double target[4][3] = {{0.5, -0.5, 0.7}, {0.5, 0.5, 0.7}, {-0.5, 0.5, 0.7}, {-0.5, -0.5, 0.7}};
    for (int k = 0; k < 4; ++k) {
        c[k] = g.positions[nearestVertex(g, target[k][0], target[k][1], target[k][2])];
    }
    const auto q = geodesy::cornerPointParam(*s.solver, c, g, s.vox.crust);
    const std::array<std::array<double, 2>, 4> unit{{{0, 0}, {1, 0}, {1, 1}, {0, 1}}};
    double worst = 0;
    const double side = q.curveLength[1];
    for (int k = 0; k < 4; ++k) worst = std::max(worst, cornerError(g, q.param, c[k], unit[k], side));
    const auto d = geodesy::parameterizationDistortion(g, q.param.uv);
    std::printf("sphere quad: side %.4f, corners within %.4f (voxel %.4f), %llu vertices covered, angle distortion "
                "mean %.4f max %.4f, area mean %.4f\n",
                side, worst, lambda, static_cast<unsigned long long>(q.param.coveredVertices), d.angle.mean,
                d.angle.max, d.area.mean);
    EXPECT_LT(worst, 1.5 * lambda);
    EXPECT_GT(q.param.coveredVertices, 200u);
    // The covered region is the cap around the pole, not its far side.
    for (std::size_t i = 0; i < g.vertexCount(); ++i)
        if (g.positions[i][2] < 0.5) {
            const auto& t = q.param.uv[i];
            EXPECT_FALSE(t[0] >= 0 && t[0] <= 1 && t[1] >= 0 && t[1] <= 1) << i;
        }
    ASSERT_TRUE(d.available);
    EXPECT_LT(d.angle.mean, 1.25);
}

TEST(CornerPointParam, ContinuousAcrossABridgedSlot)
{
    // As CenterPointParam.ContinuousAcrossABridgedSlot: a square decal straddling the slot,
    // its sides crossing the bridge sheet.
    const double gap = 0.02, S = 0.4;
    const io::RawGeometry g = slottedPlane(gap);
    CrustSolver s(g, 128, 0.05);
    const double lambda = s.voxelSize();
    const std::array<Vec3, 4> c{{{0.3, 0.3, 0}, {0.7, 0.3, 0}, {0.7, 0.7, 0}, {0.3, 0.7, 0}}};
    const auto q = geodesy::cornerPointParam(*s.solver, c, g, s.vox.crust);
    EXPECT_TRUE(q.bridged);
    const auto jumps = jumpsAcrossGap(g, q.param, gap, S);
    const double worst = *std::max_element(jumps.begin(), jumps.end());
    std::printf("slot quad: %zu pairs, worst jump beyond the gap width %.4f (voxel %.4f)\n", jumps.size(), worst,
                lambda);
    EXPECT_GT(jumps.size(), 10u);
    EXPECT_LT(worst, 2 * lambda);
    // Negative check: the halves without the patches that join their ends, and no gap
    // closing: the far corners are on another crust component.
    const io::RawGeometry apart = splitPlane(40, gap);
    CrustSolver open(apart, 128, 0.0);
    EXPECT_NE(inputErrorDetail([&] { geodesy::cornerPointParam(*open.solver, c, apart, open.vox.crust); })
                  .find("not reached"),
              std::string::npos);
}

TEST(CornerPointParam, RejectsCornersThatSpanNoQuadrilateral)
{
    const io::RawGeometry g = makePlaneGrid(24, 1.0, 0.25);
    CrustSolver s(g, 64);
    auto run = [&](const std::array<Vec3, 4>& c) { geodesy::cornerPointParam(*s.solver, c, g, s.vox.crust); };
    auto detail = [&](const std::array<Vec3, 4>& c) { return inputErrorDetail([&] { run(c); }); };
    // Coincident corners.
    EXPECT_NE(detail({{{0.2, 0.2, 0}, {0.2, 0.2, 0}, {0.8, 0.8, 0}, {0.2, 0.8, 0}}}).find("coincide"),
              std::string::npos);
    // Three corners on one straight line (one geodesic).
    EXPECT_NE(detail({{{0.2, 0.2, 0}, {0.5, 0.2, 0}, {0.8, 0.2, 0}, {0.5, 0.8, 0}}}).find("on the geodesic"),
              std::string::npos);
    // All four collinear.
    EXPECT_FALSE(detail({{{0.1, 0.5, 0}, {0.3, 0.5, 0}, {0.6, 0.5, 0}, {0.9, 0.5, 0}}}).empty());
    // A corner far from the input.
    EXPECT_NE(detail({{{0.2, 0.2, 0}, {0.8, 0.2, 0}, {0.8, 0.8, 0}, {0.2, 0.8, 2.0}}}).find("corner 4"),
              std::string::npos);
    // A bow tie (corners out of order): the sides P0P1 and P2P3 cross.
    EXPECT_NE(detail({{{0.2, 0.2, 0}, {0.8, 0.8, 0}, {0.8, 0.2, 0}, {0.2, 0.8, 0}}}).find("touch"), std::string::npos);
    // A proper quadrilateral passes.
    EXPECT_NO_THROW(run({{{0.2, 0.2, 0}, {0.8, 0.2, 0}, {0.8, 0.8, 0}, {0.2, 0.8, 0}}}));
}

TEST(BoundaryCurveParam, RejectsCurvesThatFormNoLoop)
{
    const io::RawGeometry g = makePlaneGrid(24, 1.0, 0.25);
    CrustSolver s(g, 64);
    auto detail = [&](const std::array<std::vector<Vec3>, 4>& c) {
        return inputErrorDetail([&] { geodesy::boundaryCurveParam(*s.solver, c, g); });
    };
    auto c = rectangleCurves(0.2, 0.2, 0.8, 0.8);
    auto broken = c;
    broken[2] = segmentLine({0.8, 0.4, 0}, {0.8, 0.8, 0}); // u1 does not reach v0
    EXPECT_NE(detail(broken).find("do not meet"), std::string::npos);
    broken = c;
    broken[1] = {{0.2, 0.2, 0}};
    EXPECT_NE(detail(broken).find("at least 2"), std::string::npos);
    // Curves in the wrong order (u0, u1, v0, v1): u0 and its "neighbour" u1 do not meet.
    EXPECT_FALSE(detail({c[0], c[2], c[1], c[3]}).empty());
    EXPECT_NO_THROW(geodesy::boundaryCurveParam(*s.solver, c, g));
}

} // namespace
} // namespace quadcrust::test
