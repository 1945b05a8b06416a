// SPDX-License-Identifier: MPL-2.0
// Determinant constraints, elastic (slack) constraints and the iterate monitor of the Ipopt QP.
#include "geodesy/detail/quadratic_program.h"

#include <gtest/gtest.h>

#include <cmath>

using quadcrust::geodesy::detail::QuadraticProgram;
using quadcrust::geodesy::detail::determinantCanBePositive;
using quadcrust::geodesy::detail::solveQuadraticProgram;

namespace {

/// min ½((a − 1)² + b² + c² + d²) over x = (a, b, c, d) subject to ad − bc ≥ 1; optionally with
/// bounds a = 1, b = c = 0, d ≤ dMax.
QuadraticProgram nearestUnitDeterminant(double slackWeight, double dMax = 0)
{
    QuadraticProgram qp;
    qp.variables = 4;
    for (std::uint32_t i = 0; i < 4; ++i) qp.q.push_back({i, i, 1.0});
    qp.c = {-1, 0, 0, 0};
    QuadraticProgram::Determinant det;
    det.a = {{0, 1.0}};
    det.b = {{1, 1.0}};
    det.c = {{2, 1.0}};
    det.d = {{3, 1.0}};
    det.lower = 1;
    det.slackWeight = slackWeight;
    qp.determinants.push_back(det);
    qp.start = {1, 0, 0, 0};
    if (dMax != 0) {
        qp.xl = {1, 0, 0, -1};
        qp.xu = {1, 0, 0, dMax};
    }
    return qp;
}

} // namespace

TEST(QuadraticProgram, DeterminantConstraintIsActiveAtTheOptimum)
{
    // With b = c = 0 and d = 1/a: (a − 1)² + a⁻² is least where a⁴ − a³ − 1 = 0.
    const auto r = solveQuadraticProgram(nearestUnitDeterminant(0));
    ASSERT_TRUE(r.succeeded);
    ASSERT_EQ(r.x.size(), 4u);
    const double a = r.x[0], d = r.x[3];
    EXPECT_NEAR(a * d - r.x[1] * r.x[2], 1, 1e-7);
    EXPECT_NEAR(std::pow(a, 4) - std::pow(a, 3) - 1, 0, 1e-6);
    EXPECT_NEAR(r.x[1], 0, 1e-7);
    EXPECT_NEAR(r.x[2], 0, 1e-7);
    EXPECT_TRUE(r.slack.empty());
}

TEST(QuadraticProgram, ElasticConstraintHasTheHardOptimumWhereItIsFeasible)
{
    const auto hard = solveQuadraticProgram(nearestUnitDeterminant(0));
    const auto soft = solveQuadraticProgram(nearestUnitDeterminant(10));
    ASSERT_TRUE(soft.succeeded);
    ASSERT_EQ(soft.slack.size(), 1u);
    EXPECT_NEAR(soft.slack[0], 0, 1e-7); // an exact penalty: the weight exceeds the multiplier
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(soft.x[std::size_t(i)], hard.x[std::size_t(i)], 1e-6);
}

TEST(QuadraticProgram, ElasticConstraintKeepsAnInfeasibleProgramSolvable)
{
    // a = 1, b = c = 0 and d ≤ ½: the determinant d cannot reach 1.
    EXPECT_FALSE(solveQuadraticProgram(nearestUnitDeterminant(0, 0.5)).succeeded);
    // ½d² + 10 s with d + s ≥ 1: d goes to its bound, the slack takes the rest.
    const auto soft = solveQuadraticProgram(nearestUnitDeterminant(10, 0.5));
    ASSERT_TRUE(soft.succeeded);
    EXPECT_NEAR(soft.x[3], 0.5, 1e-6);
    ASSERT_EQ(soft.slack.size(), 1u);
    EXPECT_NEAR(soft.slack[0], 0.5, 1e-6);
}

TEST(QuadraticProgram, MonitorSeesEveryVariableAndCanEndTheSolve)
{
    int calls = 0;
    bool fixedSeen = true;
    const auto r = solveQuadraticProgram(nearestUnitDeterminant(10, 0.5), 500, 1e-9, [&](int iteration, const double* z) {
        ++calls;
        // Ipopt drops fixed variables from its iterate; the monitor gets them back.
        fixedSeen = fixedSeen && z[0] == 1 && z[1] == 0 && z[2] == 0 && z[3] <= 0.5 + 1e-9 && z[4] >= 0;
        return iteration < 2;
    });
    EXPECT_TRUE(r.stopped);
    EXPECT_FALSE(r.succeeded);
    EXPECT_EQ(calls, 3); // iterations 0, 1, 2; the third call ends it
    EXPECT_TRUE(fixedSeen);
    const auto full = solveQuadraticProgram(nearestUnitDeterminant(10, 0.5), 500, 1e-9, [](int, const double*) { return true; });
    EXPECT_FALSE(full.stopped);
    EXPECT_TRUE(full.succeeded);
}

TEST(QuadraticProgram, DeterminantCanBePositiveExactlyOutsideNonPositiveSubspaces)
{
    using Det = QuadraticProgram::Determinant;
    // [[x0, x1], [x2, x3]]: every matrix.
    EXPECT_TRUE(determinantCanBePositive(Det{{{0, 1.0}}, {{1, 1.0}}, {{2, 1.0}}, {{3, 1.0}}}));
    // First row zero (u constant over the face): det ≡ 0.
    EXPECT_FALSE(determinantCanBePositive(Det{{}, {}, {{2, 1.0}}, {{3, 1.0}}}));
    // Conformal [[p, q], [−q, p]]: det = p² + q² > 0 off the origin.
    EXPECT_TRUE(determinantCanBePositive(Det{{{0, 1.0}}, {{1, 1.0}}, {{1, -1.0}}, {{0, 1.0}}}));
    // Anti-conformal [[p, q], [q, −p]]: det = −p² − q² ≤ 0 (a reflection, folded or collapsed).
    EXPECT_FALSE(determinantCanBePositive(Det{{{0, 1.0}}, {{1, 1.0}}, {{1, 1.0}}, {{0, -1.0}}}));
    // One unknown: p·I (det p²) against diag(p, −p) (det −p²); scaled forms change nothing.
    EXPECT_TRUE(determinantCanBePositive(Det{{{5, 3.0}}, {}, {}, {{5, 3.0}}}));
    EXPECT_FALSE(determinantCanBePositive(Det{{{5, 3.0}}, {}, {}, {{5, -3.0}}}));
    // Two unknowns tied so that both rows are equal: det ≡ 0.
    EXPECT_FALSE(determinantCanBePositive(Det{{{0, 1.0}}, {{1, 2.0}}, {{0, 1.0}}, {{1, 2.0}}}));
    // No unknowns at all.
    EXPECT_FALSE(determinantCanBePositive(Det{}));
}
