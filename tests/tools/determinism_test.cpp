// SPDX-License-Identifier: MPL-2.0
/// @file determinism_test.cpp
/// @brief Issue [R] 5: the same command on the same shared model gives byte-identical outputs
/// with --threads 1 and --threads 2 (voxelize .vdb, distance on the mesh and on the crust .txt,
/// field .ply, layout and quad .obj).
///
/// The .vdb files differ in one field for a benign reason: OpenVDB writes a random UUID into
/// every archive header (io::Archive, 36 characters at byte 21, not settable), so two writes of
/// the same crust never match byte for byte; the checksum in quadcrust's trailer (the last 8
/// bytes, see crust_io.h) covers that UUID and so differs too. The test compares every other
/// byte, checks that the masked field is indeed a UUID, and compares the crusts read back through
/// readCrustVdb (which verifies each file's checksum).
#include "tests/support/test_data.h"
#include "tests/tools/cli_runner.h"
#include "voxel/crust_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using quadcrust::test::describe;
using quadcrust::test::readFile;
using quadcrust::test::runCliTimed;
using quadcrust::test::tempDir;

namespace {

/// Where OpenVDB's archive header keeps its random UUID: after the 8-byte magic number, three
/// uint32 versions and the has-grid-offsets byte.
constexpr std::size_t kUuidBegin = 21, kUuidEnd = 21 + 36;

/// A shared model's path, or "" (and a skip) when the shared data is missing.
std::string model(const std::string& rel)
{
    const char* env = std::getenv("QUADCRUST_DATA");
    const std::string dir = env && *env ? env : QUADCRUST_SHARED_DATA_FOR_TESTS;
    const std::string p = dir + "/" + rel;
    return fs::exists(p) ? p : std::string();
}

/// Runs @p args (with "{out}" replaced, and "{t}" in any argument by the thread count) once with
/// --threads 1 and once with --threads 2; returns the two output files' bytes.
std::pair<std::string, std::string> runTwice(const std::vector<std::string>& args, const std::string& ext)
{
    const std::string dir = tempDir() + "/determinism";
    fs::create_directories(dir);
    std::string bytes[2];
    for (int t = 1; t <= 2; ++t) {
        const std::string out = dir + "/" + args[0] + "_t" + std::to_string(t) + "." + ext;
        std::vector<std::string> a = {"--quiet", "--threads", std::to_string(t)};
        for (const auto& x : args) {
            std::string arg = x == "{out}" ? out : x;
            if (const auto at = arg.find("{t}"); at != std::string::npos) arg.replace(at, 3, std::to_string(t));
            a.push_back(arg);
        }
        const auto r = runCliTimed(a, 300, dir);
        EXPECT_TRUE(r.status.exited && r.status.exitCode == 0) << describe(r.status) << ": " << r.err;
        bytes[t - 1] = readFile(out);
        EXPECT_FALSE(bytes[t - 1].empty()) << out;
    }
    return {bytes[0], bytes[1]};
}

} // namespace

TEST(Determinism, VoxelizeVdbIsByteIdentical)
{
    // A closed genus-2 mesh with gap closing in small tiles (so tiles run in parallel), and a
    // point cloud with the automatic gap width.
    for (const auto& [rel, extra] : std::vector<std::pair<std::string, std::vector<std::string>>>{
             {"clean/eight.off", {"--resolution", "96", "--close-gaps", "3%", "--tile-size", "24"}},
             {"points/pcl_bunny.pcd", {"--resolution", "64", "--tile-size", "16"}}}) {
        const std::string in = model(rel);
        if (in.empty()) GTEST_SKIP() << rel << " not found: set QUADCRUST_DATA to the shared data folder";
        SCOPED_TRACE(rel);
        std::vector<std::string> args = {"voxelize", in, "-o", "{out}"};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto [one, two] = runTwice(args, "vdb");
        ASSERT_FALSE(one.empty());
        const std::string dir = tempDir() + "/determinism";
        const auto a = quadcrust::voxel::readCrustVdb(dir + "/voxelize_t1.vdb");
        const auto b = quadcrust::voxel::readCrustVdb(dir + "/voxelize_t2.vdb");
        EXPECT_GT(a.crust.solidCount(), 0u);
        EXPECT_EQ(a.crust.solidCount(), b.crust.solidCount());
        EXPECT_EQ(a.crust.bridgeCount(), b.crust.bridgeCount());
        EXPECT_TRUE(a.crust.cells() == b.crust.cells());
        ASSERT_EQ(one.size(), two.size());
        ASSERT_GT(one.size(), kUuidEnd);
        for (const std::string* f : {&one, &two}) {
            const std::string uuid = f->substr(kUuidBegin, kUuidEnd - kUuidBegin);
            for (std::size_t i : {8u, 13u, 18u, 23u}) EXPECT_EQ(uuid[i], '-') << uuid;
        }
        std::size_t differing = 0;
        for (std::size_t i = 0; i < one.size(); ++i)
            if (one[i] != two[i] && (i < kUuidBegin || i >= kUuidEnd) && i + 8 < one.size()) ++differing;
        EXPECT_EQ(differing, 0u) << "the .vdb files differ outside the archive UUID and its checksum";
    }
}

TEST(Determinism, DistanceTxtIsByteIdentical)
{
    const std::string in = model("clean/eight.off");
    if (in.empty()) GTEST_SKIP() << "clean/eight.off not found: set QUADCRUST_DATA to the shared data folder";
    for (const std::string method : {"stvd", "fmm", "lanthier"}) {
        SCOPED_TRACE(method);
        const auto [one, two] = runTwice({"distance", in, "--domain", "mesh", "--method", method, "--metric",
                                          "curvature:4", "--source-vertex", "7", "-o", "{out}"},
                                         "txt");
        EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 315); // one value per vertex
        EXPECT_TRUE(one == two) << method << ": distances differ between 1 and 2 threads";
    }
}

TEST(Determinism, CrustDistanceTxtIsByteIdentical)
{
    // The crust domain (the default): Fast Marching on projected nodes, with gap closing in tiles.
    const std::string in = model("clean/eight.off");
    if (in.empty()) GTEST_SKIP() << "clean/eight.off not found: set QUADCRUST_DATA to the shared data folder";
    const auto [one, two] = runTwice({"distance", in, "--resolution", "64", "--close-gaps", "2%", "--tile-size", "16",
                                      "--source-vertex", "7", "-o", "{out}"},
                                     "txt");
    EXPECT_EQ(std::count(one.begin(), one.end(), '\n'), 315);
    EXPECT_TRUE(one == two) << "crust distances differ between 1 and 2 threads";
}

TEST(Determinism, FieldPlyIsByteIdentical)
{
    for (const std::string rel : {"clean/bob_small.ply", "clean/eight.off"}) {
        const std::string in = model(rel);
        if (in.empty()) GTEST_SKIP() << rel << " not found: set QUADCRUST_DATA to the shared data folder";
        SCOPED_TRACE(rel);
        const auto [one, two] = runTwice({"field", in, "-o", "{out}"}, "ply");
        EXPECT_EQ(one.rfind("ply\n", 0), 0u);
        EXPECT_TRUE(one == two) << "field outputs differ between 1 and 2 threads";
    }
}

TEST(Determinism, LayoutAndQuadsAreByteIdentical)
{
    // fandisk: its fold-free solve is large enough for Ipopt's linear solver (MUMPS) to pick
    // METIS when left to choose, whose orderings differ from run to run; the fold count then
    // varied between identical runs (5, 6, 16, 27, 35 over five runs).
    const std::string in = model("clean/fandisk.off");
    if (in.empty()) GTEST_SKIP() << "clean/fandisk.off not found: set QUADCRUST_DATA to the shared data folder";
    const std::string quads = tempDir() + "/determinism/quads_t{t}.obj";
    const auto [one, two] = runTwice({"layout", in, "-o", "{out}", "--quads", quads}, "obj");
    EXPECT_NE(one.find("\nl "), std::string::npos) << "the layout has no arcs";
    EXPECT_TRUE(one == two) << "layouts differ between 1 and 2 threads";
    const std::string q1 = readFile(tempDir() + "/determinism/quads_t1.obj");
    EXPECT_NE(q1.find("\nf "), std::string::npos) << "the quad mesh has no faces";
    EXPECT_TRUE(q1 == readFile(tempDir() + "/determinism/quads_t2.obj")) << "quad meshes differ between 1 and 2 threads";
}
