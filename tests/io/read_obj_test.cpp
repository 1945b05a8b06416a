// SPDX-License-Identifier: MPL-2.0
/// @file read_obj_test.cpp
/// @brief readObj(): every face index form, relative indices, colours, the normals rule, line
/// continuation, malformed input, and the shared OBJ models against stats.jsonl.
#include "io/detail/file_buffer.h"
#include "io/errors.h"
#include "io/progress.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace quadcrust::io {
namespace {

RawGeometry parse(const std::string& text, const ReadOptions& opts = {})
{
    return readObj(text.data(), text.size(), "mem.obj", opts);
}

/// @brief Expects readObj to throw InputError whose detail contains every one of @p parts.
void expectError(const std::string& text, const std::vector<std::string>& parts)
{
    SCOPED_TRACE("input:\n" + text);
    test::expectInputError([&] { parse(text); }, "mem.obj", parts);
}

using test::facesOf;

using Faces = std::vector<std::vector<std::uint32_t>>;

const char* kFourVertices = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

// === Index forms

TEST(ReadObj, EveryIndexFormAlsoMixedInOneFace)
{
    const std::string text = std::string(kFourVertices) +
                             "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                             "vn 0 0 1\n"
                             "f 1 2 3\n"
                             "f 1/1 3/3 4/4\n"
                             "f 1//1 2//1 3//1\n"
                             "f 1/1/1 2/2/1 3/3/1 4/4/1\n"
                             "f 4 3/3 2//1 1/1/1\n";
    const RawGeometry g = parse(text);
    EXPECT_EQ(g.report.format, "obj");
    EXPECT_EQ(g.vertexCount(), 4u);
    EXPECT_EQ(g.report.texcoords, 4u);
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2}, {0, 2, 3}, {0, 1, 2}, {0, 1, 2, 3}, {3, 2, 1, 0}}));
    EXPECT_EQ(g.fileFaces, 5u);
    EXPECT_EQ(g.positions[2], (std::array<double, 3>{1, 1, 0}));
}

TEST(ReadObj, NegativeIndicesAreRelativeToTheLinesBefore)
{
    const std::string text = "v 0 0 0\nv 1 0 0\nv 1 1 0\n"
                             "vt 0 0\nvt 1 1\nvn 0 0 1\n"
                             "f -3 -2 -1\n"
                             "v 0 1 0\n"
                             "f -4/-2/-1 -2/-1/-1 -1/-1/-1\n"
                             "v 5 5 5\n"; // defined after the faces: does not shift them
    const RawGeometry g = parse(text);
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2}, {0, 2, 3}}));
    EXPECT_EQ(g.vertexCount(), 5u);
}

TEST(ReadObj, PositiveIndicesMayReferToLaterVertices)
{
    const RawGeometry g = parse("f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2}}));
}

TEST(ReadObj, PolygonWithSevenCornersAndDegenerateFacesAreKept)
{
    std::string text;
    for (int i = 0; i < 7; ++i) text += "v " + std::to_string(std::cos(i)) + " " + std::to_string(std::sin(i)) + " 0\n";
    text += "f 1 2 3 4 5 6 7\nf 1 2\nf 3\nf 1 1 1\n";
    const RawGeometry g = parse(text);
    ASSERT_EQ(g.faceCount(), 4u);
    EXPECT_EQ(g.faceDegree(0), 7u);
    EXPECT_EQ(facesOf(g)[0], (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6}));
    EXPECT_EQ(facesOf(g)[1], (std::vector<std::uint32_t>{0, 1}));
    EXPECT_EQ(facesOf(g)[2], (std::vector<std::uint32_t>{2}));
    EXPECT_EQ(facesOf(g)[3], (std::vector<std::uint32_t>{0, 0, 0}));
}

TEST(ReadObj, LineAndPointElementsAreCountedNotFaces)
{
    const RawGeometry g = parse(std::string(kFourVertices) + "l 1 2 3\nl 3 4\np 1\np 2 3\np 4\nf 1 2 3\n");
    EXPECT_EQ(g.report.lineElements, 2u);
    EXPECT_EQ(g.report.pointElements, 3u);
    EXPECT_EQ(g.faceCount(), 1u);
}

TEST(ReadObj, IgnoredKeywordsCommentsAndTrailingComments)
{
    const std::string text = "# exported\nmtllib a.mtl\no thing\ng group one\ns 1\nusemtl red\n"
                             "vp 0.5 0.5\ncstype bezier\n"
                             "v 1 2 3 # a comment\nv 4 5 6#tight\nv 7 8 9\n"
                             "f 1 2 3 # the face\n\n   \n\t\n";
    const RawGeometry g = parse(text);
    ASSERT_EQ(g.vertexCount(), 3u);
    EXPECT_EQ(g.positions[1], (std::array<double, 3>{4, 5, 6}));
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2}}));
}

TEST(ReadObj, NumberFormsParseExactly)
{
    const RawGeometry g = parse("v +1.5 -2.25e3 0.1\nv 1e-320 4E2 -0\nv 123456789.125 .5 5.\n");
    ASSERT_EQ(g.vertexCount(), 3u);
    EXPECT_EQ(g.positions[0], (std::array<double, 3>{1.5, -2250.0, 0.1}));
    EXPECT_EQ(g.positions[1][0], 1e-320); // subnormal: underflow is not an error
    EXPECT_EQ(g.positions[1][1], 400.0);
    EXPECT_EQ(g.positions[2], (std::array<double, 3>{123456789.125, 0.5, 5.0}));
}

// === Colours and normals

TEST(ReadObj, VertexColoursWithAndWithoutW)
{
    const RawGeometry g = parse("v 0 0 0 1 0 0.5\nv 1 0 0 1.0 0 1 0\nv 0 1 0\nf 1 2 3\n");
    ASSERT_EQ(g.colors.size(), 3u);
    EXPECT_EQ(g.colors[0], (std::array<std::uint8_t, 4>{255, 0, 128, 255}));
    EXPECT_EQ(g.colors[1], (std::array<std::uint8_t, 4>{0, 255, 0, 255})); // x y z w r g b
    EXPECT_EQ(g.colors[2], (std::array<std::uint8_t, 4>{255, 255, 255, 255})); // no colour: white
    EXPECT_EQ(g.positions[1], (std::array<double, 3>{1, 0, 0}));

    const RawGeometry late = parse("v 0 0 0\nv 1 0 0 0 0 0\n");
    ASSERT_EQ(late.colors.size(), 2u);
    EXPECT_EQ(late.colors[0], (std::array<std::uint8_t, 4>{255, 255, 255, 255}));
    EXPECT_EQ(late.colors[1], (std::array<std::uint8_t, 4>{0, 0, 0, 255}));
    EXPECT_FALSE(parse(kFourVertices).hasColors());
    expectError("v 0 0 0 255 0 0\n", {"line 1", "colour", "outside [0, 1]"});
    expectError("v 0 0 0 1 1\n", {"line 1", "5 values"});
}

TEST(ReadObj, NormalsSharedLikeVerticesAreStoredAsWritten)
{
    const std::string text = std::string(kFourVertices) + "vn 0 0 1\nvn 0 0.6 0.8\nvn 1 0 0\nvn 0 1 0\n"
                                                         "f 1//1 2//2 3//3\nf 1//1 3//3 4//4\n";
    const RawGeometry g = parse(text);
    ASSERT_EQ(g.normals.size(), 4u);
    EXPECT_EQ(g.normals[0], (std::array<float, 3>{0, 0, 1}));
    EXPECT_EQ(g.normals[1], (std::array<float, 3>{0, 0.6f, 0.8f}));
    EXPECT_EQ(g.normals[2], (std::array<float, 3>{1, 0, 0}));
    EXPECT_EQ(g.normals[3], (std::array<float, 3>{0, 1, 0}));
}

TEST(ReadObj, NormalsThatDisagreeAreAveragedAndNormalised)
{
    // Vertex 1 (index 0) sees +x and +y: average (1,1,0)/sqrt2. Vertex 3 has +z twice.
    // Vertex 4 appears once with a normal and once without: the one it has, normalised.
    const std::string text = std::string(kFourVertices) + "vn 1 0 0\nvn 0 1 0\nvn 0 0 2\n"
                                                         "f 1//1 2//1 3//3\nf 1//2 3//3 4//3\nf 4 2 3//3\n";
    const RawGeometry g = parse(text);
    ASSERT_EQ(g.normals.size(), 4u);
    const float h = static_cast<float>(1 / std::sqrt(2.0));
    EXPECT_FLOAT_EQ(g.normals[0][0], h);
    EXPECT_FLOAT_EQ(g.normals[0][1], h);
    EXPECT_FLOAT_EQ(g.normals[0][2], 0.f);
    // Vertex 2 sees vn 1 and "no normal": averaged from the one it has.
    EXPECT_EQ(g.normals[1], (std::array<float, 3>{1, 0, 0}));
    EXPECT_EQ(g.normals[2], (std::array<float, 3>{0, 0, 2})); // consistent: as written
    EXPECT_EQ(g.normals[3], (std::array<float, 3>{0, 0, 1})); // mixed: normalised
}

TEST(ReadObj, NormalsEmptyWithoutReferencesAndZeroForVerticesWithoutOne)
{
    EXPECT_FALSE(parse(std::string(kFourVertices) + "f 1 2 3\n").hasNormals());
    EXPECT_FALSE(parse(std::string(kFourVertices) + "vn 0 0 1\nf 1 2 3\n").hasNormals()); // never referenced
    const RawGeometry g = parse(std::string(kFourVertices) + "vn 0 0 1\nf 1//1 2//1 3//1\n");
    ASSERT_EQ(g.normals.size(), 4u);
    EXPECT_EQ(g.normals[0], (std::array<float, 3>{0, 0, 1}));
    EXPECT_EQ(g.normals[3], (std::array<float, 3>{0, 0, 0})); // unreferenced vertex: no normal
}

// === Line structure

TEST(ReadObj, BackslashContinuesALine)
{
    const std::string text = "v 0 0 0\nv 1 0 \\\n 0\nv 1 1 0\nv 0 1 0\nf 1 2 \\\r\n  3 \\\n 4\nv 0 0 nan\n";
    try {
        parse(text);
        FAIL() << "NaN accepted";
    } catch (const InputError& e) {
        EXPECT_NE(e.detail().find("line 9:"), std::string::npos) << e.detail(); // line numbers stay physical
    }
    const RawGeometry g = parse(text.substr(0, text.find("v 0 0 nan")));
    ASSERT_EQ(g.vertexCount(), 4u);
    EXPECT_EQ(g.positions[1], (std::array<double, 3>{1, 0, 0}));
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2, 3}}));
}

TEST(ReadObj, CrlfAndMissingFinalNewline)
{
    const RawGeometry g = parse("v 0 0 0\r\nv 1 0 0\r\nv 0 1 0.5\r\nf 1/1/1 2 3\r\nvt 0 0\r\nvn 0 0 1\r\nf 1 2 3");
    ASSERT_EQ(g.vertexCount(), 3u);
    EXPECT_EQ(g.positions[2][2], 0.5);
    EXPECT_EQ(facesOf(g), (Faces{{0, 1, 2}, {0, 1, 2}}));
    const RawGeometry t = parse("v 0 0 0\nv 1 0 0\nv 0 1 0.25");
    ASSERT_EQ(t.vertexCount(), 3u);
    EXPECT_EQ(t.positions[2][2], 0.25);
}

TEST(ReadObj, EmptyOrFacelessInputGivesEmptyGeometry)
{
    // read() rejects an input with no vertices; readObj itself just reports what is there.
    const RawGeometry empty = parse("");
    EXPECT_EQ(empty.vertexCount(), 0u);
    EXPECT_EQ(empty.faceCount(), 0u);
    EXPECT_EQ(empty.report.format, "obj");
    EXPECT_EQ(empty.sourcePath, "mem.obj");
    const RawGeometry comments = parse("# nothing\no empty\n\n");
    EXPECT_EQ(comments.vertexCount(), 0u);
    const RawGeometry points = parse("v 1 2 3\nv 4 5 6\n");
    EXPECT_EQ(points.vertexCount(), 2u);
    EXPECT_EQ(points.faceCount(), 0u);
}

// === Malformed input

TEST(ReadObj, IndexZeroIsAnError) { expectError(std::string(kFourVertices) + "f 1 0 2\n", {"line 5", "index 0"}); }

TEST(ReadObj, IndexOutOfRange)
{
    expectError(std::string(kFourVertices) + "f 1 2 3\nf 1 2 5\nf 1 2 3\n", {"line 6", "face index 5", "[1, 4]"});
    expectError(std::string(kFourVertices) + "f 1 2 -5\n", {"line 5", "-5"});
    expectError("f 1 2 3\n", {"line 1", "no vertices"});
    expectError(std::string(kFourVertices) + "f 1 2 99999999999999\n", {"line 5", "out of range"});
}

TEST(ReadObj, TexcoordAndNormalIndexOutOfRange)
{
    expectError(std::string(kFourVertices) + "vt 0 0\nvt 1 1\nf 1/1 2/2 3/3\n", {"line 7", "texture coordinate index 3"});
    expectError(std::string(kFourVertices) + "vt 0 0\nf 1/-2 2/1 3/1\n", {"line 6", "texture coordinate index -2"});
    expectError(std::string(kFourVertices) + "vn 0 0 1\nf 1//1 2//2 3//1\n", {"line 6", "normal index 2"});
    expectError(std::string(kFourVertices) + "f 1//1 2//1 3//1\n", {"line 5", "normal index 1", "[1, 0]"});
    expectError(std::string(kFourVertices) + "vn 0 0 1\nf 1//0 2//1 3//1\n", {"line 6", "normal index 0"});
}

TEST(ReadObj, NonNumericAndNonFiniteCoordinates)
{
    expectError("v 0 0 0\nv 1 2 x\n", {"line 2", "'x'"});
    expectError("v 0 0 0\nv 1 nan 2\n", {"line 2", "non-finite"});
    expectError("v inf 0 0\n", {"line 1", "non-finite"});
    expectError("v 1e999 0 0\n", {"line 1", "out of range"});
    expectError("v 1 2\n", {"line 1", "2 values"});
    expectError("v 1,5 2 3\n", {"line 1", "1,5"});
    expectError("v 0 0 0\nvn 0 0 x\n", {"line 2", "normal"});
    expectError("v 0 0 0\nvt zz\n", {"line 2", "texture coordinate"});
}

TEST(ReadObj, MalformedFaces)
{
    expectError(std::string(kFourVertices) + "f 1 2 a\n", {"line 5", "'a'"});
    expectError(std::string(kFourVertices) + "f 1/2/3/4 2 3\n", {"line 5", "1/2/3/4"});
    expectError(std::string(kFourVertices) + "f 1.5 2 3\n", {"line 5", "1.5"});
    expectError(std::string(kFourVertices) + "f 1// 2 3\n", {"line 5", "normal index"});
    expectError(std::string(kFourVertices) + "f\n", {"line 5", "no vertices"});
}

TEST(ReadObj, BinaryGarbageIsRejected)
{
    std::string nul = std::string(kFourVertices) + "f 1 2 3\n";
    nul[10] = '\0';
    expectError(nul, {"byte 10", "not a text OBJ file"});

    std::string garbage;
    std::uint32_t x = 12345;
    for (int i = 0; i < 4096; ++i) {
        x = x * 1103515245u + 12345u;
        garbage.push_back(static_cast<char>((x >> 16) & 0xff));
    }
    expectError(garbage, {"not a text OBJ file"});
    for (char& c : garbage)
        if (c == '\0') c = '\x01';
    expectError(garbage, {"line 1", "not a text OBJ file"});
    expectError(std::string(kFourVertices) + "# fine\n\x01\x02\x03\x7f\n", {"line 6", "not a text OBJ file"});
}

// === Options

struct CountingSink : ProgressSink {
    int begins = 0, ends = 0;
    std::uint64_t last = 0;
    void begin(const std::string&, std::uint64_t) override { ++begins; }
    void update(std::uint64_t done) override { last = done; }
    void end() override { ++ends; }
};

TEST(ReadObj, ProgressAndMemoryBudget)
{
    std::string text;
    for (int i = 0; i < 100000; ++i) text += "v 1 2 3\n";
    CountingSink sink;
    ReadOptions opts;
    opts.progress = &sink;
    EXPECT_EQ(parse(text, opts).vertexCount(), 100000u);
    EXPECT_EQ(sink.begins, 1);
    EXPECT_EQ(sink.ends, 1);
    EXPECT_EQ(sink.last, text.size());

    ReadOptions tight;
    tight.memoryBudget = 1 << 20; // 100000 positions need 2.4 MB
    EXPECT_THROW(parse(text, tight), InputError);
}

// === Shared models against stats.jsonl

std::map<std::string, std::uint64_t> facesByDegree(const RawGeometry& g)
{
    std::map<std::string, std::uint64_t> m;
    for (std::size_t f = 0; f < g.fileFaces; ++f) ++m[std::to_string(g.faceDegree(f))];
    return m;
}

RawGeometry readShared(const std::string& dir, const std::string& file)
{
    const std::string path = dir + "/" + file;
    detail::FileBuffer buf(path);
    return readObj(buf.data(), buf.size(), path);
}

void checkAgainstStats(const std::string& file)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const auto stats = test::statsFor(file);
    if (stats.is_null()) return;
    const RawGeometry g = readShared(dir, file);
    EXPECT_EQ(g.vertexCount(), stats.at("V").get<std::uint64_t>()) << file;
    EXPECT_EQ(g.fileFaces, stats.at("F").get<std::uint64_t>()) << file;
    EXPECT_EQ(g.faceCount(), g.fileFaces) << file;
    using DegreeMap = std::map<std::string, std::uint64_t>;
    EXPECT_EQ(facesByDegree(g), stats.at("faces_by_deg").get<DegreeMap>()) << file;
    // unref_v: vertices no face uses.
    std::vector<bool> used(g.vertexCount(), false);
    for (const auto i : g.faceIndices) used[i] = true;
    EXPECT_EQ(static_cast<std::uint64_t>(std::count(used.begin(), used.end(), false)),
              stats.at("unref_v").get<std::uint64_t>())
        << file;
}

TEST(ReadObjShared, RockerArm) { checkAgainstStats("clean/rocker-arm.obj"); }
TEST(ReadObjShared, StanfordBunnyZipper) { checkAgainstStats("scans/stanford-bunny_zipper.obj"); }
TEST(ReadObjShared, Moebius) { checkAgainstStats("defects/moebius.obj"); }
TEST(ReadObjShared, OtherDefectsAndSoups)
{
    for (const char* f : {"defects/degenerated.obj", "defects/hourglass_ico.obj", "defects/triple_vierbein.obj",
                          "soups/teapot.obj", "soups/truck_shrec.obj"})
        checkAgainstStats(f);
}

TEST(ReadObjShared, SpotHasTexcoords)
{
    checkAgainstStats("clean/spot.obj");
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const RawGeometry g = readShared(dir, "clean/spot.obj");
    EXPECT_EQ(g.report.texcoords, 3225u); // `grep -c '^vt '` on the file
    EXPECT_FALSE(g.hasNormals());
}

TEST(ReadObjShared, RockerArmFirstVertexExact)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const std::string text = test::readFile(dir + "/clean/rocker-arm.obj");
    const auto v = text.find("v ");
    ASSERT_NE(v, std::string::npos);
    const std::string firstLine = text.substr(v, text.find('\n', v) - v);
    const RawGeometry one = parse(firstLine);
    const RawGeometry g = readShared(dir, "clean/rocker-arm.obj");
    ASSERT_EQ(one.vertexCount(), 1u);
    EXPECT_EQ(g.positions[0], one.positions[0]);
    EXPECT_EQ(g.positions[0][0], std::strtod(firstLine.c_str() + 2, nullptr));
}

} // namespace
} // namespace quadcrust::io
