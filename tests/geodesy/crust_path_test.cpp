// SPDX-License-Identifier: MPL-2.0
/// @file crust_path_test.cpp
/// @brief Geodesic paths by gradient descent on the crust field (thesis 10.3.4): planes and
/// spheres with known geodesics, a hole crossed through the bridge sheet, and `quadcrust path`.
#include "geodesy/crust_distance.h"
#include "geodesy/crust_path.h"

#include "geodesy/detail/closest_point.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "io/write.h"
#include "tests/geodesy/crust_fixture.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/support/test_data.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

namespace quadcrust::test {
namespace {

using geodesy::CrustDistanceSolver;
using geodesy::CrustPath;
using geodesy::CrustPathOptions;
using geodesy::PathGradient;
using geodesy::Vec3;
using geodesy::operator+;
using geodesy::operator-;
using geodesy::operator*;

/// The crust fixture with a path query.
struct PathSetup : CrustFixture {
    using CrustFixture::CrustFixture;
    double voxel() const { return vox.voxelSize; }
    CrustPath path(const io::RawGeometry& g, const Vec3& from, const Vec3& to, const CrustPathOptions& o = {}) const
    {
        return geodesy::crustGeodesicPath(*solver, from, to, g, vox.crust, o);
    }
};

double maxDeviation(const CrustPath& p, const Vec3& a, const Vec3& b)
{
    double m = 0;
    for (const Vec3& q : p.points) m = std::max(m, geodesy::norm(q - geodesy::detail::closestOnSegment(q, a, b)));
    return m;
}

/// Total turning angle (radians) of the polyline: a zig-zagging path turns a lot.
double turning(const CrustPath& p)
{
    double t = 0;
    for (std::size_t i = 2; i < p.points.size(); ++i) {
        const Vec3 u = geodesy::normalized(p.points[i - 1] - p.points[i - 2]);
        const Vec3 v = geodesy::normalized(p.points[i] - p.points[i - 1]);
        t += std::acos(std::clamp(geodesy::dot(u, v), -1.0, 1.0));
    }
    return t;
}

TEST(CrustPath, PlaneIsStraightSegment)
{
    const auto plane = makePlaneGrid(64, 1.0, 0.25);
    const PathSetup s(plane, 128);
    const double h = s.voxel();
    for (const auto& [a, b] : std::vector<std::pair<Vec3, Vec3>>{{{0.2, 0.3, 0}, {0.8, 0.7, 0}},
                                                                  {{0.1, 0.9, 0}, {0.85, 0.15, 0}},
                                                                  {{0.5, 0.1, 0}, {0.52, 0.9, 0}}}) {
        const double exact = geodesy::norm(b - a);
        const CrustPath p = s.path(plane, a, b);
        ASSERT_TRUE(p.reached) << p.message;
        EXPECT_FALSE(p.bridged);
        EXPECT_NEAR(p.length, exact, 0.01 * exact);
        EXPECT_LT(maxDeviation(p, a, b), 1.0 * h);
        // Runs from the source to the target, on the input (projected onto z = 0).
        EXPECT_LT(geodesy::norm(p.points.front() - a), 1e-9);
        EXPECT_LT(geodesy::norm(p.points.back() - b), 1e-9);
        for (const Vec3& q : p.points) EXPECT_NEAR(q[2], 0.0, 1e-9);
        EXPECT_GT(p.projectedPoints, 0u);
        // The length agrees with the field's own distance at the target.
        EXPECT_NEAR(p.length, p.targetDistance, 0.02 * exact);
        std::printf("plane %.3f: length %.5f (exact %.5f, rel %+.4f), max dev %.3f voxels, %zu points, "
                    "%llu steps, %llu fallback, turning %.3f rad\n",
                    exact, p.length, exact, p.length / exact - 1, maxDeviation(p, a, b) / h, p.points.size(),
                    (unsigned long long)p.steps, (unsigned long long)p.fallbackSteps, turning(p));
    }
}

TEST(CrustPath, LeastSquaresGradientZigZagsLessThanTrilinear)
{
    // The measurement behind the default: the trilinear gradient is discontinuous across cell
    // faces, so its path turns back and forth; the least-squares fit gives a smooth descent.
    const auto plane = makePlaneGrid(64, 1.0, 0.25);
    const PathSetup s(plane, 128);
    const Vec3 a{0.15, 0.2, 0}, b{0.85, 0.65, 0};
    CrustPathOptions raw;
    raw.simplifyVoxels = 0; // measure the descent itself
    raw.relaxIterations = 0;
    CrustPathOptions tri = raw;
    tri.gradient = PathGradient::Trilinear;
    const CrustPath pl = s.path(plane, a, b, raw), pt = s.path(plane, a, b, tri);
    ASSERT_TRUE(pl.reached) << pl.message;
    ASSERT_TRUE(pt.reached) << pt.message;
    const double exact = geodesy::norm(b - a), h = s.voxel();
    std::printf("least squares: rel %+.4f dev %.3f vox turning %.3f | trilinear: rel %+.4f dev %.3f vox "
                "turning %.3f\n",
                pl.length / exact - 1, maxDeviation(pl, a, b) / h, turning(pl), pt.length / exact - 1,
                maxDeviation(pt, a, b) / h, turning(pt));
    EXPECT_LT(turning(pl), turning(pt));
    EXPECT_LE(std::abs(pl.length - exact), std::abs(pt.length - exact) + 1e-3 * exact);
}

TEST(CrustPath, SphereFollowsGreatCircle)
{
    const double R = 1.0;
    const auto sphere = io::makeSphere(R, 160, 80);
    const PathSetup s(sphere, 128);
    const double h = s.voxel();
    for (const auto& [a0, b0] : std::vector<std::pair<Vec3, Vec3>>{{{1, 0.2, 0.3}, {-0.2, 1, -0.4}},
                                                                    {{0.3, -0.8, 0.5}, {0.1, 0.7, 0.7}}}) {
        // Points on the polyhedron (the mesh is inscribed; its radius is within 3e-4 of R).
        const Vec3 a = R * geodesy::normalized(a0), b = R * geodesy::normalized(b0);
        const double angle = std::acos(std::clamp(geodesy::dot(a, b) / (R * R), -1.0, 1.0));
        const double exact = R * angle;
        const CrustPath p = s.path(sphere, a, b);
        ASSERT_TRUE(p.reached) << p.message;
        EXPECT_FALSE(p.bridged);
        EXPECT_NEAR(p.length, exact, 0.01 * exact);
        const Vec3 n = geodesy::normalized(geodesy::cross(a, b));
        double off = 0, radial = 0;
        for (const Vec3& q : p.points) {
            off = std::max(off, std::abs(geodesy::dot(q, n)));
            radial = std::max(radial, std::abs(geodesy::norm(q) - R));
        }
        EXPECT_LT(off, 1.0 * h);
        // On the mesh (inscribed: within 2e-4 R of the sphere), not cutting through the crust.
        EXPECT_LT(radial, 5e-4 * R);
        // The radial check is not vacuous: without projection the path runs inside the crust.
        CrustPathOptions inside;
        inside.project = false;
        const CrustPath u = s.path(sphere, a, b, inside);
        double radialInside = 0;
        for (const Vec3& q : u.points) radialInside = std::max(radialInside, std::abs(geodesy::norm(q) - R));
        EXPECT_GT(radialInside, 5e-4 * R);
        std::printf("sphere angle %.3f: length %.5f (exact %.5f, rel %+.4f), off-plane %.3f voxels, %zu points, "
                    "radial %.2e (unprojected %.2e)\n",
                    angle, p.length, exact, p.length / exact - 1, off / h, p.points.size(), radial, radialInside);
    }
}

TEST(CrustPath, PointCloudSphere)
{
    // The sphere's vertices only: nodes sit on planes through one or two points each, so the
    // field is noisy on the scale of a voxel and the raw descent wiggles; relaxation removes
    // the wiggles without cutting through the sphere.
    const double R = 1.0;
    auto cloud = io::makeSphere(R, 200, 100);
    cloud.faceOffsets.assign(1, 0);
    cloud.faceIndices.clear();
    cloud.fileFaces = 0;
    const PathSetup s(cloud, 96, voxel::autoGapWidth(cloud));
    const Vec3 a = R * geodesy::normalized({1, 0.2, 0.3}), b = R * geodesy::normalized({-0.2, 1, -0.4});
    const double exact = R * std::acos(geodesy::dot(a, b) / (R * R));
    CrustPathOptions raw;
    raw.relaxIterations = 0;
    const CrustPath p0 = s.path(cloud, a, b, raw), p = s.path(cloud, a, b);
    ASSERT_TRUE(p0.reached) << p0.message;
    ASSERT_TRUE(p.reached) << p.message;
    std::printf("point sphere: raw %.5f relaxed %.5f exact %.5f field %.5f (rel raw %+.4f relaxed %+.4f)\n", p0.length,
                p.length, exact, p.targetDistance, p0.length / exact - 1, p.length / exact - 1);
    EXPECT_LT(p.length, p0.length);
    EXPECT_NEAR(p.length, exact, 0.02 * exact);
    double radial = 0;
    for (const Vec3& q : p.points) radial = std::max(radial, std::abs(geodesy::norm(q) - R));
    EXPECT_LT(radial, 1.5 * s.voxel());
}

/// The plane grid with the faces whose centroid is within @p r of (cx, cy) removed, and the
/// vertices only they used (loose vertices would be rasterised as points inside the hole).
io::RawGeometry punchHole(const io::RawGeometry& g, double cx, double cy, double r)
{
    io::RawGeometry out;
    std::vector<std::uint32_t> index(g.vertexCount(), UINT32_MAX);
    auto use = [&](std::uint32_t v) {
        if (index[v] == UINT32_MAX) {
            index[v] = std::uint32_t(out.positions.size());
            out.positions.push_back(g.positions[v]);
        }
        return index[v];
    };
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* v = g.faceBegin(f);
        double x = 0, y = 0;
        for (int k = 0; k < 3; ++k) x += g.positions[v[k]][0] / 3, y += g.positions[v[k]][1] / 3;
        if (std::hypot(x - cx, y - cy) < r) continue;
        out.addTriangle(use(v[0]), use(v[1]), use(v[2]));
    }
    out.fileFaces = out.faceCount();
    return out;
}

TEST(CrustPath, CrossesBridgedHole)
{
    const auto holed = punchHole(makePlaneGrid(64, 1.0, 0.25), 0.5, 0.5, 0.1);
    const Vec3 a{0.25, 0.5, 0}, b{0.75, 0.5, 0}, c{0.5, 0.5, 0};
    // The hole contains the disc of radius rh (the distance from its centre to the nearest
    // face), so going round it takes at least the tangents to that disc plus the arc between.
    double rh = 1;
    for (std::size_t f = 0; f < holed.faceCount(); ++f) {
        const std::uint32_t* v = holed.faceBegin(f);
        const Vec3 q = geodesy::detail::closestOnTriangle(c, holed.positions[v[0]], holed.positions[v[1]],
                                                          holed.positions[v[2]]);
        rh = std::min(rh, geodesy::norm(q - c));
    }
    ASSERT_GT(rh, 0.07);
    const double d = 0.25;
    const double around = 2 * (std::sqrt(d * d - rh * rh) + rh * (M_PI / 2 - std::acos(rh / d)));
    const double straight = geodesy::norm(b - a);

    const PathSetup bridged(holed, 96, 0.25);
    ASSERT_GT(bridged.vox.crust.bridgeCount(), 0u);
    const CrustPath p = bridged.path(holed, a, b);
    ASSERT_TRUE(p.reached) << p.message;
    EXPECT_TRUE(p.bridged);
    EXPECT_LT(p.length, around - 0.02);
    EXPECT_NEAR(p.length, straight, 0.02 * straight);
    // Inside the hole the path stays in the bridge sheet (a few voxels around z = 0).
    for (const Vec3& q : p.points) EXPECT_LT(std::abs(q[2]), 3 * bridged.voxel());

    // Without gap closing the same path must go round the hole.
    const PathSetup open(holed, 96, 0.0);
    const CrustPath q = open.path(holed, a, b);
    ASSERT_TRUE(q.reached) << q.message;
    EXPECT_FALSE(q.bridged);
    EXPECT_GT(q.length, around - 0.002);
    std::printf("hole (inradius %.4f): bridged %.4f (straight %.4f), open %.4f (around at least %.4f)\n", rh,
                p.length, straight, q.length, around);
}

TEST(CrustPath, SamePointGivesTwoPointPath)
{
    const auto plane = makePlaneGrid(16, 1.0, 0.0);
    const PathSetup s(plane, 32);
    const CrustPath p = s.path(plane, {0.5, 0.5, 0}, {0.5, 0.5, 0});
    EXPECT_TRUE(p.reached);
    ASSERT_EQ(p.points.size(), 2u);
    EXPECT_NEAR(p.length, 0.0, 1e-12);
}

TEST(CrustPath, TargetOutOfReachIsInputError)
{
    auto plane = makePlaneGrid(16, 1.0, 0.0);
    plane.sourcePath = "plane.obj";
    const PathSetup s(plane, 32);
    expectInputError([&] { s.path(plane, {0.5, 0.5, 0}, {0.5, 0.5, 0.5}); }, "plane.obj", {"target", "farther"});
    expectInputError([&] { s.path(plane, {0.5, 0.5, 0.5}, {0.5, 0.5, 0}); }, "plane.obj", {"source"});
    expectInputError([&] { s.path(plane, {0.5, 0.5, 0}, {NAN, 0.5, 0}); }, "plane.obj", {"target"});
}

// === CLI

std::string planeObj()
{
    static const std::string path = [] {
        const std::string p = tempDir() + "/plane.obj";
        io::writeObj(p, makePlaneGrid(48, 1.0, 0.25));
        return p;
    }();
    return path;
}

TEST(PathCli, WritesObjPolylineAndJson)
{
    const std::string out = tempDir() + "/path.obj", png = tempDir() + "/path.png";
    const auto r = runCli({"path", planeObj(), "--from", "0.2,0.3,0", "--to", "0.8,0.7,0", "--resolution", "64",
                           "-o", out, "--json", "--preview", png});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    for (const char* k : {"length", "points", "bridged", "resolution", "voxel_size", "solid_cells", "bridge_cells",
                          "nodes", "seconds", "peak_rss_mb"})
        EXPECT_TRUE(j.contains(k)) << k;
    const double exact = std::hypot(0.6, 0.4);
    EXPECT_NEAR(j["length"].get<double>(), exact, 0.01 * exact);
    EXPECT_FALSE(j["bridged"].get<bool>());

    const io::RawGeometry g = io::read(out);
    EXPECT_EQ(g.report.lineElements, 1u);
    EXPECT_EQ(g.faceCount(), 0u);
    ASSERT_EQ(g.vertexCount(), j["points"].get<std::size_t>());
    double len = 0;
    for (std::size_t i = 1; i < g.vertexCount(); ++i) len += geodesy::norm(g.positions[i] - g.positions[i - 1]);
    EXPECT_NEAR(len, j["length"].get<double>(), 1e-9);
    EXPECT_LT(geodesy::norm(g.positions.front() - Vec3{0.2, 0.3, 0}), 1e-9);
    EXPECT_FALSE(readFile(png).empty());
}

TEST(PathCli, HelpBridgedAndThreadCountIndependent)
{
    const auto help = runCli({"path", "--help"});
    EXPECT_EQ(help.exitCode, 0);
    EXPECT_NE(help.out.find("Example"), std::string::npos) << help.out;

    const std::string holed = tempDir() + "/holed.obj";
    io::writeObj(holed, punchHole(makePlaneGrid(48, 1.0, 0.25), 0.5, 0.5, 0.1));
    std::string first;
    for (const char* threads : {"1", "2"}) {
        const std::string out = tempDir() + "/holed_path_" + threads + ".obj";
        const auto r = runCli({"path", holed, "--from", "0.25,0.5,0", "--to", "0.75,0.5,0", "--resolution", "64",
                               "--close-gaps", "0.25", "--threads", threads, "-o", out, "--json"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_TRUE(j["bridged"].get<bool>());
        EXPECT_GT(j["bridge_cells"].get<std::uint64_t>(), 0u);
        EXPECT_LT(j["length"].get<double>(), 0.52); // round the hole is longer than 0.52
        if (first.empty()) first = readFile(out);
        else EXPECT_EQ(readFile(out), first);
    }
}

TEST(PathCli, WritesCsv)
{
    const std::string out = tempDir() + "/path.csv";
    const auto r = runCli({"path", planeObj(), "--from", "0.2,0.3,0", "--to", "0.8,0.7,0", "--resolution", "64",
                           "-o", out});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("length"), std::string::npos) << r.out;
    const std::string text = readFile(out);
    EXPECT_EQ(text.rfind("x,y,z\n", 0), 0u) << text.substr(0, 40);
    EXPECT_GT(std::count(text.begin(), text.end(), '\n'), 3);
}

TEST(PathCli, UsageAndInputErrors)
{
    const std::string out = tempDir() + "/bad.obj";
    auto bad = runCli({"path", planeObj(), "--from", "0.2,0.3", "--to", "0.8,0.7,0", "-o", out});
    EXPECT_EQ(bad.exitCode, 2) << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
    bad = runCli({"path", planeObj(), "--from", "0.2,0.3,0", "--to", "0.8,0.7,0", "-o", tempDir() + "/p.ply"});
    EXPECT_EQ(bad.exitCode, 2) << bad.err;
    const auto far = runCli({"path", planeObj(), "--from", "0.2,0.3,0", "--to", "5,5,5", "--resolution", "32",
                             "-o", out});
    EXPECT_EQ(far.exitCode, 3) << far.err;
    EXPECT_EQ(std::count(far.err.begin(), far.err.end(), '\n'), 1) << far.err;
    EXPECT_NE(far.err.find("target"), std::string::npos) << far.err;
    EXPECT_TRUE(readFile(out).empty()); // nothing written on failure
    const auto farSource = runCli({"path", planeObj(), "--from", "0.2,0.3,-3", "--to", "0.8,0.7,0",
                                   "--resolution", "32", "-o", out});
    EXPECT_EQ(farSource.exitCode, 3) << farSource.err;
}

} // namespace
} // namespace quadcrust::test
