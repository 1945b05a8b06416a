// SPDX-License-Identifier: MPL-2.0
/// @file memory_budget_test.cpp
/// @brief `--memory-budget SIZE` parsing and formatting (tools/memory_budget.h), and the
/// structural properties of the crust memory model (voxel/memory_estimate.h): each phase
/// contains what stays live, more of anything never costs less, tiles processed at once are
/// what gap closing pays for.
#include "tools/memory_budget.h"
#include "voxel/memory_estimate.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

using quadcrust::tools::formatMemorySize;
using quadcrust::tools::parseMemorySize;
using namespace quadcrust::voxel;

TEST(MemoryBudget, ParsesBinaryUnits)
{
    EXPECT_EQ(parseMemorySize("1"), 1u);
    EXPECT_EQ(parseMemorySize("123456"), 123456u);
    EXPECT_EQ(parseMemorySize("1K"), 1024u);
    EXPECT_EQ(parseMemorySize("512M"), 512ull << 20);
    EXPECT_EQ(parseMemorySize("512m"), 512ull << 20);
    EXPECT_EQ(parseMemorySize("4G"), 4ull << 30);
    EXPECT_EQ(parseMemorySize("1.5G"), 3ull << 29);
    EXPECT_EQ(parseMemorySize("0.5K"), 512u);
    EXPECT_EQ(parseMemorySize("2T"), 2ull << 40);
    EXPECT_EQ(parseMemorySize("4GB"), 4ull << 30);
    EXPECT_EQ(parseMemorySize("4GiB"), 4ull << 30);
    EXPECT_EQ(parseMemorySize("100B"), 100u);
    EXPECT_EQ(parseMemorySize(".5M"), 1ull << 19);
}

TEST(MemoryBudget, RefusesMalformedSizesWithOneLine)
{
    for (const char* bad : {"", "G", "-1G", "0", "0M", "1.5", "4X", "4 G", "4G ", "1e9", "1..5G", "4GBB", "+4G",
                            "99999999999T"}) {
        try {
            parseMemorySize(bad);
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const std::invalid_argument& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(std::string("'") + bad + "'"), std::string::npos) << msg;
            EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
        }
    }
}

TEST(MemoryBudget, FormatRoundsUpAndParsesBack)
{
    EXPECT_EQ(formatMemorySize(300), "300");
    EXPECT_EQ(formatMemorySize(1024), "1K");
    EXPECT_EQ(formatMemorySize(3ull << 29), "1.5G");
    EXPECT_EQ(formatMemorySize((512ull << 20) + 1), "512.1M");
    // Whatever is printed as a minimum must suffice when typed back.
    for (std::uint64_t b : {1ull, 1023ull, 1025ull, 5000000ull, 123456789ull, (7ull << 30) + 3, 1ull << 41}) {
        const std::uint64_t back = parseMemorySize(formatMemorySize(b));
        EXPECT_GE(back, b) << formatMemorySize(b);
        EXPECT_LE(double(back), double(b) * 1.1 + 1) << formatMemorySize(b);
    }
}

namespace {
CrustCounts typical()
{
    CrustCounts c;
    c.vertices = 35947;
    c.faces = 69451;
    c.faceIndices = 3 * 69451;
    c.solidCells = 900000;
    c.solidBlocks = 20000;
    c.recordPairs = 1200000;
    c.recordVertices = 35947;
    c.threads = 2;
    c.dilatedBlocks = 60000;
    c.nodes = 1800000;
    c.nodeBlocks = 26000;
    return c;
}
} // namespace

TEST(MemoryEstimate, PhasesIncludeWhatStaysLiveAndPeakIsTheirMaximum)
{
    const CrustCounts c = typical();
    const MemoryEstimate e = estimateCrustMemory(c, c.dilatedBlocks, false);
    EXPECT_GT(e.input, 24u * c.vertices); // positions alone
    for (std::uint64_t phase : {e.rasterise, e.closing, e.normals, e.write}) {
        EXPECT_GT(phase, e.input);
        EXPECT_GE(e.peak, kMemoryModel.processBaseline + phase);
    }
    EXPECT_EQ(e.peak, kMemoryModel.processBaseline + std::max({e.rasterise, e.closing, e.normals, e.write}));
    // The crust holds at least 12 B per cell (its dense list), in every phase after rasterising.
    EXPECT_GT(e.closing, e.input + 12 * c.solidCells);
}

TEST(MemoryEstimate, MoreOfAnythingNeverCostsLess)
{
    const CrustCounts base = typical();
    const MemoryEstimate e0 = estimateCrustMemory(base, base.dilatedBlocks, false);
    auto grown = [&](auto field) {
        CrustCounts c = base;
        field(c);
        return estimateCrustMemory(c, c.dilatedBlocks, false);
    };
    const MemoryEstimate more[] = {
        grown([](CrustCounts& c) { c.vertices *= 3; }),   grown([](CrustCounts& c) { c.faces *= 3; }),
        grown([](CrustCounts& c) { c.solidCells *= 3; }), grown([](CrustCounts& c) { c.solidBlocks *= 3; }),
        grown([](CrustCounts& c) { c.recordPairs *= 3; }), grown([](CrustCounts& c) { c.nodes *= 3; }),
        grown([](CrustCounts& c) { c.nodeBlocks *= 3; }), grown([](CrustCounts& c) { c.threads = 8; }),
        grown([](CrustCounts& c) { c.dilatedBlocks *= 30; }),
    };
    for (const MemoryEstimate& e : more) {
        EXPECT_GE(e.rasterise, e0.rasterise);
        EXPECT_GE(e.closing, e0.closing);
        EXPECT_GE(e.normals, e0.normals);
        EXPECT_GE(e.write, e0.write);
        EXPECT_GE(e.peak, e0.peak);
    }
    EXPECT_GT(more[8].closing, e0.closing + 29 * base.dilatedBlocks * 500) << "dilation growth is counted";
}

TEST(MemoryEstimate, TilesLowerOnlyTheClosingPhase)
{
    CrustCounts c = typical();
    c.dilatedBlocks = 2000000; // a wide gap width: closing dominates
    const MemoryEstimate untiled = estimateCrustMemory(c, c.dilatedBlocks, false);
    const MemoryEstimate tiled = estimateCrustMemory(c, c.dilatedBlocks / 50, true);
    EXPECT_LT(tiled.closing, untiled.closing / 4);
    EXPECT_EQ(tiled.rasterise, untiled.rasterise);
    EXPECT_EQ(tiled.normals, untiled.normals);
    EXPECT_LT(tiled.peak, untiled.peak);
    // Without node normals the write phase shrinks, the others do not.
    c.nodeNormals = false;
    const MemoryEstimate bare = estimateCrustMemory(c, c.dilatedBlocks, false);
    EXPECT_LT(bare.write, untiled.write);
    EXPECT_EQ(bare.closing, untiled.closing);
}
