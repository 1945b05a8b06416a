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
