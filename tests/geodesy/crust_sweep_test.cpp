// SPDX-License-Identifier: MPL-2.0
/// @file crust_sweep_test.cpp
/// @brief The sweeping crust solver (thesis 10.5.2) against the in-memory one: the same values
/// (relative difference ≤ 1e-5) on a shared clean mesh, its shuffled soup, a version with holes
/// bridged by gap closing and point clouds; a live set far below the crust; unreached parts;
/// thread-count independence; and a negative control showing the comparison would notice a
/// solver that is wrong by a sub-voxel amount.
#include "geodesy/crust_sweep.h"

#include "geodesy/crust_distance.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "tests/geodesy/crust_fixture.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/support/test_data.h"
#include "voxel/node_complex.h"
#include "voxel/voxelize.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>

namespace quadcrust::test {
namespace {

using geodesy::CrustDistanceOptions;
using geodesy::CrustSources;
using geodesy::CrustSweepField;
using geodesy::CrustSweepOptions;
using geodesy::CrustSweepSolver;
using geodesy::CrustUpdate;
using geodesy::NodePlacement;
using geodesy::Vec3;
using geodesy::operator-;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// The in-memory solution and its crust, for comparison.
struct Reference {
    std::vector<double> values;
    geodesy::CrustDistanceField field;
    std::uint64_t cells = 0, bridges = 0, nodes = 0;
    voxel::GridSpec grid;
};

Reference inMemory(const io::RawGeometry& g, int res, double closeGaps, const CrustSources& src,
                   const CrustDistanceOptions& opts = {})
{
    CrustFixture f(g, res, closeGaps, opts);
    Reference r;
    r.field = f.solver->solve(src);
    r.values = f.solver->atVertices(r.field.node);
    r.cells = f.vox.crust.cellCount();
    r.bridges = f.vox.crust.bridgeCount();
    r.nodes = f.nodes->size();
    r.grid = f.vox.crust.grid();
    return r;
}

CrustSweepField sweep(const io::RawGeometry& g, const voxel::GridSpec& grid, double closeGaps,
                      const CrustSources& src, const CrustDistanceOptions& opts = {},
                      std::uint64_t* bridges = nullptr)
{
    CrustSweepOptions so;
    so.distance = opts;
    so.closeGaps = closeGaps;
    const CrustSweepSolver solver(g, grid, so);
    if (bridges) *bridges = solver.bridgeCells();
    return solver.solveAtVertices(src);
}

/// Largest |a − b| / |b| over the entries (both +inf counts as equal; one +inf as infinitely
/// different); entries below @p floor use @p floor as denominator (the source itself is 0).
double maxRelativeDifference(const std::vector<double>& a, const std::vector<double>& b, double floor)
{
    EXPECT_EQ(a.size(), b.size());
    double worst = 0;
    for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
        if (a[i] == kInf && b[i] == kInf) continue;
        if (a[i] == kInf || b[i] == kInf) return kInf;
        worst = std::max(worst, std::fabs(a[i] - b[i]) / std::max(std::fabs(b[i]), floor));
    }
    return worst;
}

io::RawGeometry bunny()
{
    const std::string dir = sharedDataDir();
    if (dir.empty()) return {};
    return io::read(dir + "/clean/bunny_libigl.off");
}

/// Every face as its own three vertices, shuffled, every other one flipped (a soup).
io::RawGeometry soupOf(const io::RawGeometry& g)
{
    std::vector<std::size_t> order(g.faceCount());
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(11);
    std::shuffle(order.begin(), order.end(), rng);
    io::RawGeometry s;
    for (std::size_t f : order) {
        const std::uint32_t* v = g.faceBegin(f);
        const std::uint32_t base = std::uint32_t(s.positions.size());
        for (int k = 0; k < 3; ++k) s.positions.push_back(g.positions[v[k]]);
        if (f % 2) s.addTriangle(base, base + 2, base + 1);
        else s.addTriangle(base, base + 1, base + 2);
    }
    s.fileFaces = s.faceCount();
    return s;
}

/// Compares sweep and in-memory solver on @p g; returns the sweep's field.
CrustSweepField expectSameAsInMemory(const std::string& name, const io::RawGeometry& g, int res, double closeGaps,
                                     const CrustSources& src, const CrustDistanceOptions& opts = {})
{
    const Reference ref = inMemory(g, res, closeGaps, src, opts);
    std::uint64_t bridges = 0;
    const CrustSweepField s = sweep(g, ref.grid, closeGaps, src, opts, &bridges);
    const double diff = maxRelativeDifference(s.values, ref.values, 1e-3 * ref.field.maxDistance);
    std::printf("%s at %d^3: %llu nodes, %llu cells (%llu bridge); sweep peak %llu live cells, %llu live nodes; "
                "max relative difference %.3g\n",
                name.c_str(), res, (unsigned long long)ref.nodes, (unsigned long long)ref.cells,
                (unsigned long long)ref.bridges, (unsigned long long)s.peakLiveCells,
                (unsigned long long)s.peakLiveNodes, diff);
    EXPECT_LE(diff, 1e-5) << name;
    EXPECT_EQ(bridges, ref.bridges) << name;
    EXPECT_EQ(s.reachedNodes, ref.field.reachedNodes) << name;
    EXPECT_EQ(s.sourceNodes, ref.field.sourceNodes) << name;
    EXPECT_NEAR(s.maxDistance, ref.field.maxDistance, 1e-9 * ref.field.maxDistance) << name;
    return s;
}

// === Same values as the in-memory solver

TEST(CrustSweep, CleanMeshEqualsTheInMemorySolverWithAFrontFarSmallerThanTheCrust)
{
    const io::RawGeometry g = bunny();
    if (g.positions.empty()) return;
    CrustSources src;
    src.vertices = {0};
    const Reference ref = inMemory(g, 256, 0, src);
    const CrustSweepField s = expectSameAsInMemory("bunny_libigl", g, 256, 0, src);
    // Memory follows the front: at 256³ on this closed, sphere-like model the live set stays
    // a small fraction of the crust (measured about 0.1 of the cells and 0.02 of the nodes).
    EXPECT_LT(double(s.peakLiveCells), 0.25 * double(ref.cells));
    EXPECT_LT(double(s.peakLiveNodes), 0.1 * double(ref.nodes));
    EXPECT_GT(s.peakLiveNodes, 0u);
}

TEST(CrustSweep, ShuffledSoupEqualsTheInMemorySolver)
{
    const io::RawGeometry g = bunny();
    if (g.positions.empty()) return;
    const io::RawGeometry soup = soupOf(g);
    CrustSources src;
    src.points = {g.positions[0]};
    expectSameAsInMemory("bunny_libigl soup", soup, 256, 0, src);
}

TEST(CrustSweep, HolesBridgedByGapClosingEqualTheInMemorySolver)
{
    const io::RawGeometry g = io::read(sharedDataDir() + "/clean/3holes.off");
    const double diag = voxel::boundingBox(g).diagonal();
    CrustSources src;
    src.vertices = {0};
    // 3holes has three through-holes; 4% bridges the smaller gaps of its crust at 128³, so
    // both solvers must agree on the same bridge cells (counted in expectSameAsInMemory).
    const CrustSweepField s = expectSameAsInMemory("3holes, 4% gaps", g, 128, 0.04 * diag, src);
    EXPECT_GT(s.blockBuilds, 0u);
}

TEST(CrustSweep, PunchedHolesBridgedOnASharedMeshEqualTheInMemorySolver)
{
    const io::RawGeometry g = bunny();
    if (g.positions.empty()) return;
    const double diag = voxel::boundingBox(g).diagonal();
    // Remove the faces near five vertices away from the source: holes of radius 1.5%.
    std::vector<Vec3> centres;
    for (std::uint32_t k = 1; k <= 5; ++k) centres.push_back(g.positions[(k * 701) % g.vertexCount()]);
    io::RawGeometry h;
    h.positions = g.positions;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* t = g.faceBegin(f);
        bool near = false;
        for (int k = 0; k < 3; ++k)
            for (const Vec3& c : centres) near = near || geodesy::norm(g.positions[t[k]] - c) < 0.015 * diag;
        if (!near) h.addTriangle(t[0], t[1], t[2]);
    }
    h.fileFaces = h.faceCount();
    ASSERT_LT(h.faceCount(), g.faceCount());
    CrustSources src;
    src.vertices = {0};
    std::uint64_t bridges = 0;
    expectSameAsInMemory("bunny_libigl with holes, 4% gaps", h, 256, 0.04 * diag, src);
    // Without the bridges the values differ: the comparison sees the gap closing.
    const Reference ref = inMemory(h, 256, 0.04 * diag, src);
    const CrustSweepField open = sweep(h, ref.grid, 0, src, {}, &bridges);
    EXPECT_EQ(bridges, 0u);
    EXPECT_GT(maxRelativeDifference(open.values, ref.values, 1e-3 * ref.field.maxDistance), 1e-3);
}

TEST(CrustSweep, PointCloudsEqualTheInMemorySolver)
{
    const io::RawGeometry g = bunny();
    if (g.positions.empty()) return;
    const double diag = voxel::boundingBox(g).diagonal();
    io::RawGeometry withNormals;
    withNormals.positions = g.positions;
    withNormals.normals.assign(g.vertexCount(), {0, 0, 0});
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* t = g.faceBegin(f);
        const Vec3 n = geodesy::cross(g.positions[t[1]] - g.positions[t[0]], g.positions[t[2]] - g.positions[t[0]]);
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 3; ++c) withNormals.normals[t[k]][c] += float(n[c]);
    }
    io::RawGeometry bare;
    bare.positions = g.positions;
    CrustSources src;
    src.points = {g.positions[0]};
    expectSameAsInMemory("bunny_libigl points with normals", withNormals, 128, 0.05 * diag, src);
    expectSameAsInMemory("bunny_libigl points, PCA normals", bare, 128, 0.05 * diag, src);
}

TEST(CrustSweep, EveryUpdateRuleAndPlacementEqualsTheInMemorySolver)
{
    const io::RawGeometry g = bunny();
    if (g.positions.empty()) return;
    CrustSources src;
    src.vertices = {17};
    for (CrustUpdate u : {CrustUpdate::FirstOrder, CrustUpdate::Dijkstra}) {
        CrustDistanceOptions o;
        o.update = u;
        expectSameAsInMemory(u == CrustUpdate::FirstOrder ? "first-order" : "dijkstra", g, 128, 0, src, o);
    }
    CrustDistanceOptions lattice;
    lattice.placement = NodePlacement::Lattice;
    lattice.tangentPlaneInit = false;
    expectSameAsInMemory("circular on lattice nodes", g, 128, 0, src, lattice);
}

// === Negative control, unreached parts, determinism, errors

TEST(CrustSweep, AComparisonWithAnotherPlacementFailsTheTolerance)
{
    // The 1e-5 tolerance is meaningful: a sweep on lattice nodes (a solver "wrong" by the
    // sub-voxel projection only) is far outside it.
    const io::RawGeometry g = bunny();
    if (g.positions.empty()) return;
    CrustSources src;
    src.vertices = {0};
    const Reference ref = inMemory(g, 128, 0, src);
    CrustDistanceOptions lattice;
    lattice.placement = NodePlacement::Lattice;
    const CrustSweepField s = sweep(g, ref.grid, 0, src, lattice);
    EXPECT_GT(maxRelativeDifference(s.values, ref.values, 1e-3 * ref.field.maxDistance), 1e-3);
}

TEST(CrustSweep, UnreachedComponentsAreInfInBothSolvers)
{
    // Two planes 0.5 apart: separate crusts; the far one is never reached (nor rasterised).
    const io::RawGeometry g = makeTwoParallelPlanes(0.5);
    const std::size_t n = g.vertexCount() / 2;
    CrustSources src;
    src.vertices = {0};
    const Reference ref = inMemory(g, 64, 0, src);
    const CrustSweepField s = sweep(g, ref.grid, 0, src);
    for (std::size_t v = 0; v < n; ++v) EXPECT_LT(s.values[v], 2.0);
    for (std::size_t v = n; v < 2 * n; ++v) {
        EXPECT_EQ(s.values[v], kInf);
        EXPECT_EQ(ref.values[v], kInf);
    }
    EXPECT_LE(maxRelativeDifference(s.values, ref.values, 1e-3), 1e-5);
    EXPECT_EQ(s.reachedNodes, ref.field.reachedNodes);
    EXPECT_LT(s.reachedNodes, ref.nodes);
}

TEST(CrustSweep, SameValuesForAnyThreadCount)
{
    const io::RawGeometry g = bunny();
    if (g.positions.empty()) return;
    const double diag = voxel::boundingBox(g).diagonal();
    const voxel::GridSpec grid = voxel::gridForResolution(voxel::boundingBox(g).lo, voxel::boundingBox(g).hi, 128);
    CrustSources src;
    src.vertices = {0, 1000};
    std::vector<double> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        one = sweep(g, grid, 0.02 * diag, src).values;
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        two = sweep(g, grid, 0.02 * diag, src).values;
    }
    ASSERT_EQ(one.size(), two.size());
    for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << i;
}

TEST(CrustSweep, BadInputsAreInputErrors)
{
    io::RawGeometry g = io::makeSphere(1.0, 16, 8);
    g.sourcePath = "sphere.off";
    const voxel::GridSpec grid = voxel::gridForResolution(voxel::boundingBox(g).lo, voxel::boundingBox(g).hi, 32);
    CrustSweepOptions stvd;
    stvd.distance.update = CrustUpdate::Stvd;
    expectInputError([&] { CrustSweepSolver(g, grid, stvd); }, "sphere.off", {"STVD"});
    const CrustSweepSolver solver(g, grid);
    expectInputError([&] { solver.solveAtVertices({}); }, "sphere.off", {"no distance sources"});
    CrustSources far;
    far.points = {{5.0, 0.0, 0.0}};
    expectInputError([&] { solver.solveAtVertices(far); }, "sphere.off", {"5,0,0"});
    CrustSources bad;
    bad.vertices = {100000};
    expectInputError([&] { solver.solveAtVertices(bad); }, "sphere.off", {"source vertex 100000 out of range"});
}

} // namespace
} // namespace quadcrust::test
