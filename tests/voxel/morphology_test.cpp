// SPDX-License-Identifier: MPL-2.0
/// @file morphology_test.cpp
/// @brief Gap closing: the erosion preserves the topology of the dilated set (26-components and
/// Euler characteristic, computed by brute force), leaves only non-simple bridge cells and
/// never touches solid cells; holes narrower than W close with a one-cell-thick bridge, wide
/// holes stay open; parallel sheets farther apart than the dilation reach stay separate;
/// cavities wider than 2γ are not filled; one and two threads give identical results; along the
/// slowest direction (a slot across the space diagonal) closed iff w is below the γ reach.
///
/// Directional bias (see morphology.h): γ = ceil(W / (2λ/√3)) closes every gap up to W, and
/// axis-aligned gaps up to about 2γλ ≈ √3·W. The "open" cases therefore use widths beyond
/// 2γλ + 2λ (the +2λ: the closed cubes of the rim reach up to one cell into the gap on each side).
#include "voxel/morphology.h"

#include "io/errors.h"
#include "voxel/crust.h"
#include "voxel/simple_point.h"
#include "voxel_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <map>
#include <random>

using namespace quadcrust;
using namespace quadcrust::voxel;
using namespace quadcrust::voxel::test;

namespace {

GridSpec grid80()
{
    GridSpec g;
    g.origin = {-40, -40, -40.5}; // the plane z = 0 runs through the middle of cell layer 40
    g.voxelSize = 1;
    g.dims = {80, 80, 80};
    return g;
}

Vec identity(const Vec& p) { return p; }

// Plane with normal (1,1,1)/√3 (the slowest direction of 6-neighbourhood dilation), shifted by
// @p offset along the normal and by a generic vector so that nothing lies on grid planes.
auto tilted(double offset)
{
    return [offset](const Vec& p) {
        const double s2 = std::sqrt(2.0), s3 = std::sqrt(3.0), s6 = std::sqrt(6.0);
        const Vec u{1 / s2, -1 / s2, 0}, v{1 / s6, 1 / s6, -2 / s6}, n{1 / s3, 1 / s3, 1 / s3};
        Vec q;
        for (int k = 0; k < 3; ++k) q[k] = p[0] * u[k] + p[1] * v[k] + offset * n[k] + 0.137 * (k + 1);
        return q;
    };
}

struct Outcome {
    CellSet cells;
    CloseGapsResult result;
    std::uint64_t solid = 0;
};

Outcome close(const io::RawGeometry& g, double width)
{
    Crust c = Crust::rasterize(g, grid80());
    Outcome o;
    o.result = closeGaps(c, {width});
    o.cells = cellSet(c.cells());
    o.solid = c.solidCount();
    EXPECT_EQ(o.result.bridgeCells, c.bridgeCount());
    return o;
}

// Dilates, snapshots, erodes, and checks what the erosion must guarantee.
void checkErosionInvariants(const io::RawGeometry& g, const GridSpec& grid, int gamma)
{
    Crust crust = Crust::rasterize(g, grid);
    const CellSet solid = cellSet(crust.solidCells());
    const std::uint64_t added = dilate(crust, gamma);
    const CellSet dilated = cellSet(crust.cells());
    ASSERT_EQ(dilated.size(), solid.size() + added);
    ASSERT_EQ(crust.bridgeCount(), added);
    const ErodeStats st = erodeBridges(crust);
    const CellSet eroded = cellSet(crust.cells());
    EXPECT_GT(st.removed, 0u);
    EXPECT_EQ(eroded.size(), dilated.size() - st.removed);
    EXPECT_EQ(components26(eroded), components26(dilated));
    EXPECT_EQ(eulerCharacteristic(eroded), eulerCharacteristic(dilated));
    for (const auto& c : solid) ASSERT_EQ(crust.state(c), CellState::Solid);
    std::size_t bridges = 0;
    for (const auto& c : eroded) {
        if (solid.count(c)) continue;
        ++bridges;
        ASSERT_EQ(crust.state(c), CellState::Bridge);
        ASSERT_FALSE(isSimple26_6(neighbourhood(eroded, c))) << "a removable bridge cell was left";
    }
    EXPECT_EQ(bridges, crust.bridgeCount());
}

} // namespace

TEST(Morphology, GammaForWidth)
{
    const double unit = 2 / std::sqrt(3.0); // one step bridges 2λ/√3
    EXPECT_EQ(gammaForWidth(0, 1), 0);
    EXPECT_EQ(gammaForWidth(unit, 1), 1);
    EXPECT_EQ(gammaForWidth(unit * 1.001, 1), 2);
    EXPECT_EQ(gammaForWidth(3 * unit, 1), 3);
    EXPECT_EQ(gammaForWidth(6, 1), 6);       // 6 / 1.1547 = 5.196
    EXPECT_EQ(gammaForWidth(0.6, 0.1), 6);   // scale invariant
    EXPECT_THROW(gammaForWidth(-1, 1), InputError);
    EXPECT_THROW(gammaForWidth(std::nan(""), 1), InputError);
    EXPECT_THROW(gammaForWidth(1e12, 1), InputError);
}

TEST(Morphology, ErosionPreservesTopologyOfRandomPointClusters)
{
    std::mt19937_64 rng(21);
    for (int trial = 0; trial < 4; ++trial) {
        io::RawGeometry g;
        std::normal_distribution<double> spread(0, 2.5);
        std::uniform_real_distribution<double> centre(12, 28);
        for (int cl = 0; cl < 6; ++cl) {
            const Vec c{centre(rng), centre(rng), centre(rng)};
            for (int i = 0; i < 25; ++i) addVertex(g, {c[0] + spread(rng), c[1] + spread(rng), c[2] + spread(rng)});
        }
        GridSpec grid;
        grid.dims = {40, 40, 40};
        checkErosionInvariants(g, grid, 1 + trial);
        if (HasFatalFailure()) return;
    }
}

TEST(Morphology, ErosionPreservesTopologyOfRandomTriangleSoups)
{
    std::mt19937_64 rng(22);
    std::uniform_real_distribution<double> pos(6, 30), off(-3, 3);
    for (int trial = 0; trial < 3; ++trial) {
        io::RawGeometry g;
        for (int t = 0; t < 60; ++t) {
            const Vec o{pos(rng), pos(rng), pos(rng)};
            addTriangle(g, o, {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)}, {o[0] + off(rng), o[1] + off(rng), o[2] + off(rng)});
        }
        GridSpec grid;
        grid.dims = {36, 36, 36};
        checkErosionInvariants(g, grid, 2 + trial);
        if (HasFatalFailure()) return;
    }
}

TEST(Morphology, AxisAlignedHoleNarrowerThanWClosesWithOneCellThickBridge)
{
    const double W = 6;
    ASSERT_EQ(gammaForWidth(W, 1), 6);
    for (double w : {2.0, 4.0, 5.9}) {
        const Outcome o = close(sheetWithHole(25, w, identity), W);
        EXPECT_EQ(eulerCharacteristic(o.cells), 1) << "hole " << w << " must be closed (a disk)";
        EXPECT_EQ(components26(o.cells), 1);
        // A 2λ hole is already covered by the closed cubes of its rim.
        if (w > 2) {
            EXPECT_GT(o.result.bridgeCells, 0u);
        }
        // Every column through the hole holds exactly one crust cell, in the sheet's layer.
        const int lo = int(std::floor(40 - w / 2)) + 1, hi = int(std::ceil(40 + w / 2)) - 2;
        for (int x = lo; x <= hi; ++x)
            for (int y = lo; y <= hi; ++y) {
                int n = 0;
                for (int z = 0; z < 80; ++z) n += int(o.cells.count({x, y, z}));
                EXPECT_EQ(n, 1) << "column " << x << "," << y << " hole " << w;
                EXPECT_TRUE(o.cells.count({x, y, 40}));
            }
    }
}

TEST(Morphology, AxisAlignedHoleBeyondDilationReachStaysOpen)
{
    const double W = 6; // γ = 6: axis-aligned reach 2γλ + 2λ = 14
    for (double w : {16.0, 20.0}) {
        const Outcome o = close(sheetWithHole(25, w, identity), W);
        EXPECT_EQ(eulerCharacteristic(o.cells), 0) << "hole " << w << " must stay open (an annulus)";
        EXPECT_EQ(o.result.bridgeCells, 0u);
        EXPECT_EQ(o.cells.size(), o.solid) << "all dilated cells are removed again";
    }
}

TEST(Morphology, TiltedHoleNarrowerThanWClosesWithOneCellThickBridge)
{
    const double W = 6;
    for (double w : {3.0, 5.0, 5.9}) {
        const Outcome o = close(sheetWithHole(25, w, tilted(0)), W);
        EXPECT_EQ(eulerCharacteristic(o.cells), 1) << "hole " << w;
        EXPECT_GT(o.result.bridgeCells, 0u);
        // The sheet's own crust is up to 3 cells per column; the bridge is 1.
        std::map<std::pair<int, int>, int> perColumn;
        Crust crust = Crust::rasterize(sheetWithHole(25, w, tilted(0)), grid80());
        closeGaps(crust, {W});
        for (const auto& b : crust.bridgeCells()) ++perColumn[{b[0], b[1]}];
        for (const auto& kv : perColumn) EXPECT_EQ(kv.second, 1) << "bridge column " << kv.first.first << "," << kv.first.second;
    }
}

TEST(Morphology, TiltedHoleWellBeyondWStaysOpen)
{
    for (double w : {14.0, 18.0}) {
        const Outcome o = close(sheetWithHole(25, w, tilted(0)), 6);
        EXPECT_EQ(eulerCharacteristic(o.cells), 0) << "hole " << w;
        EXPECT_EQ(o.result.bridgeCells, 0u);
    }
}

// The gamma rule is tight along the space diagonal: a slot-shaped hole whose width runs along
// d = (1,1,1)/√3 (in the plane with normal (1,-1,0)/√2, which contains d) has its centre line at
// L1 distance (w/2)·√3 cells from both long rims, so γ steps reach it only for w ≤ 2γλ/√3
// (= 6.93 for W = 6), plus the rim cells' own reach (a cell touching the rim extends at most
// (1,1,1), 3 cells of L1, beyond it). Hence: closed for every w < W, open for
// w > 2(γ + 3)λ/√3 = 10.4 — the narrowest "iff" margin any direction allows (axis-aligned holes
// need w > 2γλ + 2λ = 14 to stay open). Measured: closed up to w = 9.5, open from w = 10.
TEST(Morphology, DiagonalSlotIsClosedIffNarrowerThanTheGammaReach)
{
    const double W = 6;
    const int gamma = gammaForWidth(W, 1);
    ASSERT_EQ(gamma, 6);
    const double s3 = std::sqrt(3.0), s6 = std::sqrt(6.0);
    const Vec len{-1 / s6, -1 / s6, 2 / s6}, wid{1 / s3, 1 / s3, 1 / s3}; // both ⊥ (1,-1,0)
    auto map = [&](const Vec& p) {
        Vec q;
        for (int k = 0; k < 3; ++k) q[k] = p[0] * len[k] + p[1] * wid[k] + 0.137 * (k + 1);
        return q;
    };
    // Sheet [-24, 24]² around a slot of length 24 (along len) and width w (along wid).
    auto slot = [&](double w) {
        io::RawGeometry g;
        const double h = 24, hl = 12, hw = w / 2;
        addRect(g, -h, -h, h, -hw, map);
        addRect(g, -h, hw, h, h, map);
        addRect(g, -h, -hw, -hl, hw, map);
        addRect(g, hl, -hw, h, hw, map);
        return g;
    };
    const double reach = 2 * (gamma + 3) / s3;
    for (double w : {3.0, 5.0, 5.9}) {
        ASSERT_LT(w, W);
        Crust crust = Crust::rasterize(slot(w), grid80());
        ASSERT_EQ(eulerCharacteristic(cellSet(crust.cells())), 0) << "the slot is a hole before closing, w = " << w;
        const CloseGapsResult r = closeGaps(crust, {W});
        const CellSet cells = cellSet(crust.cells());
        EXPECT_EQ(eulerCharacteristic(cells), 1) << "closed (a disk), w = " << w;
        EXPECT_EQ(components26(cells), 1);
        EXPECT_GT(r.bridgeCells, 0u);
        // One cell thick: every line along x (which crosses the plane once) holds one bridge cell.
        std::map<std::pair<int, int>, int> perLine;
        for (const auto& b : crust.bridgeCells()) ++perLine[{b[1], b[2]}];
        for (const auto& kv : perLine) EXPECT_EQ(kv.second, 1) << "bridge line " << kv.first.first << "," << kv.first.second << " w = " << w;
    }
    for (double w : {11.0, 13.0}) {
        ASSERT_GT(w, reach);
        const Outcome o = close(slot(w), W);
        EXPECT_EQ(eulerCharacteristic(o.cells), 0) << "open (an annulus), w = " << w;
        EXPECT_EQ(o.result.bridgeCells, 0u) << "w = " << w;
    }
}

TEST(Morphology, ParallelSheetsFartherApartThanTheReachStaySeparate)
{
    const double W = 6;
    auto sheets = [](double d, bool tilt) {
        io::RawGeometry g;
        if (tilt) {
            addRect(g, -20, -20, 20, 20, tilted(-d / 2));
            addRect(g, -20, -20, 20, 20, tilted(d / 2));
        } else {
            addRect(g, -20, -20, 20, 20, [d](const Vec& p) { return Vec{p[0], p[1], -d / 2}; });
            addRect(g, -20, -20, 20, 20, [d](const Vec& p) { return Vec{p[0], p[1], d / 2}; });
        }
        return g;
    };
    // Along the diagonal the reach is W plus the crust's own thickness (~3.5λ): 13 > W + 6λ.
    for (double d : {13.0, 16.0}) {
        const Outcome o = close(sheets(d, true), W);
        EXPECT_EQ(components26(o.cells), 2) << "tilted, d = " << d;
        EXPECT_EQ(o.result.bridgeCells, 0u);
    }
    // Along an axis the reach is 2γλ + 2λ = 14.
    for (double d : {16.0, 20.0}) {
        const Outcome o = close(sheets(d, false), W);
        EXPECT_EQ(components26(o.cells), 2) << "axis, d = " << d;
        EXPECT_EQ(o.result.bridgeCells, 0u);
    }
    // Closer than W: bridged, and topology preservation keeps one connection.
    for (bool tilt : {false, true}) {
        const Outcome o = close(sheets(4, tilt), W);
        EXPECT_EQ(components26(o.cells), 1) << "d = 4, tilt " << tilt;
        EXPECT_EQ(eulerCharacteristic(o.cells), 1);
        EXPECT_LT(o.result.bridgeCells, 10u) << "a single thin pillar, not a slab";
    }
}

TEST(Morphology, CavitiesWiderThanTwoGammaAreNotFilled)
{
    // A closed box of side 20 with γ = 6: the dilation leaves the middle empty, so the erosion
    // can reach and remove every added cell.
    io::RawGeometry g;
    const double h = 10;
    for (int a = 0; a < 3; ++a)
        for (double s : {-1.0, 1.0})
            addRect(g, -h, -h, h, h, [a, s, h](const Vec& p) {
                Vec q;
                q[a] = s * h + 0.21;
                q[(a + 1) % 3] = p[0] + 0.33;
                q[(a + 2) % 3] = p[1] + 0.17;
                return q;
            });
    const Outcome o = close(g, 6);
    EXPECT_EQ(o.result.gamma, 6);
    EXPECT_GT(o.result.dilatedCells, 10 * o.solid);
    EXPECT_EQ(o.result.bridgeCells, 0u);
    EXPECT_EQ(eulerCharacteristic(o.cells), 2) << "still a sphere";
    EXPECT_GT(o.result.erosion.rounds, 1);
}

TEST(Morphology, SameResultForOneAndTwoThreads)
{
    const io::RawGeometry g = sheetWithHole(25, 5, tilted(0.4));
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        Crust c = Crust::rasterize(g, grid80());
        const CloseGapsResult r = closeGaps(c, {7});
        return std::make_pair(c.cells(), r);
    };
    const auto one = run(1), two = run(2);
    EXPECT_EQ(one.first, two.first) << "same cells in the same order";
    EXPECT_EQ(one.second.bridgeCells, two.second.bridgeCells);
    EXPECT_EQ(one.second.erosion.removed, two.second.erosion.removed);
    EXPECT_EQ(one.second.erosion.rounds, two.second.erosion.rounds);
    EXPECT_GT(one.second.bridgeCells, 0u);
}

TEST(Morphology, ZeroWidthChangesNothing)
{
    Crust c = Crust::rasterize(sheetWithHole(25, 5, identity), grid80());
    const auto before = c.cells();
    const CloseGapsResult r = closeGaps(c, {0});
    EXPECT_EQ(r.gamma, 0);
    EXPECT_EQ(c.cells(), before);
    EXPECT_EQ(c.bridgeCount(), 0u);
}
