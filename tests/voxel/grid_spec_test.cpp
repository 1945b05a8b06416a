// SPDX-License-Identifier: MPL-2.0
/// @file grid_spec_test.cpp
/// @brief Grid placement: resolution along the longest side, one padding cell per side, exact
/// multiples of λ get no extra cell; invalid boxes, sizes and positions throw InputError.
#include "voxel/grid_spec.h"

#include "io/errors.h"
#include "io/raw_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace quadcrust;
using namespace quadcrust::voxel;

TEST(GridSpec, ResolutionAlongLongestSideWithOneCellPadding)
{
    const GridSpec g = gridForResolution({0, 0, 0}, {2, 1, 0.5}, 256);
    EXPECT_DOUBLE_EQ(g.voxelSize, 2.0 / 256);
    EXPECT_EQ(g.dims[0], 258);
    EXPECT_EQ(g.dims[1], 130);
    EXPECT_EQ(g.dims[2], 66);
    EXPECT_DOUBLE_EQ(g.origin[0], -g.voxelSize);
    // A side that is not a multiple of λ is rounded up.
    const GridSpec h = gridForVoxelSize({0, 0, 0}, {1.05, 1, 1}, 0.1);
    EXPECT_EQ(h.dims[0], 11 + 2);
    EXPECT_EQ(h.dims[1], 10 + 2);
    // The cell box and positions.
    EXPECT_EQ(h.cellBox().hi[0], 12);
    const auto c = h.center({0, 0, 0});
    EXPECT_NEAR(c[0], -0.05, 1e-15);
    const auto k = h.corner({1, 1, 1});
    EXPECT_NEAR(k[1], 0.0, 1e-15);
}

TEST(GridSpec, ResolutionOneAndFlatBoxes)
{
    const GridSpec g = gridForResolution({0, 0, 0}, {3, 0, 0}, 1);
    EXPECT_EQ(g.dims[0], 3);
    EXPECT_EQ(g.dims[1], 2); // zero extent: just the padding
    const GridSpec p = gridForVoxelSize({1, 1, 1}, {1, 1, 1}, 0.5); // a single point
    EXPECT_EQ(p.dims[0], 2);
}

TEST(GridSpec, InvalidInputThrows)
{
    EXPECT_THROW(gridForResolution({0, 0, 0}, {1, 1, 1}, 0), InputError);
    EXPECT_THROW(gridForResolution({0, 0, 0}, {1, 1, 1}, kMaxGridDim), InputError);
    EXPECT_THROW(gridForResolution({0, 0, 0}, {0, 0, 0}, 16), InputError);
    EXPECT_THROW(gridForResolution({0, 0, 0}, {std::nan(""), 1, 1}, 16), InputError);
    EXPECT_THROW(gridForVoxelSize({0, 0, 0}, {1, 1, 1}, 0), InputError);
    EXPECT_THROW(gridForVoxelSize({0, 0, 0}, {1, 1, 1}, -1), InputError);
    EXPECT_THROW(gridForVoxelSize({0, 0, 0}, {1, 1, 1}, 1e-9), InputError) << "too many cells";
    EXPECT_THROW(gridForVoxelSize({0, 0, 0}, {-1, 1, 1}, 0.1), InputError) << "inverted box";
}

TEST(GridSpec, BoundingBoxOfRawGeometry)
{
    io::RawGeometry g;
    g.sourcePath = "pts.xyz";
    EXPECT_THROW(boundingBox(g), InputError);
    g.positions = {{1, 2, 3}, {-1, 5, 0}, {0, 0, 4}};
    const BoundingBox b = boundingBox(g);
    EXPECT_EQ(b.lo, (std::array<double, 3>{-1, 0, 0}));
    EXPECT_EQ(b.hi, (std::array<double, 3>{1, 5, 4}));
    EXPECT_DOUBLE_EQ(b.longestSide(), 5);
    EXPECT_DOUBLE_EQ(b.diagonal(), std::sqrt(4 + 25 + 16.0));
    g.positions[1][2] = INFINITY;
    try {
        boundingBox(g);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "pts.xyz");
        EXPECT_EQ(e.detail(), "vertex 1 has a non-finite coordinate");
    }
}
