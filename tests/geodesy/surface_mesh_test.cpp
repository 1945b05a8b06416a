// SPDX-License-Identifier: MPL-2.0
/// @file surface_mesh_test.cpp
/// @brief SurfaceMesh adjacency, polar angles and input validation.
#include "geodesy/surface_mesh.h"
#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace quadcrust::geodesy {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(SurfaceMesh, TorusCountsAndTwins)
{
    const auto g = io::makeTorus(2.0, 0.5, 20, 10);
    SurfaceMesh m(g);
    EXPECT_EQ(m.vertexCount(), 200u);
    EXPECT_EQ(m.faceCount(), 400u);
    EXPECT_EQ(m.edgeCount(), 600u); // χ = V − E + F = 0
    EXPECT_EQ(m.slotCount(), 1200u);
    for (std::uint32_t v = 0; v < m.vertexCount(); ++v) {
        EXPECT_NEAR(m.ringAngle(v), 2 * kPi, 1e-12);
        for (std::uint32_t s = m.slotBegin(v); s < m.slotEnd(v); ++s) {
            EXPECT_EQ(m.slotTarget(m.slotTwin(s)), v);
            EXPECT_EQ(m.slotTwin(m.slotTwin(s)), s);
            EXPECT_EQ(m.slotEdge(s), m.slotEdge(m.slotTwin(s)));
            EXPECT_EQ(m.edgeFaceEnd(m.slotEdge(s)) - m.edgeFaceBegin(m.slotEdge(s)), 2u);
        }
    }
}

TEST(SurfaceMesh, PolarAnglesOnFlatGridAreTheTrueAngles)
{
    const auto g = test::makePlaneGrid(6, 1.0, 0.2);
    SurfaceMesh m(g);
    for (std::uint32_t v = 0; v < m.vertexCount(); ++v) {
        const auto& p = m.position(v);
        const bool bx = p[0] == 0 || p[0] == 1, by = p[1] == 0 || p[1] == 1;
        const double expectRing = bx && by ? kPi / 2 : (bx || by) ? kPi : 2 * kPi;
        EXPECT_NEAR(m.ringAngle(v), expectRing, 1e-12) << v;
        // Differences of polar angles equal the planar angles between the half-edges (ccw).
        const std::uint32_t s0 = m.slotBegin(v);
        const Vec3 d0 = m.position(m.slotTarget(s0)) - p;
        for (std::uint32_t s = s0; s < m.slotEnd(v); ++s) {
            const Vec3 d = m.position(m.slotTarget(s)) - p;
            double planar = std::atan2(d0[0] * d[1] - d0[1] * d[0], dot(d0, d));
            double polar = m.slotAngle(s) - m.slotAngle(s0);
            const double diff = std::remainder(planar - polar, 2 * kPi);
            EXPECT_NEAR(diff, 0.0, 1e-9) << v << " slot " << s;
        }
    }
}

TEST(SurfaceMesh, ConeVertexAnglesAreScaledToFullTurn)
{
    // Apex of a square pyramid: corner angles sum to less than 2π, polar angles are rescaled.
    io::RawGeometry g;
    g.positions = {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
    g.addTriangle(0, 1, 2);
    g.addTriangle(0, 2, 3);
    g.addTriangle(0, 3, 4);
    g.addTriangle(0, 4, 1);
    SurfaceMesh m(g);
    EXPECT_NEAR(m.ringAngle(0), 2 * kPi, 1e-12);
    for (std::uint32_t s = m.slotBegin(0); s < m.slotEnd(0); ++s) {
        const double a = m.slotAngle(s) / (kPi / 2);
        EXPECT_NEAR(a, std::round(a), 1e-9); // four equal sectors of π/2
    }
}

TEST(SurfaceMesh, KeepsNonManifoldAndDegenerateInputWithoutCrashing)
{
    // Three triangles on one edge (non-manifold), a triangle with a repeated index, a quad.
    io::RawGeometry g;
    g.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {2, 0, 0}, {2, 1, 0}};
    g.addTriangle(0, 1, 2);
    g.addTriangle(1, 0, 3);
    g.addTriangle(0, 1, 4);
    g.addTriangle(5, 5, 6);
    const std::uint32_t quad[] = {1, 5, 6, 2};
    g.addFace(quad, quad + 4);
    SurfaceMesh m(g);
    EXPECT_EQ(m.faceCount(), 5u); // 3 triangles + the quad's 2; the degenerate one spans nothing
    const std::uint32_t e01 = m.slotEdge(m.findSlot(0, 1));
    EXPECT_EQ(m.edgeFaceEnd(e01) - m.edgeFaceBegin(e01), 3u);
    for (std::uint32_t s = 0; s < m.slotCount(); ++s) EXPECT_TRUE(std::isfinite(m.slotAngle(s)));
    EXPECT_EQ(m.findSlot(3, 6), kNone);
}

TEST(SurfaceMesh, RejectsBadIndicesAndCoordinates)
{
    io::RawGeometry g;
    g.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    g.addTriangle(0, 1, 3);
    try {
        SurfaceMesh m(g);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.detail()), "face 0: index 3 out of range [0, 3)");
    }
    io::RawGeometry h;
    h.positions = {{0, 0, 0}, {1, std::numeric_limits<double>::quiet_NaN(), 0}, {0, 1, 0}};
    h.addTriangle(0, 1, 2);
    EXPECT_THROW(SurfaceMesh{h}, InputError);
}

} // namespace
} // namespace quadcrust::geodesy
