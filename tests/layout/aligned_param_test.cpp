// SPDX-License-Identifier: MPL-2.0
/// @file aligned_param_test.cpp
/// @brief Field-aligned parameterisation with transitions and node constraints (thesis 6.4).
#include "layout/aligned_param.h"

#include "io/synthetic.h"
#include "layout/cross_field.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"

#include <gtest/gtest.h>

#include <cmath>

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
