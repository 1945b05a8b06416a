// SPDX-License-Identifier: MPL-2.0
/// @file separation_test.cpp
/// @brief Separation indicators and heuristic I on the cube: a belt in the plane x_k = 0 cuts
/// exactly the indicators between corners on opposite sides (by geometry, the sign of x_k), three
/// belts cut all 28, and a hand-made indicator crossing a belt twice on one M4 pre-image is
/// not cut.
#include "layout/separation.h"

#include "layout/cross_field.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

constexpr int kN = 8;

struct Cube {
    Cube() : domain(test::makeCube(kN))
    {
        CrossFieldOptions o;
        o.featureAngleDeg = 45;
        field = computeCrossField(domain, o);
        report = findSingularities(domain, field, o);
    }
    std::uint32_t cellAt(double x, double y, double z) const
    {
        for (std::uint32_t c = 0; c < domain.cellCount(); ++c) {
            const Vec3& p = domain.cell(c).position;
            if (std::abs(p[0] - x) + std::abs(p[1] - y) + std::abs(p[2] - z) < 1e-9) return c;
        }
        return kNoIndex;
    }
    /// The belt in the plane x_axis = 0 through the centre of face +z (axis 0, 1) or +x (axis 2).
    DualLoop belt(const DualLoopBuilder& b, int axis) const
    {
        const std::uint32_t cell = axis == 2 ? cellAt(1, 0, 0) : cellAt(0, 0, 1);
        Vec3 dir{0, 0, 0};
        dir[axis == 2 ? 1 : 1 - axis] = 1; // along the belt
        for (std::uint32_t s = 0; s < domain.sampleCount(); ++s) {
            const auto c = domain.sampleCells(s);
            if (c[0] != cell && c[1] != cell && c[2] != cell) continue;
            for (int sheet = 0; sheet < 4; ++sheet) {
                const Vec3 u = b.m4().direction(b.m4().liftedSample(s, sheet));
                if (u[0] * dir[0] + u[1] * dir[1] + u[2] * dir[2] > 0.9) return b.build(b.m4Vertex(cell, s, sheet));
            }
        }
        return {};
    }
    TriangleMeshDomain domain;
    CrossField field;
    SingularityReport report;
};

} // namespace

TEST(Separation, CubeBeltsCutExactlyThePairsTheySeparate)
{
    const Cube c;
    ASSERT_EQ(c.report.nodes.size(), 8u);
    const SeparationIndicators si(c.domain, c.report.nodes);
    EXPECT_TRUE(si.complete());
    ASSERT_EQ(si.indicators().size(), 28u);
    for (const SeparationIndicator& s : si.indicators()) {
        EXPECT_EQ(s.cells.front(), s.a);
        EXPECT_EQ(s.cells.back(), s.b);
        for (std::size_t k = 1; k + 1 < s.cells.size(); ++k)
            for (const Singularity& n : c.report.nodes) EXPECT_NE(s.cells[k], n.cell);
    }
    DualLoopBuilder b(c.domain, c.field);
    std::vector<int> cutCount(si.indicators().size(), 0);
    for (int axis : {1, 0, 2}) {
        const DualLoop loop = c.belt(b, axis);
        ASSERT_TRUE(loop.found) << "axis " << axis;
        for (std::size_t i = 0; i < si.indicators().size(); ++i) {
            const SeparationIndicator& s = si.indicators()[i];
            const bool apart = (c.domain.cell(s.a).position[axis] > 0) != (c.domain.cell(s.b).position[axis] > 0);
            const CutEstimate e = si.estimateCut(b, loop, i);
            EXPECT_EQ(e.cut, apart) << "axis " << axis << " indicator " << i;
            EXPECT_EQ(e.crossings % 2, apart ? 1 : 0);
            cutCount[i] += e.cut;
        }
        b.accept(loop);
    }
    for (int n : cutCount) EXPECT_GE(n, 1); // all singularities separated
}

TEST(Separation, EvenCrossingsOnOnePreimageDoNotCut)
{
    const Cube c;
    const SeparationIndicators si(c.domain, c.report.nodes);
    DualLoopBuilder b(c.domain, c.field);
    const DualLoop belt = c.belt(b, 1); // plane y = 0
    ASSERT_TRUE(belt.found);
    // Corner (1,1,1) to corner (−1,1,1) on face z = 1, dipping across y = 0 and back.
    const double h = 2.0 / kN;
    SeparationIndicator s;
    for (double y = 1; y > -h - 1e-9; y -= h) s.cells.push_back(c.cellAt(1, y, 1));
    s.cells.push_back(c.cellAt(1 - h, -h, 1));
    s.cells.push_back(c.cellAt(1 - h, 0, 1));
    for (double x = 1 - h; x > -1 - 1e-9; x -= h) s.cells.push_back(c.cellAt(x, h, 1));
    for (double y = 2 * h; y < 1 + 1e-9; y += h) s.cells.push_back(c.cellAt(-1, y, 1));
    for (std::uint32_t cell : s.cells) ASSERT_NE(cell, kNoIndex);
    s.a = s.cells.front();
    s.b = s.cells.back();
    const CutEstimate e = si.estimateCut(b, belt, s);
    EXPECT_EQ(e.crossings, 2);
    EXPECT_EQ(e.preimagesCrossed, 1);
    EXPECT_FALSE(e.cut);
}

TEST(Separation, CandidatesAreCheapestCuttingLoopsAndRespectTheArrangement)
{
    const Cube c;
    const SeparationIndicators si(c.domain, c.report.nodes);
    DualLoopBuilder b(c.domain, c.field);
    auto indicatorOf = [&](const Vec3& pa, const Vec3& pb) {
        const std::uint32_t a = c.cellAt(pa[0], pa[1], pa[2]), bb = c.cellAt(pb[0], pb[1], pb[2]);
        for (std::size_t i = 0; i < si.indicators().size(); ++i) {
            const auto& s = si.indicators()[i];
            if ((s.a == a && s.b == bb) || (s.a == bb && s.b == a)) return i;
        }
        return si.indicators().size();
    };
    // Corners joined by a cube edge along y, then along x: each is cut by a belt across the
    // edge (c_α = its length 8, all such belts tie), and the second belt must not cross the first on M2.
    const std::size_t first = indicatorOf({1, 1, 1}, {1, -1, 1}), second = indicatorOf({1, 1, 1}, {-1, 1, 1});
    ASSERT_LT(first, si.indicators().size());
    ASSERT_LT(second, si.indicators().size());
    const DualLoop l1 = si.candidate(b, first);
    ASSERT_TRUE(l1.found);
    EXPECT_NEAR(l1.cost, 8.0, 0.02 * 8);
    EXPECT_TRUE(si.estimateCut(b, l1, first).cut);
    for (const auto& v : l1.vertices) EXPECT_NEAR(v.position[1], l1.vertices[0].position[1], 1e-9); // a belt y = const
    b.accept(l1);
    const DualLoop l2 = si.candidate(b, second);
    ASSERT_TRUE(l2.found);
    EXPECT_NEAR(l2.cost, 8.0, 0.02 * 8);
    EXPECT_TRUE(si.estimateCut(b, l2, second).cut);
    EXPECT_FALSE(si.estimateCut(b, l2, first).cut); // a belt x = const does not separate y = ±1
    EXPECT_EQ(b.crossingsOnM2(l1, l2), 0);
    // Deterministic for any thread count: the same candidate on one thread.
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const DualLoop again = si.candidate(b, second);
    ASSERT_EQ(again.vertices.size(), l2.vertices.size());
    for (std::size_t k = 0; k < l2.vertices.size(); ++k) EXPECT_EQ(again.vertices[k].m4Vertex, l2.vertices[k].m4Vertex);
}
