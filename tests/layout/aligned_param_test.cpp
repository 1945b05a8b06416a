// SPDX-License-Identifier: MPL-2.0
/// @file aligned_param_test.cpp
/// @brief Field-aligned parameterisation with transitions and node constraints (thesis 6.4).
#include "layout/aligned_param.h"

#include "io/synthetic.h"
#include "layout/cross_field.h"
#include "layout/singularities.h"
#include "layout/sizing_field.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

double totalArea(const TriangleMeshDomain& d)
{
    double a = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) a += d.sampleArea(s);
    return a;
}

/// Corners of both samples of every cut link satisfy the rigid transition exactly.
double worstTransition(const TriangleMeshDomain& d, const AlignedParam& p)
{
    double worst = 0;
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const DomainLink& k = d.link(l);
        const auto ca = d.sampleCells(k.a), cb = d.sampleCells(k.b);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) {
                if (ca[i] != cb[j]) continue;
                Vec2 x = p.cornerUV[k.a][i];
                for (int q = 0; q < p.transitionTurns[l]; ++q) x = {-x[1], x[0]};
                const Vec2 y = p.cornerUV[k.b][j];
                worst = std::max(worst, std::hypot(y[0] - x[0] - p.translation[l][0], y[1] - x[1] - p.translation[l][1]));
            }
    }
    return worst;
}

} // namespace

/// The cube with a field along its edges has an exact seamless parameterisation (each side a
/// square of the plane): energy ~0, no folds. A wrong rotation convention across the cut
/// leaves an energy of the order of the area.
TEST(AlignedParam, CubeHasAnAlmostExactSeamlessMap)
{
    const test::Stage1 s1(test::makeCube(8), 45);
    const TriangleMeshDomain& d = s1.domain;
    const CrossField& f = s1.field;
    ASSERT_EQ(s1.report.nodes.size(), 8u);
    const AlignedParam p = computeAlignedParam(d, f);
    const double A = totalArea(d);
    EXPECT_LT(p.energy / A, 1e-6);
    EXPECT_EQ(p.folds, 0u);
    EXPECT_LT(p.maxConstraintResidual, 1e-9);
    EXPECT_LT(worstTransition(d, p), 1e-9);
    std::size_t cuts = 0;
    for (char c : p.cutLink) cuts += c != 0;
    EXPECT_GT(cuts, 0u);
    const ParamQuality q = measureParamQuality(d, p, {}, {}, {});
    EXPECT_NEAR(q.conformal, 2.0, 1e-4);
}

/// E_confor leaves out faces the map flattens to slivers (σ2 < 10⁻³ σ1) and counts them: the
/// cube's exact map with one face's corner pulled onto the line through the other two (σ2 ~
/// 10⁻⁶ σ1, still positive area) gives 2 over the other faces and 1 collapsed face; one face
/// stretched only 10 times stays in the mean and raises it by its share.
TEST(AlignedParam, CollapsedFaceIsCountedNotAveraged)
{
    const test::Stage1 s1(test::makeCube(8), 45);
    const TriangleMeshDomain& d = s1.domain;
    const AlignedParam exact = computeAlignedParam(d, s1.field);
    const auto squash = [&](double keep) {
        AlignedParam p = exact;
        auto& uv = p.cornerUV[0];
        // Corner 2 towards the line through corners 0 and 1, keeping its position along it.
        const Vec2 e{uv[1][0] - uv[0][0], uv[1][1] - uv[0][1]}, w{uv[2][0] - uv[0][0], uv[2][1] - uv[0][1]};
        const double t = (e[0] * w[0] + e[1] * w[1]) / (e[0] * e[0] + e[1] * e[1]);
        const Vec2 foot{uv[0][0] + t * e[0], uv[0][1] + t * e[1]};
        uv[2] = {foot[0] + keep * (uv[2][0] - foot[0]), foot[1] + keep * (uv[2][1] - foot[1])};
        return measureParamQuality(d, p, {}, {}, {});
    };
    const ParamQuality sliver = squash(1e-6), stretched = squash(0.1);
    EXPECT_EQ(sliver.folds, 0u);
    EXPECT_EQ(sliver.collapsed, 1u);
    EXPECT_NEAR(sliver.conformal, 2.0, 1e-4);
    EXPECT_EQ(stretched.collapsed, 0u);
    EXPECT_GT(stretched.conformal, 2.0 + 1e-4); // ~10 on one face of 768
    EXPECT_LT(stretched.conformal, 2.1);
}

namespace {

/// The unit square with a cross field that turns at rate k along x: world angle k·x, no
/// singularity. Its curl is k everywhere, so no map has exactly these gradients; scaled by
/// e^{k·y} (the harmonic conjugate of the angle) it is a gradient field.
struct RotatingPlane {
    explicit RotatingPlane(double k) : domain(test::makePlaneGrid(24, 1.0, 0.25)), rate(k)
    {
        const std::size_t S = domain.sampleCount(), L = domain.linkCount();
        field.theta.resize(S);
        for (std::uint32_t s = 0; s < S; ++s) {
            const TangentFrame& f = domain.frame(s);
            field.theta[s] = k * f.origin[0] - std::atan2(f.e1[1], f.e1[0]);
        }
        field.periodJump.resize(L);
        for (std::uint32_t l = 0; l < L; ++l) {
            const DomainLink& e = domain.link(l);
            field.periodJump[l] = int(std::lround((field.theta[e.b] - field.theta[e.a] - e.transport) / (M_PI / 2)));
        }
        opts.alignBoundary = false;
    }
    /// Area-weighted mean of the angle between ∇u and its target direction (radians), and of
    /// |log(|∇u| / target length)|.
    std::pair<double, double> deviation(const AlignedParam& p) const
    {
        double angle = 0, length = 0, area = 0;
        for (std::uint32_t s = 0; s < domain.sampleCount(); ++s) {
            const auto cells = domain.sampleCells(s);
            double x[3], y[3];
            for (int i = 0; i < 3; ++i) x[i] = domain.cell(cells[i]).position[0], y[i] = domain.cell(cells[i]).position[1];
            const double a2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
            Vec2 gu{0, 0};
            for (int i = 0; i < 3; ++i) {
                const int j = (i + 1) % 3, m = (i + 2) % 3;
                gu[0] += p.cornerUV[s][i][0] * (y[j] - y[m]) / a2;
                gu[1] += p.cornerUV[s][i][0] * (x[m] - x[j]) / a2;
            }
            const TangentFrame& f = domain.frame(s);
            const double phi = p.chartAngle[s] + std::atan2(f.e1[1], f.e1[0]);
            double d = std::atan2(gu[1], gu[0]) - phi;
            d = std::remainder(d, 2 * M_PI);
            angle += a2 / 2 * std::abs(d);
            length += a2 / 2 * std::abs(std::log(std::hypot(gu[0], gu[1]) / p.targetLength[s]));
            area += a2 / 2;
        }
        return {angle / area, length / area};
    }
    TriangleMeshDomain domain;
    double rate;
    CrossField field;
    AlignedParamOptions opts;
};

} // namespace

/// The curl-reducing sizing (6.4.3) of the rotating field is e^{k·y} up to a constant factor:
/// log of the factor fitted by a + b·x + c·y gives c = k and b = 0 (a sign error in the
/// harmonic conjugate gives c = −k).
TEST(SizingField, RotatingPlaneFieldIsScaledByTheHarmonicConjugate)
{
    const RotatingPlane r(1.2);
    const std::vector<double> f = curlReducingSizing(r.domain, r.field);
    ASSERT_EQ(f.size(), r.domain.sampleCount());
    // Slopes of log f along x and y (area-weighted; x and y are uncorrelated on the square).
    double area = 0, sq = 0, mx = 0, my = 0, ml = 0;
    for (std::uint32_t s = 0; s < r.domain.sampleCount(); ++s) {
        const double a = r.domain.sampleArea(s);
        const Vec3& o = r.domain.frame(s).origin;
        area += a, sq += a * f[s] * f[s], mx += a * o[0], my += a * o[1], ml += a * std::log(f[s]);
    }
    mx /= area, my /= area, ml /= area;
    double vx = 0, vy = 0, cx = 0, cy = 0;
    for (std::uint32_t s = 0; s < r.domain.sampleCount(); ++s) {
        const double a = r.domain.sampleArea(s);
        const Vec3& o = r.domain.frame(s).origin;
        const double l = std::log(f[s]) - ml;
        vx += a * (o[0] - mx) * (o[0] - mx), vy += a * (o[1] - my) * (o[1] - my);
        cx += a * (o[0] - mx) * l, cy += a * (o[1] - my) * l;
    }
    const double fit[3] = {ml, cx / vx, cy / vy};
    EXPECT_NEAR(fit[2], 1.2, 0.06);
    EXPECT_NEAR(fit[1], 0.0, 0.06);
    EXPECT_NEAR(sq / area, 1.0, 1e-9); // normalised: the mean squared factor is 1
}

/// With the sizing the rotating field is integrable, so the seamless map follows it: the
/// energy (6.1) falls to a small part of the unsized one, and ∇u's direction error with it.
TEST(AlignedParam, SizingMakesARotatingFieldIntegrable)
{
    const RotatingPlane r(1.2);
    const AlignedParam plain = computeAlignedParam(r.domain, r.field, {}, r.opts);
    AlignedParamOptions sized = r.opts;
    sized.curlSizing = true;
    const AlignedParam p = computeAlignedParam(r.domain, r.field, {}, sized);
    EXPECT_EQ(p.folds, 0u);
    EXPECT_GT(plain.energy, 1e-3);
    EXPECT_LT(p.energy, 0.05 * plain.energy);
    EXPECT_LT(r.deviation(p).first, 0.3 * r.deviation(plain).first);
}

/// The anisotropic norm (6.4.3) trades length for direction: with ratio 10, ∇u turns less from
/// its target direction and changes its length more than with the plain norm.
TEST(AlignedParam, AnisotropicNormTurnsGradientsLessThanItStretchesThem)
{
    const RotatingPlane r(1.2);
    const AlignedParam plain = computeAlignedParam(r.domain, r.field, {}, r.opts);
    AlignedParamOptions aniso = r.opts;
    aniso.anisotropy = 10;
    const AlignedParam p = computeAlignedParam(r.domain, r.field, {}, aniso);
    const auto [angle0, length0] = r.deviation(plain);
    const auto [angle1, length1] = r.deviation(p);
    EXPECT_LT(angle1, 0.5 * angle0);
    EXPECT_GT(length1, length0);
    EXPECT_EQ(p.folds, 0u);
}
