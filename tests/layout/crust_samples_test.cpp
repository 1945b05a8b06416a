// SPDX-License-Identifier: MPL-2.0
/// @file crust_samples_test.cpp
/// @brief sampleCrust() on spheres with a hole: cell samples lie on the input, bridge samples
/// span the hole (and only the hole), no two samples are closer than the minimum distance, the
/// point domain over them is closed with χ = 2, and without gap closing nothing covers the hole (the
/// hole is covered by bridge samples only). crustHull() gives closed, manifold, outward surfaces
/// on the input: the holed sphere's (its volume), a torus's (χ = 0) and a thin box round a sheet.
#include "layout/crust_samples.h"

#include "io/mesh_stats.h"
#include "tests/layout/shapes.h"
#include "layout/point_domain.h"
#include "voxel/voxelize.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

constexpr double kCapZ = 0.9; // faces above this height are removed (a hole of diameter 0.87)

io::RawGeometry holedSphere()
{
    io::RawGeometry g = test::makeHoledSphere(64, 32, kCapZ);
    g.sourcePath = "holed_sphere";
    return g;
}

voxel::VoxelizeResult crustOf(const io::RawGeometry& g, double voxel, double gaps)
{
    voxel::VoxelizeOptions vo;
    vo.voxelSize = voxel;
    vo.closeGaps = gaps;
    vo.countNodes = false;
    vo.planNodeNormals = false;
    return voxel::voxelize(g, vo);
}

double dist(const std::array<double, 3>& a, const std::array<double, 3>& b)
{
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

double radius(const std::array<double, 3>& p) { return dist(p, {0, 0, 0}); }

} // namespace

TEST(CrustSamples, HoledSphereMeshClosesOverItsBridges)
{
    const io::RawGeometry g = holedSphere();
    const double lambda = 0.08;
    const voxel::VoxelizeResult vr = crustOf(g, lambda, 1.0);
    ASSERT_GT(vr.bridgeCells, 0u);
    const CrustSamples cs = sampleCrust(g, vr.crust);
    const auto& P = cs.points.positions;
    ASSERT_EQ(P.size(), cs.stats.cellSamples + cs.stats.bridgeSamples);
    EXPECT_EQ(cs.stats.inputPoints, 0u);
    EXPECT_GT(cs.stats.bridgeSamples, 5u);
    EXPECT_GT(cs.stats.cellSamples, 1000u);

    // Cell samples lie on the faces: between the polyhedron's inscribed radius and 1, and not
    // on the hole. (The UV sphere's faces are at least cos(π/32)·cos(π/64) from the centre.)
    for (std::size_t i = 0; i < cs.stats.cellSamples; ++i) {
        EXPECT_LE(radius(P[i]), 1 + 1e-9) << i;
        EXPECT_GE(radius(P[i]), std::cos(M_PI / 32) * std::cos(M_PI / 64) - 1e-9) << i;
    }
    // Bridge samples span the hole: above the cut, inside the sphere (a membrane across the cap).
    for (std::size_t i = cs.stats.cellSamples; i < P.size(); ++i) {
        EXPECT_GT(P[i][2], kCapZ - 2 * lambda) << i;
        EXPECT_LT(radius(P[i]), 1 + 0.5 * lambda) << i;
    }
    // The minimum distance: half a voxel.
    double closest = 1e300;
    for (std::size_t i = 0; i < P.size(); ++i)
        for (std::size_t j = i + 1; j < P.size(); ++j) closest = std::min(closest, dist(P[i], P[j]));
    EXPECT_GE(closest, 0.5 * lambda - 1e-12);

    const PointDomain d(cs.points, {}, &vr.crust);
    EXPECT_EQ(d.boundaryLoops(), 0u);
    EXPECT_EQ(d.eulerCharacteristic(), 2);
}

TEST(CrustSamples, WithoutGapClosingNothingCoversTheHole)
{
    // The same input and voxels without gap closing: no bridge, and no sample within 0.2 of the
    // axis over the hole (whose rim is 0.44 from it), where the closed crust puts its membrane.
    const io::RawGeometry g = holedSphere();
    auto overHole = [](const CrustSamples& cs) {
        std::size_t k = 0;
        for (const auto& p : cs.points.positions) k += p[2] > 0 && p[0] * p[0] + p[1] * p[1] < 0.2 * 0.2 ? 1 : 0;
        return k;
    };
    const voxel::VoxelizeResult open = crustOf(g, 0.08, 0);
    EXPECT_EQ(open.bridgeCells, 0u);
    const CrustSamples a = sampleCrust(g, open.crust);
    EXPECT_EQ(a.stats.bridgeSamples, 0u);
    EXPECT_EQ(overHole(a), 0u);
    const voxel::VoxelizeResult closed = crustOf(g, 0.08, 1.0);
    EXPECT_GT(overHole(sampleCrust(g, closed.crust)), 3u);
}

namespace {

/// Signed volume enclosed by a closed triangle mesh (positive when oriented outward).
double volume(const io::RawGeometry& m)
{
    double v = 0;
    for (std::size_t f = 0; f < m.faceCount(); ++f) {
        const std::uint32_t* t = m.faceBegin(f);
        const auto &a = m.positions[t[0]], &b = m.positions[t[1]], &c = m.positions[t[2]];
        v += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
              a[2] * (b[0] * c[1] - b[1] * c[0])) /
             6;
    }
    return v;
}

/// Closed, manifold, consistently oriented, no degenerate face, one component, Euler characteristic @p chi.
void expectClosedSurface(const io::RawGeometry& m, long chi)
{
    const io::MeshStats s = io::computeStats(m);
    EXPECT_EQ(s.boundaryEdges, 0u);
    EXPECT_EQ(s.nonmanifoldEdges, 0u);
    EXPECT_EQ(s.nonmanifoldVertices, 0u);
    EXPECT_EQ(s.inconsistentEdges, 0u);
    EXPECT_EQ(s.degenerateFaces, 0u);
    EXPECT_EQ(s.components, 1u);
    EXPECT_EQ(s.eulerCharacteristic, chi);
}

} // namespace

TEST(CrustHull, HoledSphereGivesItsClosedOuterSurface)
{
    const io::RawGeometry g = holedSphere();
    const double lambda = 0.08;
    const voxel::VoxelizeResult vr = crustOf(g, lambda, 1.0);
    const CrustHull h = crustHull(g, vr.crust);
    expectClosedSurface(h.mesh, 2);
    // On the sphere: every vertex within a cell diagonal, nine in ten on the faces (to the
    // polyhedron's 0.3% sag), and the enclosed volume the ball's, outward.
    std::size_t on = 0, below = 0;
    for (const auto& p : h.mesh.positions) {
        EXPECT_LT(std::abs(radius(p) - 1), std::sqrt(3.0) * lambda);
        if (p[2] < kCapZ - 2 * lambda) {
            ++below;
            on += std::abs(radius(p) - 1) < 0.005 ? 1 : 0;
        }
    }
    EXPECT_GT(double(on), 0.9 * double(below));
    EXPECT_NEAR(volume(h.mesh), 4 * M_PI / 3, 0.08 * 4 * M_PI / 3);
    EXPECT_LT(h.stats.heldBack, h.mesh.vertexCount() / 10);
}

TEST(CrustHull, TorusKeepsItsGenus)
{
    io::RawGeometry g = io::makeTorus(1.0, 0.35, 64, 24);
    g.sourcePath = "torus";
    const voxel::VoxelizeResult vr = crustOf(g, 0.05, 0);
    const CrustHull h = crustHull(g, vr.crust);
    expectClosedSurface(h.mesh, 0);
    EXPECT_GT(h.stats.cavityCells, 0u); // the tube's inside
    // Volume of the solid torus, 2π²Rr².
    EXPECT_NEAR(volume(h.mesh), 2 * M_PI * M_PI * 0.35 * 0.35, 0.08 * 2 * M_PI * M_PI * 0.35 * 0.35);
}

TEST(CrustHull, SheetGivesAClosedThinBox)
{
    // One open square: the hull wraps both sides; vertices that would land on the sheet from
    // both sides are held back, so the box keeps a positive volume and no face folds.
    io::RawGeometry g;
    g.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    g.addTriangle(0, 1, 2);
    g.addTriangle(0, 2, 3);
    g.fileFaces = 2;
    g.sourcePath = "square";
    const voxel::VoxelizeResult vr = crustOf(g, 0.05, 0);
    const CrustHull h = crustHull(g, vr.crust);
    expectClosedSurface(h.mesh, 2);
    EXPECT_GT(h.stats.heldBack, 0u);
    EXPECT_GT(volume(h.mesh), 0);
    for (const auto& p : h.mesh.positions) EXPECT_LT(std::abs(p[2]), 0.1);
}
