// SPDX-License-Identifier: MPL-2.0
/// @file triangle_box_test.cpp
/// @brief The exact SAT triangle/cube test and cell enumeration against an independent
/// brute-force test: Sutherland-Hodgman clipping of the triangle against the cube's six
/// half-spaces in double precision, evaluated for a cube shrunk and grown by ε = 1e-7 voxel.
///
/// Tolerance analysis: clipping coordinates below 2^6 voxels in double errs by < 1e-13 voxel,
/// so "shrunk cube meets the triangle" proves intersection, and "grown cube misses it" proves
/// disjointness. Only cells where the two disagree (the triangle passes within 1e-7 voxel of the
/// cube) are undecided by the reference; they are counted and must be rare for random input.
/// Exact touching configurations (vertices and planes on cell faces) are checked against
/// analytic expectations instead.
#include "voxel/triangle_box.h"

#include "voxel_test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <vector>

using namespace quadcrust::voxel;
using quadcrust::voxel::test::clipNonEmpty;

namespace {

using Vec = std::array<double, 3>;


enum class Ref { Yes, No, Unknown };

Ref reference(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c, const CellCoord& cell)
{
    const std::vector<Vec> poly = {fixedToGrid(a), fixedToGrid(b), fixedToGrid(c)};
    constexpr double eps = 1e-7;
    if (clipNonEmpty(poly, cell, -eps)) return Ref::Yes;
    if (!clipNonEmpty(poly, cell, eps)) return Ref::No;
    return Ref::Unknown;
}

FixedPoint fixedOf(const Vec& g)
{
    GridSpec grid; // origin 0, λ = 1: grid coordinates equal model coordinates
    FixedPoint p;
    EXPECT_TRUE(toFixed(grid, g, p));
    return p;
}

struct Stats {
    std::size_t cells = 0, hits = 0, unknown = 0;
};

// Compares enumeration and the single-cell test with the reference on every cell of @p box.
void checkTriangle(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c, const CellBox& box, Stats& st)
{
    std::vector<CellCoord> got;
    appendTriangleCells(a, b, c, box, got);
    std::vector<CellCoord> sorted = got;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_TRUE(std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) << "duplicate cell";
    const std::set<CellCoord> in(got.begin(), got.end());
    for (std::int32_t x = box.lo[0]; x <= box.hi[0]; ++x)
        for (std::int32_t y = box.lo[1]; y <= box.hi[1]; ++y)
            for (std::int32_t z = box.lo[2]; z <= box.hi[2]; ++z) {
                const CellCoord cell{x, y, z};
                const bool enumerated = in.count(cell) > 0;
                const bool single = triangleTouchesCell(a, b, c, cell);
                ASSERT_EQ(enumerated, single) << "enumeration and single test disagree at " << x << "," << y << "," << z;
                const Ref r = reference(a, b, c, cell);
                ++st.cells;
                st.hits += enumerated;
                if (r == Ref::Unknown) {
                    ++st.unknown;
                    continue;
                }
                ASSERT_EQ(enumerated, r == Ref::Yes)
                    << "cell " << x << "," << y << "," << z << " triangle (" << a[0] << "," << a[1] << "," << a[2]
                    << ") (" << b[0] << "," << b[1] << "," << b[2] << ") (" << c[0] << "," << c[1] << "," << c[2] << ")";
            }
}

Vec randomVec(std::mt19937_64& rng, double lo, double hi)
{
    std::uniform_real_distribution<double> u(lo, hi);
    return {u(rng), u(rng), u(rng)};
}

} // namespace

TEST(TriangleBox, FixedPointSnapPutsNearlyIntegerCoordinatesOnCellFaces)
{
    GridSpec grid;
    grid.origin = {-0.1, -0.1, -0.1};
    grid.voxelSize = 0.1;
    FixedPoint p;
    ASSERT_TRUE(toFixed(grid, {0.5, 0.2, 0.3}, p));
    // (0.5 + 0.1) / 0.1 = 6.000000000000001 in double; the snap makes it exactly 6.
    EXPECT_EQ(p[0], 6 * kFixedOne);
    EXPECT_EQ(p[1], 3 * kFixedOne);
    EXPECT_EQ(p[2], 4 * kFixedOne);
    EXPECT_FALSE(toFixed(grid, {std::nan(""), 0, 0}, p));
    EXPECT_FALSE(toFixed(grid, {1e300, 0, 0}, p));
    EXPECT_FALSE(toFixed(grid, {0.1 * (kMaxAbsGridCoordinate + 2), 0, 0}, p));
}

TEST(TriangleBox, PointTouchesEveryCellWhoseClosedCubeContainsIt)
{
    // Interior point: one cell. On a face: 2. On an edge: 4. On a corner: 8.
    const Vec cases[] = {{2.5, 3.5, 4.5}, {2.0, 3.5, 4.5}, {2.0, 3.0, 4.5}, {2.0, 3.0, 4.0}};
    const std::size_t expected[] = {1, 2, 4, 8};
    for (int i = 0; i < 4; ++i) {
        const FixedPoint p = fixedOf(cases[i]);
        std::vector<CellCoord> got;
        appendTriangleCells(p, p, p, {{-5, -5, -5}, {20, 20, 20}}, got);
        EXPECT_EQ(got.size(), expected[i]) << "case " << i;
        for (const auto& c : got)
            for (int a = 0; a < 3; ++a) {
                EXPECT_LE(c[a], cases[i][a]);
                EXPECT_GE(c[a] + 1, cases[i][a]);
            }
        const CellCoord half = cellContaining(p);
        EXPECT_EQ(half, (CellCoord{2, 3, 4})) << "half-open cell of case " << i;
    }
}

TEST(TriangleBox, RandomSmallTrianglesMatchClippingReference)
{
    std::mt19937_64 rng(1);
    Stats st;
    for (int t = 0; t < 3000; ++t) {
        const Vec o = randomVec(rng, 1, 5);
        const double size = t % 3 == 0 ? 0.3 : (t % 3 == 1 ? 1.5 : 3.0);
        const FixedPoint a = fixedOf(o);
        const FixedPoint b = fixedOf({o[0] + size * (rng() % 1000 / 500.0 - 1), o[1] + size * (rng() % 1000 / 500.0 - 1), o[2] + size * (rng() % 1000 / 500.0 - 1)});
        const Vec q = randomVec(rng, -size, size);
        const FixedPoint c = fixedOf({o[0] + q[0], o[1] + q[1], o[2] + q[2]});
        checkTriangle(a, b, c, {{-3, -3, -3}, {9, 9, 9}}, st);
        if (HasFatalFailure()) return;
    }
    EXPECT_GT(st.hits, 10000u);
    EXPECT_LT(st.unknown * 1000, st.cells) << st.unknown << " undecided of " << st.cells;
}

TEST(TriangleBox, RandomLargeTrianglesUseSlabEnumerationAndMatchReference)
{
    std::mt19937_64 rng(2);
    Stats st;
    for (int t = 0; t < 60; ++t) {
        const FixedPoint a = fixedOf(randomVec(rng, 0, 24));
        const FixedPoint b = fixedOf(randomVec(rng, 0, 24));
        const FixedPoint c = fixedOf(randomVec(rng, 0, 24));
        checkTriangle(a, b, c, {{-1, -1, -1}, {25, 25, 25}}, st);
        if (HasFatalFailure()) return;
    }
    EXPECT_GT(st.hits, 5000u);
    EXPECT_LT(st.unknown * 1000, st.cells);
}

TEST(TriangleBox, SliversAndNearlyCollinearTriangles)
{
    std::mt19937_64 rng(3);
    Stats st;
    for (int t = 0; t < 400; ++t) {
        const Vec a = randomVec(rng, 1, 15), b = randomVec(rng, 1, 15);
        const double s = (rng() % 1000) / 1000.0;
        const double h = std::pow(10.0, -double(rng() % 6)); // 1 .. 1e-5 voxel off the line
        const Vec d = randomVec(rng, -1, 1);
        const Vec c = {a[0] + s * (b[0] - a[0]) + h * d[0], a[1] + s * (b[1] - a[1]) + h * d[1],
                       a[2] + s * (b[2] - a[2]) + h * d[2]};
        checkTriangle(fixedOf(a), fixedOf(b), fixedOf(c), {{-1, -1, -1}, {17, 17, 17}}, st);
        if (HasFatalFailure()) return;
    }
    EXPECT_LT(st.unknown * 1000, st.cells);
}

TEST(TriangleBox, DegenerateTrianglesAreSegmentsAndPoints)
{
    std::mt19937_64 rng(4);
    Stats st;
    for (int t = 0; t < 300; ++t) {
        const FixedPoint a = fixedOf(randomVec(rng, 1, 12));
        FixedPoint b = fixedOf(randomVec(rng, 1, 12));
        // Make b - a divisible by 4 so that the midpoint and the 3/4 point are exact lattice points.
        for (int k = 0; k < 3; ++k) b[k] -= (b[k] - a[k]) % 4;
        FixedPoint mid, q3;
        for (int k = 0; k < 3; ++k) {
            mid[k] = a[k] + (b[k] - a[k]) / 2;
            q3[k] = a[k] + 3 * (b[k] - a[k]) / 4;
        }
        const CellBox box{{-1, -1, -1}, {14, 14, 14}};
        // Exactly collinear triangles in every vertex order equal the segment.
        std::vector<CellCoord> seg, tri1, tri2;
        appendTriangleCells(a, b, b, box, seg);
        appendTriangleCells(a, mid, b, box, tri1);
        appendTriangleCells(q3, a, b, box, tri2);
        std::sort(seg.begin(), seg.end());
        std::sort(tri1.begin(), tri1.end());
        std::sort(tri2.begin(), tri2.end());
        EXPECT_EQ(seg, tri1);
        EXPECT_EQ(seg, tri2);
        checkTriangle(a, b, b, box, st);
        checkTriangle(a, a, a, box, st);
        if (HasFatalFailure()) return;
    }
    EXPECT_LT(st.unknown * 1000, st.cells);
}

TEST(TriangleBox, TriangleInAGridPlaneTouchesBothLayers)
{
    // A triangle exactly in the plane z = 3 touches layers z = 2 and z = 3 and nothing else;
    // within the plane it touches exactly the cells of the 2D reference.
    std::mt19937_64 rng(5);
    for (int t = 0; t < 200; ++t) {
        Vec a = randomVec(rng, 1, 9), b = randomVec(rng, 1, 9), c = randomVec(rng, 1, 9);
        a[2] = b[2] = c[2] = 3.0;
        const FixedPoint fa = fixedOf(a), fb = fixedOf(b), fc = fixedOf(c);
        std::vector<CellCoord> got;
        appendTriangleCells(fa, fb, fc, {{-1, -1, -1}, {11, 11, 11}}, got);
        std::set<CellCoord> in(got.begin(), got.end());
        for (int x = -1; x <= 11; ++x)
            for (int y = -1; y <= 11; ++y) {
                // 2D reference on the lifted cell z = 3 with the z-clip removed by growing z
                std::vector<Vec> poly = {a, b, c};
                for (auto& p : poly) p[2] = 3.5;
                const bool sure = clipNonEmpty(poly, {x, y, 3}, -1e-7);
                const bool maybe = clipNonEmpty(poly, {x, y, 3}, 1e-7);
                for (int z = -1; z <= 11; ++z) {
                    const bool has = in.count({x, y, z}) > 0;
                    if (z != 2 && z != 3) {
                        ASSERT_FALSE(has) << x << "," << y << "," << z;
                    } else if (sure) {
                        ASSERT_TRUE(has) << x << "," << y << "," << z;
                    } else if (!maybe) {
                        ASSERT_FALSE(has) << x << "," << y << "," << z;
                    }
                }
            }
    }
}

TEST(TriangleBox, VertexOnACellCornerTouchesAllEightCells)
{
    const FixedPoint a = fixedOf({4, 4, 4});
    const FixedPoint b = fixedOf({4.5, 3.2, 3.7});
    const FixedPoint c = fixedOf({4.9, 3.9, 3.1});
    for (int dx = -1; dx <= 0; ++dx)
        for (int dy = -1; dy <= 0; ++dy)
            for (int dz = -1; dz <= 0; ++dz)
                EXPECT_TRUE(triangleTouchesCell(a, b, c, {4 + dx, 4 + dy, 4 + dz}));
    // The triangle lies in x in [4, 4.9], y in [3.2, 4], z in [3.1, 4] apart from the corner:
    // cells that do not contain the corner and lie beyond those ranges are not touched.
    EXPECT_FALSE(triangleTouchesCell(a, b, c, {5, 3, 3}));
    EXPECT_FALSE(triangleTouchesCell(a, b, c, {4, 2, 3}));
    EXPECT_FALSE(triangleTouchesCell(a, b, c, {3, 3, 2}));
    EXPECT_FALSE(triangleTouchesCell(a, b, c, {2, 3, 3}));
}

TEST(TriangleBox, ClipBoxRestrictsEnumeration)
{
    const FixedPoint a = fixedOf({0.5, 0.5, 0.5}), b = fixedOf({20.5, 0.5, 0.5}), c = fixedOf({0.5, 20.5, 0.5});
    std::vector<CellCoord> all, clipped;
    appendTriangleCells(a, b, c, {{-5, -5, -5}, {30, 30, 30}}, all);
    const CellBox clip{{3, 2, 0}, {8, 9, 0}};
    appendTriangleCells(a, b, c, clip, clipped);
    std::vector<CellCoord> expected;
    for (const auto& cell : all)
        if (clip.contains(cell)) expected.push_back(cell);
    std::sort(expected.begin(), expected.end());
    std::sort(clipped.begin(), clipped.end());
    EXPECT_EQ(clipped, expected);
    EXPECT_EQ(clipped.size(), 6u * 8u);
}
