// SPDX-License-Identifier: MPL-2.0
/// @file triangle_mesh_domain_test.cpp
/// @brief TriangleMeshDomain: counts, connection (transport angles undo the enclosed
/// curvature), cell/link bookkeeping, gradient operator, geodesic hook, and rejected inputs.
#include "layout/triangle_mesh_domain.h"

#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/layout/shapes.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Largest distance of (angle defect + Σ transport) from a multiple of 2π over interior cells.
double connectionError(const SurfaceDomain& d)
{
    double worst = 0;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        const DomainCell& cell = d.cell(c);
        if (cell.boundary) continue;
        double s = cell.angleDefect;
        for (const CellStep& st : cell.cycle) s += st.forward ? d.link(st.link).transport : -d.link(st.link).transport;
        worst = std::max(worst, std::abs(s - 2 * M_PI * std::round(s / (2 * M_PI))));
    }
    return worst;
}

} // namespace

TEST(TriangleMeshDomain, CountsAndEulerOfTorusAndSphere)
{
    const TriangleMeshDomain torus(io::makeTorus(1.0, 0.4, 24, 12));
    EXPECT_EQ(torus.sampleCount(), 2u * 24 * 12);
    EXPECT_EQ(torus.linkCount(), 3u * 24 * 12); // closed: every edge is interior
    EXPECT_EQ(torus.cellCount(), 24u * 12);
    EXPECT_EQ(torus.eulerCharacteristic(), 0);
    EXPECT_EQ(torus.boundaryLoops(), 0u);

    const io::RawGeometry sg = io::makeSphere(1.0, 16, 8);
    const TriangleMeshDomain sphere(sg);
    EXPECT_EQ(sphere.eulerCharacteristic(), 2);
    EXPECT_EQ(sphere.sampleCount(), sg.faceCount());
}

TEST(TriangleMeshDomain, AngleDefectsSumToTwoPiChi)
{
    for (const auto& g : {io::makeSphere(1.0, 16, 8), io::makeTorus(1.0, 0.4, 24, 12), test::makeCube(3)}) {
        const TriangleMeshDomain d(g);
        double sum = 0;
        for (std::uint32_t c = 0; c < d.cellCount(); ++c) sum += d.cell(c).angleDefect;
        EXPECT_NEAR(sum, 2 * M_PI * double(d.eulerCharacteristic()), 1e-9);
    }
}

TEST(TriangleMeshDomain, TransportAroundEveryCellUndoesItsCurvature)
{
    EXPECT_LT(connectionError(TriangleMeshDomain(io::makeSphere(1.0, 16, 8))), 1e-10);
    EXPECT_LT(connectionError(TriangleMeshDomain(io::makeTorus(1.0, 0.4, 24, 12))), 1e-10);
    const TriangleMeshDomain cube(test::makeCube(2));
    EXPECT_LT(connectionError(cube), 1e-10);
    // A cube corner encloses exactly a quarter turn of curvature.
    int corners = 0;
    for (std::uint32_t c = 0; c < cube.cellCount(); ++c)
        if (std::abs(cube.cell(c).angleDefect - M_PI / 2) < 1e-12) ++corners;
    EXPECT_EQ(corners, 8);
}

TEST(TriangleMeshDomain, TransportKeepsWorldDirectionOnFlatMeshes)
{
    // An open grid in the plane z = 0 (one cube side): parallel transport is the identity of
    // world directions, whatever the frames.
    io::RawGeometry g;
    const int n = 4;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) g.positions.push_back({double(i), double(j) * 0.7, 0.0});
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            g.addTriangle(a, b, c);
            g.addTriangle(a, c, d);
        }
    g.fileFaces = g.faceCount();
    const TriangleMeshDomain dom(g);
    EXPECT_EQ(dom.boundaryLoops(), 1u);
    const Vec3 w{0.6, 0.8, 0.0};
    for (std::uint32_t l = 0; l < dom.linkCount(); ++l) {
        const DomainLink& k = dom.link(l);
        const double ta = angleInFrame(dom.frame(k.a), w);
        const Vec3 v = directionInFrame(dom.frame(k.b), ta + k.transport);
        EXPECT_NEAR(v[0], w[0], 1e-12);
        EXPECT_NEAR(v[1], w[1], 1e-12);
    }
    // Boundary faces know their boundary tangent; interior ones do not.
    int withTangent = 0;
    for (std::uint32_t s = 0; s < dom.sampleCount(); ++s) {
        Vec3 t;
        if (dom.boundaryTangent(s, t)) {
            ++withTangent;
            EXPECT_NEAR(std::abs(t[0]) + std::abs(t[1]), 1.0, 1e-12); // axis-aligned boundary
        }
    }
    // 4n boundary edges; in two corner squares one triangle holds two of them.
    EXPECT_EQ(withTangent, 4 * n - 2);
    // The gradient operator is exact for linear functions.
    std::vector<double> f(dom.cellCount());
    for (std::uint32_t c = 0; c < dom.cellCount(); ++c)
        f[c] = 2 * dom.cell(c).position[0] - 3 * dom.cell(c).position[1];
    for (std::uint32_t s = 0; s < dom.sampleCount(); ++s) {
        const Vec2 gr = dom.gradient(s, f);
        const TangentFrame& fr = dom.frame(s);
        EXPECT_NEAR(gr[0], 2 * fr.e1[0] - 3 * fr.e1[1], 1e-12);
        EXPECT_NEAR(gr[1], 2 * fr.e2[0] - 3 * fr.e2[1], 1e-12);
    }
}

TEST(TriangleMeshDomain, LinkCellsMatchCellCycles)
{
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.4, 12, 8));
    std::vector<int> seenForward(d.linkCount(), 0), seenBackward(d.linkCount(), 0);
    for (std::uint32_t c = 0; c < d.cellCount(); ++c)
        for (const CellStep& st : d.cell(c).cycle) {
            const auto& cells = d.link(st.link).cells;
            EXPECT_EQ(st.forward ? cells[0] : cells[1], c);
            (st.forward ? seenForward : seenBackward)[st.link]++;
        }
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        EXPECT_EQ(seenForward[l], 1);
        EXPECT_EQ(seenBackward[l], 1);
    }
}

TEST(TriangleMeshDomain, GeodesicHookAndCellPath)
{
    const TriangleMeshDomain d(io::makeTorus(1.0, 0.4, 24, 12));
    const auto dist = d.cellDistances({0});
    EXPECT_EQ(dist[0], 0.0);
    for (double x : dist) EXPECT_TRUE(std::isfinite(x));
    // Around the tube, graph distances are no shorter than the Euclidean chord.
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        const Vec3 a = d.cell(0).position, b = d.cell(c).position;
        EXPECT_GE(dist[c] + 1e-12, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                             (a[2] - b[2]) * (a[2] - b[2])));
    }
    const std::uint32_t target = 100;
    const auto path = d.cellPath(0, target);
    ASSERT_FALSE(path.empty());
    std::uint32_t at = 0;
    for (const CellStep& st : path) {
        const auto& cells = d.link(st.link).cells;
        EXPECT_EQ(st.forward ? cells[0] : cells[1], at);
        at = st.forward ? cells[1] : cells[0];
    }
    EXPECT_EQ(at, target);
}

TEST(TriangleMeshDomain, RejectsInputsItCannotRepresent)
{
    io::RawGeometry empty;
    empty.positions.push_back({0, 0, 0});
    EXPECT_THROW(TriangleMeshDomain{empty}, InputError);

    // Three triangles on one edge: non-manifold.
    io::RawGeometry fin;
    fin.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    fin.addTriangle(0, 1, 2);
    fin.addTriangle(1, 0, 3);
    fin.addTriangle(0, 1, 4);
    fin.sourcePath = "fin.obj";
    try {
        TriangleMeshDomain d(fin);
        FAIL() << "non-manifold edge accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), "fin.obj");
        EXPECT_NE(e.detail().find("face 2"), std::string::npos) << e.detail();
    }

    // Two triangles touching only at vertex 0 (a bow tie): non-manifold vertex.
    io::RawGeometry bow;
    bow.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
    bow.addTriangle(0, 1, 2);
    bow.addTriangle(0, 3, 4);
    try {
        TriangleMeshDomain d(bow);
        FAIL() << "bow-tie vertex accepted";
    } catch (const InputError& e) {
        EXPECT_NE(e.detail().find("vertex 0 is non-manifold"), std::string::npos) << e.detail();
    }

    io::RawGeometry rep;
    rep.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    rep.addTriangle(0, 1, 1);
    EXPECT_THROW(TriangleMeshDomain{rep}, InputError);

    io::RawGeometry oob;
    oob.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    oob.addTriangle(0, 1, 7);
    EXPECT_THROW(TriangleMeshDomain{oob}, InputError);

    io::RawGeometry nan;
    nan.positions = {{0, 0, 0}, {1, 0, 0}, {0, std::nan(""), 0}};
    nan.addTriangle(0, 1, 2);
    EXPECT_THROW(TriangleMeshDomain{nan}, InputError);
}

TEST(TriangleMeshDomain, PolygonsAreFanTriangulatedAndMappedBack)
{
    io::RawGeometry g;
    g.positions = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}};
    const std::uint32_t quad[4] = {0, 1, 2, 3};
    g.addFace(quad, quad + 4);
    g.addTriangle(1, 4, 2);
    const TriangleMeshDomain d(g);
    ASSERT_EQ(d.sampleCount(), 3u);
    EXPECT_EQ(d.sampleFace(0), 0u);
    EXPECT_EQ(d.sampleFace(1), 0u);
    EXPECT_EQ(d.sampleFace(2), 1u);
    EXPECT_NEAR(d.sampleArea(0) + d.sampleArea(1), 1.0, 1e-15);
}
