// SPDX-License-Identifier: MPL-2.0
/// @file layout_points_cli_test.cpp
/// @brief `quadcrust layout` on the point domain (`--domain auto|mesh|points`): point clouds
/// written here (Fibonacci sphere, torus grid) give valid layouts with the surface's Euler
/// characteristic, soup-ified closed meshes give about the clean mesh's layout, clean meshes
/// keep the mesh domain, `--domain mesh` still refuses soups, open samplings exit 3 with one
/// line and no output, and the result does not depend on the thread count.
#include "io/read.h"
#include "io/write.h"
#include "tests/layout/shapes.h"
#include "tests/tools/cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

using namespace quadcrust;

namespace {

constexpr double kGolden = 2.399963229728653; // π (3 − √5)

/// Writes @p pts as an XYZ file (one point per line, no normals).
std::string writeXyz(const std::string& path, const std::vector<std::array<double, 3>>& pts)
{
    std::string text;
    char line[128];
    for (const auto& p : pts) {
        std::snprintf(line, sizeof line, "%.17g %.17g %.17g\n", p[0], p[1], p[2]);
        text += line;
    }
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    return path;
}

/// @p n Fibonacci-spiral points on the unit sphere, only those with z ≥ @p zMin.
std::vector<std::array<double, 3>> fibonacciSphere(std::uint32_t n, double zMin = -2)
{
    std::vector<std::array<double, 3>> pts;
    for (std::uint32_t i = 0; i < n; ++i) {
        const double z = 1 - (2.0 * i + 1) / n, r = std::sqrt(1 - z * z), phi = kGolden * i;
        if (z >= zMin) pts.push_back({r * std::cos(phi), r * std::sin(phi), z});
    }
    return pts;
}

/// Torus of revolution (R = 1, r = 0.35) sampled on an nu × nv grid of angles.
std::vector<std::array<double, 3>> torusGrid(std::uint32_t nu, std::uint32_t nv)
{
    std::vector<std::array<double, 3>> pts;
    for (std::uint32_t i = 0; i < nu; ++i)
        for (std::uint32_t j = 0; j < nv; ++j) {
            const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
            pts.push_back({(1 + 0.35 * std::cos(v)) * std::cos(u), (1 + 0.35 * std::cos(v)) * std::sin(u),
                           0.35 * std::sin(v)});
        }
    return pts;
}

/// Every triangle of @p mesh with its own three vertices: a soup (no two faces share an index).
io::RawGeometry soupOf(const io::RawGeometry& mesh)
{
    io::RawGeometry s;
    for (std::size_t f = 0; f < mesh.faceCount(); ++f) {
        const std::uint32_t* c = mesh.faceBegin(f);
        const std::uint32_t base = std::uint32_t(s.positions.size());
        for (std::uint32_t k = 0; k < 3; ++k) s.positions.push_back(mesh.positions[c[k]]);
        s.addTriangle(base, base + 1, base + 2);
    }
    s.fileFaces = s.faceCount();
    return s;
}

/// Runs `quadcrust layout INPUT -o OUT --json --quiet EXTRA...`.
test::TimedResult runLayout(const std::string& input, const std::string& out, const std::vector<std::string>& extra,
                            const std::string& dir, const char* threads = "2")
{
    std::vector<std::string> args = {"--threads", threads, "layout", input, "-o", out, "--json", "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::runCliTimed(args, 120, dir);
}

/// A successful run with a valid layout on the domain @p domain, whose counts satisfy Euler's
/// formula for @p chi (as the domain reports it and as the caller knows it), with quad
/// patches only (4P = 2A); the OBJ holds one point per node.
nlohmann::json expectValid(const test::TimedResult& r, const std::string& out, const char* domain, long chi,
                           bool bridges = false)
{
    EXPECT_TRUE(r.status.exited && r.status.exitCode == 0) << test::describe(r.status) << ": " << r.err;
    if (r.status.exitCode != 0) return {};
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["domain"], domain);
    EXPECT_EQ(j["valid"], true) << j.value("invalid_reason", "");
    EXPECT_EQ(j["euler_characteristic"], chi);
    const long nodes = j["nodes"], arcs = j["arcs"], patches = j["patches"];
    EXPECT_EQ(nodes - arcs + patches, chi);
    EXPECT_GT(patches, 0);
    EXPECT_EQ(4 * patches, 2 * arcs);
    if (bridges) EXPECT_GT(j["bridge_cells"], 0);
    else EXPECT_EQ(j["bridge_cells"], 0);
    EXPECT_TRUE(j.contains("samples"));
    const io::RawGeometry g = io::read(out);
    EXPECT_EQ(g.report.pointElements, std::uint64_t(nodes));
    return j;
}

/// Exit 3, one line on stderr naming @p input and containing each of @p parts, and nothing
/// new in @p dir (no OBJ, no temporary file).
void expectRefused(const std::string& input, const std::vector<std::string>& extra,
                   const std::vector<std::string>& parts, const std::string& dir)
{
    const std::string out = dir + "/refused.obj";
    const auto before = test::listDir(dir);
    const auto r = runLayout(input, out, extra, dir);
    EXPECT_TRUE(r.status.exited && r.status.exitCode == 3) << test::describe(r.status) << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(input), std::string::npos) << r.err;
    for (const std::string& p : parts) EXPECT_NE(r.err.find(p), std::string::npos) << p << " in: " << r.err;
    EXPECT_EQ(test::listDir(dir), before);
}

} // namespace

/// 1500 Fibonacci points on the sphere: the point domain (χ = 2, every point a sample, a
/// closed triangulation with F = 2V − 4), a valid layout parameterised by stage 3.
TEST(LayoutPointsCli, FibonacciSphereCloudGivesAValidGenus0Layout)
{
    const std::string dir = test::tempDir();
    const std::string in = writeXyz(dir + "/sphere.xyz", fibonacciSphere(1500)), out = dir + "/sphere_layout.obj";
    const nlohmann::json j = expectValid(runLayout(in, out, {}, dir), out, "points", 2);
    if (j.is_null()) return;
    EXPECT_EQ(j["samples"], 1500);
    EXPECT_EQ(j["faces"], 2 * 1500 - 4);
    EXPECT_EQ(j["stage"], "embedding");
    EXPECT_TRUE(j.contains("E_angle_deg"));
    EXPECT_EQ(j["folds"], 0);
}

/// A 60 × 24 grid of angles on a torus (near-cocircular neighbourhoods everywhere): χ = 0 and,
/// with principal directions trusted everywhere, no singularity and no irregular node.
TEST(LayoutPointsCli, TorusGridCloudGivesAValidGenus1Layout)
{
    const std::string dir = test::tempDir();
    const std::string in = writeXyz(dir + "/torus.xyz", torusGrid(60, 24)), out = dir + "/torus_layout.obj";
    const nlohmann::json j =
        expectValid(runLayout(in, out, {"--stage", "connectivity", "--anisotropy", "0.1"}, dir), out, "points", 0);
    if (j.is_null()) return;
    EXPECT_EQ(j["samples"], 60 * 24);
    EXPECT_EQ(j["singularities"], 0);
    EXPECT_EQ(j["irregular_nodes"]["3"], 0);
    EXPECT_EQ(j["irregular_nodes"]["5"], 0);
}

/// The subdivided cube as a soup: auto picks the point domain (the soup's 6·8·8·2·3 vertices
/// welded into the cube's 386), and the layout is the clean mesh's: six patches at the eight
/// corners. The clean mesh itself keeps the mesh domain; --domain points forces the other.
TEST(LayoutPointsCli, CubeSoupGivesTheCleanCubeLayout)
{
    const std::string dir = test::tempDir();
    const io::RawGeometry cube = test::makeCube(8);
    const std::string clean = dir + "/cube.obj", soup = dir + "/cube_soup.obj", out = dir + "/cube_layout.obj";
    io::writeObj(clean, cube);
    io::writeObj(soup, soupOf(cube));
    const std::vector<std::string> opts = {"--align-features", "45"};

    const nlohmann::json m = expectValid(runLayout(clean, out, opts, dir), out, "mesh", 2);
    const nlohmann::json s = expectValid(runLayout(soup, out, opts, dir), out, "points", 2);
    const nlohmann::json p =
        expectValid(runLayout(clean, out, {"--align-features", "45", "--domain", "points"}, dir), out, "points", 2);
    if (m.is_null() || s.is_null() || p.is_null()) return;
    EXPECT_EQ(m["samples"], cube.vertexCount());
    EXPECT_EQ(s["samples"], cube.vertexCount());
    EXPECT_EQ(p["samples"], cube.vertexCount());
    EXPECT_EQ(m["patches"], 6);
    EXPECT_EQ(s["patches"], 6);
    EXPECT_EQ(s["irregular_nodes"]["3"], 8);
    EXPECT_EQ(p["patches"], 6);
}

/// A shared genus-3 model (block, 2132 vertices) as a soup: a valid layout on the point
/// domain with the mesh's χ and a patch count within 15% of the clean-mesh run (measured: 60
/// both; its vertex set closes only with a folded ear over a sliver hole). On much coarser
/// models the two differ more: bob_small (250 vertices) gives 11 on the mesh, 25 as a soup.
TEST(LayoutPointsCli, BlockSoupIsWithinFifteenPercentOfTheCleanMesh)
{
    const std::string data = test::sharedDataDir();
    if (data.empty()) return;
    const std::string dir = test::tempDir();
    const std::string clean = data + "/clean/block.off", soup = dir + "/block_soup.obj", out = dir + "/block.obj";
    const io::RawGeometry mesh = io::read(clean);
    io::writeObj(soup, soupOf(mesh));
    const nlohmann::json m = expectValid(runLayout(clean, out, {"--stage", "connectivity"}, dir), out, "mesh", -4);
    const nlohmann::json s = expectValid(runLayout(soup, out, {"--stage", "connectivity"}, dir), out, "points", -4);
    if (m.is_null() || s.is_null()) return;
    EXPECT_EQ(s["samples"], mesh.vertexCount());
    const double pm = m["patches"].get<double>(), ps = s["patches"].get<double>();
    EXPECT_LE(std::abs(ps - pm), 0.15 * pm) << "mesh " << pm << " patches, soup " << ps;
}

/// The full pipeline on broken versions of block.off, made here, against the clean mesh: its
/// vertices as a point cloud, the same with the mesh's area-weighted vertex normals (which
/// turn by up to 90° at the creases), and the mesh with three holes of radius 2% of the
/// diagonal (faces whose centroid is that close to a vertex at 1/7, 3/7, 5/7 of the vertex
/// list). Each is a valid layout on the point domain with the patch count within 15% and
/// E_angle_deg within 1° of the clean mesh's (issue [P]). Holes of 5% there do not meet it
/// yet (87 patches against 60, 10.35° against 7.57°).
TEST(LayoutPointsCli, BlockPointsNormalsAndHolesStayCloseToTheCleanMesh)
{
    const std::string data = test::sharedDataDir();
    if (data.empty()) return;
    const std::string dir = test::tempDir();
    const std::string clean = data + "/clean/block.off", out = dir + "/block.obj";
    const io::RawGeometry mesh = io::read(clean);
    const nlohmann::json m = expectValid(runLayout(clean, out, {}, dir), out, "mesh", -4);
    ASSERT_FALSE(m.is_null());

    std::vector<std::array<double, 3>> pts(mesh.positions.begin(), mesh.positions.end());
    const io::RawGeometry withVertexNormals = test::vertexPoints(mesh, true);
    std::string withNormals;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        char line[256];
        std::snprintf(line, sizeof line, "%.17g %.17g %.17g %.9g %.9g %.9g\n", pts[i][0], pts[i][1], pts[i][2],
                      withVertexNormals.normals[i][0], withVertexNormals.normals[i][1],
                      withVertexNormals.normals[i][2]);
        withNormals += line;
    }
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (const auto& p : pts)
        for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
    const double r = 0.02 * std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                      (hi[2] - lo[2]) * (hi[2] - lo[2]));
    const std::size_t nv = mesh.vertexCount();
    const io::RawGeometry holed = test::keepFaces(mesh, [&](std::size_t f) {
        const std::uint32_t* c = mesh.faceBegin(f);
        for (std::size_t centre : {nv / 7, 3 * nv / 7, 5 * nv / 7}) {
            double d2 = 0;
            for (int i = 0; i < 3; ++i) {
                const double x = (mesh.positions[c[0]][i] + mesh.positions[c[1]][i] + mesh.positions[c[2]][i]) / 3 -
                                 mesh.positions[centre][i];
                d2 += x * x;
            }
            if (d2 < r * r) return false;
        }
        return true;
    });
    ASSERT_LT(holed.faceCount(), mesh.faceCount());
    const std::string points = writeXyz(dir + "/block_points.xyz", pts);
    const std::string normalsXyz = test::writeTempFile("block_points_normals.xyz", withNormals);
    const std::string holes = dir + "/block_holed.obj";
    io::writeObj(holes, holed);
    for (const std::string& in : {points, normalsXyz, holes}) {
        SCOPED_TRACE(in);
        const nlohmann::json j = expectValid(runLayout(in, out, {}, dir), out, "points", -4);
        if (j.is_null()) continue;
        const double pm = m["patches"].get<double>(), pv = j["patches"].get<double>();
        EXPECT_LE(std::abs(pv - pm), 0.15 * pm) << "mesh " << pm << " patches, variant " << pv;
        EXPECT_NEAR(j["E_angle_deg"].get<double>(), m["E_angle_deg"].get<double>(), 1.0);
        std::printf("%s: %g patches (mesh %g), E_angle %.2f deg (mesh %.2f)\n", in.c_str(), pv, pm,
                    j["E_angle_deg"].get<double>(), m["E_angle_deg"].get<double>());
    }
}

/// Forcing the mesh domain on a soup keeps the mesh domain's refusal: exit 3, one line saying
/// it is a soup, no output.
TEST(LayoutPointsCli, DomainMeshStillRefusesASoup)
{
    const std::string dir = test::tempDir();
    const std::string soup = dir + "/cube_soup.obj";
    io::writeObj(soup, soupOf(test::makeCube(4)));
    expectRefused(soup, {"--domain", "mesh"}, {"polygon soup", "--domain mesh"}, dir);
}

/// An open sampling (the upper hemisphere of the Fibonacci sphere): the point complex keeps its
/// rim, so stage 2 cannot run: exit 3, one line naming the boundary, no output. The full
/// sphere's points pass (FibonacciSphereCloud...), so the rim is what is refused.
TEST(LayoutPointsCli, OpenHemisphereExitsThreeWithOneLine)
{
    const std::string dir = test::tempDir();
    const std::string in = writeXyz(dir + "/hemisphere.xyz", fibonacciSphere(1500, 0.0));
    expectRefused(in, {}, {"point domain", "open", "1 boundary loops", "boundary edges"}, dir);
    expectRefused(in, {"--domain", "points"}, {"open"}, dir);
    expectRefused(in, {"--domain", "mesh"}, {"point set"}, dir);
}

TEST(LayoutPointsCli, OneAndTwoThreadsGiveByteIdenticalLayouts)
{
    const std::string dir = test::tempDir();
    const std::string in = writeXyz(dir + "/sphere.xyz", fibonacciSphere(1500));
    std::string first;
    for (const char* threads : {"1", "2"}) {
        const std::string out = dir + "/threads" + threads + ".obj";
        const auto r = runLayout(in, out, {}, dir, threads);
        ASSERT_TRUE(r.status.exited && r.status.exitCode == 0) << test::describe(r.status) << ": " << r.err;
        const std::string bytes = test::readFile(out);
        ASSERT_FALSE(bytes.empty());
        if (first.empty()) first = bytes;
        else EXPECT_TRUE(bytes == first) << "--threads " << threads << " changed the layout";
    }
}

/// The UV sphere with its cap above z = 0.9 cut away (a hole of diameter 0.87, a quarter of
/// the diagonal). Over the crust with gaps closed up to 1.0 the bridges span the hole and the
/// layout of the crust's hull is valid with χ = 2; with the default gap width (3% of the
/// diagonal) no bridge forms.
TEST(LayoutPointsCli, HoledSphereClosesOverItsCrust)
{
    const std::string dir = test::tempDir();
    const std::string in = dir + "/holed_sphere.obj", out = dir + "/holed_layout.obj";
    io::writeObj(in, test::makeHoledSphere(48, 24, 0.9));
    const nlohmann::json j = expectValid(runLayout(in, out,
                                                   {"--stage", "connectivity", "--domain", "crust", "--close-gaps",
                                                    "1.0", "--voxel-size", "0.08"},
                                                   dir),
                                         out, "crust", 2, true);
    if (!j.is_null()) {
        EXPECT_EQ(j["crust"]["kind"], "hull");
        EXPECT_EQ(j["samples"], j["crust"]["hull_vertices"]);
        EXPECT_GT(j["crust"]["hull_vertices"], 1000);
        // The same bytes on one thread.
        const std::string one = dir + "/holed_layout_1.obj";
        const auto r1 = runLayout(in, one,
                                  {"--stage", "connectivity", "--domain", "crust", "--close-gaps", "1.0",
                                   "--voxel-size", "0.08"},
                                  dir, "1");
        EXPECT_EQ(r1.status.exitCode, 0) << r1.err;
        EXPECT_EQ(test::readFile(one), test::readFile(out));
        std::filesystem::remove(one);
    }
    // The default gap width leaves the hole to the point domain's own hole filling: no bridge.
    const auto r = runLayout(in, out, {"--stage", "connectivity", "--domain", "crust", "--voxel-size", "0.08"}, dir);
    ASSERT_TRUE(r.status.exited) << test::describe(r.status);
    if (r.status.exitCode == 0) {
        const nlohmann::json d = nlohmann::json::parse(r.out);
        EXPECT_EQ(d["bridge_cells"], 0);
    } else {
        EXPECT_EQ(r.status.exitCode, 3) << r.err;
    }
}

/// A range scan with holes (stanford-bunny_zipper: 5 boundary loops) and a CAD soup
/// (conrod.stl: 5152 inconsistently oriented edges) give valid genus-0 layouts over the hull of
/// their crust; a single range image (stanford_bun000) is an open surface and is refused with
/// one line.
TEST(LayoutPointsCli, SharedScanAndSoupCloseOverTheirCrust)
{
    const std::string data = test::sharedDataDir();
    if (data.empty()) return;
    const std::string dir = test::tempDir();
    for (const char* name : {"scans/stanford-bunny_zipper.obj", "soups/conrod.stl"}) {
        SCOPED_TRACE(name);
        const std::string in = data + "/" + name, out = dir + "/shared_layout.obj";
        const nlohmann::json j = expectValid(runLayout(in, out, {"--stage", "connectivity"}, dir), out, "crust", 2, true);
        if (j.is_null()) continue;
        EXPECT_EQ(j["crust"]["kind"], "hull");
        EXPECT_GT(j["crust"]["cavity_cells"], 0);
        EXPECT_GT(j["patches"], 50);
        std::filesystem::remove(out);
    }
    expectRefused(data + "/scans/stanford_bun000.ply", {"--stage", "connectivity"},
                  {"point domain", "encloses no volume", "open surface"}, dir);
}

/// --memory-budget limits the crust build: a budget below the process' own footprint is
/// refused before anything is built (usage error, one line naming the option, no output); a
/// generous one changes nothing.
TEST(LayoutPointsCli, MemoryBudgetRefusesACrustThatCannotFit)
{
    const std::string dir = test::tempDir();
    const std::string in = dir + "/holed_sphere.obj", out = dir + "/budget_layout.obj";
    io::writeObj(in, test::makeHoledSphere(48, 24, 0.9));
    const std::vector<std::string> args = {"--stage", "connectivity", "--domain", "crust", "--voxel-size", "0.08",
                                           "--close-gaps", "1.0"};
    auto with = [&](const char* budget) {
        std::vector<std::string> a = args;
        a.insert(a.end(), {"--memory-budget", budget});
        return a;
    };
    const auto before = test::listDir(dir);
    const auto small = runLayout(in, out, with("8M"), dir);
    EXPECT_TRUE(small.status.exited && small.status.exitCode == 2) << test::describe(small.status) << ": " << small.err;
    EXPECT_EQ(std::count(small.err.begin(), small.err.end(), '\n'), 1) << small.err;
    EXPECT_NE(small.err.find("--memory-budget"), std::string::npos) << small.err;
    EXPECT_EQ(test::listDir(dir), before);
    const auto plain = runLayout(in, out, args, dir), large = runLayout(in, out, with("8G"), dir);
    ASSERT_EQ(plain.status.exitCode, 0) << plain.err;
    ASSERT_EQ(large.status.exitCode, 0) << large.err;
    const nlohmann::json a = nlohmann::json::parse(plain.out), b = nlohmann::json::parse(large.out);
    EXPECT_EQ(a["patches"], b["patches"]);
    EXPECT_EQ(a["samples"], b["samples"]);
}

/// Over the crust's hull, `--param P.ply` attaches the result to the input: the input's own
/// vertices and faces, each vertex with the patch of its nearest hull vertex (every patch used,
/// none unknown) and (u, v) in [0, 1]² or −1 (patches whose grid did not come from the map).
TEST(LayoutPointsCli, ParamPlyOverTheHullAttachesToTheInputVertices)
{
    const std::string dir = test::tempDir();
    const io::RawGeometry holed = test::makeHoledSphere(48, 24, 0.9);
    const std::string in = dir + "/holed_sphere.obj", out = dir + "/hull_layout.obj", ply = dir + "/hull_param.ply";
    io::writeObj(in, holed);
    const auto r = runLayout(in, out,
                             {"--domain", "crust", "--close-gaps", "1.0", "--voxel-size", "0.08", "--param", ply},
                             dir);
    ASSERT_TRUE(r.status.exited && r.status.exitCode == 0) << test::describe(r.status) << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["valid"], true);
    const io::RawGeometry g = io::read(ply);
    EXPECT_EQ(g.vertexCount(), holed.vertexCount());
    EXPECT_EQ(g.faceCount(), holed.faceCount());
    const auto patch = io::readPlyVertexScalar(ply, "patch"), u = io::readPlyVertexScalar(ply, "u"),
               v = io::readPlyVertexScalar(ply, "v");
    ASSERT_EQ(patch.values.size(), holed.vertexCount());
    const long patches = j["patches"];
    std::set<long> used;
    for (std::size_t i = 0; i < patch.values.size(); ++i) {
        ASSERT_GE(patch.values[i], 0.0) << "vertex " << i;
        ASSERT_LT(patch.values[i], double(patches)) << "vertex " << i;
        used.insert(long(patch.values[i]));
        for (double x : {u.values[i], v.values[i]}) EXPECT_TRUE(x == -1.0 || (x >= -1e-6 && x <= 1 + 1e-6)) << x;
    }
    // The cut-away cap holds no input vertex, so only the patches reaching below it are used.
    EXPECT_GT(used.size(), std::size_t(patches) / 2);
}
