// SPDX-License-Identifier: MPL-2.0
/// @file point_domain_test.cpp
/// @brief PointDomain on analytic samplings: topology of the consistent complex (sphere χ = 2,
/// torus χ = 0, open cylinder with two boundary loops), Gauss–Bonnet and Poincaré–Hopf through
/// the unchanged stage 1, outward PCA normals (also under noise), given normals kept, welding
/// of soup vertices, crust-restricted neighbourhoods, thread-count independence, bad input.
#include "layout/point_domain.h"

#include "io/errors.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "layout/cross_field.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "voxel/crust.h"
#include "voxel/grid_spec.h"
#include "tests/layout/shapes.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <set>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

constexpr double kGolden = 2.399963229728653; // π (3 − √5)

/// Uniform double in [0, 1) from a fixed-seed engine (the same on every platform, unlike
/// std::uniform_real_distribution).
double uniform01(std::mt19937& g) { return (double(g()) + 0.5) / 4294967296.0; }

/// @p n Fibonacci-spiral points on the sphere of radius @p radius, each moved radially by a
/// uniform amount in ±noise·radius. No faces, no normals.
io::RawGeometry fibonacciSphere(std::uint32_t n, double radius, double noise = 0, std::uint32_t seed = 7)
{
    io::RawGeometry g;
    std::mt19937 rng(seed);
    for (std::uint32_t i = 0; i < n; ++i) {
        const double z = 1 - (2.0 * i + 1) / n, r = std::sqrt(1 - z * z), phi = kGolden * i;
        const double s = radius * (1 + noise * (2 * uniform01(rng) - 1));
        g.positions.push_back({s * r * std::cos(phi), s * r * std::sin(phi), s * z});
    }
    return g;
}

/// Open cylinder of radius 1 around z, z ∈ [0, H]: a spiral of @p n points, no caps.
io::RawGeometry spiralCylinder(std::uint32_t n, double H)
{
    io::RawGeometry g;
    for (std::uint32_t i = 0; i < n; ++i) {
        const double z = H * (i + 0.5) / n, phi = kGolden * i;
        g.positions.push_back({std::cos(phi), std::sin(phi), z});
    }
    return g;
}

/// Only the vertices of a mesh (a point set).
io::RawGeometry pointsOf(const io::RawGeometry& mesh)
{
    io::RawGeometry g;
    g.positions = mesh.positions;
    return g;
}

double defectSum(const SurfaceDomain& d)
{
    double s = 0;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) s += d.cell(c).angleDefect;
    return s;
}

std::size_t boundaryCells(const SurfaceDomain& d)
{
    std::size_t k = 0;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) k += d.cell(c).boundary;
    return k;
}

void printStats(const char* what, const PointDomain& d)
{
    const PointDomainStats& s = d.stats();
    std::printf("[%s] points %zu welded %zu openRings %zu ringTris %zu consistent %zu twoVotes %zu "
                "filled %zu (%zu holes) droppedFans %zu triangles %zu unused %zu flipped %zu crustRejected %zu "
                "chi %ld\n",
                what, s.points, s.welded, s.openRings, s.ringTriangles, s.consistent, s.twoVotes, s.filled,
                s.filledHoles, s.droppedFans, s.triangles, s.unusedPoints, s.flippedNormals, s.crustRejected,
                d.eulerCharacteristic());
}

} // namespace

TEST(PointDomain, FibonacciSphereIsAClosedGenus0Complex)
{
    const io::RawGeometry g = fibonacciSphere(2000, 1.0);
    const PointDomain d(g);
    printStats("sphere 2000", d);
    EXPECT_EQ(d.eulerCharacteristic(), 2);
    EXPECT_EQ(boundaryCells(d), 0u);
    EXPECT_EQ(d.boundaryLoops(), 0u);
    EXPECT_EQ(d.cellCount(), 2000u); // every point is a cell
    EXPECT_EQ(d.stats().unusedPoints, 0u);
    EXPECT_EQ(d.stats().droppedFans, 0u);
    EXPECT_NEAR(defectSum(d), 4 * M_PI, 1e-9);
    // Closed triangle complex: 3F = 2E, and every link has a cell on both sides.
    EXPECT_EQ(2 * d.linkCount(), 3 * d.sampleCount());
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        EXPECT_NE(d.link(l).cells[0], kNoIndex);
        EXPECT_NE(d.link(l).cells[1], kNoIndex);
    }
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) ASSERT_EQ(d.cellPoint(c), c);
}

TEST(PointDomain, PcaNormalsAndTrianglesPointOutwardOnTheSphere)
{
    const io::RawGeometry g = fibonacciSphere(2000, 1.0);
    const PointDomain d(g);
    EXPECT_FALSE(d.stats().givenNormals);
    const auto& n = d.pointNormals();
    ASSERT_EQ(n.size(), g.positions.size());
    double worst = 1;
    for (std::size_t i = 0; i < n.size(); ++i) {
        const auto& p = g.positions[i];
        ASSERT_GT(p[0] * n[i][0] + p[1] * n[i][1] + p[2] * n[i][2], 0) << "point " << i;
        worst = std::min(worst, p[0] * n[i][0] + p[1] * n[i][1] + p[2] * n[i][2]);
    }
    EXPECT_GT(worst, 0.99); // PCA on a sphere of radius 1 at this density: within ~8°
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const TangentFrame& f = d.frame(s);
        ASSERT_GT(f.normal[0] * f.origin[0] + f.normal[1] * f.origin[1] + f.normal[2] * f.origin[2], 0)
            << "sample " << s;
    }
    // The orientation really was propagated: half the raw PCA directions point inward.
    EXPECT_GT(d.stats().flippedNormals, 100u);
}

TEST(PointDomain, StageOneRunsUnchangedOnTheSphere)
{
    const PointDomain d(fibonacciSphere(2000, 1.0));
    CrossField f = computeCrossField(d);
    const SingularityReport r = findSingularities(d, f);
    EXPECT_TRUE(r.closed);
    EXPECT_EQ(r.eulerCharacteristic, 2);
    EXPECT_EQ(r.indexSumQuarters, 4 * 2); // Poincaré–Hopf
    EXPECT_LT(r.connectionError, 1e-9);
    int sum = 0;
    for (const Singularity& s : r.nodes) sum += s.indexQuarters;
    EXPECT_EQ(sum, 8);
    EXPECT_FALSE(r.nodes.empty());
    std::printf("[sphere 2000] %zu nodes, smoothness %.4g\n", r.nodes.size(), f.smoothnessEnergy);
}

TEST(PointDomain, UniformRandomSphereIsClosed)
{
    // Independent uniform points: clumps and voids, unlike the Fibonacci spiral.
    for (std::uint32_t seed : {1u, 2u, 3u}) {
        std::mt19937 rng(seed);
        io::RawGeometry g;
        for (int i = 0; i < 3000; ++i) {
            const double z = 2 * uniform01(rng) - 1, phi = 2 * M_PI * uniform01(rng), r = std::sqrt(1 - z * z);
            g.positions.push_back({r * std::cos(phi), r * std::sin(phi), z});
        }
        const PointDomain d(g);
        printStats("uniform random sphere 3000", d);
        EXPECT_EQ(d.eulerCharacteristic(), 2) << "seed " << seed;
        EXPECT_EQ(boundaryCells(d), 0u) << "seed " << seed;
        EXPECT_EQ(d.cellCount(), g.vertexCount()) << "seed " << seed;
    }
}

TEST(PointDomain, NoisySphereStaysClosedWithOutwardNormals)
{
    // Radial noise of ±1%, ±3% and ±5% of the radius; the spacing is 0.079, so ±5% is more
    // than half the spacing (measured before PointDomainOptions::projectToPlanes and unfold
    // existed: χ between −11 and −4 at ±5%).
    for (auto [noise, seed] : {std::pair<double, std::uint32_t>{0.01, 1u}, {0.01, 2u}, {0.01, 3u}, {0.03, 1u}, {0.05, 1u}}) {
        const io::RawGeometry g = fibonacciSphere(2000, 1.0, noise, seed);
        const PointDomain d(g);
        char label[64];
        std::snprintf(label, sizeof label, "sphere 2000, noise %.0f%%, seed %u", 100 * noise, seed);
        printStats(label, d);
        EXPECT_EQ(d.eulerCharacteristic(), 2) << "noise " << noise << " seed " << seed;
        EXPECT_EQ(boundaryCells(d), 0u) << "noise " << noise << " seed " << seed;
        EXPECT_NEAR(defectSum(d), 4 * M_PI, 1e-9);
        const auto& n = d.pointNormals();
        for (std::size_t i = 0; i < n.size(); ++i) {
            const auto& p = g.positions[i];
            ASSERT_GT(p[0] * n[i][0] + p[1] * n[i][1] + p[2] * n[i][2], 0) << "noise " << noise << " point " << i;
        }
        CrossField f = computeCrossField(d);
        EXPECT_EQ(findSingularities(d, f).indexSumQuarters, 8) << "noise " << noise << " seed " << seed;
    }
}

TEST(PointDomain, TorusGridSamplesGiveChiZero)
{
    // A (u, v) grid: every quad of neighbours is (nearly) cocircular, so neighbouring rings
    // disagree on diagonals; the two-vote pass and hole filling must close the complex.
    for (auto [nu, nv] : {std::pair<std::uint32_t, std::uint32_t>{64, 24}, {48, 20}}) {
        const PointDomain d(pointsOf(io::makeTorus(1.0, 0.35, nu, nv)));
        printStats("torus grid", d);
        EXPECT_EQ(d.eulerCharacteristic(), 0) << nu << "x" << nv;
        EXPECT_EQ(boundaryCells(d), 0u);
        EXPECT_EQ(d.cellCount(), std::size_t(nu) * nv);
        EXPECT_NEAR(defectSum(d), 0, 1e-9);
        CrossFieldOptions o;
        o.curvature.anisotropyThreshold = 0.1;
        CrossField f = computeCrossField(d, o);
        const SingularityReport r = findSingularities(d, f, o);
        EXPECT_EQ(r.indexSumQuarters, 0);
    }
}

TEST(PointDomain, WithoutTheCocircularToleranceTheGridTorusFallsApart)
{
    // The negative of the test above: each corner of a near-cocircular quad then picks the
    // diagonal not through itself, few triangles get three votes and the complex is riddled
    // with holes (measured χ = 22 instead of 0 before small open flaps were dropped; now the
    // flaps go, a quarter of the points keep no triangle and the rest is open).
    PointDomainOptions o;
    o.cocircularTolerance = 0;
    const PointDomain d(pointsOf(io::makeTorus(1.0, 0.35, 64, 24)), o);
    printStats("torus grid, no cocircular tolerance", d);
    EXPECT_GT(d.boundaryLoops(), 0u);
    EXPECT_GT(boundaryCells(d), 0u);
    EXPECT_GT(d.stats().unusedPoints, 64u * 24u / 10u);
}

TEST(PointDomain, GradientOfALinearFunctionIsItsTangentialPart)
{
    // Cross-check of the operator and of the cell ↔ point numbering: f = x + 2y − z on the
    // cells, P1 gradient = the projection of (1, 2, −1) onto the triangle's plane, exactly.
    const io::RawGeometry g = fibonacciSphere(1000, 1.0, 0.01);
    const PointDomain d(g);
    std::vector<double> f(d.cellCount());
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        const auto& p = g.positions[d.cellPoint(c)];
        f[c] = p[0] + 2 * p[1] - p[2];
    }
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const TangentFrame& fr = d.frame(s);
        const Vec2 gr = d.gradient(s, f);
        EXPECT_NEAR(gr[0], fr.e1[0] + 2 * fr.e1[1] - fr.e1[2], 1e-9);
        EXPECT_NEAR(gr[1], fr.e2[0] + 2 * fr.e2[1] - fr.e2[2], 1e-9);
    }
}

TEST(PointDomain, RandomTorusSamplesGiveChiZero)
{
    // Area-uniform random points, thinned to a minimum distance (dart throwing).
    const double R = 1.0, r = 0.4, dmin = 0.045;
    std::mt19937 rng(11);
    io::RawGeometry g;
    std::vector<std::array<double, 3>> dense;
    while (dense.size() < 40000) {
        const double u = 2 * M_PI * uniform01(rng), v = 2 * M_PI * uniform01(rng);
        if (uniform01(rng) * (R + r) > R + r * std::cos(v)) continue;
        dense.push_back({(R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v)});
    }
    for (const auto& p : dense) {
        bool ok = true;
        for (const auto& q : g.positions) {
            const double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
            if (dx * dx + dy * dy + dz * dz < dmin * dmin) {
                ok = false;
                break;
            }
        }
        if (ok) g.positions.push_back(p);
    }
    const PointDomain d(g);
    printStats("random torus", d);
    EXPECT_EQ(d.eulerCharacteristic(), 0);
    EXPECT_EQ(boundaryCells(d), 0u);
    EXPECT_NEAR(defectSum(d), 0, 1e-9);
    // Outward: the normal points away from the tube's centre line.
    const auto& n = d.pointNormals();
    for (std::size_t i = 0; i < n.size(); ++i) {
        const auto& p = g.positions[i];
        const double rho = std::hypot(p[0], p[1]);
        const std::array<double, 3> c{R * p[0] / rho, R * p[1] / rho, 0};
        ASSERT_GT((p[0] - c[0]) * n[i][0] + (p[1] - c[1]) * n[i][1] + (p[2] - c[2]) * n[i][2], 0) << "point " << i;
    }
}

TEST(PointDomain, OpenCylinderHasTwoBoundaryLoops)
{
    const double H = 2;
    const io::RawGeometry g = spiralCylinder(3000, H);
    const PointDomain d(g);
    printStats("cylinder 3000", d);
    EXPECT_EQ(d.eulerCharacteristic(), 0); // an annulus
    EXPECT_EQ(d.boundaryLoops(), 2u);
    const double spacing = std::sqrt(2 * M_PI * H / 3000);
    std::size_t nb = 0;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        if (!d.cell(c).boundary) continue;
        ++nb;
        const double z = d.cell(c).position[2];
        EXPECT_TRUE(z < 2 * spacing || z > H - 2 * spacing) << "boundary cell at z = " << z;
    }
    EXPECT_GT(nb, 20u);
    // The two boundary loops run along the rims: total length ≈ 2 · 2π.
    const io::RawGeometry& cx = d.complex();
    std::set<std::pair<std::uint32_t, std::uint32_t>> half;
    for (std::size_t f = 0; f < cx.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) half.insert({cx.faceBegin(f)[k], cx.faceBegin(f)[(k + 1) % 3]});
    double rim = 0;
    for (const auto& [a, b] : half)
        if (!half.count({b, a})) rim += std::hypot(g.positions[a][0] - g.positions[b][0], g.positions[a][1] - g.positions[b][1],
                                                   g.positions[a][2] - g.positions[b][2]);
    EXPECT_NEAR(rim, 4 * M_PI, 0.1 * 4 * M_PI);
    std::printf("[cylinder 3000] %zu boundary cells, boundary length %.4f (2 rims: %.4f)\n", nb, rim, 4 * M_PI);
    std::size_t tangents = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        Vec3 t;
        if (!d.boundaryTangent(s, t)) continue;
        ++tangents;
        EXPECT_LT(std::abs(t[2]), 0.5); // along the rim, not up the side
    }
    EXPECT_GT(tangents, 0u);
    // The boundary cells have open cycles; stage 1 still runs.
    CrossField f = computeCrossField(d);
    const SingularityReport r = findSingularities(d, f);
    EXPECT_FALSE(r.closed);
    EXPECT_EQ(r.indexSumQuarters + r.boundaryIndexSumQuarters, 0);
}

TEST(PointDomain, GivenNormalsAreUsedWithTheirOrientation)
{
    io::RawGeometry g = fibonacciSphere(1500, 1.0);
    for (const auto& p : g.positions) g.normals.push_back({float(-p[0]), float(-p[1]), float(-p[2])});
    const PointDomain d(g);
    EXPECT_TRUE(d.stats().givenNormals);
    EXPECT_EQ(d.stats().flippedNormals, 0u);
    EXPECT_EQ(d.eulerCharacteristic(), 2);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const TangentFrame& f = d.frame(s);
        ASSERT_LT(f.normal[0] * f.origin[0] + f.normal[1] * f.origin[1] + f.normal[2] * f.origin[2], 0);
    }
}

/// Given normals orient the plane fits; their direction does not set the tangent planes. On a
/// sphere whose given normals are all tilted 40° (the same way round a fixed axis), inward:
/// the complex is still closed with χ = 2, every triangle faces inward as the normals say.
TEST(PointDomain, TiltedGivenNormalsOrientButDoNotTiltTheRings)
{
    io::RawGeometry g = fibonacciSphere(1500, 1.0);
    const double tilt = 40 * M_PI / 180;
    for (const auto& p : g.positions) {
        // −p turned by `tilt` toward the tangent e_z × p (or e_x × p near the poles).
        Vec3 t = std::abs(p[2]) < 0.9 ? Vec3{-p[1], p[0], 0} : Vec3{0, -p[2], p[1]};
        const double tl = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
        g.normals.push_back({float(-p[0] * std::cos(tilt) + t[0] / tl * std::sin(tilt)),
                             float(-p[1] * std::cos(tilt) + t[1] / tl * std::sin(tilt)),
                             float(-p[2] * std::cos(tilt) + t[2] / tl * std::sin(tilt))});
    }
    const PointDomain d(g);
    EXPECT_TRUE(d.stats().givenNormals);
    EXPECT_EQ(d.boundaryLoops(), 0u);
    EXPECT_EQ(d.eulerCharacteristic(), 2);
    for (std::uint32_t i = 0; i < d.cellCount(); ++i) {
        const Vec3& n = d.pointNormals()[i];
        const auto& p = g.positions[i];
        ASSERT_LT(n[0] * p[0] + n[1] * p[1] + n[2] * p[2], -0.99) << "point " << i; // the fit, inward
    }
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const TangentFrame& f = d.frame(s);
        ASSERT_LT(f.normal[0] * f.origin[0] + f.normal[1] * f.origin[1] + f.normal[2] * f.origin[2], 0);
    }
}

/// block.off's vertices with the mesh's area-weighted vertex normals, which turn by up to 90°
/// across its creases: closed with the mesh's χ, as without normals. Rings built in the
/// planes of those normals left 13 boundary loops.
TEST(PointDomain, MeshVertexNormalsAtCreasesKeepBlockClosed)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const io::RawGeometry mesh = io::read(dir + "/clean/block.off");
    const io::RawGeometry g = test::vertexPoints(mesh, true);
    const PointDomain d(g);
    printStats("block, vertex normals", d);
    EXPECT_TRUE(d.stats().givenNormals);
    EXPECT_EQ(d.boundaryLoops(), 0u);
    EXPECT_EQ(d.eulerCharacteristic(), test::statsFor("clean/block.off")["euler"].get<long>());
}

/// fertility.off's vertices with the mesh's vertex normals leave one 13-edge hole whose loop is
/// far from planar: ear clipping in the loop's mean plane ends with a last triangle facing
/// away. The minimum-area triangulation closes it, with fertility's χ = −6 (genus 4).
TEST(PointDomain, HoleEarClippingCannotCloseIsTriangulatedByMinimumArea)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const io::RawGeometry mesh = io::read(dir + "/clean/fertility.off");
    const PointDomain d(test::vertexPoints(mesh, true));
    printStats("fertility, vertex normals", d);
    EXPECT_EQ(d.boundaryLoops(), 0u);
    EXPECT_EQ(d.eulerCharacteristic(), test::statsFor("clean/fertility.off")["euler"].get<long>());
    EXPECT_NEAR(defectSum(d), 2 * M_PI * double(d.eulerCharacteristic()), 1e-6);
}

TEST(PointDomain, SoupVerticesAreWelded)
{
    // Every triangle of a sphere with its own three corners: 3F positions, V distinct.
    const io::RawGeometry mesh = io::makeSphere(1.0, 32, 16);
    io::RawGeometry soup;
    for (std::size_t f = 0; f < mesh.faceCount(); ++f) {
        const std::uint32_t* c = mesh.faceBegin(f);
        const std::uint32_t base = std::uint32_t(soup.positions.size());
        for (int k = 0; k < 3; ++k) soup.positions.push_back(mesh.positions[c[k]]);
        soup.addTriangle(base, base + 1, base + 2);
    }
    const PointDomain d(soup);
    printStats("sphere soup", d);
    std::size_t distinct = mesh.vertexCount();
    EXPECT_EQ(d.stats().welded, soup.vertexCount() - distinct);
    EXPECT_EQ(d.eulerCharacteristic(), 2);
}

TEST(PointDomain, CrustKeepsParallelSheetsApart)
{
    // Two jittered grids 0.03 apart, normals +z on both (so normals cannot tell them apart):
    // in plain kNN the rings mix the sheets; the crust (voxel 0.005) keeps them apart.
    const double h = 0.05, gap = 0.03;
    std::mt19937 rng(5);
    io::RawGeometry pts, mesh;
    const int n = 21;
    for (int s = 0; s < 2; ++s)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double jx = (i > 0 && i < n - 1) ? 0.2 * h * (uniform01(rng) - 0.5) : 0;
                const double jy = (j > 0 && j < n - 1) ? 0.2 * h * (uniform01(rng) - 0.5) : 0;
                pts.positions.push_back({i * h + jx, j * h + jy, s * gap});
                pts.normals.push_back({0, 0, 1});
            }
    mesh.positions = pts.positions;
    for (int s = 0; s < 2; ++s)
        for (int j = 0; j + 1 < n; ++j)
            for (int i = 0; i + 1 < n; ++i) {
                const std::uint32_t a = std::uint32_t(s * n * n + j * n + i);
                mesh.addTriangle(a, a + 1, a + std::uint32_t(n) + 1);
                mesh.addTriangle(a, a + std::uint32_t(n) + 1, a + std::uint32_t(n));
            }
    const voxel::BoundingBox box = voxel::boundingBox(mesh);
    const voxel::Crust crust = voxel::Crust::rasterize(mesh, voxel::gridForVoxelSize(box.lo, box.hi, 0.005));

    auto mixed = [&](const PointDomain& d) {
        std::size_t k = 0;
        for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
            const auto c = d.sampleCells(s);
            const double z0 = d.cell(c[0]).position[2];
            k += d.cell(c[1]).position[2] != z0 || d.cell(c[2]).position[2] != z0;
        }
        return k;
    };
    const PointDomain apart(pts, {}, &crust);
    printStats("sheets, crust", apart);
    EXPECT_GT(apart.stats().crustRejected, 0u);
    EXPECT_EQ(mixed(apart), 0u);
    EXPECT_EQ(apart.eulerCharacteristic(), 2); // two disks
    EXPECT_EQ(apart.boundaryLoops(), 2u);
    EXPECT_EQ(apart.cellCount(), pts.vertexCount());

    const PointDomain plain(pts);
    printStats("sheets, plain kNN", plain);
    EXPECT_GT(mixed(plain), 0u); // the negative: without the crust the sheets are stitched
}

TEST(PointDomain, SameComplexForAnyThreadCount)
{
    const io::RawGeometry g = fibonacciSphere(3000, 1.0, 0.01);
    io::RawGeometry one, two;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        one = PointDomain(g).complex();
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        two = PointDomain(g).complex();
    }
    EXPECT_EQ(one.faceIndices, two.faceIndices);
    EXPECT_GT(one.faceCount(), 0u);
}

TEST(PointDomain, TimingTenThousandPoints)
{
    // Reported, not asserted (speed belongs to benchmarks); the topology is asserted.
    const io::RawGeometry g = fibonacciSphere(10000, 1.0, 0.005);
    const auto t0 = std::chrono::steady_clock::now();
    const PointDomain d(g);
    const auto t1 = std::chrono::steady_clock::now();
    CrossField f = computeCrossField(d);
    const SingularityReport r = findSingularities(d, f);
    const auto t2 = std::chrono::steady_clock::now();
    printStats("sphere 10000", d);
    std::printf("[sphere 10000] domain %.3f s, cross field + singularities %.3f s, %zu nodes\n",
                std::chrono::duration<double>(t1 - t0).count(), std::chrono::duration<double>(t2 - t1).count(),
                r.nodes.size());
    EXPECT_EQ(d.eulerCharacteristic(), 2);
    EXPECT_EQ(r.indexSumQuarters, 8);
}

TEST(PointDomain, RejectsBadInput)
{
    io::RawGeometry few;
    few.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    EXPECT_THROW(PointDomain{few}, InputError);
    io::RawGeometry nan = fibonacciSphere(100, 1.0);
    nan.positions[42][1] = std::nan("");
    try {
        PointDomain d(nan);
        FAIL() << "NaN accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("point 42"), std::string::npos) << e.what();
    }
    PointDomainOptions bad;
    bad.ringNeighbours = 2;
    EXPECT_THROW(PointDomain(fibonacciSphere(100, 1.0), bad), InputError);
    // Collinear points span no surface.
    io::RawGeometry line;
    for (int i = 0; i < 50; ++i) line.positions.push_back({double(i), 0, 0});
    EXPECT_THROW(PointDomain{line}, InputError);
    // Outside the range of model units the triangle operators take: an input error, not a
    // refusal of the complex (a RuntimeError).
    for (double scale : {1e40, 1e-40}) {
        io::RawGeometry far = fibonacciSphere(100, scale);
        EXPECT_THROW(PointDomain{far}, InputError) << scale;
    }
}

/// The vertices of every clean shared model as a point cloud without normals or faces. Mesh
/// vertex sets are harder than the samplings above (adaptive, anisotropic spacing, sharp
/// creases), and some models come out with a few holes, so this asserts what holds for all
/// (a manifold complex over nearly all points, Gauss–Bonnet), the exact topology and
/// Poincaré–Hopf on those that come out closed, and prints χ next to the mesh's.
TEST(PointDomain, VerticesOfSharedCleanModels)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    int models = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir + "/clean")) {
        const std::string name = "clean/" + entry.path().filename().string();
        SCOPED_TRACE(name);
        const io::RawGeometry mesh = io::read(entry.path().string());
        const auto t0 = std::chrono::steady_clock::now();
        const PointDomain d(pointsOf(mesh));
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const nlohmann::json st = test::statsFor(name);
        ASSERT_TRUE(st.contains("euler"));
        const long chi = st["euler"].get<long>();
        std::printf("%-24s V %6zu chi %4ld (mesh %4ld) boundary loops %3zu boundary cells %5zu unused %4zu %.2f s\n",
                    name.c_str(), mesh.vertexCount(), d.eulerCharacteristic(), chi, d.boundaryLoops(),
                    boundaryCells(d), d.stats().unusedPoints, sec);
        EXPECT_NEAR(defectSum(d), 2 * M_PI * double(d.eulerCharacteristic()), 1e-6);
        EXPECT_GE(double(d.cellCount()), 0.95 * double(mesh.vertexCount()));
        // The models whose vertex sets come out closed with the mesh's topology (measured; the
        // others keep 1–5 holes, casting and fandisk many along their sharp creases). Block and
        // eight need the folded ears of the hole filling (a sliver hole of three edges on block,
        // two four-edge holes on eight whose convex ear leaves a folded last triangle).
        for (const char* exact : {"clean/3holes.off", "clean/spot.obj", "clean/bob_small.ply", "clean/joint_42k.off",
                                  "clean/fertility.off", "clean/block.off", "clean/eight.off"})
            if (name == exact) {
                EXPECT_EQ(d.eulerCharacteristic(), chi);
                EXPECT_EQ(d.boundaryLoops(), 0u);
                CrossField f = computeCrossField(d);
                EXPECT_EQ(findSingularities(d, f).indexSumQuarters, 4 * chi);
            }
        ++models;
    }
    EXPECT_GE(models, 12);
}

/// A real point cloud with normals (CGAL's kitten, genus 1): closed with χ = 0 from the file's
/// normals and from PCA normals, whose propagated orientation agrees with the file's everywhere.
TEST(PointDomain, KittenPointCloud)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const io::RawGeometry g = io::read(dir + "/points/kitten.xyz");
    ASSERT_TRUE(g.hasNormals());
    const PointDomain given(g);
    printStats("kitten, file normals", given);
    EXPECT_TRUE(given.stats().givenNormals);
    EXPECT_EQ(given.eulerCharacteristic(), 0);
    EXPECT_EQ(given.boundaryLoops(), 0u);

    io::RawGeometry bare = g;
    bare.normals.clear();
    const PointDomain pca(bare);
    printStats("kitten, PCA normals", pca);
    EXPECT_EQ(pca.eulerCharacteristic(), 0);
    EXPECT_EQ(pca.boundaryLoops(), 0u);
    std::size_t agree = 0;
    for (std::size_t i = 0; i < g.vertexCount(); ++i) {
        const auto& n = pca.pointNormals()[i];
        agree += n[0] * g.normals[i][0] + n[1] * g.normals[i][1] + n[2] * g.normals[i][2] > 0;
    }
    EXPECT_EQ(agree, g.vertexCount());
    CrossField f = computeCrossField(pca);
    EXPECT_EQ(findSingularities(pca, f).indexSumQuarters, 0);
}

/// Real scans as point sets: the Stanford bunny zipper vertices (closed but for 5 holes in the
/// base), one raw range image (open sheets) and Laurana (4 holes). Builds, reports, and checks
/// what the data fixes: the range image is open, and nearly every point becomes a cell.
TEST(PointDomain, ScansAsPointSets)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    for (const char* rel : {"scans/stanford-bunny_zipper.obj", "scans/stanford_bun000.ply", "scans/Laurana50k.ply"}) {
        SCOPED_TRACE(rel);
        const io::RawGeometry g = pointsOf(io::read(dir + "/" + rel));
        const auto t0 = std::chrono::steady_clock::now();
        const PointDomain d(g);
        const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        printStats(rel, d);
        std::printf("[%s] %.2f s, boundary loops %zu, boundary cells %zu\n", rel, sec, d.boundaryLoops(), boundaryCells(d));
        EXPECT_GE(double(d.cellCount()), 0.95 * double(g.vertexCount() - d.stats().welded));
        EXPECT_NEAR(defectSum(d), 2 * M_PI * double(d.eulerCharacteristic()), 1e-6);
        if (std::string(rel) == "scans/stanford_bun000.ply") {
            EXPECT_GT(d.boundaryLoops(), 0u);
        }
    }
}
