// SPDX-License-Identifier: MPL-2.0
/// @file tiling_test.cpp
/// @brief Tiled gap closing (thesis 10.5.2) gives the same crust, cell for cell, as the untiled
/// run: on random soups with tiles small enough to force margin growth, on sheets whose bridges
/// span many tiles, on shared scans and soups, and for one and two threads.
#include "voxel/morphology.h"

#include "io/read.h"
#include "tests/support/test_data.h"
#include "voxel/crust.h"
#include "voxel/grid_spec.h"
#include "voxel_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace quadcrust;
using namespace quadcrust::voxel;
using namespace quadcrust::voxel::test;

namespace {

struct Compared {
    CloseGapsResult untiled, tiled;
};

// Closes gaps untiled and tiled on two rasterisations of @p g and expects identical cells.
Compared expectTiledEqualsUntiled(const io::RawGeometry& g, const GridSpec& grid, double width, std::int64_t tile)
{
    Crust a = Crust::rasterize(g, grid, {});
    Crust b = Crust::rasterize(g, grid, {});
    Compared c;
    c.untiled = closeGaps(a, {width});
    CloseGapsOptions opts;
    opts.width = width;
    opts.tileSize = tile;
    c.tiled = closeGaps(b, opts);
    EXPECT_EQ(a.cells(), b.cells()) << "tile " << tile << ", width " << width;
    EXPECT_EQ(a.bridgeCells(), b.bridgeCells());
    EXPECT_EQ(a.bridgeCount(), b.bridgeCount());
    EXPECT_EQ(c.untiled.bridgeCells, c.tiled.bridgeCells);
    EXPECT_GT(c.tiled.tiles, 1);
    return c;
}

io::RawGeometry randomSoup(int triangles, double lo, double hi, double size, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> pos(lo, hi), off(-size, size);
    io::RawGeometry g;
    for (int t = 0; t < triangles; ++t) {
        const Vec o{pos(rng), pos(rng), pos(rng)};
        addTriangle(g, o, {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)}, {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)});
    }
    return g;
}

} // namespace

TEST(Tiling, RandomSoupsForManyTileSizes)
{
    GridSpec grid;
    grid.dims = {48, 48, 48};
    int retries = 0;
    // Tiles this small are all margin (each grown tile covers most of the scene): slow per cell,
    // but they make the taint test fire and the margins grow.
    for (int seed = 0; seed < 2; ++seed) {
        const io::RawGeometry g = randomSoup(120, 6, 42, 4, 100 + seed);
        for (double width : {2.0, 4.5})
            for (std::int64_t tile : {13, 24}) {
                const Compared c = expectTiledEqualsUntiled(g, grid, width, tile);
                retries += c.tiled.tileRetries;
                if (HasFailure()) return;
            }
    }
    EXPECT_GT(retries, 0) << "small tiles must exercise the margin growth";
}

TEST(Tiling, BridgesSpanningManyTiles)
{
    GridSpec grid;
    grid.origin = {-40, -40, -40.5};
    grid.dims = {80, 80, 80};
    const double s2 = std::sqrt(2.0), s6 = std::sqrt(6.0);
    auto tilted = [&](const Vec& p) {
        const Vec u{1 / s2, -1 / s2, 0}, v{1 / s6, 1 / s6, -2 / s6};
        Vec q;
        for (int k = 0; k < 3; ++k) q[k] = p[0] * u[k] + p[1] * v[k] + 0.137 * (k + 1);
        return q;
    };
    expectTiledEqualsUntiled(sheetWithHole(25, 5.5, [](const Vec& p) { return p; }), grid, 6, 6);
    expectTiledEqualsUntiled(sheetWithHole(25, 5.5, tilted), grid, 6, 10);
    expectTiledEqualsUntiled(sheetWithHole(25, 30, tilted), grid, 6, 16); // stays open
}

TEST(Tiling, SameResultForOneAndTwoThreads)
{
    GridSpec grid;
    grid.dims = {48, 48, 48};
    const io::RawGeometry g = randomSoup(200, 6, 42, 4, 7);
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        Crust c = Crust::rasterize(g, grid, {});
        CloseGapsOptions opts;
        opts.width = 3;
        opts.tileSize = 11;
        closeGaps(c, opts);
        return c.cells();
    };
    EXPECT_EQ(run(1), run(2));
}

TEST(Tiling, SharedScansAndSoupsTiledEqualsUntiled)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const char* models[] = {"scans/stanford-bunny_zipper.obj", "soups/abc_00000002_trimesh_001.stl",
                            "soups/truck_shrec.obj", "defects/many_small_holes.ply"};
    for (const char* m : models) {
        SCOPED_TRACE(m);
        const io::RawGeometry g = io::read(dir + "/" + m);
        const BoundingBox box = boundingBox(g);
        const GridSpec grid = gridForResolution(box.lo, box.hi, 96);
        const double width = 0.02 * box.diagonal();
        const Compared c = expectTiledEqualsUntiled(g, grid, width, 32);
        EXPECT_GT(c.untiled.bridgeCells, 0u);
        if (HasFailure()) return;
    }
}
