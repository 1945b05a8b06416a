// SPDX-License-Identifier: MPL-2.0
/// @file crust_test.cpp
/// @brief Crust rasterisation: the cell set equals a brute-force clipping test over all cells,
/// records list exactly the touching faces and containing vertices, polygons and degenerate
/// faces follow the documented rules, results do not depend on the thread count, and bad input
/// throws InputError.
#include "voxel/crust.h"

#include "io/errors.h"
#include "io/raw_geometry.h"
#include "voxel/grid_spec.h"
#include "voxel/triangle_box.h"
#include "voxel_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

using namespace quadcrust;
using namespace quadcrust::voxel;
using namespace quadcrust::voxel::test;

namespace {

GridSpec unitGrid(std::int64_t n)
{
    GridSpec g;
    g.origin = {0, 0, 0};
    g.voxelSize = 1;
    g.dims = {n, n, n};
    return g;
}


io::RawGeometry randomSoup(int triangles, double extent, double size, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> pos(1, extent - 1 - size), off(0, size);
    io::RawGeometry g;
    for (int t = 0; t < triangles; ++t) {
        const Vec o{pos(rng), pos(rng), pos(rng)};
        addTriangle(g, o, {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)},
                    {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)});
    }
    return g;
}

std::vector<std::vector<std::uint32_t>> faceRecords(const Crust& c)
{
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t i = 0; i < c.solidCount(); ++i) {
        const auto r = c.facesInCell(i);
        out.emplace_back(r.begin(), r.end());
    }
    return out;
}

std::vector<std::vector<std::uint32_t>> vertexRecords(const Crust& c)
{
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t i = 0; i < c.solidCount(); ++i) {
        const auto r = c.verticesInCell(i);
        out.emplace_back(r.begin(), r.end());
    }
    return out;
}

} // namespace

TEST(Crust, RandomSoupEqualsBruteForceClippingOverEveryCell)
{
    const int n = 20;
    const io::RawGeometry g = randomSoup(150, n, 4, 11);
    const Crust crust = Crust::rasterize(g, unitGrid(n));
    const CellSet in = cellSet(crust.solidCells());
    ASSERT_EQ(in.size(), crust.solidCount());
    std::size_t undecided = 0;
    for (int x = 0; x < n; ++x)
        for (int y = 0; y < n; ++y)
            for (int z = 0; z < n; ++z) {
                const CellCoord c{x, y, z};
                bool sure = false, maybe = false;
                std::vector<std::uint32_t> expectedFaces;
                for (std::size_t f = 0; f < g.faceCount(); ++f) {
                    const auto* idx = g.faceBegin(f);
                    // The reference sees the same snapped coordinates as the rasteriser.
                    std::vector<Vec> poly;
                    for (int k = 0; k < 3; ++k) {
                        FixedPoint p;
                        ASSERT_TRUE(toFixed(crust.grid(), g.positions[idx[k]], p));
                        poly.push_back(fixedToGrid(p));
                    }
                    const bool s = clipNonEmpty(poly, c, -1e-7), m = clipNonEmpty(poly, c, 1e-7);
                    sure |= s;
                    maybe |= m;
                    if (s) expectedFaces.push_back(std::uint32_t(f));
                }
                const bool has = in.count(c) > 0;
                EXPECT_EQ(crust.state(c), has ? CellState::Solid : CellState::Empty);
                if (sure) {
                    ASSERT_TRUE(has) << x << "," << y << "," << z;
                }
                if (!maybe) {
                    ASSERT_FALSE(has) << x << "," << y << "," << z;
                }
                if (sure != maybe) ++undecided;
                if (has && sure == maybe) {
                    const auto rec = crust.facesInCell(std::size_t(crust.solidIndex(c)));
                    EXPECT_EQ(std::vector<std::uint32_t>(rec.begin(), rec.end()), expectedFaces);
                }
            }
    EXPECT_GT(crust.solidCount(), 1000u);
    EXPECT_LT(undecided, 10u);
}

TEST(Crust, SolidIndexStateAndVertexRecordsAreConsistent)
{
    const io::RawGeometry g = randomSoup(300, 32, 3, 12);
    const Crust crust = Crust::rasterize(g, unitGrid(32));
    const auto& cells = crust.solidCells();
    for (std::size_t i = 0; i < cells.size(); ++i) {
        ASSERT_EQ(crust.solidIndex(cells[i]), std::int64_t(i));
        ASSERT_EQ(crust.state(cells[i]), CellState::Solid);
    }
    EXPECT_EQ(crust.solidIndex({-5, 3, 3}), -1);
    EXPECT_EQ(crust.bridgeCount(), 0u);
    EXPECT_EQ(crust.cells().size(), cells.size());
    // Every vertex is recorded exactly once, in its half-open cell.
    std::vector<int> seen(g.vertexCount(), 0);
    for (std::size_t i = 0; i < cells.size(); ++i)
        for (std::uint32_t v : crust.verticesInCell(i)) {
            ++seen[v];
            FixedPoint p;
            ASSERT_TRUE(toFixed(crust.grid(), g.positions[v], p));
            EXPECT_EQ(cellContaining(p), cells[i]);
        }
    for (std::size_t v = 0; v < seen.size(); ++v) ASSERT_EQ(seen[v], 1) << "vertex " << v;
    // Face records are the exact per-triangle cell sets.
    std::size_t pairs = 0;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const auto* idx = g.faceBegin(f);
        FixedPoint p[3];
        for (int k = 0; k < 3; ++k) ASSERT_TRUE(toFixed(crust.grid(), g.positions[idx[k]], p[k]));
        std::vector<CellCoord> touched;
        appendTriangleCells(p[0], p[1], p[2], crust.grid().cellBox(), touched);
        pairs += touched.size();
        for (const auto& c : touched) {
            const auto rec = crust.facesInCell(std::size_t(crust.solidIndex(c)));
            ASSERT_TRUE(std::binary_search(rec.begin(), rec.end(), std::uint32_t(f)));
        }
    }
    std::size_t recorded = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) recorded += crust.facesInCell(i).size();
    EXPECT_EQ(recorded, pairs);
}

TEST(Crust, PolygonsAreFanTriangulatedAndDegenerateFacesAreSegmentsAndPoints)
{
    io::RawGeometry g;
    // A non-planar pentagon, a segment (degree 2) and a point (degree 1, on a cell edge).
    const Vec pent[5] = {{1.2, 1.3, 2.1}, {7.7, 1.9, 3.3}, {8.4, 6.1, 5.2}, {4.1, 8.8, 2.2}, {1.5, 6.2, 6.9}};
    std::vector<std::uint32_t> ids;
    for (const auto& p : pent) ids.push_back(addVertex(g, p));
    g.addFace(ids.begin(), ids.end());
    const std::uint32_t s0 = addVertex(g, {2.5, 9.5, 9.5}), s1 = addVertex(g, {9.25, 2.5, 8.75});
    const std::uint32_t seg[2] = {s0, s1};
    g.addFace(seg, seg + 2);
    const std::uint32_t pt = addVertex(g, {5, 5, 8.5});
    g.addFace(&pt, &pt + 1);
    g.fileFaces = 3;

    const GridSpec grid = unitGrid(12);
    const Crust crust = Crust::rasterize(g, grid);
    FixedPoint f[8];
    for (int v = 0; v < 8; ++v) ASSERT_TRUE(toFixed(grid, g.positions[v], f[v]));
    std::set<CellCoord> pentCells, segCells, ptCells;
    for (int i = 1; i + 1 < 5; ++i) {
        std::vector<CellCoord> t;
        appendTriangleCells(f[0], f[i], f[i + 1], grid.cellBox(), t);
        pentCells.insert(t.begin(), t.end());
    }
    std::vector<CellCoord> t;
    appendTriangleCells(f[5], f[6], f[6], grid.cellBox(), t);
    segCells.insert(t.begin(), t.end());
    t.clear();
    appendTriangleCells(f[7], f[7], f[7], grid.cellBox(), t);
    ptCells.insert(t.begin(), t.end());
    EXPECT_EQ(ptCells.size(), 4u) << "a point on a cell edge touches 4 closed cubes";

    std::set<CellCoord> all = pentCells;
    all.insert(segCells.begin(), segCells.end());
    all.insert(ptCells.begin(), ptCells.end());
    const auto& cells = crust.solidCells();
    EXPECT_EQ(std::set<CellCoord>(cells.begin(), cells.end()), all);
    for (std::size_t i = 0; i < cells.size(); ++i) {
        std::vector<std::uint32_t> expected;
        if (pentCells.count(cells[i])) expected.push_back(0);
        if (segCells.count(cells[i])) expected.push_back(1);
        if (ptCells.count(cells[i])) expected.push_back(2);
        const auto rec = crust.facesInCell(i);
        EXPECT_EQ(std::vector<std::uint32_t>(rec.begin(), rec.end()), expected);
    }
}

TEST(Crust, PointSetsMarkTheHalfOpenCellOfEachPoint)
{
    io::RawGeometry g;
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.5, 15.5);
    std::set<CellCoord> expected;
    for (int i = 0; i < 2000; ++i) {
        Vec p{u(rng), u(rng), u(rng)};
        if (i % 10 == 0) p[0] = std::floor(p[0]); // on a cell face: still one cell
        addVertex(g, p);
        expected.insert({std::int32_t(std::floor(p[0])), std::int32_t(std::floor(p[1])), std::int32_t(std::floor(p[2]))});
    }
    const Crust crust = Crust::rasterize(g, unitGrid(16));
    const auto& cells = crust.solidCells();
    EXPECT_EQ(std::set<CellCoord>(cells.begin(), cells.end()), expected);
    std::size_t recorded = 0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        EXPECT_FALSE(crust.verticesInCell(i).empty());
        EXPECT_TRUE(crust.facesInCell(i).empty());
        recorded += crust.verticesInCell(i).size();
    }
    EXPECT_EQ(recorded, g.vertexCount());
}

TEST(Crust, LooseVerticesAreRasterisedOnlyWhenAsked)
{
    io::RawGeometry g;
    addTriangle(g, {1.5, 1.5, 1.5}, {2.5, 1.5, 1.5}, {1.5, 2.5, 1.5});
    addVertex(g, {8.5, 8.5, 8.5});
    CrustOptions opts;
    const Crust with = Crust::rasterize(g, unitGrid(10), opts);
    EXPECT_EQ(with.state({8, 8, 8}), CellState::Solid);
    opts.looseVertices = false;
    const Crust without = Crust::rasterize(g, unitGrid(10), opts);
    EXPECT_EQ(without.state({8, 8, 8}), CellState::Empty);
    EXPECT_EQ(with.solidCount(), without.solidCount() + 1);
    // Not in the crust, so not recorded either.
    std::size_t recorded = 0;
    for (std::size_t i = 0; i < without.solidCount(); ++i) recorded += without.verticesInCell(i).size();
    EXPECT_EQ(recorded, 3u);
}

TEST(Crust, ClipBoxAndOptionalRecords)
{
    const io::RawGeometry g = randomSoup(200, 24, 5, 13);
    const Crust full = Crust::rasterize(g, unitGrid(24));
    CrustOptions opts;
    opts.clip = CellBox{{4, 5, 6}, {15, 14, 13}};
    opts.recordFaces = false;
    opts.recordVertices = false;
    const Crust part = Crust::rasterize(g, unitGrid(24), opts);
    std::vector<CellCoord> expected;
    for (const auto& c : full.solidCells())
        if (opts.clip->contains(c)) expected.push_back(c);
    std::sort(expected.begin(), expected.end());
    auto got = part.solidCells();
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, expected);
    EXPECT_FALSE(part.hasFaceRecords());
    EXPECT_FALSE(part.hasVertexRecords());
    EXPECT_TRUE(part.facesInCell(0).empty());
    EXPECT_TRUE(full.hasFaceRecords());
}

TEST(Crust, SameResultForOneAndTwoThreads)
{
    const io::RawGeometry g = randomSoup(4000, 64, 6, 14);
    GridSpec grid = unitGrid(64);
    auto build = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        return Crust::rasterize(g, grid);
    };
    const Crust one = build(1), two = build(2);
    EXPECT_EQ(one.solidCells(), two.solidCells()) << "same cells in the same dense order";
    EXPECT_EQ(faceRecords(one), faceRecords(two));
    EXPECT_EQ(vertexRecords(one), vertexRecords(two));
    EXPECT_GT(one.solidCount(), 20000u);
}

TEST(Crust, AxisAlignedBoxFacesTouchBothLayersOfCells)
{
    // The unit cube [0,1]³ at resolution 4: faces lie on grid planes (after the padding cell,
    // at grid coordinates 1 and 5) and touch the cells on both sides.
    io::RawGeometry g;
    auto quad = [&](Vec a, Vec b, Vec c, Vec d) {
        const std::uint32_t ids[4] = {addVertex(g, a), addVertex(g, b), addVertex(g, c), addVertex(g, d)};
        g.addFace(ids, ids + 4);
    };
    quad({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});
    quad({0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1});
    const GridSpec grid = gridForResolution({0, 0, 0}, {1, 1, 1}, 4);
    ASSERT_EQ(grid.dims[0], 6);
    const Crust crust = Crust::rasterize(g, grid);
    // Each face covers x, y cells 0..5 (closed: the boundary lines at 1 and 5 touch cells 0 and 5)
    // in two z layers: 6·6·2 per face.
    EXPECT_EQ(crust.solidCount(), 2u * 6 * 6 * 2);
    EXPECT_EQ(crust.state({0, 0, 0}), CellState::Solid);
    EXPECT_EQ(crust.state({3, 3, 1}), CellState::Solid);
    EXPECT_EQ(crust.state({3, 3, 2}), CellState::Empty);
    EXPECT_EQ(crust.state({3, 3, 4}), CellState::Solid);
    EXPECT_EQ(crust.state({3, 3, 5}), CellState::Solid);
}

TEST(Crust, BadInputThrowsInputError)
{
    GridSpec grid = unitGrid(8);
    io::RawGeometry empty;
    empty.sourcePath = "empty.obj";
    EXPECT_THROW(Crust::rasterize(empty, grid), InputError);

    io::RawGeometry nan;
    nan.sourcePath = "nan.ply";
    addTriangle(nan, {1, 1, 1}, {2, 1, 1}, {1, 2, 1});
    nan.positions[2][1] = std::nan("");
    try {
        Crust::rasterize(nan, grid);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "nan.ply");
        EXPECT_EQ(e.detail(), "vertex 2 has a non-finite coordinate");
    }

    io::RawGeometry range;
    addTriangle(range, {1, 1, 1}, {2, 1, 1}, {1, 2, 1});
    range.faceIndices[1] = 7;
    try {
        Crust::rasterize(range, grid);
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.detail(), "face 0: vertex index 7 out of range [0, 3)");
    }

    io::RawGeometry offsets;
    addTriangle(offsets, {1, 1, 1}, {2, 1, 1}, {1, 2, 1});
    offsets.faceOffsets.back() = 5;
    EXPECT_THROW(Crust::rasterize(offsets, grid), InputError);

    io::RawGeometry far;
    addTriangle(far, {1, 1, 1}, {2, 1, 1}, {1, 2, 4e6});
    EXPECT_THROW(Crust::rasterize(far, grid), InputError);

    io::RawGeometry ok;
    addTriangle(ok, {1, 1, 1}, {2, 1, 1}, {1, 2, 1});
    GridSpec bad = grid;
    bad.dims[1] = 0;
    EXPECT_THROW(Crust::rasterize(ok, bad), InputError);
    bad = grid;
    bad.voxelSize = -1;
    EXPECT_THROW(Crust::rasterize(ok, bad), InputError);
}
