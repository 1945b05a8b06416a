// SPDX-License-Identifier: MPL-2.0
/// @file refinement_test.cpp
/// @brief 1-to-4 refinement with the field carried over: the refined mesh's counts (V + E
/// vertices, 4F faces, same χ), crosses that keep their 3D directions, link residuals equal to
/// the parent's, singularities recomputed on the refined mesh equal to the input's, and stage 2
/// made valid by it on a mesh too coarse for loops.
#include "layout/refinement.h"

#include "layout/dual_loop_layout.h"
#include "layout/detail/vec.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <utility>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// A cube with n × n squares per side and its stage-1 field along the edges.
struct Coarse : test::Stage1 {
    explicit Coarse(int n) : test::Stage1(test::makeCube(n), 45) {}
};

std::size_t edgeCount(const TriangleMeshDomain& d)
{
    std::set<std::pair<std::uint32_t, std::uint32_t>> e;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        for (int k = 0; k < 3; ++k) e.insert(std::minmax(c[k], c[(k + 1) % 3]));
    }
    return e.size();
}

} // namespace

TEST(Refinement, SplitsEveryFaceInFourAndKeepsTheSurface)
{
    const Coarse c(2);
    const RefinedDomain r = refineForLayout(c.domain, c.field, c.report.nodes);
    const TriangleMeshDomain& d = *r.domain;
    EXPECT_EQ(d.sampleCount(), 4 * c.domain.sampleCount());
    EXPECT_EQ(d.cellCount(), c.domain.cellCount() + edgeCount(c.domain));
    EXPECT_EQ(d.eulerCharacteristic(), c.domain.eulerCharacteristic());
    double area = 0, refinedArea = 0;
    for (std::uint32_t s = 0; s < c.domain.sampleCount(); ++s) area += c.domain.sampleArea(s);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        refinedArea += d.sampleArea(s);
        // Each child lies in its parent: same plane, its centre inside the parent's triangle.
        const std::uint32_t p = r.parentSample[s];
        const TangentFrame &pf = c.domain.frame(p), &cf = d.frame(s);
        EXPECT_NEAR(detail::dot(pf.normal, cf.normal), 1.0, 1e-12);
        EXPECT_NEAR(detail::dot(detail::sub(cf.origin, pf.origin), pf.normal), 0.0, 1e-12);
    }
    EXPECT_NEAR(refinedArea, area, 1e-12 * area);
    for (std::uint32_t cell = 0; cell < c.domain.cellCount(); ++cell) {
        const Vec3 a = c.domain.cell(cell).position, b = d.cell(r.cellOfParentCell[cell]).position;
        EXPECT_EQ(a, b);
    }
}

TEST(Refinement, CrossesKeepTheirDirectionsAndLinksTheirParentsResidual)
{
    const Coarse c(3);
    const RefinedDomain r = refineForLayout(c.domain, c.field, c.report.nodes);
    const TriangleMeshDomain& d = *r.domain;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const std::uint32_t p = r.parentSample[s];
        const Vec3 u = directionInFrame(c.domain.frame(p), c.field.theta[p]);
        const Vec3 v = directionInFrame(d.frame(s), r.field.theta[s]);
        EXPECT_NEAR(detail::norm(detail::sub(u, v)), 0.0, 1e-12);
    }
    // Residuals: 0 inside a parent, the parent link's across a parent edge (that is, not
    // merely equal modulo a quarter turn: the period jump is the parent's).
    std::size_t across = 0;
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const DomainLink& k = d.link(l);
        const std::uint32_t pa = r.parentSample[k.a], pb = r.parentSample[k.b];
        double want = 0;
        if (pa != pb) {
            ++across;
            for (std::uint32_t m = 0; m < c.domain.linkCount(); ++m) {
                const DomainLink& q = c.domain.link(m);
                if (q.a == pa && q.b == pb) want = linkResidual(c.domain, c.field, m);
                if (q.a == pb && q.b == pa) want = -linkResidual(c.domain, c.field, m);
            }
        }
        EXPECT_NEAR(linkResidual(d, r.field, l), want, 1e-9) << "link " << l;
    }
    EXPECT_EQ(across, 2 * c.domain.linkCount()); // two child links per parent edge
}

TEST(Refinement, SingularitiesOfTheRefinedFieldAreTheInputOnes)
{
    for (int n : {1, 2, 4}) {
        SCOPED_TRACE(n);
        const Coarse c(n);
        ASSERT_EQ(c.report.nodes.size(), 8u);
        RefinedDomain r = refineForLayout(c.domain, c.field, c.report.nodes);
        // Recomputed from the carried-over period jumps, independently of r.singularities.
        const SingularityReport again = findSingularities(*r.domain, r.field);
        ASSERT_EQ(again.nodes.size(), c.report.nodes.size());
        ASSERT_EQ(r.singularities.size(), c.report.nodes.size());
        std::set<std::uint32_t> cells;
        for (const Singularity& s : again.nodes) cells.insert(s.cell);
        for (std::size_t i = 0; i < c.report.nodes.size(); ++i) {
            const Singularity &in = c.report.nodes[i], &out = r.singularities[i];
            EXPECT_EQ(out.indexQuarters, in.indexQuarters);
            EXPECT_EQ(out.position, in.position);
            EXPECT_EQ(r.domain->cell(out.cell).position, in.position);
            EXPECT_TRUE(cells.count(out.cell)) << "singularity " << i << " moved";
        }
        EXPECT_EQ(again.indexSumQuarters, c.report.indexSumQuarters);
    }
}

TEST(Refinement, CoarseCubeNeedsItForAValidLayout)
{
    // One triangle pair per side: the eight corner singularities are all adjacent, and the
    // two vertices of a side leave no room for a loop between them.
    const Coarse c(1);
    DualLoopLayoutOptions none;
    none.maxRefinements = 0;
    const DualLoopLayout L0 = buildDualLoopLayout(c.domain, c.field, c.report.nodes, none);
    EXPECT_FALSE(L0.graph.validity.valid);
    EXPECT_EQ(L0.stats.refinements, 0);
    EXPECT_EQ(L0.refined, nullptr);

    const DualLoopLayout L = buildDualLoopLayout(c.domain, c.field, c.report.nodes);
    EXPECT_TRUE(L.graph.validity.valid) << L.graph.validity.failure;
    ASSERT_GE(L.stats.refinements, 1);
    ASSERT_NE(L.refined, nullptr);
    const TriangleMeshDomain& d = L.domain(c.domain);
    EXPECT_EQ(&d, L.refined.get());
    EXPECT_EQ(d.sampleCount(), c.domain.sampleCount() << (2 * L.stats.refinements));
    // The graph lives on the refined mesh: loop cells, node cells and face chains index it.
    for (const DualLoop& l : L.loops)
        for (const LoopVertex& v : l.vertices) EXPECT_LT(v.cell, d.cellCount());
    for (const LayoutArc& a : L.graph.arcs)
        for (std::uint32_t s : a.faceChain) EXPECT_LT(s, d.sampleCount());
    const long chi = long(L.graph.nodes.size()) - long(L.graph.arcs.size()) + long(L.graph.patches.size());
    EXPECT_EQ(chi, 2);
    // Singularities kept their places, now as cells of the refined mesh.
    ASSERT_EQ(L.singularities.size(), c.report.nodes.size());
    for (std::size_t i = 0; i < L.singularities.size(); ++i)
        EXPECT_EQ(d.cell(L.singularities[i].cell).position, c.report.nodes[i].position);
}
