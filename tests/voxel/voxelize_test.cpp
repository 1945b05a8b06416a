// SPDX-License-Identifier: MPL-2.0
/// @file voxelize_test.cpp
/// @brief The one-call pipeline behind `quadcrust voxelize`: its counts agree with the crust,
/// tiled and untiled give the same crust, `auto` gap widths follow the point spacing and
/// connect point clouds, shared soups close their cracks, and bad input throws InputError.
#include "voxel/voxelize.h"

#include "io/errors.h"
#include "io/read.h"
#include "tests/support/test_data.h"
#include "voxel/node_complex.h"
#include "voxel_test_util.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace quadcrust;
using namespace quadcrust::voxel;
using namespace quadcrust::voxel::test;

TEST(Voxelize, CountsAgreeWithTheCrust)
{
    const io::RawGeometry g = sheetWithHole(10, 2, [](const Vec& p) { return Vec{p[0], p[1], 0.3 * p[0] + 0.1}; });
    VoxelizeOptions opts;
    opts.resolution = 64;
    opts.closeGaps = 1.5;
    const VoxelizeResult r = voxelize(g, opts);
    EXPECT_EQ(r.resolution, 64);
    EXPECT_DOUBLE_EQ(r.voxelSize, 20.0 / 64);
    EXPECT_EQ(r.solidCells, r.crust.solidCount());
    EXPECT_EQ(r.bridgeCells, r.crust.bridgeCount());
    EXPECT_GT(r.bridgeCells, 0u);
    EXPECT_EQ(r.nodes, countNodes(r.crust));
    EXPECT_EQ(r.nodes, NodeComplex(r.crust).size());
    EXPECT_EQ(r.gamma, gammaForWidth(1.5, r.voxelSize));
    EXPECT_EQ(r.closeGaps, 1.5);
    EXPECT_EQ(r.tiles, 1);
    EXPECT_GE(r.seconds.rasterise, 0);

    opts.tileSize = 16;
    const VoxelizeResult t = voxelize(g, opts);
    EXPECT_GT(t.tiles, 1);
    EXPECT_EQ(t.crust.cells(), r.crust.cells());

    VoxelizeOptions bySize;
    bySize.voxelSize = 0.5;
    const VoxelizeResult s = voxelize(g, bySize);
    EXPECT_EQ(s.voxelSize, 0.5);
    EXPECT_EQ(s.resolution, 40);
    EXPECT_EQ(s.gamma, 0);
}

TEST(Voxelize, AutoGapWidthFollowsPointSpacingAndConnectsTheCloud)
{
    // Jittered samples of a plane with spacing 0.5.
    io::RawGeometry g;
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> jitter(-0.1, 0.1);
    for (int i = 0; i < 60; ++i)
        for (int j = 0; j < 60; ++j) addVertex(g, {0.5 * i + jitter(rng), 0.5 * j + jitter(rng), 0.2 * i + jitter(rng)});
    const double w = autoGapWidth(g);
    EXPECT_GT(w, 2 * 0.5 * 0.7);
    EXPECT_LT(w, 2 * 0.5 * 1.1);
    VoxelizeOptions opts;
    opts.voxelSize = 0.12; // finer than the spacing: the bare points are many components
    const VoxelizeResult bare = voxelize(g, opts);
    EXPECT_GT(components26(cellSet(bare.crust.cells())), 100);
    opts.closeGaps = w;
    const VoxelizeResult closed = voxelize(g, opts);
    EXPECT_EQ(components26(cellSet(closed.crust.cells())), 1);
    EXPECT_EQ(autoGapWidth(io::RawGeometry{}), 0);
}

TEST(Voxelize, SharedSoupAndPointCloudBecomeConnected)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    {
        const io::RawGeometry soup = io::read(dir + "/soups/truck_shrec.obj");
        VoxelizeOptions opts;
        opts.resolution = 128;
        const VoxelizeResult open = voxelize(soup, opts);
        EXPECT_GT(components26(cellSet(open.crust.cells())), 1) << "the truck's parts do not all touch";
        opts.closeGaps = gapWidthFromPercent(boundingBox(soup), 1.0);
        const VoxelizeResult closed = voxelize(soup, opts);
        EXPECT_EQ(components26(cellSet(closed.crust.cells())), 1);
        EXPECT_GT(closed.bridgeCells, 0u);
    }
    {
        const io::RawGeometry cloud = io::read(dir + "/points/kitten.xyz");
        VoxelizeOptions opts;
        opts.resolution = 128;
        EXPECT_GT(components26(cellSet(voxelize(cloud, opts).crust.cells())), 1000);
        opts.closeGaps = autoGapWidth(cloud);
        EXPECT_EQ(components26(cellSet(voxelize(cloud, opts).crust.cells())), 1);
    }
}

TEST(Voxelize, BadInputThrowsInputError)
{
    io::RawGeometry empty;
    EXPECT_THROW(voxelize(empty), InputError);

    io::RawGeometry point;
    point.sourcePath = "one.xyz";
    addVertex(point, {1, 2, 3});
    try {
        voxelize(point);
        FAIL() << "a single point has no extent for --resolution";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "one.xyz");
    }
    VoxelizeOptions bySize;
    bySize.voxelSize = 0.1;
    EXPECT_EQ(voxelize(point, bySize).solidCells, 1u);

    io::RawGeometry nan = sheetWithHole(5, 1, [](const Vec& p) { return p; });
    nan.sourcePath = "nan.obj";
    nan.positions[4][0] = std::nan("");
    try {
        voxelize(nan);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "nan.obj");
        EXPECT_EQ(e.detail(), "vertex 4 has a non-finite coordinate");
    }

    const io::RawGeometry ok = sheetWithHole(5, 1, [](const Vec& p) { return p; });
    VoxelizeOptions bad;
    bad.resolution = 0;
    EXPECT_THROW(voxelize(ok, bad), InputError);
    bad.resolution = kMaxGridDim;
    EXPECT_THROW(voxelize(ok, bad), InputError);
    bad = {};
    bad.closeGaps = -1;
    EXPECT_THROW(voxelize(ok, bad), InputError);
    bad.closeGaps = 1e9; // γ far beyond the grid
    EXPECT_THROW(voxelize(ok, bad), InputError);
    bad = {};
    bad.voxelSize = -0.5;
    EXPECT_THROW(voxelize(ok, bad), InputError);
    EXPECT_THROW(gapWidthFromPercent(boundingBox(ok), -3), InputError);
}
