// SPDX-License-Identifier: MPL-2.0
/// @file singularities_test.cpp
/// @brief Irregular nodes: cube corners, torus, sphere, Poincaré–Hopf on every shared clean
/// model (χ checked against stats.jsonl), splitting of index ≥ 1, merging of the genus-1
/// valence-3/5 pair, and thread-count independence.
#include "layout/singularities.h"

#include "io/read.h"
#include "io/synthetic.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <tbb/global_control.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Field options for the torus tests: every face of these tori is anisotropic enough to be
/// aligned (|κmax − κmin| · radius ≥ 0.2), which the default threshold (0.5) does not grant at
/// this resolution; unaligned, the smoothest field prefers a few ±1/4 pairs on the outer rim.
CrossFieldOptions torusOptions()
{
    CrossFieldOptions o;
    o.curvature.anisotropyThreshold = 0.1;
    return o;
}

} // namespace

TEST(Singularities, CubeHasEightValence3NodesAtItsCorners)
{
    for (double feature : {0.0, 45.0}) {
        const TriangleMeshDomain d(test::makeCube(6));
        CrossFieldOptions o;
        o.featureAngleDeg = feature;
        CrossField f = computeCrossField(d, o);
        const SingularityReport r = findSingularities(d, f, o);
        ASSERT_EQ(r.nodes.size(), 8u) << "feature angle " << feature;
        for (const Singularity& s : r.nodes) {
            EXPECT_EQ(s.valence, 3);
            EXPECT_EQ(s.indexQuarters, 1);
            for (double x : s.position) EXPECT_EQ(std::abs(x), 1.0); // a corner
        }
        EXPECT_EQ(r.indexSumQuarters, 8);
        EXPECT_EQ(r.eulerCharacteristic, 2);
    }
}

TEST(Singularities, TorusHasNone)
{
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, 64, 32));
    CrossField f = computeCrossField(d, torusOptions());
    const SingularityReport r = findSingularities(d, f, torusOptions());
    EXPECT_TRUE(r.nodes.empty());
    EXPECT_EQ(r.indexSumQuarters, 0);
    EXPECT_FALSE(r.mergedGenus1Pair);
}

TEST(Singularities, SphereIndicesSumToTwo)
{
    const TriangleMeshDomain d(io::makeSphere(1.0, 48, 24));
    CrossField f = computeCrossField(d);
    const SingularityReport r = findSingularities(d, f);
    EXPECT_EQ(r.indexSumQuarters, 4 * 2);
    EXPECT_FALSE(r.nodes.empty());
    int sum = 0;
    for (const auto& s : r.nodes) {
        sum += s.indexQuarters;
        EXPECT_LT(s.indexQuarters, 4);
        EXPECT_EQ(s.valence, 4 - s.indexQuarters);
    }
    EXPECT_EQ(sum, 8);
    EXPECT_LT(r.connectionError, 1e-9);
}

TEST(Singularities, HighIndexIsSplit)
{
    // Pile four quarters onto one cell of a singularity-free torus field by editing jumps,
    // then let the split spread them out again.
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, 32, 16));
    CrossField f = computeCrossField(d, torusOptions());
    {
        CrossField probe = f;
        ASSERT_TRUE(findSingularities(d, probe, torusOptions()).nodes.empty());
    }
    const std::uint32_t c = 40;
    int moved = 0;
    for (const CellStep& st : d.cell(c).cycle) {
        if (moved == 4) break;
        // Move a quarter from the neighbour onto c.
        const auto& cells = d.link(st.link).cells;
        const std::uint32_t other = cells[0] == c ? cells[1] : cells[0];
        f.periodJump[st.link] += cells[0] == other ? -1 : 1;
        ++moved;
    }
    ASSERT_EQ(cellIndices(d, f)[c], 4);
    SingularityOptions noSplit;
    noSplit.splitHighIndex = false;
    noSplit.mergeGenus1Pair = false;
    CrossField copy = f;
    EXPECT_EQ(findSingularities(d, copy, torusOptions(), noSplit).cellIndexQuarters[c], 4);

    SingularityOptions splitOnly;
    splitOnly.mergeGenus1Pair = false;
    CrossField split = f;
    const SingularityReport r = findSingularities(d, split, torusOptions(), splitOnly);
    EXPECT_EQ(r.splitNodes, 3);
    EXPECT_EQ(r.indexSumQuarters, 0);
    for (const auto& s : r.nodes) EXPECT_LE(s.indexQuarters, 1);
    EXPECT_EQ(r.cellIndexQuarters[c], 1);
    // The split leaves +1/4 on c and one −1/4 neighbour: on a torus that is the forbidden
    // valence-3/5 pair, which the default options then merge away.
    ASSERT_EQ(r.nodes.size(), 2u);
    const SingularityReport merged = findSingularities(d, f, torusOptions());
    EXPECT_TRUE(merged.mergedGenus1Pair);
    EXPECT_TRUE(merged.nodes.empty());
}

TEST(Singularities, Genus1Valence3And5PairIsMerged)
{
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.35, 32, 16));
    CrossField f = computeCrossField(d, torusOptions());
    {
        CrossField probe = f;
        ASSERT_TRUE(findSingularities(d, probe, torusOptions()).nodes.empty());
    }
    // Create the forbidden pair: move one quarter from cell 0 to a cell far away.
    const std::uint32_t far = 16 * 16 + 8;
    for (const CellStep& st : d.cellPath(far, 0)) {
        const auto& cells = d.link(st.link).cells;
        const std::uint32_t from = st.forward ? cells[0] : cells[1];
        f.periodJump[st.link] += cells[0] == from ? -1 : 1;
    }
    const auto q = cellIndices(d, f);
    ASSERT_EQ(q[0], 1);
    ASSERT_EQ(q[far], -1);

    CrossField kept = f;
    SingularityOptions noMerge;
    noMerge.mergeGenus1Pair = false;
    const SingularityReport before = findSingularities(d, kept, torusOptions(), noMerge);
    ASSERT_EQ(before.nodes.size(), 2u);
    EXPECT_EQ(before.nodes[0].valence + before.nodes[1].valence, 8);

    const SingularityReport r = findSingularities(d, f, torusOptions());
    EXPECT_TRUE(r.mergedGenus1Pair);
    EXPECT_TRUE(r.nodes.empty());
    EXPECT_EQ(r.indexSumQuarters, 0);
}

TEST(Singularities, SameNodesForAnyThreadCount)
{
    const TriangleMeshDomain d(test::makeCube(5));
    auto run = [&](int threads) {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        CrossField f = computeCrossField(d);
        const SingularityReport r = findSingularities(d, f);
        std::vector<std::uint32_t> cells;
        for (const auto& s : r.nodes) cells.push_back(s.cell);
        return std::make_pair(cells, f.theta);
    };
    EXPECT_EQ(run(1), run(2));
}

/// Every closed clean model of the shared data: Σ index = χ exactly, and χ agrees with the
/// independent count in stats.jsonl.
TEST(Singularities, PoincareHopfOnSharedCleanModels)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    std::map<std::string, long> euler;
    {
        std::ifstream in(dir + "/stats.jsonl");
        ASSERT_TRUE(in) << "stats.jsonl missing in " << dir;
        std::string line;
        while (std::getline(in, line)) {
            if (line.empty()) continue;
            const auto j = nlohmann::json::parse(line);
            if (j.contains("file") && j.contains("euler"))
                euler[j["file"].get<std::string>()] = j["euler"].get<long>();
        }
    }
    int models = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir + "/clean")) {
        const std::string path = entry.path().string();
        const std::string name = "clean/" + entry.path().filename().string();
        SCOPED_TRACE(name);
        const io::RawGeometry g = io::read(path);
        const TriangleMeshDomain d(g);
        ASSERT_TRUE(euler.count(name)) << name << " not in stats.jsonl";
        EXPECT_EQ(d.eulerCharacteristic(), euler[name]);
        CrossField f = computeCrossField(d);
        const SingularityReport r = findSingularities(d, f);
        EXPECT_TRUE(r.closed);
        EXPECT_EQ(r.indexSumQuarters, 4 * r.eulerCharacteristic);
        long sum = 0;
        for (const auto& s : r.nodes) {
            sum += s.indexQuarters;
            EXPECT_LT(s.indexQuarters, 4);
        }
        EXPECT_EQ(sum, 4 * r.eulerCharacteristic);
        EXPECT_LT(r.connectionError, 1e-8);
        ++models;
    }
    EXPECT_GE(models, 12);
}

/// Open surfaces: boundary cells carry indices too, and interior + boundary = χ.
TEST(Singularities, BoundaryIndicesOfPlateAndCylinder)
{
    // A flat square plate (χ = 1): the field follows the boundary, +1/4 at each corner.
    io::RawGeometry g;
    const int n = 8;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) g.positions.push_back({double(i), double(j), 0.0});
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            // Two corner triangles hold two boundary edges each; at a right angle the field is
            // aligned to both, so every boundary index is an exact quarter.
            g.addTriangle(a, b, d);
            g.addTriangle(b, c, d);
        }
    const TriangleMeshDomain plate(g);
    CrossField f = computeCrossField(plate);
    const SingularityReport r = findSingularities(plate, f);
    EXPECT_FALSE(r.closed);
    EXPECT_TRUE(r.nodes.empty());
    EXPECT_EQ(r.boundaryNodes.size(), 4u);
    for (const auto& s : r.boundaryNodes) EXPECT_EQ(s.indexQuarters, 1);
    EXPECT_EQ(r.indexSumQuarters + r.boundaryIndexSumQuarters, 4 * plate.eulerCharacteristic());
    EXPECT_LT(r.boundaryRoundingError, 1e-9);

    const TriangleMeshDomain cyl(test::makeCylinder(0.5, 2.0, 32, 16));
    CrossField fc = computeCrossField(cyl);
    const SingularityReport rc = findSingularities(cyl, fc);
    EXPECT_TRUE(rc.nodes.empty());
    EXPECT_TRUE(rc.boundaryNodes.empty());
    EXPECT_LT(rc.boundaryRoundingError, 1e-9);
    EXPECT_EQ(cyl.eulerCharacteristic(), 0);
}
