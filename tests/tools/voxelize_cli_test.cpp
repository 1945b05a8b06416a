// SPDX-License-Identifier: MPL-2.0
/// @file voxelize_cli_test.cpp
/// @brief `quadcrust voxelize`: JSON counts, the .vdb it writes read back, gap bridging on a
/// model with known holes, thread-count independence, the error contract, `--memory-budget`
/// (the chosen tiles keep the measured peak RSS within the budget and give the untiled crust;
/// impossible budgets are refused before the build, with a minimum that suffices) and
/// `--preview` (pixel statistics: bridge colour present exactly when there are bridge cells).
#include "io/synthetic.h"
#include "io/write.h"
#include "tests/support/sanitizers.h"
#include "tests/support/test_data.h"
#include "voxel/crust_io.h"

#include "tools/memory_budget.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <png.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

using nlohmann::json;
using quadcrust::test::runCli;
using quadcrust::test::sharedDataDir;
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

// === --memory-budget

namespace {

// The bunny scan at 320³ with 2% gaps and no normals: gap closing is a large part of the peak,
// so a budget just below the untiled estimate must be met by tiling (measured on this machine:
// untiled estimate ~96 MiB, peak RSS ~82 MiB; 64 tiles of 40 cells stay under ~77 MiB).
std::vector<std::string> bunnyArgs(const std::string& bunny, const std::string& out)
{
    return {"voxelize", bunny, "--resolution", "320", "--close-gaps", "2%", "--no-normals",
            "--threads", "2", "-o", out, "--json", "--quiet"};
}

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more)
{
    args.insert(args.end(), more.begin(), more.end());
    return args;
}

// The size in the refusal message "... needs at least 85.4M ..." (a sufficient budget) or, with
// @p lower, "... needs more than 70.7M ..." (a bound from the input alone).
std::string statedMinimum(const std::string& err, bool lower = false)
{
    std::smatch m;
    if (!std::regex_search(err, m, std::regex(lower ? "needs more than ([0-9.]+[KMGT]?)" : "needs at least ([0-9.]+[KMGT]?)")))
        return "";
    return m[1];
}

std::string plusOneMiB(const std::string& size)
{
    return std::to_string((quadcrust::tools::parseMemorySize(size) >> 20) + 1) + "M";
}

} // namespace

TEST(VoxelizeCli, MemoryBudgetChoosesTilesThatKeepThePeakWithinIt)
{
    const std::string data = sharedDataDir();
    if (data.empty()) return;
    const std::string bunny = data + "/scans/stanford-bunny_zipper.obj";
    const std::string plain = tempDir() + "/budget_plain.vdb", tiled = tempDir() + "/budget_tiled.vdb";

    // The estimate models the plain build: ASan's shadow memory and quarantine take the measured
    // peak RSS past it (282 MiB against 204 MiB here).
    if (quadcrust::test::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer inflates the resident set";
    const auto free = runCli(with(bunnyArgs(bunny, plain), {"--memory-budget", "100G"}));
    ASSERT_EQ(free.exitCode, 0) << free.err;
    const json jf = json::parse(free.out);
    EXPECT_EQ(jf["tiles"], 1) << "a budget that fits keeps the crust untiled (tiles cost time)";
    const double untiled = jf["memory_estimate_mb"].get<double>();
    EXPECT_LE(jf["peak_rss_mb"].get<double>(), untiled) << "the untiled estimate holds";

    // Just below the untiled estimate: only tiles can fit.
    const std::string budget = std::to_string(int(std::floor(untiled)) - 1) + "M";
    const auto r = runCli(with(bunnyArgs(bunny, tiled), {"--memory-budget", budget}));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_GT(j["tiles"].get<int>(), 1);
    const double budgetMb = j["memory_budget_mb"].get<double>();
    EXPECT_DOUBLE_EQ(budgetMb, std::floor(untiled) - 1);
    EXPECT_LE(j["memory_estimate_mb"].get<double>(), budgetMb);
    // The whole process, baseline (~64 MiB here) included, stays within the budget.
    EXPECT_LE(j["peak_rss_mb"].get<double>(), budgetMb);
    // Tiling changes memory, not the crust.
    EXPECT_EQ(j["bridge_cells"], jf["bridge_cells"]);
    EXPECT_TRUE(quadcrust::voxel::readCrustVdb(plain).crust.cells() == quadcrust::voxel::readCrustVdb(tiled).crust.cells());
}

TEST(VoxelizeCli, ImpossibleBudgetsAreRefusedBeforeTheBuildWithASufficientMinimum)
{
    const std::string data = sharedDataDir();
    if (data.empty()) return;
    const std::string bunny = data + "/scans/stanford-bunny_zipper.obj";
    const std::string out = tempDir() + "/budget_refused.vdb";
    auto expectRefused = [&](const quadcrust::test::CommandResult& r, const std::string& what) {
        EXPECT_EQ(r.exitCode, 2) << what << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find("--memory-budget"), std::string::npos) << r.err;
        EXPECT_FALSE(std::ifstream(out).good()) << what << ": nothing is written";
    };

    // Below the process baseline: refused from the input alone, with a lower bound.
    const auto tiny = runCli(with(bunnyArgs(bunny, out), {"--memory-budget", "1M"}));
    expectRefused(tiny, "1M");
    const std::string lower = statedMinimum(tiny.err, true);
    ASSERT_NE(lower, "") << tiny.err;
    // 8192³ would need gigabytes and minutes to rasterise: the refusal must come from the
    // cheap estimate, before any rasterisation (otherwise this test runs out of time or memory).
    const auto huge = runCli({"voxelize", bunny, "--resolution", "8192", "--memory-budget", "512M", "-o", out, "--quiet"});
    expectRefused(huge, "8192");
    EXPECT_NE(statedMinimum(huge.err, true), "") << huge.err;
    // Malformed sizes are usage errors too.
    for (const char* bad : {"4Q", "-1G", "0"}) {
        const auto r = runCli({"voxelize", brokenTorusPly(), "--memory-budget", bad, "-o", out});
        EXPECT_EQ(r.exitCode, 2) << bad << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    // The minimums below start from the measured baseline, which ASan inflates several times: a
    // budget just above it then fits the tiles, unlike in the plain build.
    if (quadcrust::test::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer inflates the resident set";

    // Above that bound, after the count pass: the stated minimum is what the smallest tiles
    // need (more than the bound), named with their tile size.
    const std::string above = plusOneMiB(lower);
    const auto small = runCli(with(bunnyArgs(bunny, out), {"--memory-budget", above}));
    expectRefused(small, above);
    const std::string minimum = statedMinimum(small.err);
    ASSERT_NE(minimum, "") << small.err;
    EXPECT_GT(quadcrust::tools::parseMemorySize(minimum), quadcrust::tools::parseMemorySize(above));
    EXPECT_NE(small.err.find("--tile-size"), std::string::npos) << "names the tile size of the minimum: " << small.err;

    // A given --tile-size that cannot fit is refused, naming that tile size.
    const auto fixed = runCli(with(bunnyArgs(bunny, out), {"--memory-budget", above, "--tile-size", "64"}));
    expectRefused(fixed, above + " with tiles");
    EXPECT_NE(fixed.err.find("--tile-size 64"), std::string::npos) << fixed.err;

    // Without gap closing the minimum is the untiled estimate, and it is enough for that run.
    const std::vector<std::string> plain = {"voxelize", bunny, "--resolution", "320", "--no-normals", "-o", out, "--quiet"};
    const auto plainLower = runCli(with(plain, {"--memory-budget", "1M"}));
    expectRefused(plainLower, "1M untiled");
    const auto plainRefused = runCli(with(plain, {"--memory-budget", plusOneMiB(statedMinimum(plainLower.err, true))}));
    expectRefused(plainRefused, "untiled");
    const std::string enough = statedMinimum(plainRefused.err);
    ASSERT_NE(enough, "") << plainRefused.err;
    EXPECT_NE(plainRefused.err.find("(untiled)"), std::string::npos) << plainRefused.err;
    const auto ok = runCli(with(plain, {"--memory-budget", enough, "--json"}));
    ASSERT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_LE(json::parse(ok.out)["peak_rss_mb"].get<double>(), double(quadcrust::tools::parseMemorySize(enough)) / 1048576.0);
    std::remove(out.c_str());
}

// === --preview

namespace {

struct Picture {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
    std::size_t count(bool (*pred)(const std::uint8_t*)) const
    {
        std::size_t n = 0;
        for (std::size_t i = 0; i + 3 < rgba.size(); i += 4) n += pred(&rgba[i]);
        return n;
    }
};

Picture readPng(const std::string& path)
{
    Picture p;
    png_image image{};
    image.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&image, path.c_str())) return p;
    image.format = PNG_FORMAT_RGBA;
    p.rgba.resize(PNG_IMAGE_SIZE(image));
    if (!png_image_finish_read(&image, nullptr, p.rgba.data(), 0, nullptr)) return {};
    p.width = int(image.width);
    p.height = int(image.height);
    return p;
}

// The renderer's bridge orange (0.98, 0.55, 0.12), shaded or tinted over hidden bridges, is
// red > green > blue with clear steps; the solid grey-blue has red < green < blue.
bool orange(const std::uint8_t* px) { return px[0] > px[1] + 40 && px[1] > px[2] + 30; }
bool background(const std::uint8_t* px) { return px[0] == 255 && px[1] == 255 && px[2] == 255; }

} // namespace

TEST(VoxelizeCli, PreviewShowsBridgeCellsExactlyWhenThereAreSome)
{
    const std::string dir = tempDir();
    for (const bool close : {false, true}) {
        const std::string png = dir + (close ? "/closed.png" : "/open.png");
        std::vector<std::string> args = {"voxelize", brokenTorusPly(), "--resolution", "96", "--no-normals",
                                         "--preview", png, "-o", dir + "/preview.vdb", "--json", "--quiet"};
        if (close) args.insert(args.end(), {"--close-gaps", "5%"});
        const auto r = runCli(args);
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const json j = json::parse(r.out);
        EXPECT_TRUE(j["seconds"].contains("preview"));
        const Picture p = readPng(png);
        ASSERT_EQ(p.width, 800) << png;
        ASSERT_EQ(p.height, 800);
        const double total = double(p.width) * p.height;
        const double drawn = total - double(p.count(background));
        EXPECT_GT(drawn, 0.1 * total) << "the torus covers a good part of the picture";
        EXPECT_LT(drawn, 0.9 * total) << "and leaves a margin";
        const std::size_t bridgePixels = p.count(orange);
        if (j["bridge_cells"].get<std::uint64_t>() == 0) {
            EXPECT_FALSE(close);
            EXPECT_EQ(bridgePixels, 0u) << "no bridge cells, no bridge colour";
        } else {
            EXPECT_TRUE(close);
            EXPECT_GT(bridgePixels, 50u) << j["bridge_cells"] << " bridge cells must show";
        }
    }
    // A preview that cannot be written fails like any output.
    const auto bad = runCli({"voxelize", brokenTorusPly(), "--resolution", "32", "--preview", dir + "/missing/x.png",
                             "-o", dir + "/p2.vdb", "--quiet"});
    EXPECT_NE(bad.exitCode, 0);
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
}
