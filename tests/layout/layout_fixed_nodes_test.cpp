// SPDX-License-Identifier: MPL-2.0
/// @file layout_fixed_nodes_test.cpp
/// @brief Selective optimisation of nodes in stage 3 (thesis 6.5.2): a node the user fixes is
/// disregarded in the gradient descent (interior nodes, boundary nodes sliding along the
/// boundary) and is not moved onto its stretch's corner either, while the other nodes are
/// still optimised with a residual that never rises. Shapes: a spherical cap (interior and
/// boundary nodes), a coarse tube (two boundary nodes that slide) and a square whose grid is
/// rounded so that stage 2 puts a boundary node off the corner.
#include "layout/layout_embedding.h"

#include "io/errors.h"
#include "layout/dual_loop_layout.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Stages 1 and 2 of the test shapes, built once for the whole suite.
const test::LayoutRun& cap()
{
    static const test::LayoutRun r(test::makeHoledSphere(48, 24, 0.5));
    return r;
}
const test::LayoutRun& tube()
{
    static const test::LayoutRun r(test::makeCylinder(1, 3, 32, 30));
    return r;
}
const test::LayoutRun& roundedSquare()
{
    static const test::LayoutRun r = [] {
        io::RawGeometry grid = test::makePlaneGrid(24, 1.0, 0.0);
        for (auto& p : grid.positions)
            for (auto& x : p) x = std::round(x * 1e6) / 1e6;
        return test::LayoutRun(grid);
    }();
    return r;
}

LayoutEmbedding embed(const test::LayoutRun& r, std::vector<std::uint32_t> fixedNodes = {})
{
    LayoutEmbeddingOptions o;
    o.fixedNodes = std::move(fixedNodes);
    return embedLayout(r.domain, r.field, r.report.nodes, r.layout, o);
}

/// Accepted node steps never raise the residual (6.5.1), with or without fixed nodes.
void expectFallingResidual(const LayoutEmbedding& e)
{
    ASSERT_EQ(e.energyHistory.size(), std::size_t(e.nodeSteps) + 1);
    EXPECT_DOUBLE_EQ(e.energyHistory.front(), e.initialEnergy);
    for (std::size_t i = 1; i < e.energyHistory.size(); ++i) EXPECT_LT(e.energyHistory[i], e.energyHistory[i - 1]);
}

} // namespace

/// The cap's interior node (valence 2) moves 2 → 82 in the descent; held, it stays on its
/// stage-2 vertex while a boundary node still slides and the residual still falls. Measured:
/// free 4 steps, 7 moves, E 1.706 → 1.558; node 0 held 3 steps, 3 moves (node 2: 732 → 729),
/// E 1.706 → 1.592.
TEST(LayoutFixedNodes, HeldInteriorNodeStaysWhileTheOthersAreOptimised)
{
    const test::LayoutRun& r = cap();
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    const LayoutEmbedding free = embed(r);
    EXPECT_EQ(free.fixedNodes, 0u);
    std::uint32_t inner = kNoIndex;
    for (std::uint32_t i = 0; i < g.nodes.size(); ++i)
        if (!g.nodes[i].boundary && free.nodeCell[i] != g.nodes[i].cell) inner = i;
    ASSERT_NE(inner, kNoIndex) << "no interior node moves without fixing: the case is not exercised";

    const LayoutEmbedding held = embed(r, {inner});
    EXPECT_EQ(held.fixedNodes, 1u);
    EXPECT_EQ(held.nodeCell[inner], g.nodes[inner].cell);
    std::size_t othersMoved = 0;
    for (std::uint32_t i = 0; i < g.nodes.size(); ++i) othersMoved += i != inner && held.nodeCell[i] != g.nodes[i].cell;
    EXPECT_GT(othersMoved, 0u);
    EXPECT_GT(held.nodeMoves, 0);
    expectFallingResidual(free);
    expectFallingResidual(held);
    EXPECT_LT(held.energyHistory.back(), held.initialEnergy);
    EXPECT_EQ(held.topologyMismatches, 0);
    EXPECT_LT(held.param.maxConstraintResidual, 1e-9);
}

/// The tube's two boundary nodes both slide along their circle (9 → 8, 966 → 967); with the
/// first held only the second moves (measured: 966 → 968 in two steps, the same E 0.0146: the
/// shear depends on the nodes' angle apart only).
TEST(LayoutFixedNodes, HeldBoundaryNodeDoesNotSlide)
{
    const test::LayoutRun& r = tube();
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    ASSERT_EQ(g.nodes.size(), 2u);
    const LayoutEmbedding free = embed(r);
    ASSERT_NE(free.nodeCell[0], g.nodes[0].cell) << "node 0 does not slide: the case is not exercised";
    ASSERT_NE(free.nodeCell[1], g.nodes[1].cell) << "node 1 does not slide: the case is not exercised";

    const LayoutEmbedding held = embed(r, {0});
    EXPECT_EQ(held.nodeCell[0], g.nodes[0].cell);
    EXPECT_NE(held.nodeCell[1], g.nodes[1].cell);
    EXPECT_TRUE(held.domain(r.domain).cell(held.nodeCell[1]).boundary);
    EXPECT_GT(held.nodeMoves, 0);
    expectFallingResidual(held);
}

/// With every node held the descent has nothing to move: no step, no move, no solve, and the
/// map is the one without node optimisation (maxNodeSteps 0), bit for bit.
TEST(LayoutFixedNodes, AllNodesHeldIsNodeOptimisationOff)
{
    for (const test::LayoutRun* r : {&cap(), &tube()}) {
        const QuadLayoutGraph& g = r->layout.graph;
        ASSERT_TRUE(g.validity.valid) << g.validity.failure;
        std::vector<std::uint32_t> all;
        for (std::uint32_t i = 0; i < g.nodes.size(); ++i) all.push_back(i);
        ASSERT_GT(embed(*r).nodeMoves, 0) << "nothing moves without fixing: the case is not exercised";
        const LayoutEmbedding held = embed(*r, all);
        EXPECT_EQ(held.fixedNodes, g.nodes.size());
        EXPECT_EQ(held.nodeMoves, 0);
        EXPECT_EQ(held.nodeSteps, 0);
        EXPECT_EQ(held.nodeSolves, 0);
        ASSERT_EQ(held.energyHistory.size(), 1u);
        for (std::uint32_t i = 0; i < g.nodes.size(); ++i) EXPECT_EQ(held.nodeCell[i], g.nodes[i].cell) << "node " << i;
        LayoutEmbeddingOptions off;
        off.maxNodeSteps = 0;
        const LayoutEmbedding still = embedLayout(r->domain, r->field, r->report.nodes, r->layout, off);
        EXPECT_EQ(held.param.energy, still.param.energy);
        EXPECT_EQ(held.nodeCell, still.nodeCell);
    }
}

/// On the rounded square stage 2 puts three boundary nodes off the square's corners and stage 3
/// moves them onto the corners (22 → 24, 550 → 600, 616 → 624); a held one stays where it is
/// (the user's choice beats the corner), the others are still moved. Measured with node 1
/// held: 2 relocated, E/A 0.0045 instead of 3e-28 (the map is no longer a rigid motion).
TEST(LayoutFixedNodes, HeldBoundaryNodeIsNotMovedOntoTheCorner)
{
    const test::LayoutRun& r = roundedSquare();
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    const LayoutEmbedding free = embed(r);
    std::uint32_t moved = kNoIndex;
    for (std::uint32_t i = 0; i < g.nodes.size() && moved == kNoIndex; ++i)
        if (free.nodeCell[i] != g.nodes[i].cell) moved = i;
    ASSERT_NE(moved, kNoIndex) << "no node goes to a corner: the case is not exercised";
    ASSERT_GE(free.relocatedBoundaryNodes, 1);

    const LayoutEmbedding held = embed(r, {moved});
    EXPECT_EQ(held.nodeCell[moved], g.nodes[moved].cell);
    EXPECT_EQ(held.relocatedBoundaryNodes, free.relocatedBoundaryNodes - 1);
    for (std::uint32_t i = 0; i < g.nodes.size(); ++i) {
        if (i == moved) continue;
        EXPECT_EQ(held.nodeCell[i], free.nodeCell[i]) << "node " << i;
    }
    expectFallingResidual(held);
}

/// Ids are checked before any work: one past the last node is refused with a message naming
/// it; a repeated id holds its node once.
TEST(LayoutFixedNodes, OutOfRangeIdsAreRefusedAndRepeatsCountOnce)
{
    const test::LayoutRun& r = tube();
    const std::uint32_t n = std::uint32_t(r.layout.graph.nodes.size());
    try {
        embed(r, {0, n});
        FAIL() << "fixed node " << n << " of " << n << " accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("fixed node " + std::to_string(n) + " out of range"), std::string::npos)
            << e.what();
    }
    const LayoutEmbedding twice = embed(r, {1, 1});
    EXPECT_EQ(twice.fixedNodes, 1u);
    EXPECT_EQ(twice.nodeCell[1], r.layout.graph.nodes[1].cell);
}
