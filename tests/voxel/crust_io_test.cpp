// SPDX-License-Identifier: MPL-2.0
/// @file crust_io_test.cpp
/// @brief .vdb round trip of a crust: cells, states, grid and metadata come back identical;
/// with the input, records are rebuilt and bridge cells kept; a file for another input, a
/// missing file and garbage throw InputError.
#include "voxel/crust_io.h"

#include "io/errors.h"
#include "tests/support/test_data.h"
#include "voxel/morphology.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel_test_util.h"

#include <gtest/gtest.h>

using namespace quadcrust;
using namespace quadcrust::voxel;
using namespace quadcrust::voxel::test;

namespace {

GridSpec grid40()
{
    GridSpec g;
    g.origin = {-20, -20, -20.5};
    g.voxelSize = 1;
    g.dims = {40, 40, 40};
    return g;
}

io::RawGeometry holedSheet() { return sheetWithHole(15, 5, [](const Vec& p) { return p; }); }

} // namespace

TEST(CrustIo, RoundTripKeepsCellsStatesGridAndMetadata)
{
    const io::RawGeometry g = holedSheet();
    Crust crust = Crust::rasterize(g, grid40());
    const CloseGapsResult r = closeGaps(crust, {6});
    ASSERT_GT(crust.bridgeCount(), 0u);
    const NodeComplex nodes(crust);
    const NodeNormals normals = computeNodeNormals(g, crust, nodes);
    CrustFileInfo info;
    info.resolution = 38;
    info.closeGaps = 6;
    info.gamma = r.gamma;
    info.source = "sheet.obj";
    info.inputHash = inputHash(g);
    const std::string path = quadcrust::test::tempDir() + "/crust.vdb";
    writeCrustVdb(path, crust, info, &nodes, &normals);

    const CrustFile back = readCrustVdb(path);
    EXPECT_EQ(back.crust.cells(), crust.cells());
    EXPECT_EQ(back.crust.bridgeCells(), crust.bridgeCells());
    EXPECT_EQ(back.crust.solidCells(), crust.solidCells());
    EXPECT_EQ(back.crust.bridgeCount(), crust.bridgeCount());
    EXPECT_EQ(back.crust.grid().origin, crust.grid().origin);
    EXPECT_EQ(back.crust.grid().voxelSize, crust.grid().voxelSize);
    EXPECT_EQ(back.crust.grid().dims, crust.grid().dims);
    EXPECT_FALSE(back.crust.hasFaceRecords());
    EXPECT_EQ(back.info.resolution, 38);
    EXPECT_EQ(back.info.closeGaps, 6);
    EXPECT_EQ(back.info.gamma, r.gamma);
    EXPECT_EQ(back.info.source, "sheet.obj");
    EXPECT_EQ(back.info.inputHash, inputHash(g));
    for (const auto& c : crust.solidCells()) EXPECT_EQ(back.crust.solidIndex(c), crust.solidIndex(c));

    // Written again from what was read, it reads back the same (files differ only in the
    // random UUID OpenVDB stamps into every file).
    const std::string again = quadcrust::test::tempDir() + "/again.vdb";
    writeCrustVdb(again, back.crust, back.info);
    const CrustFile twice = readCrustVdb(again);
    EXPECT_TRUE(twice.crust.cells() == crust.cells());
    EXPECT_TRUE(twice.crust.bridgeCells() == crust.bridgeCells());
}

TEST(CrustIo, ReadingWithTheInputRebuildsRecordsAndKeepsBridges)
{
    const io::RawGeometry g = holedSheet();
    Crust crust = Crust::rasterize(g, grid40());
    closeGaps(crust, {6});
    CrustFileInfo info;
    info.inputHash = inputHash(g);
    const std::string path = quadcrust::test::tempDir() + "/with_input.vdb";
    writeCrustVdb(path, crust, info);
    const CrustFile back = readCrustVdb(path, &g);
    EXPECT_EQ(back.crust.cells(), crust.cells());
    EXPECT_EQ(back.crust.bridgeCount(), crust.bridgeCount());
    ASSERT_TRUE(back.crust.hasFaceRecords());
    for (std::size_t i = 0; i < crust.solidCount(); ++i) {
        const auto a = crust.facesInCell(i), b = back.crust.facesInCell(i);
        ASSERT_EQ(std::vector<std::uint32_t>(a.begin(), a.end()), std::vector<std::uint32_t>(b.begin(), b.end()));
    }
    // Another input is refused.
    io::RawGeometry other = sheetWithHole(15, 3, [](const Vec& p) { return p; });
    EXPECT_THROW(readCrustVdb(path, &other), InputError);
}

TEST(CrustIo, BadFilesThrowInputError)
{
    EXPECT_THROW(readCrustVdb(quadcrust::test::tempDir() + "/missing.vdb"), InputError);
    const std::string junk = quadcrust::test::writeTempFile("junk.vdb", "this is not a vdb file at all");
    EXPECT_THROW(readCrustVdb(junk), InputError);
    const std::string empty = quadcrust::test::writeTempFile("empty.vdb", "");
    EXPECT_THROW(readCrustVdb(empty), InputError);
}
