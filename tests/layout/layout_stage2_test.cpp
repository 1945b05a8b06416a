// SPDX-License-Identifier: MPL-2.0
/// @file layout_stage2_test.cpp
/// @brief Stage 2 end to end: greedy separation and primalisation on a cube (3 loops, 8 nodes
/// of valence 3, 6 quads), a torus without singularities (post-validation alone cuts it into a
/// disc), shared real models (the fast ones, joint.off through refinement, in CI; the whole
/// table by hand), the removal of redundant loops, and negative tests that show the validity check has teeth
/// (too few loops; loops that cross on M2 give a layout that is quad-only on M but violates
/// (D1) and the region valence–index relation of Theorem 5.1.1), loops that run along
/// each other on shared mesh edges, and the along-loop cost factor that keeps them apart.
#include "layout/dual_loop_layout.h"

#include "io/read.h"
#include "io/synthetic.h"
#include "layout/cross_field.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <map>
#include <numeric>
#include <set>
#include <utility>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Structural checks every valid layout must pass, recomputed from the graph (not the
/// validity flags): Euler, Poincaré–Hopf over node valences, patches with 4 corners and sides
/// that agree with the arcs, rotations that list each half-arc once at the node it belongs to,
/// face chains that start and end at the arc's nodes and cross loops exactly once.
void expectConsistentLayout(const TriangleMeshDomain& d, const DualLoopLayout& L)
{
    const QuadLayoutGraph& g = L.graph;
    const long chi = d.eulerCharacteristic();
    EXPECT_EQ(long(g.nodes.size()) - long(g.arcs.size()) + long(g.patches.size()), chi);
    // Σ (4 − valence) over inner nodes + Σ (3 − valence) over boundary nodes = 4χ for an
    // all-quad layout; every arc borders two patch sides, a boundary arc one.
    long defect = 0;
    std::size_t boundaryNodes = 0, boundaryArcs = 0;
    for (const LayoutNode& n : g.nodes) {
        defect += (n.boundary ? 3 : 4) - n.valence;
        boundaryNodes += n.boundary;
    }
    for (const LayoutArc& a : g.arcs) boundaryArcs += a.boundary;
    EXPECT_EQ(defect, 4 * chi);
    EXPECT_EQ(boundaryArcs, boundaryNodes); // round each hole they alternate
    EXPECT_EQ(4 * g.patches.size(), 2 * g.arcs.size() - boundaryArcs);
    std::vector<int> halfUse(2 * g.arcs.size(), 0);
    for (std::uint32_t n = 0; n < g.nodes.size(); ++n) {
        EXPECT_EQ(int(g.nodes[n].rotation.size()), g.nodes[n].valence);
        for (std::uint32_t h : g.nodes[n].rotation) {
            ++halfUse[h];
            EXPECT_EQ(g.arcs[h / 2].nodes[h % 2], n);
        }
    }
    for (int u : halfUse) EXPECT_EQ(u, 1);
    for (const LayoutPatch& p : g.patches)
        for (int k = 0; k < 4; ++k) {
            const LayoutArc& a = g.arcs[p.arcs[std::size_t(k)]];
            const std::set<std::uint32_t> ends{a.nodes[0], a.nodes[1]};
            const std::set<std::uint32_t> corner{p.corners[std::size_t(k)], p.corners[std::size_t((k + 1) % 4)]};
            EXPECT_EQ(ends, corner) << "patch side " << k;
        }
    // Face chains.
    std::set<std::pair<std::uint32_t, std::uint32_t>> loopEdges;
    for (const DualLoop& l : L.loops)
        for (std::size_t i = 0; i < l.edgeCount(); ++i) {
            const std::uint32_t a = l.vertices[i].cell, b = l.edgeEnd(i).cell;
            loopEdges.emplace(std::min(a, b), std::max(a, b));
        }
    std::size_t chains = 0;
    for (const LayoutArc& a : g.arcs) {
        if (a.faceChain.empty()) continue;
        ++chains;
        EXPECT_EQ(a.faceChain.front(), g.nodes[a.nodes[0]].sample);
        EXPECT_EQ(a.faceChain.back(), g.nodes[a.nodes[1]].sample);
        int crossed = 0;
        for (std::size_t k = 0; k + 1 < a.faceChain.size(); ++k) {
            const auto f = d.sampleCells(a.faceChain[k]), h = d.sampleCells(a.faceChain[k + 1]);
            std::vector<std::uint32_t> common;
            for (std::uint32_t x : f)
                for (std::uint32_t y : h)
                    if (x == y) common.push_back(x);
            ASSERT_GE(common.size(), 1u);
            if (common.size() == 2 && loopEdges.count({std::min(common[0], common[1]), std::max(common[0], common[1])}))
                ++crossed;
        }
        EXPECT_EQ(crossed, 1);
    }
    EXPECT_GT(chains, g.arcs.size() / 2);
}

/// Lifts a cycle of cells to M4 from its first cell on @p sheet of a face at it.
DualLoop lift(const DualLoopBuilder& b, const TriangleMeshDomain& d, const std::vector<std::uint32_t>& cells, int sheet)
{
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        if (c[0] == cells[0] || c[1] == cells[0] || c[2] == cells[0])
            return b.liftCycle(b.m4Vertex(cells[0], s, sheet), cells);
    }
    return {};
}

/// The principal field of a torus of revolution about z (one direction along the meridians),
/// exact per triangle, with period jumps from rounding each link's residual: no singularity.
CrossField torusField(const TriangleMeshDomain& d, double R)
{
    CrossField f;
    f.theta.resize(d.sampleCount());
    f.periodJump.resize(d.linkCount());
    f.constraint.assign(d.sampleCount(), CrossConstraint::Free);
    f.target.assign(d.sampleCount(), 0);
    f.alignTurns.assign(d.sampleCount(), 0);
    f.gaugeFixed.assign(d.sampleCount(), 0);
    f.treeLink.assign(d.linkCount(), 0);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const Vec3& p = d.frame(s).origin;
        const double u = std::atan2(p[1], p[0]), v = std::atan2(p[2], std::hypot(p[0], p[1]) - R);
        f.theta[s] = angleInFrame(d.frame(s), {-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v)});
    }
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const DomainLink& k = d.link(l);
        f.periodJump[l] = int(std::lround((f.theta[k.b] - f.theta[k.a] - k.transport) / (M_PI / 2)));
    }
    return f;
}

struct CubeCase : test::Stage1 {
    CubeCase() : test::Stage1(test::makeCube(8), 45) {}
};

} // namespace

TEST(LayoutStage2, CubeGivesThreeLoopsEightNodesSixQuads)
{
    const CubeCase c;
    ASSERT_EQ(c.report.nodes.size(), 8u);
    const DualLoopLayout L = buildDualLoopLayout(c.domain, c.field, c.report.nodes);
    const QuadLayoutGraph& g = L.graph;
    EXPECT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_TRUE(L.separated);
    EXPECT_EQ(L.loops.size(), 3u);
    EXPECT_EQ(g.nodes.size(), 8u);
    EXPECT_EQ(g.arcs.size(), 12u);
    EXPECT_EQ(g.patches.size(), 6u);
    EXPECT_EQ(g.valenceHistogram[3], 8);
    EXPECT_EQ(g.mergedSingularities, 0);
    EXPECT_EQ(g.validity.valenceMismatches, 0);
    // Every node holds its own corner singularity; every patch has four different corners.
    std::set<std::uint32_t> cells;
    for (const LayoutNode& n : g.nodes) {
        ASSERT_EQ(n.singularities.size(), 1u);
        cells.insert(n.cell);
    }
    EXPECT_EQ(cells.size(), 8u);
    for (const LayoutPatch& p : g.patches)
        EXPECT_EQ(std::set<std::uint32_t>(p.corners.begin(), p.corners.end()).size(), 4u);
    // Each loop is a belt: it crosses the other two on M, never on M2.
    for (std::size_t i = 0; i < L.loops.size(); ++i) EXPECT_GE(L.loops[i].vertices.size(), 3u);
    expectConsistentLayout(c.domain, L);
    EXPECT_EQ(L.stats.pairIndicators, 28u);
}

TEST(LayoutStage2, TorusWithoutSingularitiesIsCutIntoOneRegularPatch)
{
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, 48, 24));
    CrossField f = torusField(d, 1.0);
    const SingularityReport rep = findSingularities(d, f);
    ASSERT_EQ(rep.nodes.size(), 0u) << "principal directions of a torus of revolution have no singularity";
    const DualLoopLayout L = buildDualLoopLayout(d, f, rep.nodes);
    const QuadLayoutGraph& g = L.graph;
    EXPECT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_TRUE(L.separated);
    EXPECT_EQ(g.validity.euler, 0);
    EXPECT_GE(g.patches.size(), 1u);
    EXPECT_GE(L.loops.size(), 2u); // a torus needs a meridian and a longitude at least
    EXPECT_GE(L.stats.cycleIndicators, 2u);
    for (const LayoutNode& n : g.nodes) EXPECT_EQ(n.valence, 4); // no irregular node
    expectConsistentLayout(d, L);
}

/// A face of @p d at vertex @p cell.
std::uint32_t faceAt(const TriangleMeshDomain& d, std::uint32_t cell)
{
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        if (c[0] == cell || c[1] == cell || c[2] == cell) return s;
    }
    return kNoIndex;
}

// Boundaries (thesis 5.3): a square's boundary-aligned field has no singularity, so only the
// boundary's turning asks for curves; two straight boundary-to-boundary curves cut it into one
// patch with a corner in each of its four regions.
TEST(LayoutStage2, SquareIsOnePatchBetweenTwoStraightBoundaryCurves)
{
    const std::uint32_t n = 24;
    const test::Stage1 s(test::makePlaneGrid(n, 1.0, 0.0));
    ASSERT_EQ(s.report.nodes.size(), 0u);
    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes);
    const QuadLayoutGraph& g = L.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_TRUE(L.separated);
    EXPECT_EQ(L.stats.refinements, 0);
    EXPECT_GE(L.stats.boundaryIndicators, 2u);
    ASSERT_EQ(L.loops.size(), 2u);
    int alongX = 0, alongY = 0;
    for (const DualLoop& l : L.loops) {
        EXPECT_TRUE(l.open);
        const Vec3 a = l.vertices.front().position, b = l.vertices.back().position;
        // Straight across, from one side to the opposite one, along one grid line.
        const bool horizontal = std::abs(a[1] - b[1]) < 1e-9;
        (horizontal ? alongX : alongY)++;
        for (const LoopVertex& v : l.vertices) EXPECT_NEAR(v.position[horizontal ? 1 : 0], a[horizontal ? 1 : 0], 1e-9);
        EXPECT_NEAR(l.length, 1.0, 1e-9);
    }
    EXPECT_EQ(alongX, 1);
    EXPECT_EQ(alongY, 1);
    EXPECT_EQ(g.patches.size(), 1u);
    ASSERT_EQ(g.nodes.size(), 4u);
    for (const LayoutNode& node : g.nodes) {
        EXPECT_TRUE(node.boundary);
        EXPECT_EQ(node.valence, 2); // a convex corner: two boundary arcs
        EXPECT_TRUE(s.domain.cell(node.cell).boundary);
    }
    EXPECT_EQ(g.boundaryValenceHistogram[2], 4);
    EXPECT_EQ(std::accumulate(g.valenceHistogram.begin(), g.valenceHistogram.end(), 0), 0); // no inner node
    std::set<std::uint32_t> cornerRegions;
    for (std::uint32_t c : {0u, n, n * (n + 1), n * (n + 1) + n}) cornerRegions.insert(g.regions.sampleRegion[faceAt(s.domain, c)]);
    EXPECT_EQ(cornerRegions.size(), 4u);
    for (const LayoutArc& a : g.arcs) EXPECT_TRUE(a.boundary);
    expectConsistentLayout(s.domain, L);
}

TEST(LayoutStage2, OpenCylinderIsCutByOneLoopAndOneBoundaryCurve)
{
    const test::Stage1 s(test::makeCylinder(1.0, 2.0, 48, 24));
    ASSERT_EQ(s.report.nodes.size(), 0u);
    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes);
    const QuadLayoutGraph& g = L.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_EQ(g.validity.euler, 0);
    EXPECT_EQ(L.stats.boundaryIndicators, 1u); // the two boundary loops' pair
    EXPECT_GE(L.stats.cycleIndicators, 1u);    // each end of the tube is an annulus until a curve ends there
    int closed = 0, open = 0;
    for (const DualLoop& l : L.loops) {
        if (l.open) {
            ++open;
            // Along the axis, from one end to the other, at one angle.
            const double angle = std::atan2(l.vertices[0].position[1], l.vertices[0].position[0]);
            for (const LoopVertex& v : l.vertices) EXPECT_NEAR(std::atan2(v.position[1], v.position[0]), angle, 1e-6);
            EXPECT_NEAR(std::abs(l.vertices.back().position[2] - l.vertices.front().position[2]), 2.0, 1e-9);
        } else {
            ++closed;
            for (const LoopVertex& v : l.vertices) EXPECT_NEAR(v.position[2], l.vertices[0].position[2], 1e-9);
        }
    }
    EXPECT_EQ(closed, 1);
    EXPECT_EQ(open, 1);
    EXPECT_EQ(g.patches.size(), 1u);
    EXPECT_EQ(g.nodes.size(), 2u); // one on each boundary loop
    expectConsistentLayout(s.domain, L);
}

// A hemisphere's boundary-aligned field has four singularities of index 1/4; curves between
// them cut the disc into four boundary regions, and the singularities become the corners of
// boundary nodes.
TEST(LayoutStage2, HemisphereIsCutByBoundaryCurvesIntoValidPatches)
{
    const test::Stage1 s(test::makeHoledSphere(48, 24, 0.0));
    ASSERT_EQ(s.domain.boundaryLoops(), 1u);
    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes);
    const QuadLayoutGraph& g = L.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_EQ(g.validity.euler, 1);
    for (const DualLoop& l : L.loops) {
        if (!l.open) continue;
        EXPECT_TRUE(s.domain.cell(l.vertices.front().cell).boundary);
        EXPECT_TRUE(s.domain.cell(l.vertices.back().cell).boundary);
        for (std::size_t i = 1; i + 1 < l.vertices.size(); ++i) EXPECT_FALSE(s.domain.cell(l.vertices[i].cell).boundary);
    }
    for (const LayoutNode& node : g.nodes)
        if (node.boundary) {
            EXPECT_TRUE(s.domain.cell(node.cell).boundary);
        }
    expectConsistentLayout(s.domain, L);
}

// A square frame (the unit square without its middle ninth): the hole's boundary turns by −2π,
// in four concave corners. Post-validation cuts it until no stretch of boundary turns by more
// than a quarter turn, and the redundant-loop pass may not merge the stretches again: a ring
// of 8 patches, four curves from the outer sides to the hole's corners' sides. Before the pass
// kept the excess turning, it merged the hole back into one stretch (one valence-7 node).
TEST(LayoutStage2, SquareFrameIsARingOfEightPatches)
{
    const std::uint32_t n = 24;
    const io::RawGeometry grid = test::makePlaneGrid(n, 1.0, 0.0);
    const io::RawGeometry frame = test::keepFaces(grid, [&](std::size_t f) {
        const std::uint32_t* v = grid.faceBegin(f);
        double x = 0, y = 0;
        for (int k = 0; k < 3; ++k) x += grid.positions[v[k]][0] / 3, y += grid.positions[v[k]][1] / 3;
        return !(x > 1.0 / 3 && x < 2.0 / 3 && y > 1.0 / 3 && y < 2.0 / 3);
    });
    const test::Stage1 s(frame);
    ASSERT_EQ(s.domain.boundaryLoops(), 2u);
    ASSERT_EQ(s.report.nodes.size(), 0u);
    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes);
    const QuadLayoutGraph& g = L.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_EQ(g.validity.euler, 0);
    EXPECT_EQ(g.patches.size(), 8u);
    int concave = 0, convex = 0;
    for (const BoundarySegment& seg : g.regions.boundarySegments) {
        EXPECT_LE(std::abs(seg.turning), M_PI / 2 + 1e-9);
        concave += seg.turning < -1e-9;
        convex += seg.turning > 1e-9;
    }
    EXPECT_EQ(concave, 4); // one hole corner per stretch
    EXPECT_EQ(convex, 4);
    EXPECT_EQ(g.boundaryValenceHistogram[2], 4); // outer corners
    EXPECT_EQ(g.boundaryValenceHistogram[4], 4); // the hole's corners
    for (const DualLoop& l : L.loops) EXPECT_TRUE(l.open);
    expectConsistentLayout(s.domain, L);
}

// With DualLoopLayoutOptions::separateFromBoundary the hemisphere's singularities keep nodes of
// their own: the disc as a centre quad with four round it (a loop round the centre crossed by two
// curves), four inner nodes of valence 3, none in a boundary region.
TEST(LayoutStage2, HemisphereSingularitiesSeparatedFromTheBoundaryGiveFivePatches)
{
    const test::Stage1 s(test::makeHoledSphere(48, 24, 0.0));
    ASSERT_EQ(s.report.nodes.size(), 4u);
    DualLoopLayoutOptions o;
    o.separateFromBoundary = true;
    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes, o);
    const QuadLayoutGraph& g = L.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_EQ(g.boundarySingularities, 0);
    EXPECT_EQ(g.mergedSingularities, 0);
    EXPECT_EQ(g.patches.size(), 5u);
    int closed = 0, open = 0;
    for (const DualLoop& l : L.loops) (l.open ? open : closed)++;
    EXPECT_EQ(closed, 1);
    EXPECT_EQ(open, 2);
    int inner = 0;
    for (const LayoutNode& n : g.nodes) {
        if (n.boundary) continue;
        ++inner;
        EXPECT_EQ(n.singularities.size(), 1u);
        EXPECT_EQ(n.valence, 3);
    }
    EXPECT_EQ(inner, 4);
    expectConsistentLayout(s.domain, L);
}

// The boundary checks have teeth: without post-validation the square gets no curve (no SI
// asks for one) and is not a layout; a curve cut short inside the surface, or one of the two
// curves alone, is refused by primalisation.
TEST(LayoutStage2, SquareWithoutBoundaryCutsOrWithBrokenCurvesIsInvalid)
{
    const test::Stage1 s(test::makePlaneGrid(16, 1.0, 0.0));
    DualLoopLayoutOptions none;
    none.maxPostValidationRounds = 0;
    none.maxRefinements = 0;
    const DualLoopLayout bare = buildDualLoopLayout(s.domain, s.field, s.report.nodes, none);
    EXPECT_FALSE(bare.graph.validity.valid);
    EXPECT_TRUE(bare.loops.empty());

    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes);
    ASSERT_TRUE(L.graph.validity.valid) << L.graph.validity.failure;
    ASSERT_EQ(L.loops.size(), 2u);
    const QuadLayoutGraph one = primalize(s.domain, {L.loops[0]}, s.report.nodes);
    EXPECT_FALSE(one.validity.valid);
    EXPECT_NE(one.validity.failure.find("crosses no loop"), std::string::npos) << one.validity.failure;
    std::vector<DualLoop> cut = L.loops;
    cut[1].vertices.pop_back();
    const QuadLayoutGraph shortCurve = primalize(s.domain, cut, s.report.nodes);
    EXPECT_FALSE(shortCurve.validity.valid);
    EXPECT_NE(shortCurve.validity.failure.find("ends inside the surface"), std::string::npos) << shortCurve.validity.failure;
}

TEST(LayoutStage2, TooFewLoopsFailValidation)
{
    const CubeCase c;
    const DualLoopLayout L = buildDualLoopLayout(c.domain, c.field, c.report.nodes);
    ASSERT_EQ(L.loops.size(), 3u);
    // Two belts: still a quad layout (4 nodes, 2 patches), but each node merges two corners.
    std::vector<DualLoop> two(L.loops.begin(), L.loops.begin() + 2);
    const QuadLayoutGraph g2 = primalize(c.domain, two, c.report.nodes);
    EXPECT_TRUE(g2.validity.valid) << g2.validity.failure;
    EXPECT_EQ(g2.nodes.size(), 4u);
    EXPECT_EQ(g2.patches.size(), 2u);
    EXPECT_EQ(g2.mergedSingularities, 4);
    EXPECT_EQ(g2.validity.valenceMismatches, 0); // two corners of index 1/4: valence 2
    // One belt crosses nothing: two valence-0 regions, not a layout.
    const QuadLayoutGraph g1 = primalize(c.domain, {L.loops[0]}, c.report.nodes);
    EXPECT_FALSE(g1.validity.valid);
    EXPECT_FALSE(g1.validity.d3Valence);
    EXPECT_EQ(g1.regions.count, 2u);

    // A torus cut by a meridian only is an annulus.
    const std::uint32_t nu = 32, nv = 16;
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, nu, nv));
    CrossField f = torusField(d, 1.0);
    const SingularityReport rep = findSingularities(d, f);
    const DualLoopBuilder b(d, f);
    std::vector<std::uint32_t> meridian;
    for (std::uint32_t j = 0; j < nv; ++j) meridian.push_back(j); // i = 0
    const DualLoop m = lift(b, d, meridian, 0);
    ASSERT_TRUE(m.found);
    const QuadLayoutGraph gm = primalize(d, {m}, rep.nodes);
    EXPECT_FALSE(gm.validity.valid);
    ASSERT_EQ(gm.regions.count, 1u);
    EXPECT_EQ(gm.regions.euler[0], 0); // annulus
}

TEST(LayoutStage2, CrossingOnM2BreaksValidity)
{
    // Meridian i = 0, parallel j = 0, and a diagonal cycle (k, 5 + k) that crosses the meridian
    // once and the parallel twice. On M the three form a quad-only cell decomposition of the
    // torus, but the diagonal lifts onto the meridian's M2 sheet (or, from the other sheet,
    // onto the parallel's), so some crossing lies on one M2 sheet: (D1) fails, and regions
    // without singularities get valences other than 4 — Theorem 5.1.1 needs M2-simplicity.
    const std::uint32_t nu = 48, nv = 24;
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, nu, nv));
    CrossField f = torusField(d, 1.0);
    const SingularityReport rep = findSingularities(d, f);
    ASSERT_EQ(rep.nodes.size(), 0u);
    const DualLoopBuilder b(d, f);
    std::vector<std::uint32_t> mer, par, diag;
    for (std::uint32_t j = 0; j < nv; ++j) mer.push_back(j);
    for (std::uint32_t i = 0; i < nu; ++i) par.push_back(i * nv);
    for (std::uint32_t k = 0; k < nu; ++k) diag.push_back(k * nv + (5 + k) % nv);
    const DualLoop m = lift(b, d, mer, 0), p = lift(b, d, par, 1);
    ASSERT_TRUE(m.found);
    ASSERT_TRUE(p.found);
    ASSERT_NE(m.vertices[0].m2Vertex, p.vertices[0].m2Vertex); // different line sheets at (0,0)
    const QuadLayoutGraph base = primalize(d, {m, p}, rep.nodes);
    EXPECT_TRUE(base.validity.valid) << base.validity.failure;
    EXPECT_EQ(base.patches.size(), 1u);
    for (int sheet : {0, 1}) {
        const DualLoop x = lift(b, d, diag, sheet);
        ASSERT_TRUE(x.found);
        const QuadLayoutGraph g = primalize(d, {m, p, x}, rep.nodes);
        EXPECT_FALSE(g.validity.valid);
        EXPECT_FALSE(g.validity.d1Transversal) << g.validity.failure;
        // The same curves without their lift: a quad layout on M, but not the one the field implies.
        DualLoop plain = x;
        for (auto& v : plain.vertices) v.m2Vertex = kNoIndex;
        DualLoop pm = m, pp = p;
        for (auto& v : pm.vertices) v.m2Vertex = kNoIndex;
        for (auto& v : pp.vertices) v.m2Vertex = kNoIndex;
        const QuadLayoutGraph onM = primalize(d, {pm, pp, plain}, rep.nodes);
        EXPECT_TRUE(onM.validity.valid) << onM.validity.failure;
        EXPECT_EQ(onM.patches.size(), 4u);
        EXPECT_GT(onM.validity.valenceMismatches, 0);
    }
}

TEST(LayoutStage2, StripBetweenLoopsRunningAlongEachOtherJoinsARegion)
{
    // Meridian M (i = 0), parallel P (j = 12), and a loop M' homotopic to M that runs along
    // it over j = 0..5, then on column i = 1 round the rest of the tube and back to M through
    // (1, 0). M' leaves M to the same side at both ends, so it does not cross M: the band
    // between them is an annulus that P cuts into a disc, and over j = 0..5 the band is only
    // the strip between the two loops on their shared edges. Two regular regions, 2 patches.
    const std::uint32_t nu = 32, nv = 24;
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, nu, nv));
    CrossField f = torusField(d, 1.0);
    const SingularityReport rep = findSingularities(d, f);
    ASSERT_EQ(rep.nodes.size(), 0u);
    const DualLoopBuilder b(d, f);
    auto cell = [nv](std::uint32_t i, std::uint32_t j) { return i * nv + j % nv; };
    std::vector<std::uint32_t> mer, par, along;
    for (std::uint32_t j = 0; j < nv; ++j) mer.push_back(cell(0, j));
    for (std::uint32_t i = 0; i < nu; ++i) par.push_back(cell(i, 12));
    for (std::uint32_t j = 0; j <= 5; ++j) along.push_back(cell(0, j));
    for (std::uint32_t j = 6; j <= nv; ++j) along.push_back(cell(1, j));
    const DualLoop m = lift(b, d, mer, 0), p = lift(b, d, par, 1), x = lift(b, d, along, 0);
    ASSERT_TRUE(m.found);
    ASSERT_TRUE(p.found);
    ASSERT_TRUE(x.found);
    const QuadLayoutGraph g = primalize(d, {m, p, x}, rep.nodes);
    EXPECT_TRUE(g.validity.valid) << g.validity.failure;
    ASSERT_EQ(g.nodes.size(), 2u);
    EXPECT_EQ(g.arcs.size(), 4u);
    EXPECT_EQ(g.patches.size(), 2u);
    EXPECT_EQ(g.regions.euler[0], 1);
    EXPECT_EQ(g.regions.euler[1], 1);
    for (const LayoutNode& n : g.nodes) EXPECT_EQ(n.valence, 4);
    EXPECT_EQ(g.validity.valenceMismatches, 0);
    // The band's faces below and above P are joined only through the strip along the run.
    const auto faceAt = [&](std::uint32_t i, std::uint32_t j) { return std::uint32_t(2 * (i * nv + j)); };
    const std::uint32_t band = g.regions.sampleRegion[faceAt(0, 10)];
    EXPECT_EQ(g.regions.sampleRegion[faceAt(0, 20)], band);
    EXPECT_NE(g.regions.sampleRegion[faceAt(0, 2)], band); // beside the run, across M'
    EXPECT_EQ(g.regions.sampleRegion[faceAt(0, 2)], g.regions.sampleRegion[faceAt(nu - 1, 2)]);
    // Without the strip the band would fall apart into two regions (three in all).
    EXPECT_EQ(g.regions.count, 2u);
    // Without the shared run (M' replaced by the column i = 1 meridian) the layout is regular.
    std::vector<std::uint32_t> col;
    for (std::uint32_t j = 0; j < nv; ++j) col.push_back(cell(1, j));
    const DualLoop c = lift(b, d, col, 0);
    ASSERT_TRUE(c.found);
    const QuadLayoutGraph g2 = primalize(d, {m, p, c}, rep.nodes);
    EXPECT_TRUE(g2.validity.valid) << g2.validity.failure;
    EXPECT_EQ(g2.validity.valenceMismatches, 0);
    EXPECT_EQ(g2.patches.size(), 2u);
}

namespace {

struct ModelRun {
    std::size_t singularities = 0;
    DualLoopLayout layout;
    double seconds = 0;
    double cpuSeconds = 0; ///< process CPU time, all threads (the machine may be shared)
};

ModelRun runModel(const TriangleMeshDomain& d, const DualLoopLayoutOptions& opts = {})
{
    ModelRun r;
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    CrossField f = computeCrossField(d);
    const SingularityReport rep = findSingularities(d, f);
    r.singularities = rep.nodes.size();
    r.layout = buildDualLoopLayout(d, f, rep.nodes, opts);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.cpuSeconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
    return r;
}

void printRun(const char* file, int thesisPatches, std::size_t faces, const ModelRun& r)
{
    const DualLoopLayout& L = r.layout;
    const QuadLayoutGraph& g = L.graph;
    int irregular = 0, faceless = 0;
    for (int v = 0; v < 8; ++v) irregular += v == 4 ? 0 : g.valenceHistogram[std::size_t(v)];
    for (const LayoutNode& n : g.nodes) faceless += n.sample == kNoIndex;
    std::printf("[ stage2 ] %-22s F %6zu | singularities %3zu | loops %3zu | nodes %4zu (irregular %3d, faceless %3d) | arcs %4zu | "
                "patches %4zu (thesis %3d) | merged %2d | valence mismatches %2d | valid %d %s | separated %d | "
                "candidates %3zu, propagations %5zu, rounds %d, SIs %zu pair + %zu post pair + %zu cycle, uncuttable %zu (%zu on one edge) | "
                "refinements %d, removed loops %zu, plain retry %d | seconds %.1f (coverings %.1f, loops %.1f, primalise %.2f), cpu %.1f\n",
                file, faces, r.singularities, L.loops.size(), g.nodes.size(), irregular, faceless, g.arcs.size(),
                g.patches.size(), thesisPatches, g.mergedSingularities, g.validity.valenceMismatches,
                int(g.validity.valid), g.validity.failure.c_str(), int(L.separated), L.stats.candidatesComputed,
                L.stats.propagations, L.stats.postValidationRounds, L.stats.pairIndicators,
                L.stats.addedPairIndicators, L.stats.cycleIndicators, L.stats.hopelessIndicators,
                L.stats.adjacentPairIndicators, L.stats.refinements, L.stats.removedLoops, int(L.stats.plainRetry), r.seconds, L.stats.secondsCoverings,
                L.stats.secondsLoops, L.stats.secondsPrimalise, r.cpuSeconds);
    std::fflush(stdout);
}

} // namespace

TEST(LayoutStage2, SharedModel)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const char* file = "clean/3holes.off";
    const TriangleMeshDomain d(io::read(dir + "/" + file));
    const ModelRun r = runModel(d);
    printRun(file, 20, d.sampleCount(), r);
    const QuadLayoutGraph& g = r.layout.graph;
    EXPECT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_TRUE(r.layout.separated);
    EXPECT_EQ(g.validity.euler, -4); // genus 3
    EXPECT_EQ(g.validity.valenceMismatches, 0);
    EXPECT_EQ(g.mergedSingularities, 0);
    if (g.validity.valid) expectConsistentLayout(d, r.layout);
    // Every node of valence other than 4 holds exactly one singularity (Theorem 5.1.1).
    for (const LayoutNode& n : g.nodes) EXPECT_EQ(n.valence == 4, n.singularities.empty());
}

/// Sharp features (thesis 5.3): a cube's twelve edges, each a chain of 8 mesh edges between
/// two corner singularities, lift to twelve curves on M2. The equator of the cube crosses the
/// four vertical edges: lifted on the sheet that runs along it, it crosses them where they
/// are not aligned (0 feature crossings); lifted on the sheet a quarter turn away, which runs
/// along those edges, it crosses each of them once on M2 (4). The layout of 5.3 still gives
/// the cube's six patches, with every loop crossing the features at right angles only.
TEST(LayoutStage2, CubeEdgesLiftToTwelveFeatureCurvesCrossedOnlyAcross)
{
    const CubeCase c;
    DualLoopOptions lo;
    lo.featureAngleDeg = 45;
    const DualLoopBuilder b(c.domain, c.field, lo);
    EXPECT_EQ(b.featureCurves().edges, 96u);
    EXPECT_EQ(b.featureCurves().unalignedEdges, 0u);
    EXPECT_EQ(b.featureCurves().curves, 12u);
    std::vector<std::pair<double, std::uint32_t>> equator;
    for (std::uint32_t v = 0; v < c.domain.cellCount(); ++v) {
        const Vec3& p = c.domain.cell(v).position;
        if (std::abs(p[2]) < 1e-12) equator.emplace_back(std::atan2(p[1], p[0]), v);
    }
    std::sort(equator.begin(), equator.end());
    ASSERT_EQ(equator.size(), 32u);
    std::vector<std::uint32_t> cells;
    for (const auto& [angle, v] : equator) cells.push_back(v);
    std::multiset<int> counts;
    for (int sheet : {0, 1}) {
        const DualLoop belt = lift(b, c.domain, cells, sheet);
        ASSERT_TRUE(belt.found);
        counts.insert(b.featureCrossingsOnM2(belt));
    }
    EXPECT_EQ(counts, (std::multiset<int>{0, 4}));

    DualLoopLayoutOptions opts;
    opts.loops.featureAngleDeg = 45;
    const DualLoopLayout L = buildDualLoopLayout(c.domain, c.field, c.report.nodes, opts);
    EXPECT_TRUE(L.graph.validity.valid) << L.graph.validity.failure;
    EXPECT_EQ(L.graph.patches.size(), 6u);
    EXPECT_EQ(L.stats.features.curves, 12u);
    EXPECT_EQ(L.stats.featureCrossings, 0);
}

/// A path lifts to two paths on M2, one per sheet. The equator of the cube crosses the inner
/// vertices of a vertical edge at its midpoint: on M2 it crosses exactly one of the two lifts,
/// once (the one on the sheet the equator passes there), whichever sheet it is lifted on.
TEST(LayoutStage2, PathLiftsToTwoM2PathsOfWhichTheEquatorCrossesOne)
{
    const CubeCase c;
    const DualLoopBuilder b(c.domain, c.field);
    std::vector<std::pair<double, std::uint32_t>> edge, equator;
    for (std::uint32_t v = 0; v < c.domain.cellCount(); ++v) {
        const Vec3& p = c.domain.cell(v).position;
        if (std::abs(p[0] - 1) < 1e-12 && std::abs(p[1] - 1) < 1e-12 && std::abs(p[2]) < 1 - 1e-9) edge.emplace_back(p[2], v);
        if (std::abs(p[2]) < 1e-12) equator.emplace_back(std::atan2(p[1], p[0]), v);
    }
    std::sort(edge.begin(), edge.end());
    std::sort(equator.begin(), equator.end());
    ASSERT_EQ(edge.size(), 7u);
    std::vector<std::uint32_t> path, belt;
    for (const auto& [z, v] : edge) path.push_back(v);
    for (const auto& [a, v] : equator) belt.push_back(v);
    const auto lifts = b.liftPathToM2(path);
    ASSERT_EQ(lifts[0].size(), 7u);
    ASSERT_EQ(lifts[1].size(), 7u);
    for (std::size_t i = 0; i < 7; ++i) {
        EXPECT_NE(lifts[0][i], lifts[1][i]);
        for (const auto& lift : lifts) {
            const std::vector<std::uint32_t> over = b.m4VerticesOver(lift[i]);
            ASSERT_EQ(over.size(), 2u);
            EXPECT_EQ(b.reversedM4Vertex(over[0]), over[1]); // the two directions of one line
        }
    }
    for (int sheet : {0, 1}) {
        const DualLoop loop = lift(b, c.domain, belt, sheet);
        ASSERT_TRUE(loop.found);
        EXPECT_EQ(std::multiset<int>({b.crossingsOnM2(lifts[0], loop), b.crossingsOnM2(lifts[1], loop)}),
                  (std::multiset<int>{0, 1}));
    }
}

/// Additional loops (thesis 5.3) on eight.off (two can be added): every one added cuts the second M2 lift of a
/// pair SI so far cut on one sheet only, so each raises the number of doubly-cut SIs; the
/// counts agree with a recount from the indicators and a fresh builder, and the layout stays
/// valid.
TEST(LayoutStage2, ExtraLoopsDoublyCutSinglyCutIndicators)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const test::Stage1 s(io::read(dir + "/clean/eight.off"));
    std::vector<std::size_t> doubly;
    std::size_t patches = 0;
    for (int extra : {1, 2}) {
        SCOPED_TRACE(extra);
        DualLoopLayoutOptions opts;
        opts.maxExtraLoops = extra;
        const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes, opts);
        ASSERT_TRUE(L.graph.validity.valid) << L.graph.validity.failure;
        ASSERT_EQ(L.stats.refinements, 0);
        ASSERT_EQ(L.stats.extraLoops, std::size_t(extra));
        expectConsistentLayout(s.domain, L);
        EXPECT_GT(L.graph.patches.size(), patches);
        patches = L.graph.patches.size();
        doubly.push_back(L.stats.doublyCutIndicators);
        // Recount from scratch.
        const DualLoopBuilder b(s.domain, s.field);
        const SeparationIndicators pairs(s.domain, s.report.nodes);
        std::size_t singly = 0, both = 0;
        for (const SeparationIndicator& si : pairs.indicators()) {
            if (si.a == si.b || si.cells.size() < 3) continue;
            const auto lifts = b.liftPathToM2(std::vector<std::uint32_t>(si.cells.begin() + 1, si.cells.end() - 1));
            if (lifts[0].empty()) continue;
            bool cut[2] = {false, false};
            for (int k = 0; k < 2; ++k)
                for (const DualLoop& l : L.loops) cut[k] = cut[k] || b.crossingsOnM2(lifts[std::size_t(k)], l) % 2 == 1;
            singly += cut[0] != cut[1];
            both += cut[0] && cut[1];
        }
        EXPECT_EQ(singly, L.stats.singlyCutIndicators);
        EXPECT_EQ(both, L.stats.doublyCutIndicators);
    }
    EXPECT_LT(doubly[0], doubly[1]);
}

/// fandisk.off with its sharp edges (40°): the field aligned to them, loops built without the
/// feature curves cross some of them on M2 (pass over a feature along its direction, so no
/// separatrix can follow it); with them none does, and the layout stays valid.
TEST(LayoutStage2, SharpFeaturesOfASharedModelAreNeverCrossedAlongThem)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const test::Stage1 s(io::read(dir + "/clean/fandisk.off"), 40);
    DualLoopLayoutOptions opts;
    const DualLoopLayout plain = buildDualLoopLayout(s.domain, s.field, s.report.nodes, opts);
    opts.loops.featureAngleDeg = 40;
    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes, opts);
    ASSERT_EQ(plain.stats.refinements, 0);
    ASSERT_EQ(L.stats.refinements, 0);
    DualLoopOptions lo;
    lo.featureAngleDeg = 40;
    const DualLoopBuilder b(s.domain, s.field, lo);
    int plainCrossings = 0, crossings = 0;
    for (const DualLoop& l : plain.loops) plainCrossings += b.featureCrossingsOnM2(l);
    for (const DualLoop& l : L.loops) crossings += b.featureCrossingsOnM2(l);
    std::printf("fandisk, features 40 deg: %zu edges, %zu curves, %zu unaligned; loops %zu / %zu, patches %zu / %zu, "
                "feature crossings %d / %d (without / with feature curves)\n",
                b.featureCurves().edges, b.featureCurves().curves, b.featureCurves().unalignedEdges, plain.loops.size(),
                L.loops.size(), plain.graph.patches.size(), L.graph.patches.size(), plainCrossings, crossings);
    EXPECT_GT(plainCrossings, 0);
    EXPECT_EQ(crossings, 0);
    EXPECT_EQ(L.stats.featureCrossings, 0);
    EXPECT_TRUE(L.graph.validity.valid) << L.graph.validity.failure;
    if (L.graph.validity.valid) expectConsistentLayout(s.domain, L);
}

/// A loop may graze itself on M2 (pass one M2 vertex twice, on two M4 sheets); a later loop
/// running along its second pass and crossing it there must count as crossing. rocker-arm.obj
/// with 256 rounding solves is such a case: loop 6 passes two M2 vertices twice, and loop 8
/// crossed it at vertex 7835 unseen by the builder's check (one pass per vertex), so the
/// layout failed (D1). Every pair of accepted loops now reads 0 crossings both ways.
TEST(LayoutStage2, LoopGrazingItselfOnM2IsNotCrossedUnseen)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const TriangleMeshDomain d(io::read(dir + "/clean/rocker-arm.obj"));
    CrossFieldOptions fo;
    fo.maxRoundingSolves = 256;
    CrossField f = computeCrossField(d, fo);
    const SingularityReport rep = findSingularities(d, f, fo);
    const DualLoopLayout L = buildDualLoopLayout(d, f, rep.nodes);
    EXPECT_TRUE(L.graph.validity.valid) << L.graph.validity.failure;
    EXPECT_TRUE(L.graph.validity.d1Transversal);
    const DualLoopBuilder b(L.domain(d), f);
    int grazing = 0;
    for (std::size_t i = 0; i < L.loops.size(); ++i) {
        std::set<std::uint32_t> m2;
        for (const LoopVertex& v : L.loops[i].vertices) m2.insert(v.m2Vertex);
        grazing += m2.size() < L.loops[i].vertices.size();
        for (std::size_t j = 0; j < L.loops.size(); ++j)
            if (i != j) {
                EXPECT_EQ(b.crossingsOnM2(L.loops[i], L.loops[j]), 0) << "loops " << i << ", " << j;
            }
    }
    std::printf("rocker-arm, 256 rounding solves: %zu loops (%d grazing themselves on M2), %zu patches\n",
                L.loops.size(), grazing, L.graph.patches.size());
}

/// The shared clean models that run in seconds, among them joint.off, whose 446 faces are too
/// coarse for the loops its 15 singularities need: valid only on the refined mesh. The others
/// run by hand in the table below.
TEST(LayoutStage2, FastSharedModelsGiveValidLayouts)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    struct Model {
        const char* file;
        long chi;
        bool refined;
    };
    for (const Model& m : {Model{"clean/eight.off", -2, false}, Model{"clean/bob_small.ply", 0, false},
                           Model{"clean/block.off", -4, false}, Model{"clean/joint.off", -2, true}}) {
        SCOPED_TRACE(m.file);
        const TriangleMeshDomain d(io::read(dir + "/" + m.file));
        ASSERT_EQ(d.eulerCharacteristic(), m.chi);
        const ModelRun r = runModel(d);
        printRun(m.file, 0, d.sampleCount(), r);
        const QuadLayoutGraph& g = r.layout.graph;
        EXPECT_TRUE(g.validity.valid) << g.validity.failure;
        EXPECT_EQ(g.validity.euler, m.chi);
        EXPECT_EQ(g.validity.valenceMismatches, 0);
        EXPECT_EQ(r.layout.stats.refinements > 0, m.refined);
        if (g.validity.valid) expectConsistentLayout(r.layout.domain(d), r.layout);
    }
}

// A shared model with three holes cut out (faces within 5% of the diagonal round three of its
// vertices), on the mesh domain as an open surface: loops and boundary curves give a valid
// layout whose every boundary loop carries curve ends, with χ = −4 − 3.
TEST(LayoutStage2, SharedModelWithThreeHolesGivesValidLayoutWithBoundaryCurves)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const io::RawGeometry full = io::read(dir + "/clean/block.off");
    double diag = 0;
    {
        Vec3 lo = full.positions[0], hi = lo;
        for (const auto& p : full.positions)
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
        diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    }
    std::vector<Vec3> centres;
    for (std::size_t k = 1; k <= 3; ++k) centres.push_back(full.positions[k * full.vertexCount() / 4]);
    const io::RawGeometry holed = test::keepFaces(full, [&](std::size_t f) {
        const std::uint32_t* v = full.faceBegin(f);
        Vec3 c{0, 0, 0};
        for (int i = 0; i < 3; ++i)
            for (int k = 0; k < 3; ++k) c[k] += full.positions[v[i]][k] / 3;
        for (const Vec3& x : centres)
            if (std::hypot(c[0] - x[0], c[1] - x[1], c[2] - x[2]) < 0.05 * diag) return false;
        return true;
    });
    const test::Stage1 s(holed);
    ASSERT_EQ(s.domain.boundaryLoops(), 3u);
    ASSERT_EQ(s.domain.eulerCharacteristic(), -7);
    const DualLoopLayout L = buildDualLoopLayout(s.domain, s.field, s.report.nodes);
    const QuadLayoutGraph& g = L.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    EXPECT_EQ(g.validity.euler, -7);
    EXPECT_EQ(g.validity.valenceMismatches, 0);
    EXPECT_GE(L.stats.boundaryIndicators, 3u); // the three pairs of holes (measured: no more)
    std::size_t curves = 0;
    for (const DualLoop& l : L.loops) curves += l.open;
    EXPECT_GE(curves, 3u);
    // Every hole carries curve ends: no region holds a whole boundary loop.
    for (const BoundarySegment& seg : g.regions.boundarySegments) EXPECT_FALSE(seg.wholeLoop);
    expectConsistentLayout(L.domain(s.domain), L);
}

/// Steps along accepted loops made dearer (DualLoopOptions::alongLoopCostFactor = 2): on
/// joint.off with plain c_α, loops run along each other and leave 6 nodes without a face (thin
/// strips between them) among 47; with the factor none is left and the layout is smaller.
TEST(LayoutStage2, AlongLoopCostFactorLeavesNoFacelessNodes)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const TriangleMeshDomain d(io::read(dir + "/clean/joint.off"));
    auto faceless = [](const QuadLayoutGraph& g) {
        int n = 0;
        for (const LayoutNode& node : g.nodes) n += node.sample == kNoIndex;
        return n;
    };
    DualLoopLayoutOptions plainOpts, apartOpts;
    plainOpts.loops.alongLoopCostFactor = 1;
    apartOpts.loops.alongLoopCostFactor = 2;
    const ModelRun plain = runModel(d, plainOpts), apart = runModel(d, apartOpts);
    printRun("clean/joint.off (plain c_alpha)", 79, d.sampleCount(), plain);
    printRun("clean/joint.off (along factor 2)", 79, d.sampleCount(), apart);
    for (const ModelRun* r : {&plain, &apart}) {
        EXPECT_TRUE(r->layout.graph.validity.valid) << r->layout.graph.validity.failure;
        EXPECT_EQ(r->layout.graph.validity.valenceMismatches, 0);
        EXPECT_FALSE(r->layout.stats.plainRetry);
        if (r->layout.graph.validity.valid) expectConsistentLayout(r->layout.domain(d), r->layout);
    }
    EXPECT_GT(faceless(plain.layout.graph), 0);
    EXPECT_EQ(faceless(apart.layout.graph), 0);
    EXPECT_LT(apart.layout.graph.patches.size(), plain.layout.graph.patches.size());
}

/// Dropping loops the valid layout does not need: still valid, no singularity merged that was
/// not before, fewer loops and patches.
TEST(LayoutStage2, RedundantLoopsAreRemoved)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const TriangleMeshDomain d(io::read(dir + "/clean/block.off"));
    CrossField f = computeCrossField(d);
    const SingularityReport rep = findSingularities(d, f);
    DualLoopLayoutOptions keep;
    keep.removeRedundantLoops = false;
    const DualLoopLayout all = buildDualLoopLayout(d, f, rep.nodes, keep);
    const DualLoopLayout fewer = buildDualLoopLayout(d, f, rep.nodes);
    ASSERT_TRUE(all.graph.validity.valid) << all.graph.validity.failure;
    ASSERT_TRUE(fewer.graph.validity.valid) << fewer.graph.validity.failure;
    EXPECT_EQ(all.stats.removedLoops, 0u);
    EXPECT_GT(fewer.stats.removedLoops, 0u);
    EXPECT_EQ(fewer.loops.size() + fewer.stats.removedLoops, all.loops.size());
    EXPECT_LT(fewer.graph.patches.size(), all.graph.patches.size());
    EXPECT_LE(fewer.graph.mergedSingularities, all.graph.mergedSingularities);
    EXPECT_EQ(fewer.graph.validity.valenceMismatches, 0);
    // The loops kept are accepted ones, in their order.
    std::size_t j = 0;
    for (const DualLoop& l : fewer.loops) {
        while (j < all.loops.size() && all.loops[j].vertices.size() != l.vertices.size()) ++j;
        ASSERT_LT(j, all.loops.size());
        EXPECT_EQ(all.loops[j].vertices[0].m4Vertex, l.vertices[0].m4Vertex);
        ++j;
    }
    expectConsistentLayout(d, fewer);
    // Each loop left is needed: without any one of them the layout is invalid or merges more.
    for (std::size_t k = 0; k < fewer.loops.size(); ++k) {
        std::vector<DualLoop> less = fewer.loops;
        less.erase(less.begin() + long(k));
        const QuadLayoutGraph g = primalize(d, less, rep.nodes);
        EXPECT_TRUE(!g.validity.valid || g.mergedSingularities > fewer.graph.mergedSingularities ||
                    g.validity.valenceMismatches > 0)
            << "loop " << k << " is redundant too";
    }
}

/// The benchmark table of the note (thesis Table 5.1 beside ours); slow, run by hand with
/// --gtest_also_run_disabled_tests --gtest_filter=*Table*. QUADCRUST_STAGE2_MODELS picks
/// models (e.g. "block,ferti"), QUADCRUST_STAGE2_MAXSTARTS sets maxStartsPerIndicator,
/// QUADCRUST_STAGE2_REUSE=1 turns reuseCachedLoops on, QUADCRUST_STAGE2_ALONG sets
/// DualLoopOptions::alongLoopCostFactor (e.g. 2).
TEST(LayoutStage2, DISABLED_SharedModelsTable)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    struct Model {
        const char* file;
        int thesisPatches;
    };
    for (const Model& m : {Model{"clean/3holes.off", 20}, Model{"clean/block.off", 76}, Model{"clean/fertility.off", 98},
                           Model{"clean/joint.off", 79}, Model{"clean/joint_42k.off", 79}, Model{"clean/rocker-arm.obj", 115}, Model{"clean/eight.off", 0},
                           Model{"clean/bob_small.ply", 0}, Model{"clean/spot.obj", 0}, Model{"clean/bunny_libigl.off", 0},
                           Model{"clean/casting.off", 0}, Model{"clean/fandisk.off", 0}}) {
        const char* only = std::getenv("QUADCRUST_STAGE2_MODELS"); // e.g. "block,fertility"
        if (only && !std::strstr(only, std::string(m.file).substr(6, 5).c_str())) continue;
        SCOPED_TRACE(m.file);
        const TriangleMeshDomain d(io::read(dir + "/" + m.file));
        DualLoopLayoutOptions o;
        if (const char* starts = std::getenv("QUADCRUST_STAGE2_MAXSTARTS")) o.maxStartsPerIndicator = std::stoul(starts);
        if (const char* reuse = std::getenv("QUADCRUST_STAGE2_REUSE")) o.reuseCachedLoops = std::string(reuse) == "1";
        if (const char* along = std::getenv("QUADCRUST_STAGE2_ALONG")) o.loops.alongLoopCostFactor = std::stod(along);
        const ModelRun r = runModel(d, o);
        printRun(m.file, m.thesisPatches, d.sampleCount(), r);
        EXPECT_TRUE(r.layout.graph.validity.valid) << r.layout.graph.validity.failure;
    }
}

/// Without M2-simplicity (the builder may cross accepted loops on M2, the greedy keeps
/// candidates that do) the same model no longer gives a valid layout.
TEST(LayoutStage2, WithoutM2SimplicityTheSharedModelFailsValidation)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const char* file = std::getenv("QUADCRUST_STAGE2_TEETH") ? std::getenv("QUADCRUST_STAGE2_TEETH") : "clean/3holes.off";
    const TriangleMeshDomain d(io::read(dir + "/" + file));
    DualLoopLayoutOptions o;
    o.loops.forbidCrossings = false;
    o.keepArrangementM2Simple = false;
    o.maxRefinements = 0;         // the failure on the input mesh, not another try on a finer one
    const ModelRun r = runModel(d, o);
    printRun(file, 20, d.sampleCount(), r);
    EXPECT_FALSE(r.layout.graph.validity.valid);
    EXPECT_FALSE(r.layout.graph.validity.d1Transversal) << r.layout.graph.validity.failure;
    // The premise, checked independently of primalisation: some accepted loops cross on M2.
    CrossField f = computeCrossField(d);
    findSingularities(d, f);
    const DualLoopBuilder b(d, f);
    int crossings = 0;
    const auto& loops = r.layout.loops;
    for (std::size_t i = 0; i < loops.size(); ++i)
        for (std::size_t j = 0; j < loops.size(); ++j)
            if (i != j) crossings += b.crossingsOnM2(loops[i], loops[j]);
    EXPECT_GT(crossings, 0);
}
