// SPDX-License-Identifier: MPL-2.0
/// @file layout_cli_test.cpp
/// @brief `quadcrust layout --stage connectivity`: JSON summary against Euler's formula of the
/// input, the OBJ read back by our reader, input the command must refuse (exit 3, one line, no
/// output), stage 3 by default with its parameterisation, usage errors (exit 2),
/// byte-identical output for any thread count, and nodes held by --fix-nodes.
#include "io/read.h"
#include "io/write.h"
#include "tests/layout/shapes.h"
#include "tests/support/sanitizers.h"
#include "tests/tools/cli_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <map>
#include <utility>

using namespace quadcrust;

namespace {

/// χ = V − E + F of a mesh's used vertices, counted here from the face list (not by the CLI).
long eulerOf(const io::RawGeometry& g)
{
    std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
    std::set<std::uint32_t> used;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* c = g.faceBegin(f);
        const std::uint32_t n = g.faceDegree(f);
        for (std::uint32_t k = 0; k < n; ++k) {
            used.insert(c[k]);
            edges.insert(std::minmax(c[k], c[(k + 1) % n]));
        }
    }
    return long(used.size()) - long(edges.size()) + long(g.faceCount());
}

/// A torus of revolution (R = 1, r = 0.35), nu × nv quads split in two, written as OFF.
std::string writeTorusOff(const std::string& path, std::uint32_t nu, std::uint32_t nv)
{
    std::ostringstream o;
    o << "OFF\n" << nu * nv << " " << 2 * nu * nv << " 0\n";
    o.precision(17);
    for (std::uint32_t i = 0; i < nu; ++i)
        for (std::uint32_t j = 0; j < nv; ++j) {
            const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
            o << (1 + 0.35 * std::cos(v)) * std::cos(u) << " " << (1 + 0.35 * std::cos(v)) * std::sin(u) << " "
              << 0.35 * std::sin(v) << "\n";
        }
    for (std::uint32_t i = 0; i < nu; ++i)
        for (std::uint32_t j = 0; j < nv; ++j) {
            const std::uint32_t a = i * nv + j, b = ((i + 1) % nu) * nv + j, c = ((i + 1) % nu) * nv + (j + 1) % nv,
                                d = i * nv + (j + 1) % nv;
            o << "3 " << a << " " << b << " " << c << "\n3 " << a << " " << c << " " << d << "\n";
        }
    const std::string text = o.str();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    std::fwrite(text.data(), 1, text.size(), f);
    std::fclose(f);
    return path;
}

/// Counts lines of the OBJ that start with @p prefix.
std::size_t countLines(const std::string& text, const std::string& prefix)
{
    std::istringstream in(text);
    std::string line;
    std::size_t n = 0;
    while (std::getline(in, line)) n += line.rfind(prefix, 0) == 0;
    return n;
}

/// The checks every successful run must pass: a valid layout whose counts satisfy Euler's
/// formula for the input's χ, and an OBJ that reopens with one point per node and one
/// polyline per arc and per loop.
nlohmann::json expectValidLayout(const std::string& input, const std::string& obj, const test::TimedResult& r)
{
    EXPECT_TRUE(r.status.exited && r.status.exitCode == 0) << test::describe(r.status) << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["valid"], true) << j.value("invalid_reason", "");
    EXPECT_FALSE(j.contains("invalid_reason"));
    const long nodes = j["nodes"], arcs = j["arcs"], patches = j["patches"];
    const io::RawGeometry in = io::read(input);
    EXPECT_EQ(nodes - arcs + patches, eulerOf(in));
    EXPECT_GT(patches, 0);
    // Every patch is a quad with four arc sides, each arc bounds two patch sides, an arc along
    // the surface boundary one: 4P = 2A − boundary arcs.
    EXPECT_EQ(4 * patches, 2 * arcs - j["boundary_arcs"].get<long>());
    for (const char* k : {"coverings", "indicators", "loops", "primalise"}) EXPECT_TRUE(j["seconds"].contains(k)) << k;
    EXPECT_TRUE(j["irregular_nodes"].contains("3"));
    EXPECT_TRUE(j["irregular_nodes"].contains("5"));
    EXPECT_TRUE(j.contains("merged_singularities"));
    EXPECT_TRUE(j.contains("peak_rss_mb"));

    const io::RawGeometry g = io::read(obj);
    EXPECT_EQ(g.faceCount(), 0u);
    EXPECT_EQ(g.report.pointElements, std::uint64_t(nodes));
    EXPECT_EQ(g.report.lineElements, std::uint64_t(arcs) + j["loops"].get<std::uint64_t>());
    const std::string text = test::readFile(obj);
    EXPECT_EQ(countLines(text, "g arc_"), std::size_t(arcs));
    EXPECT_EQ(countLines(text, "g loop_"), j["loops"].get<std::size_t>());
    EXPECT_EQ(countLines(text, "o "), 3u);
    return j;
}

} // namespace

// Open surfaces (thesis 5.3, 6.3) on the mesh domain: the tube gets a loop round it and a
// boundary-to-boundary curve along it (an open polyline in the OBJ), one patch with a boundary
// node on each end; the full pipeline embeds it without folds, and its quad mesh keeps the two
// boundary loops. `--domain auto` closes holes instead, and an open tube encloses nothing: one
// line that names the mesh domain.
TEST(LayoutCli, OpenCylinderGetsALoopAndABoundaryCurveAndAQuadMesh)
{
    const std::string dir = test::tempDir();
    const std::string tube = dir + "/tube.obj", obj = dir + "/tube_layout.obj";
    io::writeObj(tube, test::makeCylinder(1.0, 2.0, 48, 24));
    const auto r = test::runCliTimed(
        {"layout", tube, "--domain", "mesh", "--stage", "connectivity", "-o", obj, "--json", "--quiet"}, 120, dir);
    const nlohmann::json j = expectValidLayout(tube, obj, r);
    EXPECT_EQ(j["boundary_loops"], 2);
    EXPECT_EQ(j["loops"], 2);
    EXPECT_EQ(j["curves"], 1);
    EXPECT_EQ(j["patches"], 1);
    EXPECT_EQ(j["boundary_nodes"], 2);
    EXPECT_EQ(j["boundary_arcs"], 2);
    EXPECT_EQ(j["euler_characteristic"], 0);
    EXPECT_EQ(j["boundary_node_valences"]["3"], 2); // each end: a self-arc along it and the arc across
    // One loop polyline closes (its last index repeats its first), the curve's does not.
    std::istringstream in(test::readFile(obj));
    std::string line;
    bool inLoops = false;
    int closed = 0, open = 0;
    while (std::getline(in, line)) {
        if (line.rfind("o ", 0) == 0) inLoops = line == "o loops";
        if (!inLoops || line.rfind("l ", 0) != 0) continue;
        std::istringstream ids(line.substr(2));
        std::vector<long> v;
        for (long x; ids >> x;) v.push_back(x);
        ASSERT_GE(v.size(), 3u);
        (v.front() == v.back() ? closed : open)++;
    }
    EXPECT_EQ(closed, 1);
    EXPECT_EQ(open, 1);

    const std::string quads = dir + "/tube_quads.obj";
    const auto full = test::runCliTimed(
        {"layout", tube, "--domain", "mesh", "-o", obj + ".full.obj", "--quads", quads, "--json", "--quiet"}, 120, dir);
    ASSERT_TRUE(full.status.exited && full.status.exitCode == 0) << test::describe(full.status) << ": " << full.err;
    const nlohmann::json jf = nlohmann::json::parse(full.out);
    EXPECT_EQ(jf["valid"], true);
    EXPECT_EQ(jf["folds"], 0);
    EXPECT_EQ(jf["arcs_along_boundary"], 2);
    const io::RawGeometry qm = io::read(quads);
    EXPECT_GT(qm.faceCount(), 0u);
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edgeUse;
    for (std::size_t f = 0; f < qm.faceCount(); ++f) {
        ASSERT_EQ(qm.faceDegree(f), 4u);
        const std::uint32_t* v = qm.faceBegin(f);
        for (int k = 0; k < 4; ++k) ++edgeUse[{std::min(v[k], v[(k + 1) % 4]), std::max(v[k], v[(k + 1) % 4])}];
    }
    std::size_t boundaryEdges = 0;
    for (const auto& [e, n] : edgeUse) {
        EXPECT_LE(n, 2);
        boundaryEdges += n == 1;
    }
    EXPECT_EQ(long(qm.vertexCount()) - long(edgeUse.size()) + long(qm.faceCount()), 0); // χ of the tube
    EXPECT_GT(boundaryEdges, 0u);

    const auto before = test::listDir(dir);
    const auto closing = test::runCliTimed({"layout", tube, "-o", obj + ".auto.obj"}, 120, dir);
    EXPECT_TRUE(closing.status.exited && closing.status.exitCode == 3) << test::describe(closing.status) << ": " << closing.err;
    EXPECT_EQ(std::count(closing.err.begin(), closing.err.end(), '\n'), 1) << closing.err;
    EXPECT_NE(closing.err.find("--domain mesh"), std::string::npos) << closing.err;
    EXPECT_EQ(test::listDir(dir), before);
}

TEST(LayoutCli, CubeGivesSixPatchesAndEightValence3Nodes)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/cube.obj", obj = dir + "/cube_layout.obj", png = dir + "/cube_layout.png";
    io::writeObj(cube, test::makeCube(8));
    const auto r = test::runCliTimed({"layout", cube, "--stage", "connectivity", "--align-features", "45", "-o", obj,
                                      "--json", "--quiet", "--preview", png},
                                     120, dir);
    const nlohmann::json j = expectValidLayout(cube, obj, r);
    EXPECT_EQ(j["loops"], 3);
    EXPECT_EQ(j["nodes"], 8);
    EXPECT_EQ(j["arcs"], 12);
    EXPECT_EQ(j["patches"], 6);
    EXPECT_EQ(j["irregular_nodes"]["3"], 8);
    EXPECT_EQ(j["irregular_nodes"]["5"], 0);
    EXPECT_EQ(j["merged_singularities"], 0);
    EXPECT_EQ(j["refinements"], 0);
    // --align-features also keeps the loops off the edges' lifts (thesis 5.3): 12 edges of 8
    // mesh edges each, one curve on M2 per cube edge, none crossed.
    EXPECT_EQ(j["feature_edges"], 96);
    EXPECT_EQ(j["feature_curves"], 12);
    EXPECT_EQ(j["unaligned_feature_edges"], 0);
    EXPECT_EQ(j["feature_crossings"], 0);
    EXPECT_FALSE(j.contains("extra_loops")); // only with --extra-loops
    const std::string image = test::readFile(png);
    ASSERT_GT(image.size(), 8u);
    EXPECT_EQ(image.substr(1, 3), "PNG");
    // Node points sit on the cube's corners (the singularities), within one grid step.
    const io::RawGeometry g = io::read(obj);
    const std::string text = test::readFile(obj);
    std::istringstream in(text);
    std::string line;
    std::size_t corners = 0;
    while (std::getline(in, line)) {
        if (line.rfind("p ", 0) != 0) continue;
        const auto& p = g.positions[std::stoul(line.substr(2)) - 1];
        corners += std::abs(std::abs(p[0]) - 1) < 0.25 && std::abs(std::abs(p[1]) - 1) < 0.25 &&
                   std::abs(std::abs(p[2]) - 1) < 0.25;
    }
    EXPECT_EQ(corners, 8u);
}

TEST(LayoutCli, TorusWithoutSingularitiesGivesARegularLayout)
{
    const std::string dir = test::tempDir();
    const std::string torus = writeTorusOff(dir + "/torus.off", 48, 24), obj = dir + "/torus_layout.obj";
    const auto r = test::runCliTimed(
        {"layout", torus, "--stage", "connectivity", "--anisotropy", "0.1", "-o", obj, "--json", "--quiet"}, 120, dir);
    const nlohmann::json j = expectValidLayout(torus, obj, r);
    EXPECT_EQ(j["singularities"], 0);
    EXPECT_GE(j["loops"], 2); // a meridian and a longitude at least
    EXPECT_EQ(j["irregular_nodes"]["3"], 0);
    EXPECT_EQ(j["irregular_nodes"]["5"], 0);
}

TEST(LayoutCli, CoarseJointIsRefinedIntoAValidLayout)
{
    const std::string data = test::sharedDataDir();
    if (data.empty()) return;
    const std::string dir = test::tempDir(), input = data + "/clean/joint.off", obj = dir + "/joint_layout.obj";
    const auto r = test::runCliTimed({"layout", input, "--stage", "connectivity", "-o", obj, "--json", "--quiet"}, 300, dir);
    const nlohmann::json j = expectValidLayout(input, obj, r);
    EXPECT_GE(j["refinements"], 1);
    EXPECT_EQ(j["euler_characteristic"], -2);
    // Without refinement the same run gives no layout, and says why.
    const auto r0 = test::runCliTimed(
        {"layout", input, "--stage", "connectivity", "--max-refinements", "0", "-o", obj, "--json", "--quiet"}, 300, dir);
    ASSERT_EQ(r0.status.exitCode, 0) << r0.err;
    const nlohmann::json j0 = nlohmann::json::parse(r0.out);
    EXPECT_EQ(j0["valid"], false);
    EXPECT_FALSE(j0.value("invalid_reason", "").empty());
}

/// --layouts (default 2): where the first layout's map folds, a second layout (loops kept off
/// each other's edges) is embedded and kept if it folds less. 3holes with --norm-ratio 3 folds
/// one face in its first layout and none in the second.
TEST(LayoutCli, ASecondLayoutIsKeptWhereTheFirstOnesMapFolds)
{
    const std::string data = test::sharedDataDir();
    if (data.empty()) return;
    const std::string dir = test::tempDir(), input = data + "/clean/3holes.off", obj = dir + "/3holes_layout.obj";
    const auto r = test::runCliTimed({"layout", input, "--norm-ratio", "3", "-o", obj, "--json", "--quiet"}, 300, dir);
    const nlohmann::json j = expectValidLayout(input, obj, r);
    EXPECT_EQ(j["layouts_embedded"], 2); // the first map folded
    EXPECT_EQ(j["along_loop_factor"], 2.0);
    EXPECT_EQ(j["folds"], 0);
    EXPECT_EQ(j["refinements"], 0);
}

/// Without --stage the pipeline runs to stage 3: on the cube the constrained parameterisation
/// is the unfolded cube (conformal, no folds), written as per-corner texture coordinates.
TEST(LayoutCli, DefaultStageParameterisesTheLayout)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/cube8.obj", obj = dir + "/cube8_layout.obj", param = dir + "/cube8_param.obj";
    io::writeObj(cube, test::makeCube(8));
    const auto r = test::runCliTimed(
        {"layout", cube, "--align-features", "45", "-o", obj, "--param", param, "--json", "--quiet"}, 120, dir);
    const nlohmann::json j = expectValidLayout(cube, obj, r);
    EXPECT_EQ(j["stage"], "embedding");
    EXPECT_EQ(j["patches"], 6);
    EXPECT_EQ(j["folds"], 0);
    EXPECT_EQ(j["constrained_arcs"], 12);
    EXPECT_NEAR(j["E_confor"].get<double>(), 2.0, 1e-4);
    EXPECT_LT(j["E_final_per_area"].get<double>(), 1e-6);
    for (const char* k : {"E_init", "E_final", "E_seamless", "E_angle_deg", "E_planar", "surface_area"})
        EXPECT_TRUE(j.contains(k)) << k;
    for (const char* k : {"guiding_field", "embedding", "base_complex"}) EXPECT_TRUE(j["seconds"].contains(k)) << k;
    // The base complex traced from the map is the layout (6.4.2), and the OBJ's arcs are its
    // iso-lines: the cube's edges, straight from corner to corner.
    EXPECT_EQ(j["base_complex_matches"], true);
    EXPECT_EQ(j["traced_arcs"], 12);
    EXPECT_EQ(j["failed_traces"], 0);
    EXPECT_EQ(j["cone_defects"], 0);
    const std::string text = test::readFile(obj);
    std::size_t isoLines = 0;
    for (std::size_t at = 0; (at = text.find(" iso-line\n", at)) != std::string::npos; ++at) ++isoLines;
    EXPECT_EQ(isoLines, 12u);
    const io::RawGeometry g = io::read(param);
    EXPECT_EQ(g.faceCount(), 6u * 8 * 8 * 2);
    EXPECT_EQ(countLines(test::readFile(param), "vt "), 3 * g.faceCount());
}

TEST(LayoutCli, UnknownStageAndParamWithoutEmbeddingExitTwo)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/small_cube.obj", obj = dir + "/bad_stage.obj";
    io::writeObj(cube, test::makeCube(2));
    for (const std::vector<std::string>& extra :
         {std::vector<std::string>{"--stage", "quads"},
          std::vector<std::string>{"--stage", "connectivity", "--param", dir + "/p.obj"},
          std::vector<std::string>{"--param", dir + "/p.vtk"}, std::vector<std::string>{"--quads", dir + "/q.ply"}}) {
        std::vector<std::string> args{"layout", cube, "-o", obj};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto r = test::runCliTimed(args, 60, dir);
        EXPECT_TRUE(r.status.exited && r.status.exitCode == 2) << test::describe(r.status) << " " << extra[0];
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_TRUE(test::readFile(obj).empty());
    }
}

/// Tiny point sets, soups and open meshes: with --domain mesh each is refused for what it is;
/// on the point domain (auto) each is too small or open to be a closed surface. Both ways:
/// exit 3, one line naming the file, no output.
TEST(LayoutCli, PointsAndSoupsExitThreeWithOneLineAndNoOutput)
{
    const std::string dir = test::tempDir();
    struct Case {
        std::string name, content, mentions; // `mentions`: the --domain mesh refusal
        std::string stage = "connectivity";
    };
    const std::vector<Case> cases = {
        {"cloud.xyz", "0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n", "point set"},
        // Degenerate point sets: collinear, and five copies of one point.
        {"line.xyz", "0 0 0\n1 0 0\n2 0 0\n3 0 0\n4 0 0\n", "point set"},
        {"same.xyz", "1 2 3\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n", "point set"},
        // Two triangles that do not share their common corners' vertices.
        {"soup.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 4 6 5\n", "soup"},
        // Three triangles on one edge.
        {"fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 2 1 4\nf 1 2 5\n", "soup"},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const std::string in = test::writeTempFile(c.name, c.content);
        const std::string out = dir + "/" + c.name + ".layout.obj";
        for (const char* domain : {"mesh", "auto"}) {
            SCOPED_TRACE(domain);
            const auto before = test::listDir(dir);
            const auto r = test::runCliTimed(
                {"layout", in, "--stage", c.stage, "--domain", domain, "-o", out, "--preview", out + ".png"}, 60, dir);
            EXPECT_TRUE(r.status.exited && r.status.exitCode == 3) << test::describe(r.status) << ": " << r.err;
            EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
            EXPECT_NE(r.err.find(in), std::string::npos) << r.err;
            EXPECT_NE(r.err.find(std::string(domain) == "mesh" ? c.mentions : "point domain"), std::string::npos)
                << r.err;
            EXPECT_EQ(test::listDir(dir), before); // neither the OBJ nor the PNG nor a temporary file
        }
    }
}

TEST(LayoutCli, OneAndTwoThreadsGiveByteIdenticalLayoutParameterisationAndQuads)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/cube.obj";
    io::writeObj(cube, test::makeCube(8));
    const std::string torus = writeTorusOff(dir + "/torus.off", 48, 24);
    std::vector<std::vector<std::string>> inputs = {{cube, "--align-features", "45"}, {torus, "--anisotropy", "0.1"}};
    const std::string data = test::sharedDataDir();
    if (!data.empty()) inputs.push_back({data + "/clean/joint.off"}); // refined, many parallel propagations
    for (const auto& input : inputs) {
        SCOPED_TRACE(input[0]);
        std::string first, firstParam, firstQuads;
        for (const char* threads : {"1", "2"}) {
            const std::string obj = dir + "/threads" + threads + ".obj", param = dir + "/param" + threads + ".obj";
            std::vector<std::string> args = {"--threads", threads, "layout"};
            args.insert(args.end(), input.begin(), input.end());
            const std::string quads = dir + "/quads" + threads + ".obj";
            for (const char* a : {"--param", param.c_str(), "--quads", quads.c_str(), "--quiet", "-o"}) args.push_back(a);
            args.push_back(obj);
            const auto r = test::runCliTimed(args, 300, dir);
            ASSERT_TRUE(r.status.exited && r.status.exitCode == 0) << test::describe(r.status) << ": " << r.err;
            const std::string bytes = test::readFile(obj), paramBytes = test::readFile(param), quadBytes = test::readFile(quads);
            ASSERT_FALSE(bytes.empty());
            ASSERT_FALSE(paramBytes.empty());
            ASSERT_FALSE(quadBytes.empty());
            if (first.empty()) first = bytes, firstParam = paramBytes, firstQuads = quadBytes;
            else {
                EXPECT_TRUE(bytes == first) << "--threads " << threads << " changed the layout";
                EXPECT_TRUE(paramBytes == firstParam) << "--threads " << threads << " changed the parameterisation";
                EXPECT_TRUE(quadBytes == firstQuads) << "--threads " << threads << " changed the quad mesh";
            }
        }
    }
}

/// `--quads`: the cube's 6 patches as 8 × 8 quads each (edge 1/4 of the side 2), an OBJ of
/// quads only that reopens with χ = 2 and one group per patch; other extensions exit 2.
TEST(LayoutCli, QuadsWritesAConformingQuadMesh)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/cubeq.obj", obj = dir + "/cubeq_layout.obj", quads = dir + "/cubeq_quads.obj";
    io::writeObj(cube, test::makeCube(8));
    const auto r = test::runCliTimed({"layout", cube, "--align-features", "45", "-o", obj, "--quads", quads,
                                      "--quad-size", "0.25", "--json", "--quiet"},
                                     120, dir);
    const nlohmann::json j = expectValidLayout(cube, obj, r);
    EXPECT_EQ(j["quads"], 6 * 64);
    EXPECT_EQ(j["flipped_quads"], 0);
    EXPECT_EQ(j["degenerate_quads"], 0);
    EXPECT_EQ(j["patches_from_parameterisation"], 6);
    EXPECT_DOUBLE_EQ(j["quad_size"].get<double>(), 0.25);
    EXPECT_EQ(j["quad_mesh"], quads);
    EXPECT_TRUE(j["seconds"].contains("extraction"));
    const io::RawGeometry g = io::read(quads);
    ASSERT_EQ(g.faceCount(), 6u * 64);
    for (std::size_t f = 0; f < g.faceCount(); ++f) ASSERT_EQ(g.faceDegree(f), 4u);
    EXPECT_EQ(eulerOf(g), 2);
    EXPECT_EQ(countLines(test::readFile(quads), "g patch_"), 6u);

    // --integer-sizes with q = 0.3: all 12 arcs (length 2 = 6.67 q) are held at 7 q in the map,
    // which stays fold-free and traces back to the layout; the counts read from the map's
    // charts are 7 x 7 per side (on the cube the same as from the surface lengths).
    const auto ri = test::runCliTimed({"layout", cube, "--align-features", "45", "-o", obj, "--quads", quads,
                                       "--quad-size", "0.3", "--integer-sizes", "--json", "--quiet"},
                                      120, dir);
    const nlohmann::json ji = expectValidLayout(cube, obj, ri);
    EXPECT_EQ(ji["integer_arcs"], 12);
    EXPECT_EQ(ji["quads"], 6 * 49);
    EXPECT_EQ(ji["folds"], 0);
    EXPECT_EQ(ji["base_complex_matches"], true);

    const auto bad = test::runCliTimed({"layout", cube, "-o", obj, "--quads", dir + "/q.ply"}, 60, dir);
    EXPECT_TRUE(bad.status.exited && bad.status.exitCode == 2) << test::describe(bad.status);
}

/// `--param P.ply`: per vertex its patch and (u, v) ∈ [0, 1]² in it. On the cube every vertex
/// gets one of the 6 patches; the vertices of a patch lie on one side (one coordinate ±1), and
/// (u, v) are its other two coordinates mapped affinely onto [0, 1]² (lattice multiples of 1/8).
TEST(LayoutCli, ParamPlyGivesEveryVertexItsPatchAndCoordinates)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/cubep.obj", obj = dir + "/cubep_layout.obj", ply = dir + "/cubep_param.ply";
    io::writeObj(cube, test::makeCube(8));
    const auto r = test::runCliTimed({"layout", cube, "--align-features", "45", "-o", obj, "--param", ply, "--quiet"}, 120, dir);
    ASSERT_TRUE(r.status.exited && r.status.exitCode == 0) << test::describe(r.status) << ": " << r.err;
    const io::RawGeometry g = io::read(ply);
    const auto patch = io::readPlyVertexScalar(ply, "patch"), u = io::readPlyVertexScalar(ply, "u"),
               v = io::readPlyVertexScalar(ply, "v");
    ASSERT_EQ(patch.values.size(), g.vertexCount());
    std::map<int, std::vector<std::size_t>> byPatch;
    std::size_t withUV = 0;
    for (std::size_t i = 0; i < g.vertexCount(); ++i) {
        ASSERT_GE(patch.values[i], 0.0) << "vertex " << i;
        byPatch[int(patch.values[i])].push_back(i);
        if (u.values[i] < 0) continue;
        ++withUV;
        EXPECT_LE(u.values[i], 1.0);
        EXPECT_LE(v.values[i], 1.0);
        EXPECT_NEAR(u.values[i] * 8, std::round(u.values[i] * 8), 1e-4);
        EXPECT_NEAR(v.values[i] * 8, std::round(v.values[i] * 8), 1e-4);
    }
    EXPECT_EQ(byPatch.size(), 6u);
    EXPECT_EQ(withUV, g.vertexCount()); // from the patch charts, and along the arcs from the quad grids
    for (const auto& [p, vs] : byPatch) {
        int axis = -1;
        for (int k = 0; k < 3 && axis < 0; ++k) {
            bool all = true;
            for (std::size_t i : vs) all = all && std::abs(std::abs(g.positions[i][std::size_t(k)]) - 1) < 1e-9 &&
                                           g.positions[i][std::size_t(k)] * g.positions[vs[0]][std::size_t(k)] > 0;
            if (all) axis = k;
        }
        EXPECT_GE(axis, 0) << "patch " << p << " is not on one side";
    }
}

/// Stage 2's homotopy-basis indicators (thesis 5.2.2) against shortest paths only
/// (`--shortest-indicators-only`): on joint (genus 2) both layouts are valid, and the pairs that
/// are close only around a handle are separated by fewer loops with the basis: fewer patches.
TEST(LayoutCli, HomotopyIndicatorsGiveJointASimplerLayout)
{
    const std::string data = test::sharedDataDir();
    if (data.empty()) return;
    const std::string dir = test::tempDir(), input = data + "/clean/joint.off", obj = dir + "/joint_layout.obj";
    std::vector<long> patches;
    for (const bool basis : {true, false}) {
        std::vector<std::string> args = {"layout", input, "--stage", "connectivity", "-o", obj, "--json", "--quiet"};
        if (!basis) args.push_back("--shortest-indicators-only");
        const auto r = test::runCliTimed(args, 300, dir);
        const nlohmann::json j = expectValidLayout(input, obj, r);
        if (j.is_null()) return;
        EXPECT_EQ(j["euler_characteristic"], -2);
        patches.push_back(j["patches"].get<long>());
    }
    EXPECT_LT(patches[0], patches[1]);
}

/// --memory-budget bounds stage 2: a budget below its estimate is refused after stage 1, before
/// the coverings are built (exit 2, one line naming the option and what it needs, no output);
/// a budget above the stated need lets the run finish with its peak inside it.
TEST(LayoutCli, MemoryBudgetRefusesStageTwoBeforeBuildingAndBoundsThePeak)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/cube.obj", obj = dir + "/cube_layout.obj";
    io::writeObj(cube, test::makeCube(24)); // 6912 faces: about 108 MiB of loop search estimated
    const auto before = test::listDir(dir);
    const auto small = test::runCliTimed(
        {"layout", cube, "--stage", "connectivity", "-o", obj, "--json", "--quiet", "--memory-budget", "120M"}, 120, dir);
    ASSERT_TRUE(small.status.exited) << test::describe(small.status);
    EXPECT_EQ(small.status.exitCode, 2) << small.err;
    EXPECT_EQ(std::count(small.err.begin(), small.err.end(), '\n'), 1) << small.err;
    EXPECT_NE(small.err.find("--memory-budget"), std::string::npos) << small.err;
    EXPECT_NE(small.err.find("6912 faces"), std::string::npos) << small.err;
    EXPECT_EQ(test::listDir(dir), before); // no OBJ, no temporary file
    // "stage 2 needs at least <size>": 1.5 times that is enough, and the peak stays inside it.
    // Not under ASan: its shadow memory inflates the peak the estimate starts from.
    if (test::kAddressSanitizer) GTEST_SKIP() << "peak resident size under AddressSanitizer";
    const std::size_t at = small.err.find("needs at least ");
    ASSERT_NE(at, std::string::npos) << small.err;
    const std::string need = small.err.substr(at + 15, small.err.find(' ', at + 15) - at - 15);
    const double needMiB = std::stod(need) * (need.back() == 'G' ? 1024 : 1);
    ASSERT_EQ(need.back() == 'G' || need.back() == 'M', true) << need;
    const std::string budget = std::to_string(int(needMiB * 1.5)) + "M";
    const auto r = test::runCliTimed(
        {"layout", cube, "--stage", "connectivity", "-o", obj, "--json", "--quiet", "--memory-budget", budget}, 120, dir);
    const nlohmann::json j = expectValidLayout(cube, obj, r);
    EXPECT_EQ(j["patches"], 6);
    EXPECT_LE(j["peak_rss_mb"].get<double>(), needMiB * 1.5);
}

namespace {

/// The node points of a layout OBJ, by node id, as printed (`# node I …` then its `v` line).
std::map<std::uint32_t, std::string> nodeLines(const std::string& obj)
{
    std::istringstream in(test::readFile(obj));
    std::map<std::uint32_t, std::string> out;
    std::string line;
    long node = -1;
    while (std::getline(in, line)) {
        if (line.rfind("# node ", 0) == 0) node = std::stol(line.substr(7));
        else if (node >= 0 && line.rfind("v ", 0) == 0) out[std::uint32_t(node)] = line, node = -1;
    }
    return out;
}

/// A tube of 32 × 30 segments as an OBJ in @p dir: stage 2 puts its two boundary nodes a third
/// of a turn apart and node optimisation slides both along the boundary (see
/// LayoutBoundaryEmbedding.BoundaryNodesSlideAlongTheBoundary), so a held node shows.
std::string writeSlidingTube(const std::string& dir)
{
    const std::string tube = dir + "/sliding_tube.obj";
    io::writeObj(tube, test::makeCylinder(1, 3, 32, 30));
    return tube;
}

} // namespace

/// --fix-nodes (thesis 6.5.2): the point nearest to a stage-2 node holds it there, while the
/// other node still moves; the JSON counts the held nodes (0 without the option).
TEST(LayoutCli, FixNodesHoldsTheNodeNearestToEachPoint)
{
    const std::string dir = test::tempDir() + "/fix_nodes";
    std::filesystem::create_directories(dir);
    const std::string tube = writeSlidingTube(dir);
    const std::string stage2 = dir + "/stage2.obj", free = dir + "/free.obj", held = dir + "/held.obj";
    const auto r2 = test::runCliTimed({"layout", tube, "--domain", "mesh", "--stage", "connectivity", "-o", stage2,
                                       "--json", "--quiet"}, 60, dir);
    ASSERT_EQ(r2.status.exitCode, 0) << r2.err;
    const auto rf = test::runCliTimed({"layout", tube, "--domain", "mesh", "-o", free, "--json", "--quiet"}, 60, dir);
    ASSERT_EQ(rf.status.exitCode, 0) << rf.err;
    const nlohmann::json jf = nlohmann::json::parse(rf.out);
    EXPECT_EQ(jf["fixed_nodes"], 0);
    const auto before = nodeLines(stage2), moved = nodeLines(free);
    ASSERT_EQ(before.size(), 2u);
    ASSERT_NE(moved.at(0), before.at(0)) << "node optimisation kept node 0: the case is not exercised";
    ASSERT_NE(moved.at(1), before.at(1)) << "node optimisation kept node 1: the case is not exercised";

    // Node 0's stage-2 point, a little off (the nearest node is picked), with a comment and a
    // blank line the reader skips.
    double x = 0, y = 0, z = 0;
    ASSERT_EQ(std::sscanf(before.at(0).c_str(), "v %lf %lf %lf", &x, &y, &z), 3);
    char point[128];
    std::snprintf(point, sizeof point, "%.9g %.9g %.9g", x + 0.01, y - 0.01, z + 0.01);
    const std::string fix = dir + "/fix.txt";
    {
        std::FILE* f = std::fopen(fix.c_str(), "wb");
        std::fprintf(f, "# hold the first node\n\n  %s\r\n", point);
        std::fclose(f);
    }
    const auto rh = test::runCliTimed(
        {"layout", tube, "--domain", "mesh", "-o", held, "--fix-nodes", fix, "--json", "--quiet"}, 60, dir);
    ASSERT_EQ(rh.status.exitCode, 0) << rh.err;
    const nlohmann::json jh = nlohmann::json::parse(rh.out);
    EXPECT_EQ(jh["fixed_nodes"], 1);
    const auto after = nodeLines(held);
    EXPECT_EQ(after.at(0), before.at(0));
    EXPECT_NE(after.at(1), before.at(1)); // the other node is still optimised
    EXPECT_GT(jh["node_moves"].get<int>(), 0);
}

namespace {

/// Runs the full pipeline on @p tube with a --fix-nodes file of @p content: exit 3, one line
/// naming the file and @p mentions, and nothing written to @p dir (no layout, no quad mesh, no
/// temporary file).
void expectRefusedFixFile(const std::string& tube, const std::string& dir, const std::string& name,
                          const std::string& content, const std::string& mentions)
{
    SCOPED_TRACE(name);
    const std::string fix = dir + "/" + name;
    {
        std::FILE* f = std::fopen(fix.c_str(), "wb");
        std::fwrite(content.data(), 1, content.size(), f);
        std::fclose(f);
    }
    const auto listing = test::listDir(dir);
    const auto r = test::runCliTimed({"layout", tube, "--domain", "mesh", "-o", dir + "/out.obj", "--quads",
                                      dir + "/q.obj", "--fix-nodes", fix, "--quiet"}, 60, dir);
    EXPECT_TRUE(r.status.exited && r.status.exitCode == 3) << test::describe(r.status) << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(fix + ": " + mentions), std::string::npos) << r.err;
    EXPECT_EQ(test::listDir(dir), listing);
}

} // namespace

/// --fix-nodes files that are not one `x y z` per line: exit 3 before any work, one line with
/// the file and the line at fault, nothing written.
TEST(LayoutCli, BadFixNodesFilesExitThreeWithOneLineAndNoOutput)
{
    const std::string dir = test::tempDir() + "/bad_fix_nodes";
    std::filesystem::create_directories(dir);
    const std::string tube = writeSlidingTube(dir);
    expectRefusedFixFile(tube, dir, "short.txt", "0 0 0\n1 2\n", "line 2: 2 numbers");
    expectRefusedFixFile(tube, dir, "word.txt", "# a comment\n1 x 2\n", "line 2: 'x' is not a number");
    expectRefusedFixFile(tube, dir, "trailing.txt", "1 2 3 4\n", "line 1: more than three numbers");
    expectRefusedFixFile(tube, dir, "nan.txt", "\n0 0 nan\n", "line 2: 'nan' is not a finite number");
    expectRefusedFixFile(tube, dir, "overflow.txt", "1e999 0 0\n", "line 1: '1e999' is not a finite number");
    expectRefusedFixFile(tube, dir, "empty.txt", "", "no points");
    expectRefusedFixFile(tube, dir, "comments.txt", "# nothing here\n\n   \n", "no points");
    const auto missing = test::runCliTimed(
        {"layout", tube, "--domain", "mesh", "-o", dir + "/out.obj", "--fix-nodes", dir + "/none.txt", "--quiet"}, 60, dir);
    EXPECT_EQ(missing.status.exitCode, 3) << missing.err;
    EXPECT_NE(missing.err.find(dir + "/none.txt: cannot open"), std::string::npos) << missing.err;
    EXPECT_TRUE(test::readFile(dir + "/out.obj").empty());
}

/// Two points that pick the same stage-2 node are refused once stage 2 knows the nodes (exit 3,
/// nothing written); without stage 3 the option is a usage error (exit 2), as --param is.
TEST(LayoutCli, FixNodesPickingANodeTwiceOrWithoutStage3IsRefused)
{
    const std::string dir = test::tempDir() + "/twice_fix_nodes";
    std::filesystem::create_directories(dir);
    const std::string tube = writeSlidingTube(dir);
    const std::string stage2 = dir + "/stage2.obj";
    const auto r2 = test::runCliTimed({"layout", tube, "--domain", "mesh", "--stage", "connectivity", "-o", stage2,
                                       "--quiet"}, 60, dir);
    ASSERT_EQ(r2.status.exitCode, 0) << r2.err;
    const std::string node0 = nodeLines(stage2).at(0).substr(2); // "x y z" of node 0
    expectRefusedFixFile(tube, dir, "same_node.txt", node0 + "\n# the same point again\n" + node0 + "\n",
                         "lines 1 and 3 pick the same layout node 0");

    const std::string fix = dir + "/good.txt";
    {
        std::FILE* f = std::fopen(fix.c_str(), "wb");
        std::fprintf(f, "%s\n", node0.c_str());
        std::fclose(f);
    }
    const auto listing = test::listDir(dir);
    const auto usage = test::runCliTimed({"layout", tube, "--domain", "mesh", "--stage", "connectivity", "-o",
                                          dir + "/out.obj", "--fix-nodes", fix}, 60, dir);
    EXPECT_TRUE(usage.status.exited && usage.status.exitCode == 2) << test::describe(usage.status) << ": " << usage.err;
    EXPECT_EQ(std::count(usage.err.begin(), usage.err.end(), '\n'), 1) << usage.err;
    EXPECT_NE(usage.err.find("--fix-nodes"), std::string::npos) << usage.err;
    EXPECT_EQ(test::listDir(dir), listing);
}
