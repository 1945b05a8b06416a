// SPDX-License-Identifier: MPL-2.0
/// @file node_complex_test.cpp
/// @brief Node complex: nodes are exactly the corners of crust cells, identified with the cell
/// at their upper corner; the neighbour table is the 6-neighbourhood of those cells (symmetric,
/// equal to a brute-force look-up); arc flags say whether the arc is an edge of a crust cell.
#include "voxel/node_complex.h"

#include "voxel/crust.h"
#include "voxel/morphology.h"
#include "voxel_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <random>
#include <set>

using namespace quadcrust;
using namespace quadcrust::voxel;
using namespace quadcrust::voxel::test;

namespace {

GridSpec unitGrid(std::int64_t n)
{
    GridSpec g;
    g.dims = {n, n, n};
    return g;
}

Crust pointsCrust(const std::vector<Vec>& pts, std::int64_t n = 16)
{
    io::RawGeometry g;
    for (const auto& p : pts) addVertex(g, p);
    return Crust::rasterize(g, unitGrid(n));
}

} // namespace

TEST(NodeComplex, SingleCellHasEightCornerNodes)
{
    const Crust crust = pointsCrust({{5.5, 6.5, 7.5}});
    const NodeComplex nodes(crust);
    ASSERT_EQ(nodes.size(), 8u);
    EXPECT_EQ(countNodes(crust), 8u);
    const auto corners = nodes.cellNodes({5, 6, 7});
    std::set<NodeComplex::NodeId> distinct(corners.begin(), corners.end());
    EXPECT_EQ(distinct.size(), 8u);
    for (int b = 0; b < 8; ++b) {
        const auto n = corners[b];
        ASSERT_NE(n, NodeComplex::kNoNode);
        const CellCoord expected{5 + (b & 1), 6 + (b >> 1 & 1), 7 + (b >> 2 & 1)};
        EXPECT_EQ(nodes.corner(n), expected);
        EXPECT_EQ(nodes.cell(n), (CellCoord{expected[0] - 1, expected[1] - 1, expected[2] - 1}));
        EXPECT_EQ(nodes.position(n), (Vec{double(expected[0]), double(expected[1]), double(expected[2])}));
        EXPECT_EQ(nodes.nodeAtCorner(expected), n);
        // Each corner of a cube has 3 arcs, all edges of the cube.
        int count = 0;
        for (int d = 0; d < 6; ++d) {
            const auto m = nodes.neighbor(n, d);
            if (m == NodeComplex::kNoNode) continue;
            ++count;
            EXPECT_TRUE(nodes.arcInCrust(n, d));
            EXPECT_EQ(nodes.neighbor(m, d ^ 1), n) << "neighbours are symmetric";
        }
        EXPECT_EQ(count, 3);
    }
    EXPECT_EQ(nodes.find({0, 0, 0}), NodeComplex::kNoNode);
}

TEST(NodeComplex, ArcAcrossAOneCellGapIsANeighbourButNotACrustEdge)
{
    // Cells (2,2,2) and (4,2,2): corners at x = 3 and x = 4 are 6-adjacent node cells, but the
    // arc between them belongs to cell (3,·,·), which is empty.
    const Crust crust = pointsCrust({{2.5, 2.5, 2.5}, {4.5, 2.5, 2.5}});
    const NodeComplex nodes(crust);
    EXPECT_EQ(nodes.size(), 16u);
    const auto a = nodes.nodeAtCorner({3, 2, 2}), b = nodes.nodeAtCorner({4, 2, 2});
    ASSERT_NE(a, NodeComplex::kNoNode);
    ASSERT_NE(b, NodeComplex::kNoNode);
    EXPECT_EQ(nodes.neighbor(a, NodeComplex::PlusX), b);
    EXPECT_EQ(nodes.neighbor(b, NodeComplex::MinusX), a);
    EXPECT_FALSE(nodes.arcInCrust(a, NodeComplex::PlusX));
    EXPECT_FALSE(nodes.arcInCrust(b, NodeComplex::MinusX));
    EXPECT_TRUE(nodes.arcInCrust(a, NodeComplex::MinusX));
}

TEST(NodeComplex, RandomCrustMatchesBruteForce)
{
    std::mt19937_64 rng(31);
    io::RawGeometry g;
    std::uniform_real_distribution<double> u(1, 23), off(-2, 2);
    for (int t = 0; t < 80; ++t) {
        const Vec o{u(rng), u(rng), u(rng)};
        addTriangle(g, o, {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)}, {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)});
    }
    Crust crust = Crust::rasterize(g, unitGrid(26));
    closeGaps(crust, {2.5}); // bridge cells are crust cells too
    ASSERT_GT(crust.bridgeCount(), 0u);
    const CellSet cells = cellSet(crust.cells());
    CellSet expected;
    for (const auto& c : cells)
        for (int d = 0; d < 8; ++d) expected.insert({c[0] - (d & 1), c[1] - (d >> 1 & 1), c[2] - (d >> 2 & 1)});
    const NodeComplex nodes(crust);
    ASSERT_EQ(nodes.size(), expected.size());
    EXPECT_EQ(countNodes(crust), expected.size());
    for (std::size_t n = 0; n < nodes.size(); ++n) {
        const CellCoord c = nodes.cell(NodeComplex::NodeId(n));
        ASSERT_TRUE(expected.count(c));
        ASSERT_EQ(nodes.find(c), n);
        for (int d = 0; d < 6; ++d) {
            CellCoord q = c;
            q[d >> 1] += (d & 1) ? 1 : -1;
            const auto m = nodes.neighbor(NodeComplex::NodeId(n), d);
            ASSERT_EQ(m != NodeComplex::kNoNode, expected.count(q) > 0);
            if (m == NodeComplex::kNoNode) continue;
            ASSERT_EQ(nodes.cell(m), q);
            // Arc between corners c+1 and q+1: an edge of one of the 4 cells around it.
            const int a = d >> 1, b = (a + 1) % 3, e = (a + 2) % 3;
            bool inCrust = false;
            for (int t = 0; t < 4; ++t) {
                CellCoord k = c;
                k[a] = std::max(c[a], q[a]);
                k[b] += t & 1;
                k[e] += t >> 1;
                inCrust |= cells.count(k) > 0;
            }
            ASSERT_EQ(nodes.arcInCrust(NodeComplex::NodeId(n), d), inCrust);
        }
    }
    // Every crust cell has all 8 corner nodes.
    for (const auto& c : cells)
        for (auto n : nodes.cellNodes(c)) ASSERT_NE(n, NodeComplex::kNoNode);
}

TEST(NodeComplex, SameNodesForOneAndTwoThreads)
{
    std::mt19937_64 rng(32);
    std::uniform_real_distribution<double> u(1, 60);
    std::vector<Vec> pts;
    for (int i = 0; i < 20000; ++i) pts.push_back({u(rng), u(rng), u(rng)});
    const Crust crust = pointsCrust(pts, 64);
    auto build = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        const NodeComplex nodes(crust);
        std::vector<std::array<NodeComplex::NodeId, 6>> nb;
        std::vector<CellCoord> cs;
        for (std::size_t n = 0; n < nodes.size(); ++n) {
            nb.push_back(nodes.neighbors(NodeComplex::NodeId(n)));
            cs.push_back(nodes.cell(NodeComplex::NodeId(n)));
        }
        return std::make_pair(cs, nb);
    };
    EXPECT_EQ(build(1), build(2));
}
