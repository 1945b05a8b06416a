// SPDX-License-Identifier: MPL-2.0
/// @file base_complex_test.cpp
/// @brief The base complex traced from a layout-constrained map (thesis 6.4.2): iso-lines from
/// the nodes, compared with the layout.
#include "layout/base_complex.h"

#include "io/read.h"
#include "layout/layout_embedding.h"
#include "layout/primalize.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

double polylineLength(const std::vector<Vec3>& p)
{
    double l = 0;
    for (std::size_t i = 1; i < p.size(); ++i)
        l += std::sqrt((p[i][0] - p[i - 1][0]) * (p[i][0] - p[i - 1][0]) + (p[i][1] - p[i - 1][1]) * (p[i][1] - p[i - 1][1]) +
                       (p[i][2] - p[i - 1][2]) * (p[i][2] - p[i - 1][2]));
    return l;
}

} // namespace

/// The cube's map is the unfolded cube, so the iso-lines from its corners run along its edges:
/// every arc is traced, and its curve is the straight edge (length 2) between its corners.
TEST(BaseComplex, CubeIsoLinesAreItsEdges)
{
    const test::LayoutRun r(test::makeCube(8), 45);
    ASSERT_TRUE(r.layout.graph.validity.valid);
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    const TriangleMeshDomain& d = e.domain(r.domain);
    const QuadLayoutGraph& g = r.layout.graph;
    const BaseComplex b = traceBaseComplex(d, g, e.param, e.nodeCell);
    EXPECT_TRUE(b.matchesLayout) << b.mismatch;
    EXPECT_EQ(b.traces, 24u); // 8 corners of valence 3
    EXPECT_EQ(b.failedTraces, 0u);
    EXPECT_EQ(b.matchedArcs, 12u);
    ASSERT_EQ(b.arcCurves.size(), g.arcs.size());
    for (std::size_t a = 0; a < g.arcs.size(); ++a) {
        const std::vector<Vec3>& c = b.arcCurves[a];
        ASSERT_GE(c.size(), 2u);
        const Vec3 &p = d.cell(e.nodeCell[g.arcs[a].nodes[0]]).position, &q = d.cell(e.nodeCell[g.arcs[a].nodes[1]]).position;
        for (int k = 0; k < 3; ++k) {
            EXPECT_NEAR(c.front()[std::size_t(k)], p[std::size_t(k)], 1e-12);
            EXPECT_NEAR(c.back()[std::size_t(k)], q[std::size_t(k)], 1e-12);
        }
        EXPECT_NEAR(polylineLength(c), 2.0, 1e-9) << "arc " << a;
    }
}

/// The comparison has teeth: a rotation system with two half-arcs exchanged at one corner, or
/// a map whose node constraints use the wrong labels, is not the traced complex.
TEST(BaseComplex, OtherRotationsAndBrokenMapsDoNotMatch)
{
    const test::LayoutRun r(test::makeCube(8), 45);
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    const TriangleMeshDomain& d = e.domain(r.domain);
    QuadLayoutGraph g = r.layout.graph;
    std::swap(g.nodes[0].rotation[0], g.nodes[0].rotation[1]);
    const BaseComplex swapped = traceBaseComplex(d, g, e.param, e.nodeCell);
    EXPECT_FALSE(swapped.matchesLayout);
    EXPECT_LT(swapped.matchedArcs, 12u);
    EXPECT_FALSE(swapped.mismatch.empty());

    // Every arc labelled iso-u in its last chart: the map degenerates (see
    // LayoutEmbedding.SwappedLabelsBreakTheMap) and its iso-lines no longer join the corners.
    const QuadLayoutGraph& good = r.layout.graph;
    std::vector<IsoLineConstraint> wrong;
    for (const LayoutArc& arc : good.arcs) {
        IsoLineConstraint c;
        c.faceChain = arc.faceChain;
        c.startCell = good.nodes[arc.nodes[0]].cell;
        c.endCell = good.nodes[arc.nodes[1]].cell;
        c.labelAt = c.faceChain.size() - 1;
        wrong.push_back(c);
    }
    const AlignedParam broken = computeAlignedParam(d, e.guidingField, wrong);
    std::vector<std::uint32_t> cells;
    for (const LayoutNode& n : good.nodes) cells.push_back(n.cell);
    const BaseComplex b = traceBaseComplex(d, good, broken, cells);
    EXPECT_FALSE(b.matchesLayout);
    EXPECT_LT(b.matchedArcs, 12u);
}

/// A shared clean model whose map is fold-free: eight.off's layout (10 patches, two valence-6
/// nodes) is traced back exactly from its parameterisation after node optimisation.
TEST(BaseComplex, EightIsTracedBackFromItsMap)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const test::LayoutRun r(io::read(dir + "/clean/eight.off"));
    ASSERT_TRUE(r.layout.graph.validity.valid);
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    ASSERT_EQ(e.quality.folds, 0u);
    const BaseComplex b = traceBaseComplex(e.domain(r.domain), r.layout.graph, e.param, e.nodeCell);
    EXPECT_TRUE(b.matchesLayout) << b.mismatch;
    EXPECT_EQ(b.matchedArcs, r.layout.graph.arcs.size());
    EXPECT_EQ(b.failedTraces, 0u);
    std::size_t valenceSum = 0;
    for (const LayoutNode& n : r.layout.graph.nodes) valenceSum += n.rotation.size();
    EXPECT_EQ(b.traces, valenceSum);
}

/// Node spacing (thesis 6.9) keeps the layout's structure: on 3holes.off the node connection
/// constraints alone let short arcs come out reversed (their two nodes swap order along their
/// iso-line, with no fold to show it), so iso-lines from three nodes run past the node their
/// arc ends at: 9 of 86 arcs not traced back. Holding such arcs at a minimal length in the
/// right direction traces every arc back, still without folds.
TEST(BaseComplex, NodeSpacingKeepsTheOrderOfNodesAlongIsoLines)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const test::LayoutRun r(io::read(dir + "/clean/3holes.off"));
    ASSERT_TRUE(r.layout.graph.validity.valid);
    const QuadLayoutGraph& g = r.layout.graph;
    LayoutEmbeddingOptions off;
    off.nodeSpacing = 0;
    const LayoutEmbedding free = embedLayout(r.domain, r.field, r.report.nodes, r.layout, off);
    const BaseComplex bf = traceBaseComplex(free.domain(r.domain), g, free.param, free.nodeCell);
    EXPECT_EQ(free.spacedArcs, 0u);
    EXPECT_LT(bf.matchedArcs, g.arcs.size() - free.unconstrainedArcs);

    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    const BaseComplex b = traceBaseComplex(e.domain(r.domain), g, e.param, e.nodeCell);
    std::printf("3holes: traced back %zu of %zu arcs without node spacing, %zu with (%zu arcs spaced, %zu folds)\n",
                bf.matchedArcs, g.arcs.size(), b.matchedArcs, e.spacedArcs, e.quality.folds);
    EXPECT_GT(e.spacedArcs, 0u);
    EXPECT_EQ(e.quality.folds, 0u);
    EXPECT_TRUE(b.matchesLayout) << b.mismatch;
    EXPECT_EQ(b.matchedArcs, g.arcs.size());
}
