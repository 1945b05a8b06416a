// SPDX-License-Identifier: MPL-2.0
/// @file cross_field_test.cpp
/// @brief Cross field: follows the rulings of a cylinder, obeys hard feature and boundary
/// constraints exactly, keeps period jumps 0 on the spanning forest, is smooth on a torus,
/// and is bit-identical for 1 and 2 threads.
#include "layout/cross_field.h"

#include "io/errors.h"
#include "io/synthetic.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Smallest angle between any direction of the cross of sample s and the world direction w.
double crossDeviation(const SurfaceDomain& d, const CrossField& f, std::uint32_t s, const Vec3& w)
{
    const double a = angleInFrame(d.frame(s), w) - f.theta[s];
    const double m = std::remainder(a, M_PI / 2); // in [−π/4, π/4]
    return std::abs(m);
}

} // namespace

TEST(CrossField, CylinderFieldFollowsRulings)
{
    const TriangleMeshDomain d(test::makeCylinder(0.5, 2.0, 48, 40));
    const CrossField f = computeCrossField(d);
    double worst = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) worst = std::max(worst, crossDeviation(d, f, s, {0, 0, 1}));
    EXPECT_LT(worst, 0.5 * M_PI / 180) << "worst deviation from the rulings " << worst * 180 / M_PI << "°";
    // No twist needed: the smooth aligned field has (almost) zero smoothness energy.
    EXPECT_LT(f.smoothnessEnergy, 1e-6);
}

TEST(CrossField, CylinderWithoutAlignmentStillFollowsBoundaries)
{
    // Boundary circles are hard constraints; the smoothest field between them is the rulings.
    const TriangleMeshDomain d(test::makeCylinder(0.5, 2.0, 48, 40));
    CrossFieldOptions o;
    o.alignmentWeight = 0;
    const CrossField f = computeCrossField(d, o);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) EXPECT_LT(crossDeviation(d, f, s, {0, 0, 1}), 1e-6);
}

TEST(CrossField, HardConstraintsAreExactAndTreeJumpsZero)
{
    const TriangleMeshDomain d(test::makeCube(4));
    CrossFieldOptions o;
    o.featureAngleDeg = 45;
    const CrossField f = computeCrossField(d, o);
    std::size_t features = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        if (f.constraint[s] != CrossConstraint::Feature) continue;
        ++features;
        EXPECT_EQ(f.theta[s], f.target[s]);
    }
    // 12 cube edges × 4 segments × 2 sides; a corner triangle may touch two edges.
    EXPECT_LE(features, 96u);
    EXPECT_GE(features, 96u - 2 * 8);
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        if (f.treeLink[l]) {
            EXPECT_EQ(f.periodJump[l], 0);
        }
    }
    std::size_t tree = 0;
    for (char t : f.treeLink) tree += t;
    // A forest with one tree per hard sample: samples − trees links.
    EXPECT_EQ(tree, d.sampleCount() - features);
    // A cube's crosses can follow its edges everywhere: the field is exactly parallel.
    EXPECT_LT(f.smoothnessEnergy, 1e-12);
}

TEST(CrossField, TorusFieldIsSmoothAndPrincipal)
{
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, 64, 32));
    CrossFieldOptions o;
    o.curvature.anisotropyThreshold = 0.1; // every face of this torus is anisotropic enough
    const CrossField f = computeCrossField(d, o);
    EXPECT_EQ(f.curvature.reliableCount, d.sampleCount());
    // Principal directions of a torus are the parallels and meridians.
    double worst = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const Vec3& p = d.frame(s).origin;
        const Vec3 around = {-p[1], p[0], 0};
        const double n = std::hypot(around[0], around[1]);
        worst = std::max(worst, crossDeviation(d, f, s, {around[0] / n, around[1] / n, 0}));
    }
    EXPECT_LT(worst, 2.0 * M_PI / 180);
    EXPECT_GT(f.integerVariables, 0u);
}

TEST(CrossField, SameFieldForAnyThreadCount)
{
    const TriangleMeshDomain d(io::makeSphere(1.0, 48, 24));
    CrossField one, two;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = computeCrossField(d);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        two = computeCrossField(d);
    }
    EXPECT_EQ(one.theta, two.theta);
    EXPECT_EQ(one.periodJump, two.periodJump);
}

TEST(CrossField, RejectsInvalidOptions)
{
    const TriangleMeshDomain d(io::makeSphere(1.0, 8, 4));
    CrossFieldOptions o;
    o.alignmentWeight = -1;
    EXPECT_THROW(computeCrossField(d, o), InputError);
    o.alignmentWeight = 100;
    o.featureAngleDeg = 200;
    EXPECT_THROW(computeCrossField(d, o), InputError);
}
