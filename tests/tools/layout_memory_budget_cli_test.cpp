// SPDX-License-Identifier: MPL-2.0
/// @file layout_memory_budget_cli_test.cpp
/// @brief `quadcrust layout --memory-budget` for stage 3 (layout::estimateEmbeddingBytes): a
/// budget that stage 2 meets but the parameterisation's estimate does not is refused after
/// stage 2, before the embedding (exit 2, one line, nothing written).
/// Without `--memory-budget` the machine's physical memory is the budget of voxelize, distance
/// and layout: a request far beyond it is refused at once from the estimate (exit 1, one line
/// naming the file and the machine's size), instead of exhausting memory.
#include "io/write.h"
#include "tests/layout/shapes.h"
#include "tests/tools/cli_runner.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

using namespace quadcrust;

namespace {

/// The size after "<stage> needs at least " in a refusal, in MiB (0 if there is none).
double neededMiB(const std::string& err, const std::string& stage)
{
    const std::string key = stage + " needs at least ";
    const std::size_t at = err.find(key);
    if (at == std::string::npos) return 0;
    const std::size_t from = at + key.size();
    const std::string size = err.substr(from, err.find(' ', from) - from);
    if (size.empty() || (size.back() != 'M' && size.back() != 'G')) return 0;
    return std::stod(size) * (size.back() == 'G' ? 1024 : 1);
}

} // namespace

/// A budget found sufficient for stages 1 and 2 (the stage-2 refusal's own "needs at least",
/// with room to spare) is below stage 3's estimate on the same cube: the default (stage 3) run
/// gets through stage 2 and stops with exit 2 and one line naming the option, stage 3 and the
/// faces, and leaves no output.
TEST(LayoutMemoryBudgetCli, StageThreeIsRefusedWhereStageTwoFits)
{
    const std::string dir = test::tempDir();
    const std::string cube = dir + "/cube.obj", obj = dir + "/cube_layout.obj";
    io::writeObj(cube, test::makeCube(24)); // 6912 faces
    const auto run = [&](const std::string& budget) {
        return test::runCliTimed({"layout", cube, "-o", obj, "--json", "--quiet", "--memory-budget", budget}, 120, dir);
    };

    // What stage 2 needs, from its refusal of a budget just above the process' baseline.
    const auto probe = run("100M");
    ASSERT_TRUE(probe.status.exited) << test::describe(probe.status);
    ASSERT_EQ(probe.status.exitCode, 2) << probe.err;
    const double stage2 = neededMiB(probe.err, "stage 2");
    ASSERT_GT(stage2, 100) << probe.err;

    const std::string budget = std::to_string(int(stage2 * 1.25)) + "M";
    const auto before = test::listDir(dir);
    const auto r = run(budget);
    ASSERT_TRUE(r.status.exited) << test::describe(r.status);
    EXPECT_EQ(r.status.exitCode, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("--memory-budget"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("6912 faces"), std::string::npos) << r.err;
    EXPECT_GT(neededMiB(r.err, "stage 3"), stage2 * 1.25) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out; // no JSON summary of a run that did not happen
    EXPECT_EQ(test::listDir(dir), before); // no OBJ, no temporary file
}

/// 400000 voxels along a cube's side would need terabytes: without --memory-budget each
/// command refuses from its estimate within seconds (a run that started to rasterise would
/// meet the timeout or the machine's memory first), in one line naming the input and the
/// machine's memory, exit 1, and writes nothing.
TEST(MemoryBudgetCli, WithoutABudgetTheMachinesMemoryIsTheLimit)
{
    const std::string dir = test::tempDir() + "/no_budget";
    std::filesystem::create_directories(dir);
    const std::string cube = dir + "/cube.obj", soup = dir + "/soup.obj";
    // A big cube (side 2000), so that 400000 voxels stay above OpenVDB's smallest voxel size.
    io::RawGeometry big = test::makeCube(8);
    for (auto& p : big.positions)
        for (double& x : p) x *= 1000;
    io::writeObj(cube, big);
    io::writeObj(soup, test::makeSoup(big));
    const std::vector<std::vector<std::string>> runs = {
        {"voxelize", cube, "--resolution", "400000", "-o", dir + "/out.vdb"},
        {"distance", cube, "--source-vertex", "0", "--resolution", "400000", "-o", dir + "/out.txt"},
        {"layout", soup, "--domain", "crust", "--resolution", "400000", "-o", dir + "/out.obj"},
    };
    for (const auto& args : runs) {
        const auto before = test::listDir(dir);
        const auto r = test::runCliTimed(args, 60, test::tempDir());
        ASSERT_TRUE(r.status.exited) << args[0] << ": " << test::describe(r.status);
        EXPECT_EQ(r.status.exitCode, 1) << args[0] << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_NE(r.err.find(args[1]), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("this machine has"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find("--memory-budget"), std::string::npos) << r.err;
        EXPECT_EQ(test::listDir(dir), before) << args[0] << ": nothing written";
    }
}
