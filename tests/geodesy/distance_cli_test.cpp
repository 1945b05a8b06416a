// SPDX-License-Identifier: MPL-2.0
/// @file distance_cli_test.cpp
/// @brief `quadcrust distance` on the crust (default) and `--domain mesh`: outputs, JSON keys,
/// usage and input errors.
#include "tests/support/sanitizers.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

using nlohmann::json;
using quadcrust::test::readFile;
using quadcrust::test::runCli;
using quadcrust::test::tempDir;
using quadcrust::test::writeTempFile;

namespace {

/// (n+1)² vertices on the unit square, 2n² triangles; optionally a second, disjoint copy.
std::string planeOff(int n, bool twoComponents = false)
{
    const int copies = twoComponents ? 2 : 1;
    const int nv = (n + 1) * (n + 1), nf = 2 * n * n;
    std::ostringstream s;
    s << "OFF\n" << copies * nv << " " << copies * nf << " 0\n";
    for (int c = 0; c < copies; ++c)
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i) s << double(i) / n + 3 * c << " " << double(j) / n << " 0\n";
    for (int c = 0; c < copies; ++c)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const int a = c * nv + j * (n + 1) + i, b = a + 1, d = a + n + 1, e = d + 1;
                s << "3 " << a << " " << b << " " << e << "\n3 " << a << " " << e << " " << d << "\n";
            }
    return s.str();
}

std::vector<std::string> lines(const std::string& text)
{
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
}

void expectUsageError(const std::vector<std::string>& args, const std::string& mention)
{
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(mention), std::string::npos) << r.err;
}

} // namespace

TEST(DistanceCli, StvdOnPlaneWritesTxtAndJson)
{
    const std::string in = writeTempFile("plane.off", planeOff(8));
    const std::string out = tempDir() + "/d.txt";
    const auto r = runCli({"distance", in, "--domain", "mesh", "--method", "stvd", "--k", "30",
                           "--source-vertex", "0", "-o", out, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["reached"], 81);
    EXPECT_EQ(j["unreached"], 0);
    EXPECT_NEAR(j["max_distance"].get<double>(), std::sqrt(2.0), 1e-9); // STVD is exact here
    EXPECT_TRUE(j["seconds"].contains("distance"));
    const auto l = lines(readFile(out));
    ASSERT_EQ(l.size(), 81u);
    EXPECT_EQ(std::stod(l[0]), 0.0);
    EXPECT_NEAR(std::stod(l[8]), 1.0, 1e-12); // vertex (1, 0)
}

TEST(DistanceCli, AllMethodsAndOutputFormats)
{
    const std::string in = writeTempFile("plane2.off", planeOff(6));
    const std::string dir = tempDir();
    for (const char* method : {"dijkstra", "stvd", "lanthier", "fmm"}) {
        const auto r = runCli({"distance", in, "--domain", "mesh", "--method", method, "--metric",
                               "field:10", "--source-vertex", "3", "-o", dir + "/m.csv", "--json"});
        ASSERT_EQ(r.exitCode, 0) << method << ": " << r.err;
        const auto l = lines(readFile(dir + "/m.csv"));
        ASSERT_EQ(l.size(), 50u) << method;
        EXPECT_EQ(l[0], "x,y,z,distance");
    }
    auto r = runCli({"distance", in, "--domain", "mesh", "--metric", "curvature:20",
                     "--source-vertex", "3", "-o", dir + "/m.ply"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(readFile(dir + "/m.ply").find("property float distance"), std::string::npos);
}

TEST(DistanceCli, UnreachedVerticesAreInf)
{
    const std::string in = writeTempFile("two.off", planeOff(3, true));
    const std::string out = tempDir() + "/two.txt";
    const auto r = runCli({"distance", in, "--domain", "mesh", "--method", "dijkstra",
                           "--source-vertex", "0", "-o", out, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["reached"], 16);
    EXPECT_EQ(j["unreached"], 16);
    const auto l = lines(readFile(out));
    ASSERT_EQ(l.size(), 32u);
    EXPECT_EQ(l[31], "inf");
}

TEST(DistanceCli, FieldFileFromVertices)
{
    const std::string in = writeTempFile("plane3.off", planeOff(4));
    std::string field = "# one vector per vertex\n";
    for (int i = 0; i < 25; ++i) field += "1, 0, 0\n";
    const std::string ff = writeTempFile("field.txt", field);
    const std::string out = tempDir() + "/f.txt";
    auto r = runCli({"distance", in, "--domain", "mesh", "--method", "dijkstra", "--metric",
                     "field:5:" + ff, "--source-vertex", "0", "-o", out});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto l = lines(readFile(out));
    EXPECT_NEAR(std::stod(l[4]), 1.0, 1e-12);  // along the field
    EXPECT_NEAR(std::stod(l[20]), 5.0, 1e-12); // across it: γ times longer
    const std::string bad = writeTempFile("field_bad.txt", "1 0 0\n0 1 0\n");
    r = runCli({"distance", in, "--domain", "mesh", "--metric", "field:5:" + bad,
                "--source-vertex", "0", "-o", out});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("2 field vectors, expected 25"), std::string::npos) << r.err;
    const std::string garbage = writeTempFile("field_garbage.txt", "1 0 zz\n");
    r = runCli({"distance", in, "--domain", "mesh", "--metric", "field:5:" + garbage,
                "--source-vertex", "0", "-o", out});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("line 1"), std::string::npos) << r.err;
}

TEST(DistanceCli, UsageAndInputErrors)
{
    const std::string in = writeTempFile("plane4.off", planeOff(2));
    const std::string out = tempDir() + "/e.txt";
    expectUsageError({"distance", in, "--method", "heat", "--source-vertex", "0", "-o", out},
                     "fm or stvd");
    expectUsageError({"distance", in, "-o", out}, "--source");
    expectUsageError({"distance", in, "--source", "1,2", "-o", out}, "X,Y,Z");
    expectUsageError({"distance", in, "--source", "0,0,0", "--update", "magic", "-o", out}, "--update");
    expectUsageError({"distance", in, "--source", "0,0,0", "-o", out, "--preview", tempDir() + "/p.jpg"},
                     ".png");
    expectUsageError({"distance", in, "--domain", "mesh", "--source", "0,0,0", "--source-vertex", "0",
                      "-o", out}, "--source-vertex only");
    expectUsageError({"distance", in, "--domain", "mesh", "--method", "fmm", "--repair", "magic",
                      "--source-vertex", "0", "-o", out}, "--repair");
    expectUsageError({"distance", in, "--domain", "mesh", "--method", "heat", "--source-vertex", "0",
                      "-o", out}, "heat");
    expectUsageError({"distance", in, "--domain", "mesh", "--metric", "field:0.5",
                      "--source-vertex", "0", "-o", out}, "GAMMA");
    expectUsageError({"distance", in, "--domain", "mesh", "--metric", "tensor:3",
                      "--source-vertex", "0", "-o", out}, "--metric");
    expectUsageError({"distance", in, "--domain", "mesh", "-o", out}, "--source-vertex");
    expectUsageError({"distance", in, "--domain", "mesh", "--source-vertex", "0", "-o",
                      tempDir() + "/e.obj"}, ".txt");
    expectUsageError({"distance", in, "--domain", "mesh", "--k", "0", "--source-vertex", "0",
                      "-o", out}, "--k");
    const auto r = runCli({"distance", in, "--domain", "mesh", "--source-vertex", "9", "-o", out});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("--source-vertex 9 out of range [0, 9)"), std::string::npos) << r.err;
    EXPECT_TRUE(readFile(out).empty()); // nothing written on failure
    // Crust domain: a source far from the input names the source.
    const auto far = runCli({"distance", in, "--source", "0.5,0.5,3", "--resolution", "16", "-o", out});
    EXPECT_EQ(far.exitCode, 3) << far.err;
    EXPECT_NE(far.err.find("source 0.5,0.5,3"), std::string::npos) << far.err;
    EXPECT_TRUE(readFile(out).empty());
}

TEST(DistanceCli, CrustDomainOnPlaneIsEuclideanAndReportsUnreachedParts)
{
    // Two unit squares 3 apart: distances on the first are Euclidean from the source, the
    // second is not connected to it and is written as inf.
    const int n = 8;
    const std::string in = writeTempFile("plane_two.off", planeOff(n, true));
    const std::string out = tempDir() + "/crust_d.txt";
    const std::string png = tempDir() + "/crust_d.png";
    const auto r = runCli({"distance", in, "--source", "0.25,0.5,0", "--resolution", "128", "-o", out,
                           "--preview", png, "--json", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    for (const char* key : {"reached", "unreached", "max_distance", "resolution", "voxel_size", "nodes",
                            "solid_cells", "bridge_cells", "seconds", "peak_rss_mb"})
        EXPECT_TRUE(j.contains(key)) << key;
    for (const char* phase : {"crust", "solve", "interpolate"}) EXPECT_TRUE(j["seconds"].contains(phase)) << phase;
    const int nv = (n + 1) * (n + 1);
    EXPECT_EQ(j["reached"].get<int>(), nv);
    EXPECT_EQ(j["unreached"].get<int>(), nv);
    const auto l = lines(readFile(out));
    ASSERT_EQ(int(l.size()), 2 * nv);
    double maxErr = 0;
    for (int v = 0; v < nv; ++v) {
        const double x = double(v % (n + 1)) / n, y = double(v / (n + 1)) / n;
        maxErr = std::max(maxErr, std::abs(std::stod(l[v]) - std::hypot(x - 0.25, y - 0.5)));
    }
    EXPECT_LT(maxErr, 0.02); // a few voxels' worth near the source, far less elsewhere
    for (int v = nv; v < 2 * nv; ++v) EXPECT_EQ(l[v], "inf");
    EXPECT_FALSE(readFile(png).empty());
}

// === --sweep (thesis 10.5.2)

TEST(DistanceCli, SweepWritesTheDefaultOutputAndReportsItsLiveCells)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const std::string in = dir + "/soups/teapot.obj";
    const std::string plain = tempDir() + "/teapot_default.txt", swept = tempDir() + "/teapot_sweep.txt";
    const std::vector<std::string> base = {"distance", in, "--source-vertex", "0", "--resolution", "256",
                                           "--close-gaps", "0.5%", "--json", "--quiet"};
    auto with = [&](std::vector<std::string> extra) {
        std::vector<std::string> a = base;
        a.insert(a.end(), extra.begin(), extra.end());
        return a;
    };
    const auto r0 = runCli(with({"-o", plain}));
    ASSERT_EQ(r0.exitCode, 0) << r0.err;
    const auto r1 = runCli(with({"--sweep", "-o", swept}));
    ASSERT_EQ(r1.exitCode, 0) << r1.err;
    const json j0 = json::parse(r0.out), j1 = json::parse(r1.out);
    EXPECT_TRUE(j1["sweep"].get<bool>());
    EXPECT_FALSE(j0.contains("peak_live_cells"));
    const auto live = j1["peak_live_cells"].get<std::uint64_t>();
    EXPECT_GT(live, 0u);
    EXPECT_LT(live, j0["solid_cells"].get<std::uint64_t>() + j0["bridge_cells"].get<std::uint64_t>());
    EXPECT_EQ(j1["bridge_cells"], j0["bridge_cells"]);
    EXPECT_EQ(j1["reached_nodes"], j0["reached_nodes"]);
    EXPECT_EQ(j1["reached"], j0["reached"]);
    const auto a = lines(readFile(plain)), b = lines(readFile(swept));
    ASSERT_EQ(a.size(), b.size());
    ASSERT_FALSE(a.empty());
    double worst = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (a[i] == "inf" || b[i] == "inf") {
            EXPECT_EQ(a[i], b[i]) << i;
            continue;
        }
        const double x = std::stod(a[i]), y = std::stod(b[i]);
        worst = std::max(worst, std::abs(x - y) / std::max(std::abs(x), 1e-6));
    }
    EXPECT_LE(worst, 1e-5);
}

TEST(DistanceCli, MemoryBudgetSuggestsSweepAndTheSweepRefusesWhatItCannotFit)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const std::string in = dir + "/soups/teapot.obj";
    const std::string out = tempDir() + "/teapot_budget.txt";
    // At 512³ the in-memory solver is estimated at about 320M; the sweep at about 75M fits.
    const std::vector<std::string> args = {"distance", in, "--source-vertex", "0", "--resolution", "512",
                                           "--close-gaps", "0", "--memory-budget", "100M", "-o", out};
    expectUsageError(args, "--sweep");
    EXPECT_TRUE(readFile(out).empty());
    std::vector<std::string> sweep = args;
    sweep.push_back("--sweep");
    sweep.push_back("--quiet");
    // A budget below the process itself: even the sweep refuses, in one line, before working.
    std::vector<std::string> tiny = sweep;
    tiny[9] = "1M";
    expectUsageError(tiny, "even for --sweep");
    expectUsageError({"distance", in, "--source-vertex", "0", "--sweep", "--method", "stvd", "-o", out}, "--sweep");
    expectUsageError({"distance", in, "--source-vertex", "0", "--sweep", "--domain", "mesh", "-o", out}, "--sweep");
    expectUsageError({"distance", in, "--source-vertex", "0", "--memory-budget", "lots", "-o", out},
                     "--memory-budget");
    // The sweep's estimate adds the process' peak RSS so far: about 71M here, 209M under ASan.
    if (quadcrust::test::kAddressSanitizer) GTEST_SKIP() << "AddressSanitizer inflates the resident set past 100M";
    const auto ok = runCli(sweep);
    ASSERT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_FALSE(readFile(out).empty());
}
