// SPDX-License-Identifier: MPL-2.0
/// @file read_off_test.cpp
/// @brief readOff(): the four header variants, count placement, comments, colours, counts that
/// disagree with the data, malformed input, and the shared OFF models against stats.jsonl.
#include "io/detail/file_buffer.h"
#include "io/errors.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace quadcrust::io {
namespace {

RawGeometry parse(const std::string& text)
{
    return readOff(text.data(), text.size(), "mem.off");
}

void expectError(const std::string& text, const std::vector<std::string>& parts)
{
    SCOPED_TRACE("input:\n" + text);
    test::expectInputError([&] { parse(text); }, "mem.off", parts);
}

using Faces = std::vector<std::vector<std::uint32_t>>;

using test::facesOf;

const char* kCubeVertices = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n";
const char* kCubeFaces = "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n";
const Faces kCube{{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};

// === Valid variants

TEST(ReadOff, PlainCube)
{
    const RawGeometry g = parse(std::string("OFF\n8 6 12\n") + kCubeVertices + kCubeFaces);
    EXPECT_EQ(g.report.format, "off");
    EXPECT_EQ(g.sourcePath, "mem.off");
    ASSERT_EQ(g.vertexCount(), 8u);
    EXPECT_EQ(g.positions[6], (std::array<double, 3>{1, 1, 1}));
    EXPECT_EQ(facesOf(g), kCube);
    EXPECT_EQ(g.fileFaces, 6u);
    EXPECT_FALSE(g.hasNormals());
    EXPECT_FALSE(g.hasColors());
}

TEST(ReadOff, CountsOnTheHeaderLineOrAfterComments)
{
    EXPECT_EQ(facesOf(parse(std::string("OFF 8 6 0\n") + kCubeVertices + kCubeFaces)), kCube);
    EXPECT_EQ(facesOf(parse(std::string("OFF 8 6\n") + kCubeVertices + kCubeFaces)), kCube); // no edge count
    EXPECT_EQ(facesOf(parse(std::string("# made by hand\n\n#another\nOFF # the keyword\n# counts next\n\n8 6 0 # counts\n") +
                          kCubeVertices + kCubeFaces)),
              kCube);
}

TEST(ReadOff, CommentsAndBlankLinesAnywhere)
{
    const std::string text = "OFF\n4 2 0\n"
                             "# vertices\n0 0 0 # origin\n\n1 0 0\n   # indented comment\n1 1 0.5\n0 1 0\n"
                             "\n# faces\n3 0 1 2 # first\n\n3 0 2 3\n# trailing comment\n\n";
    const RawGeometry g = parse(text);
    ASSERT_EQ(g.vertexCount(), 4u);
    EXPECT_EQ(g.positions[2], (std::array<double, 3>{1, 1, 0.5}));
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2}, {0, 2, 3}}));
}

TEST(ReadOff, CrlfTabsMissingFinalNewlineAndNumberForms)
{
    const RawGeometry g = parse("OFF\r\n3 1 0\r\n\t+1.5 -2e-3 .25\r\n1e2 0 0\r\n0 1 0\r\n3\t0 1 2");
    ASSERT_EQ(g.vertexCount(), 3u);
    EXPECT_EQ(g.positions[0], (std::array<double, 3>{1.5, -2e-3, 0.25}));
    EXPECT_EQ(g.positions[1][0], 100.0);
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2}}));
}

TEST(ReadOff, MixedDegreesDegenerateFacesAndFaceColoursIgnored)
{
    const std::string text = "OFF\n5 4 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 2\n"
                             "4 0 1 2 3 255 0 0\n3 0 2 4 0.5 0.5 0.5 1\n2 3 4\n1 4\n";
    const RawGeometry g = parse(text);
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2, 3}, {0, 2, 4}, {3, 4}, {4}}));
}

TEST(ReadOff, ColouredVerticesIntegerAndFloatWithOptionalAlpha)
{
    const std::string text = "COFF\n3 1 0\n"
                             "0 0 0 255 0 0\n"
                             "1 0 0 0 128 255 64\n"
                             "0 1 0 1.0 0.5 0 0.5\n"
                             "3 0 1 2\n";
    const RawGeometry g = parse(text);
    ASSERT_EQ(g.colors.size(), 3u);
    EXPECT_EQ(g.colors[0], (std::array<std::uint8_t, 4>{255, 0, 0, 255}));
    EXPECT_EQ(g.colors[1], (std::array<std::uint8_t, 4>{0, 128, 255, 64}));
    EXPECT_EQ(g.colors[2], (std::array<std::uint8_t, 4>{255, 128, 0, 128}));
    EXPECT_FALSE(g.hasNormals());
    expectError("COFF\n1 0 0\n0 0 0 300 0 0\n", {"line 3", "outside [0, 255]"});
    expectError("COFF\n1 0 0\n0 0 0 1.5 0 0\n", {"line 3", "outside [0, 1]"});
    expectError("COFF\n1 0 0\n0 0 0\n", {"line 3", "3 values", "r g b"});
}

TEST(ReadOff, NormalsAndBoth)
{
    const RawGeometry n = parse("NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0.6 0.8\n0 1 0 1 0 0\n3 0 1 2\n");
    ASSERT_EQ(n.normals.size(), 3u);
    EXPECT_EQ(n.normals[1], (std::array<float, 3>{0, 0.6f, 0.8f}));
    EXPECT_FALSE(n.hasColors());

    const RawGeometry nc = parse("NCOFF 2 0 0\n0 0 0 0 0 1 10 20 30\n1 2 3 1 0 0 0.0 1.0 0.0 1.0\n");
    ASSERT_EQ(nc.vertexCount(), 2u);
    EXPECT_EQ(nc.positions[1], (std::array<double, 3>{1, 2, 3}));
    EXPECT_EQ(nc.normals[1], (std::array<float, 3>{1, 0, 0}));
    EXPECT_EQ(nc.colors[0], (std::array<std::uint8_t, 4>{10, 20, 30, 255}));
    EXPECT_EQ(nc.colors[1], (std::array<std::uint8_t, 4>{0, 255, 0, 255}));
    EXPECT_EQ(nc.faceCount(), 0u);

    expectError("NOFF\n1 0 0\n0 0 0\n", {"line 3", "3 values", "nx ny nz"});
    expectError("NOFF\n1 0 0\n0 0 0 0 nan 1\n", {"line 3", "non-finite"});
}

TEST(ReadOff, KeywordIsCaseInsensitive)
{
    EXPECT_EQ(parse("off\n1 0 0\n1 2 3\n").vertexCount(), 1u);
}

// === Counts that disagree with the data

TEST(ReadOff, FewerVerticesThanClaimed)
{
    // Long coordinates, so that the bytes could hold 8 vertices and the data itself is short.
    const std::string five = "0.000000 0.000000 0.000000\n1.000000 0.000000 0.000000\n1.000000 1.000000 0.000000\n"
                             "0.000000 1.000000 0.000000\n0.000000 0.000000 1.000000\n";
    expectError("OFF\n8 0 0\n" + five, {"line 8", "expected 8 vertices, found 5"});
    expectError("OFF\n8 1 0\n" + five + "3 0 1 2\n", {"line 8", "expected 8 vertices, found 5", "looks like a face"});
    // Too short for even the fewest bytes per vertex: caught before reading any data.
    expectError("OFF\n8 0 0\n0 0 0\n1 0 0\n", {"header claims 8 vertices"});
}

TEST(ReadOff, FewerOrMoreFacesThanClaimed)
{
    std::string fourFaces(kCubeFaces);
    fourFaces = fourFaces.substr(0, fourFaces.find("4 2 3 7 6"));
    expectError(std::string("OFF\n8 6 0\n") + kCubeVertices + fourFaces, {"expected 6 faces, found 4"});
    expectError(std::string("OFF\n8 5 0\n") + kCubeVertices + kCubeFaces, {"line 16", "data after"});
    expectError(std::string("OFF\n7 6 0\n") + kCubeVertices + kCubeFaces, {"line 10"});
}

TEST(ReadOff, FaceShorterThanItsCount)
{
    expectError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", {"line 6", "claims 4 vertices but lists 3"});
    expectError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n0 # empty\n", {"line 6", "0 vertices"});
    expectError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", {"line 6"});
}

TEST(ReadOff, IndexOutOfRange)
{
    expectError("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n", {"line 7", "face index 3 out of range [0, 2]"});
    expectError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", {"line 6", "face index -1"});
    expectError("OFF\n0 1 0\n3 0 1 2\n", {"line 3", "no vertices"});
}

TEST(ReadOff, NonNumericValues)
{
    expectError("OFF\n3 1 0\n0 0 0\n1 2 x\n0 1 0\n3 0 1 2\n", {"line 4", "'x'"});
    expectError("OFF\n3 1 0\n0 0 0\n1 2 inf\n0 1 0\n3 0 1 2\n", {"line 4", "non-finite"});
    expectError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 b\n", {"line 6", "'b'"});
    expectError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n", {"line 6", "2.5"});
    expectError("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\nthree 0 1 2\n", {"line 6", "three"});
    expectError("OFF\nx 1 0\n", {"line 2", "vertex count", "'x'"});
    expectError("OFF\n3 -1 0\n", {"line 2", "face count"});
    expectError("OFF\n3\n", {"line 2", "face count"});
    expectError("OFF\n3 1 0 7\n", {"line 2", "'7'"});
    expectError("OFF\n", {"line 2", "missing vertex and face counts"});
}

TEST(ReadOff, AbsurdCountsFailBeforeAllocating)
{
    expectError("OFF\n1000000000000 1 0\n0 0 0\n", {"header claims 1000000000000 vertices"});
    expectError("OFF\n1 1000000000000 0\n0 0 0\n3 0 0 0\n", {"header claims 1000000000000 faces"});
    expectError("OFF 99999999999999999999 1 0\n", {"vertex count"}); // does not fit in 64 bits
}

// === Not OFF at all

TEST(ReadOff, HeaderProblems)
{
    expectError("", {"empty file"});
    expectError("# only a comment\n\n", {"no OFF header"});
    expectError("OFF BINARY\n8 6 0\n", {"line 1", "binary OFF is not supported"});
    expectError("4OFF\n1 0 0\n0 0 0 0\n", {"line 1", "unsupported OFF variant '4OFF'"});
    expectError("STOFF\n1 0 0\n0 0 0 0 0\n", {"unsupported OFF variant 'STOFF'"});
    expectError("ply\nformat ascii 1.0\n", {"line 1", "not an OFF file", "'ply'"});
    expectError("8 6 0\n0 0 0\n", {"not an OFF file"});
    std::string binary("\x7f" "ELF\x02\x01\x01\0\0\0\0\0\0\0\0\0\x03\0", 18);
    expectError(binary, {"not an OFF file", "\\x7fELF"});
}

// === Shared models against stats.jsonl

void checkAgainstStats(const std::string& file)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const auto stats = test::statsFor(file);
    if (stats.is_null()) return;
    const std::string path = dir + "/" + file;
    detail::FileBuffer buf(path);
    const RawGeometry g = readOff(buf.data(), buf.size(), path);
    EXPECT_EQ(g.vertexCount(), stats.at("V").get<std::uint64_t>()) << file;
    EXPECT_EQ(g.fileFaces, stats.at("F").get<std::uint64_t>()) << file;
    std::map<std::string, std::uint64_t> byDegree;
    for (std::size_t f = 0; f < g.faceCount(); ++f) ++byDegree[std::to_string(g.faceDegree(f))];
    using DegreeMap = std::map<std::string, std::uint64_t>;
    EXPECT_EQ(byDegree, stats.at("faces_by_deg").get<DegreeMap>()) << file;
    EXPECT_EQ(g.report.format, "off");
}

TEST(ReadOffShared, CleanModels)
{
    for (const char* f : {"clean/3holes.off", "clean/block.off", "clean/bunny_libigl.off", "clean/casting.off",
                          "clean/eight.off", "clean/fandisk.off", "clean/fertility.off", "clean/joint.off",
                          "clean/joint_42k.off"})
        checkAgainstStats(f);
}

TEST(ReadOffShared, MixedQuadsAndTrianglesWithTrailingSpaceAfterKeyword)
{
    checkAgainstStats("defects/cgal_pmp_incompatible_orientation.off");
}

TEST(ReadOffShared, CommentLinesBeforeTheKeyword) { checkAgainstStats("defects/blobby-shuffled.off"); }
TEST(ReadOffShared, BoeingSoup) { checkAgainstStats("soups/boeing.off"); }
TEST(ReadOffShared, QuadsToStitch) { checkAgainstStats("defects/quads_to_stitch.off"); }

TEST(ReadOffShared, FirstVertexOfFertilityExact)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    detail::FileBuffer buf(dir + "/clean/fertility.off");
    const RawGeometry g = readOff(buf.data(), buf.size(), "fertility.off");
    // Third line of the file: "5.47789 31.1822 10.7274 ".
    EXPECT_EQ(g.positions[0], (std::array<double, 3>{5.47789, 31.1822, 10.7274}));
}

} // namespace
} // namespace quadcrust::io
