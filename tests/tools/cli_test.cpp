// SPDX-License-Identifier: MPL-2.0
/// @file cli_test.cpp
/// @brief The command-line contract (CLI.md): help and version, exit codes, one-line errors,
/// JSON output, atomic outputs, and the demo's self-generated example.
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;
using quadcrust::test::readFile;
using quadcrust::test::runCli;
using quadcrust::test::tempDir;
using quadcrust::test::writeTempFile;

namespace {

std::size_t lineCount(const std::string& s) { return std::count(s.begin(), s.end(), '\n'); }

/// Asserts the one-line error contract for an input error.
void expectInputError(const std::vector<std::string>& args, const std::string& mustMention)
{
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_EQ(lineCount(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("quadcrust: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(mustMention), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
}

const char* kCube = "OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                    "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";

} // namespace

TEST(Cli, VersionAndHelp)
{
    auto r = runCli({"--version"});
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_NE(r.out.find("0."), std::string::npos) << r.out;
    r = runCli({"--help"});
    EXPECT_EQ(r.exitCode, 0);
    EXPECT_NE(r.out.find("info"), std::string::npos);
    EXPECT_NE(r.out.find("demo"), std::string::npos);
    for (const char* cmd : {"info", "demo", "voxelize", "distance", "field"}) {
        r = runCli({cmd, "--help"});
        EXPECT_EQ(r.exitCode, 0) << cmd;
        EXPECT_NE(r.out.find("Example"), std::string::npos) << cmd << ": " << r.out;
    }
}

TEST(Cli, UsageErrorsExitTwo)
{
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{}, {"no-such-command"}, {"info"}, {"info", "a.off", "--bogus"},
          {"info", "a.off", "--threads", "0"}}) {
        const auto r = runCli(args);
        EXPECT_EQ(r.exitCode, 2) << (args.empty() ? "" : args[0]) << ": " << r.err;
        EXPECT_EQ(lineCount(r.err), 1u) << r.err;
        EXPECT_EQ(r.err.rfind("quadcrust: error: ", 0), 0u) << r.err;
    }
}

TEST(Cli, InputErrorsExitThreeWithOneLine)
{
    expectInputError({"info", tempDir() + "/does-not-exist.ply"}, "does-not-exist.ply");
    expectInputError({"info", writeTempFile("empty.obj", "")}, "empty.obj");
    expectInputError({"info", writeTempFile("garbage.ply", std::string("\x01\x02\x03\x00\xff", 5))},
                     "garbage.ply");
    expectInputError({"info", writeTempFile("bad.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n")},
                     "bad.off");
    expectInputError({"info", writeTempFile("huge.ply", "ply\nformat binary_little_endian 1.0\n"
                                                        "element vertex 1000000000000\nproperty float x\n"
                                                        "property float y\nproperty float z\nend_header\n")},
                     "huge.ply");
    expectInputError({"info", writeTempFile("nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n")},
                     "nan.obj");
    expectInputError({"info", writeTempFile("model.unknownext", "hello world\n")}, "model.unknownext");
    expectInputError({"info", tempDir()}, tempDir());
}

TEST(Cli, InfoJsonOnACube)
{
    const std::string path = writeTempFile("cube.off", kCube);
    const auto r = runCli({"info", path, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["kind"], "mesh");
    EXPECT_EQ(j["vertices"], 8);
    EXPECT_EQ(j["faces"], 6);
    EXPECT_EQ(j["faces_by_degree"], json({{"4", 6}}));
    EXPECT_EQ(j["euler_characteristic"], 2);
    EXPECT_EQ(j["boundary_edges"], 0);
    EXPECT_EQ(j["inconsistent_edges"], 0);
    EXPECT_NEAR(j["diagonal"].get<double>(), std::sqrt(3.0), 1e-12);
    EXPECT_EQ(j["bbox"]["max"], json({1.0, 1.0, 1.0}));
    EXPECT_TRUE(j["seconds"].contains("read"));
    EXPECT_GT(j["peak_rss_mb"].get<double>(), 0.0);
    // Human-readable output names the kind; --quiet prints nothing on stderr.
    const auto h = runCli({"info", path, "--quiet"});
    EXPECT_EQ(h.exitCode, 0);
    EXPECT_NE(h.out.find("mesh"), std::string::npos);
    EXPECT_TRUE(h.err.empty()) << h.err;
}

TEST(Cli, PreviewIsAPngAndNoTempFileRemains)
{
    const std::string dir = tempDir() + "/preview";
    fs::create_directories(dir);
    const std::string path = writeTempFile("cube2.off", kCube);
    const auto r = runCli({"info", path, "--preview", dir + "/cube.png", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const std::string png = readFile(dir + "/cube.png");
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir)) {
        ++files;
        EXPECT_EQ(e.path().filename(), "cube.png");
    }
    EXPECT_EQ(files, 1u);
    // An unwritable preview target is a runtime failure (1) and leaves nothing behind.
    const auto bad = runCli({"info", path, "--preview", dir + "/missing/cube.png", "--quiet"});
    EXPECT_EQ(bad.exitCode, 1) << bad.err;
    EXPECT_FALSE(fs::exists(dir + "/missing"));
}

TEST(Cli, ThreadCountDoesNotChangeResults)
{
    const std::string path = writeTempFile("cube3.off", kCube);
    auto one = json::parse(runCli({"info", path, "--json", "--threads", "1"}).out);
    auto two = json::parse(runCli({"info", path, "--json", "--threads", "2"}).out);
    one.erase("seconds");
    one.erase("peak_rss_mb");
    two.erase("seconds");
    two.erase("peak_rss_mb");
    EXPECT_EQ(one, two);
}

// The demo damages a 96×48 torus on purpose; its statistics follow from what was done to it:
// 3 punched holes + 1 crack + 1 loose square = 5 boundary loops; 2 components; 8 duplicated faces;
// 24 unwelded crack vertices; 1 vertex left unused inside the 2×2 hole; 12 inconsistent edges
// around the flipped 3×3 block + 24 from the duplicated faces; Euler characteristic
// 0 (torus) − 3 (holes) − 1 (crack) + 1 (square) + 8 (duplicates add faces only) = 5.
TEST(Cli, DemoWritesItsExampleAndStatistics)
{
    const std::string dir = tempDir() + "/demo";
    const auto r = runCli({"demo", "-o", dir, "--json", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    for (const char* f : {"broken_torus.ply", "broken_torus.obj", "info.json", "broken_torus.png"})
        EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
    const json info = json::parse(readFile(dir + "/info.json"));
    EXPECT_EQ(info, j["model"]);
    EXPECT_EQ(info["faces"], 2 * 96 * 48 - 20 + 8 + 2);
    EXPECT_EQ(info["boundary_loops"], 5);
    EXPECT_EQ(info["components"], 2);
    EXPECT_EQ(info["duplicate_faces"], 8);
    EXPECT_EQ(info["duplicate_position_vertices"], 24);
    EXPECT_EQ(info["unreferenced_vertices"], 1);
    EXPECT_EQ(info["inconsistent_edges"], 36);
    EXPECT_EQ(info["euler_characteristic"], 5);
    EXPECT_EQ(info["kind"], "soup");
    EXPECT_TRUE(fs::exists(dir + "/broken_torus_crust.vdb"));
    EXPECT_GT(j["crust"]["bridge_cells"].get<std::uint64_t>(), 0u);
}
