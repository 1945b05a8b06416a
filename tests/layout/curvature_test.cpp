// SPDX-License-Identifier: MPL-2.0
/// @file curvature_test.cpp
/// @brief Shape-operator fit against analytic curvatures (sphere, cylinder, torus), the
/// reliability selection, scale-awareness of the integration radius on noisy input, and
/// independence of the thread count.
#include "layout/curvature.h"

#include "io/errors.h"
#include "io/synthetic.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <cstdio>
#include <random>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Angle (radians, in [0, π/2]) between a sample's κmin direction and the z axis.
double minDirectionToAxis(const SurfaceDomain& d, std::uint32_t s, const SampleCurvature& c)
{
    const Vec3 dir = directionInFrame(d.frame(s), c.maxAngle + M_PI / 2);
    return std::acos(std::min(1.0, std::abs(dir[2])));
}

} // namespace

TEST(Curvature, SphereIsUmbilicAndUnreliable)
{
    const double R = 2.0;
    const TriangleMeshDomain d(io::makeSphere(R, 64, 32));
    const CurvatureField c = estimateCurvature(d);
    ASSERT_EQ(c.samples.size(), d.sampleCount());
    double meanMax = 0, meanMin = 0;
    for (const auto& s : c.samples) {
        meanMax += s.kMax;
        meanMin += s.kMin;
    }
    meanMax /= double(c.samples.size());
    meanMin /= double(c.samples.size());
    EXPECT_NEAR(meanMax, 1 / R, 0.05 / R);
    EXPECT_NEAR(meanMin, 1 / R, 0.05 / R);
    // Umbilic everywhere: principal directions carry no information there.
    EXPECT_LT(double(c.reliableCount), 0.05 * double(c.samples.size()));
}

TEST(Curvature, CylinderHasRulingsAsMinimalDirections)
{
    const double R = 0.5;
    const TriangleMeshDomain d(test::makeCylinder(R, 2.0, 48, 40));
    CurvatureOptions o;
    o.anisotropyThreshold = 0.1; // |κmax − κmin| · radius ≈ 2 · 0.07 here
    const CurvatureField c = estimateCurvature(d, o);
    std::size_t interior = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const double z = d.frame(s).origin[2];
        if (z < 0.2 || z > 1.8) continue; // fits near the rim see only one side
        ++interior;
        const auto& k = c.samples[s];
        EXPECT_NEAR(k.kMax, 1 / R, 0.05 / R);
        EXPECT_NEAR(k.kMin, 0.0, 0.05 / R);
        EXPECT_LT(minDirectionToAxis(d, s, k), 1.0 * M_PI / 180);
        EXPECT_TRUE(k.reliable);
    }
    EXPECT_GT(interior, 1000u);
}

TEST(Curvature, TorusCurvaturesMatchTheFormula)
{
    const double R = 1.0, r = 0.35;
    const TriangleMeshDomain d(io::makeTorus(R, r, 96, 48));
    CurvatureOptions o;
    o.anisotropyThreshold = 0.1;
    const CurvatureField c = estimateCurvature(d, o);
    double worst = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const Vec3& p = d.frame(s).origin;
        const double rho = std::hypot(p[0], p[1]);
        const double cosv = (rho - R) / r; // distance from the axis encodes the tube angle
        const double k1 = 1 / r, k2 = cosv / (R + r * cosv);
        worst = std::max(worst, std::abs(c.samples[s].kMax - k1) / k1);
        worst = std::max(worst, std::abs(c.samples[s].kMin - k2) / k1);
    }
    EXPECT_LT(worst, 0.05);
    EXPECT_EQ(c.reliableCount, d.sampleCount()); // never umbilic when R > 2r
}

TEST(Curvature, LargerIntegrationRadiusTamesNoise)
{
    io::RawGeometry g = test::makeCylinder(0.5, 2.0, 96, 80);
    std::mt19937 rng(7);
    std::normal_distribution<double> noise(0.0, 0.002); // ~6% of the edge length
    for (auto& p : g.positions)
        for (auto& x : p) x += noise(rng);
    const TriangleMeshDomain d(g);
    auto meanError = [&](double radius) {
        CurvatureOptions o;
        o.integrationRadius = radius;
        const CurvatureField c = estimateCurvature(d, o);
        double sum = 0;
        int n = 0;
        for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
            const double z = d.frame(s).origin[2];
            if (z < 0.4 || z > 1.6) continue;
            sum += minDirectionToAxis(d, s, c.samples[s]);
            ++n;
        }
        return sum / n;
    };
    const double small = meanError(0), large = meanError(0.2);
    std::printf("mean ruling error: radius 0 %.2f deg, radius 0.2 %.2f deg\n", small * 180 / M_PI, large * 180 / M_PI);
    EXPECT_LT(large, 0.3 * small) << "radius 0: " << small << " rad, radius 0.15: " << large << " rad";
    EXPECT_LT(large, 8.0 * M_PI / 180);
}

TEST(Curvature, SameResultForAnyThreadCount)
{
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, 64, 32));
    CurvatureField one, two;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = estimateCurvature(d);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        two = estimateCurvature(d);
    }
    for (std::size_t s = 0; s < one.samples.size(); ++s) {
        EXPECT_EQ(one.samples[s].kMax, two.samples[s].kMax);
        EXPECT_EQ(one.samples[s].maxAngle, two.samples[s].maxAngle);
    }
}

TEST(Curvature, RejectsInvalidOptions)
{
    const TriangleMeshDomain d(io::makeSphere(1.0, 8, 4));
    CurvatureOptions o;
    o.integrationRadius = -1;
    EXPECT_THROW(estimateCurvature(d, o), InputError);
    o.integrationRadius = std::nan("");
    EXPECT_THROW(estimateCurvature(d, o), InputError);
}
