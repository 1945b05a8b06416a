// SPDX-License-Identifier: MPL-2.0
/// @file voxelize_cli_test.cpp
/// @brief `quadcrust voxelize`: JSON counts, the .vdb it writes read back, gap bridging on a
/// model with known holes, thread-count independence, and the error contract.
#include "io/synthetic.h"
#include "io/write.h"
#include "tests/support/test_data.h"
#include "voxel/crust_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <string>

using nlohmann::json;
using quadcrust::test::runCli;
using quadcrust::test::tempDir;
using quadcrust::test::writeTempFile;

namespace {

std::string brokenTorusPly()
{
    static const std::string path = [] {
        auto g = quadcrust::io::makeTorus(1.0, 0.35, 96, 48);
        quadcrust::io::breakDemoModel(g, 96, 48);
        const std::string p = tempDir() + "/broken_torus.ply";
        quadcrust::io::writePly(p, g);
        return p;
    }();
    return path;
}

} // namespace

TEST(VoxelizeCli, CountsAndFileAgree)
{
    const std::string out = tempDir() + "/plain.vdb";
    const auto r = runCli({"voxelize", brokenTorusPly(), "--resolution", "64", "-o", out, "--json", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    for (const char* k : {"resolution", "voxel_size", "solid_cells", "bridge_cells", "nodes", "gamma",
                          "close_gaps", "tiles", "seconds", "peak_rss_mb"})
        EXPECT_TRUE(j.contains(k)) << k;
    for (const char* k : {"rasterise", "dilate", "erode", "write"}) EXPECT_TRUE(j["seconds"].contains(k)) << k;
    EXPECT_EQ(j["resolution"], 64);
    EXPECT_EQ(j["bridge_cells"], 0); // a mesh gets no gap closing unless asked
    EXPECT_EQ(j["gamma"], 0);
    // The torus (outer diameter 2.7) spans 64 cells; its surface is a 2-manifold, so the crust
    // has far more cells than a single layer of the 64×64 bounding square but far fewer than
    // the 64×64×17 bounding box.
    const auto solid = j["solid_cells"].get<std::uint64_t>();
    EXPECT_GT(solid, 64u * 64u);
    EXPECT_LT(solid, 64u * 64u * 17u);
    EXPECT_GT(j["nodes"].get<std::uint64_t>(), solid);
    const auto file = quadcrust::voxel::readCrustVdb(out);
    EXPECT_EQ(file.crust.solidCount(), solid);
    EXPECT_EQ(file.crust.bridgeCount(), 0u);
    EXPECT_EQ(file.info.resolution, 64);
}

TEST(VoxelizeCli, ClosesTheDemoHolesAndThreadsAgree)
{
    const std::string one = tempDir() + "/closed1.vdb", two = tempDir() + "/closed2.vdb";
    const auto r1 = runCli({"voxelize", brokenTorusPly(), "--resolution", "96", "--close-gaps", "5%",
                            "-o", one, "--json", "--quiet", "--threads", "1"});
    const auto r2 = runCli({"voxelize", brokenTorusPly(), "--resolution", "96", "--close-gaps", "5%",
                            "-o", two, "--json", "--quiet", "--threads", "2"});
    ASSERT_EQ(r1.exitCode, 0) << r1.err;
    ASSERT_EQ(r2.exitCode, 0) << r2.err;
    const json j1 = json::parse(r1.out), j2 = json::parse(r2.out);
    EXPECT_GT(j1["bridge_cells"].get<std::uint64_t>(), 0u); // the punched holes and the crack close
    EXPECT_GT(j1["gamma"].get<int>(), 0);
    for (const char* k : {"solid_cells", "bridge_cells", "nodes", "gamma", "close_gaps"})
        EXPECT_EQ(j1[k], j2[k]) << k;
    auto a = quadcrust::voxel::readCrustVdb(one).crust.cells();
    auto b = quadcrust::voxel::readCrustVdb(two).crust.cells();
    EXPECT_TRUE(a == b);
}

TEST(VoxelizeCli, ErrorContract)
{
    const std::string out = tempDir() + "/never.vdb";
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"voxelize", brokenTorusPly(), "-o", out, "--resolution", "0"},
          {"voxelize", brokenTorusPly(), "-o", out, "--close-gaps", "wide"},
          {"voxelize", brokenTorusPly(), "-o", out, "--resolution", "64", "--voxel-size", "0.1"},
          {"voxelize", brokenTorusPly()}}) {
        const auto r = runCli(args);
        EXPECT_EQ(r.exitCode, 2) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    const auto bad = runCli({"voxelize", writeTempFile("flat.off", "OFF\n1 0 0\n0 0 0\n"), "-o", out});
    EXPECT_EQ(bad.exitCode, 3) << bad.err;
    EXPECT_EQ(bad.err.rfind("quadcrust: error: ", 0), 0u) << bad.err;
    EXPECT_FALSE(std::ifstream(out).good()); // nothing written on failure
}
