// SPDX-License-Identifier: MPL-2.0
/// @file read_stl_test.cpp
/// @brief Tests of readStl(): binary/ASCII detection, welding, degenerate faces, malformed input,
/// and the shared STL models against the independent counts in stats.jsonl.
#include "io/errors.h"
#include "io/progress.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

using quadcrust::InputError;
using quadcrust::io::RawGeometry;
using quadcrust::io::readStl;
using quadcrust::test::inputErrorDetail;

namespace {

using Tri = std::array<std::array<float, 3>, 3>;

std::string binaryStl(const std::vector<Tri>& tris, const std::string& header = "",
                      std::uint32_t claimed = std::numeric_limits<std::uint32_t>::max())
{
    std::string out(80, ' ');
    std::memcpy(out.data(), header.data(), std::min<std::size_t>(header.size(), 80));
    const std::uint32_t n = claimed == std::numeric_limits<std::uint32_t>::max()
                                ? static_cast<std::uint32_t>(tris.size())
                                : claimed;
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((n >> (8 * i)) & 0xFF));
    for (const Tri& t : tris) {
        const float normal[3] = {0, 0, 1};
        out.append(reinterpret_cast<const char*>(normal), 12);
        for (const auto& c : t) out.append(reinterpret_cast<const char*>(c.data()), 12);
        out.append("\0\0", 2);
    }
    return out;
}

std::string asciiStl(const std::vector<Tri>& tris, const std::string& name = "test")
{
    std::string out = "solid " + name + "\n";
    char buf[128];
    for (const Tri& t : tris) {
        out += "  facet normal 0 0 1\n    outer loop\n";
        for (const auto& c : t) {
            // %.17g of the float's exact double value: ASCII is parsed at double precision, so
            // this is what makes both encodings decode to the same positions.
            std::snprintf(buf, sizeof buf, "      vertex %.17g %.17g %.17g\n", double(c[0]),
                          double(c[1]), double(c[2]));
            out += buf;
        }
        out += "    endloop\n  endfacet\n";
    }
    out += "endsolid " + name + "\n";
    return out;
}

RawGeometry read(const std::string& bytes, const std::string& path = "mem.stl")
{
    return readStl(bytes.data(), bytes.size(), path);
}

/// A tetrahedron: 4 triangles, 4 distinct corners, coordinates exact in float.
const std::vector<Tri> kTetra = {
    Tri{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
    Tri{{{0, 0, 0}, {0, 0, 1.5f}, {1, 0, 0}}},
    Tri{{{0, 0, 0}, {0, 1, 0}, {0, 0, 1.5f}}},
    Tri{{{1, 0, 0}, {0, 0, 1.5f}, {0, 1, 0}}},
};

void expectTetra(const RawGeometry& g)
{
    ASSERT_EQ(g.vertexCount(), 4u);
    ASSERT_EQ(g.faceCount(), 4u);
    EXPECT_EQ(g.fileFaces, 4u);
    const std::vector<std::array<double, 3>> pos = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1.5}};
    EXPECT_EQ(g.positions, pos);
    const std::vector<std::uint32_t> idx = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
    EXPECT_EQ(g.faceIndices, idx);
    EXPECT_EQ(g.faceOffsets, (std::vector<std::uint32_t>{0, 3, 6, 9, 12}));
    EXPECT_EQ(g.report.stlCorners, 12u);
    EXPECT_EQ(g.report.weldedCorners, 8u);
    EXPECT_FALSE(g.hasNormals()); // facet normals are never turned into vertex normals
    EXPECT_FALSE(g.hasColors());
}

} // namespace

TEST(ReadStl, BinaryAndAsciiOfTheSameTrianglesAreIdentical)
{
    const RawGeometry b = read(binaryStl(kTetra));
    const RawGeometry a = read(asciiStl(kTetra));
    EXPECT_EQ(b.report.format, "stl-binary");
    EXPECT_EQ(a.report.format, "stl-ascii");
    expectTetra(b);
    expectTetra(a);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.faceIndices, b.faceIndices);
    EXPECT_EQ(b.sourcePath, "mem.stl");
}

TEST(ReadStl, BinaryWhoseHeaderStartsWithSolidIsBinary)
{
    const std::string bytes = binaryStl(kTetra, "solid exported by a CAD tool");
    ASSERT_EQ(bytes.compare(0, 5, "solid"), 0);
    const RawGeometry g = read(bytes);
    EXPECT_EQ(g.report.format, "stl-binary");
    expectTetra(g);
}

TEST(ReadStl, AsciiKeywordsAreCaseInsensitiveAndLayoutFree)
{
    const std::string text = "SOLID Mixed\r\nFacet Normal 0 0 1 Outer Loop\r\n"
                             "VERTEX 0 0 0 vertex 1 0 0\r\n Vertex 0 1 0\r\n"
                             "ENDLOOP EndFacet\r\nENDSOLID Mixed\r\n";
    const RawGeometry g = read(text);
    EXPECT_EQ(g.report.format, "stl-ascii");
    ASSERT_EQ(g.vertexCount(), 3u);
    ASSERT_EQ(g.faceCount(), 1u);
    EXPECT_EQ(g.positions[1], (std::array<double, 3>{1, 0, 0}));
}

TEST(ReadStl, AsciiWithSeveralSolidsWeldsAcrossThem)
{
    const std::vector<Tri> first = {Tri{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}};
    const std::vector<Tri> second = {Tri{{{1, 0, 0}, {1, 1, 0}, {0, 1, 0}}},
                                     Tri{{{5, 5, 5}, {6, 5, 5}, {5, 6, 5}}}};
    const RawGeometry g = read(asciiStl(first, "a") + asciiStl(second, "b"));
    EXPECT_EQ(g.faceCount(), 3u);
    EXPECT_EQ(g.fileFaces, 3u);
    EXPECT_EQ(g.vertexCount(), 7u); // (1,0,0) and (0,1,0) shared between the solids
    EXPECT_EQ(g.report.weldedCorners, 2u);
    EXPECT_EQ(g.faceIndices, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2, 4, 5, 6}));
}

TEST(ReadStl, WeldsOnlyBitEqualPositionsAndTreatsSignedZeroAsZero)
{
    const float nudged = std::nextafter(1.0f, 2.0f);
    const std::vector<Tri> tris = {
        Tri{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
        Tri{{{1, 0, 0}, {1, 1, 0}, {0, 1, 0}}},                  // shares an edge: 2 welded corners
        Tri{{{nudged, 0, 0}, {-0.0f, -0.0f, 0}, {0, 1, -0.0f}}}, // 1 ulp off: not welded;
                                                                 // signed zeros weld with 0
    };
    for (const std::string& bytes : {binaryStl(tris), asciiStl(tris)}) {
        const RawGeometry g = read(bytes);
        ASSERT_EQ(g.vertexCount(), 5u) << g.report.format;
        EXPECT_EQ(g.report.stlCorners, 9u);
        EXPECT_EQ(g.report.weldedCorners, 4u);
        EXPECT_EQ(g.faceIndices, (std::vector<std::uint32_t>{0, 1, 2, 1, 3, 2, 4, 0, 2}));
        EXPECT_EQ(g.positions[4][0], double(nudged));
        EXPECT_FALSE(std::signbit(g.positions[0][0]));
    }
}

TEST(ReadStl, DegenerateTrianglesAreKeptAsFaces)
{
    const std::vector<Tri> tris = {
        Tri{{{0, 0, 0}, {0, 0, 0}, {1, 0, 0}}}, // two corners equal
        Tri{{{2, 2, 2}, {2, 2, 2}, {2, 2, 2}}}, // all three equal
        Tri{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}}, // collinear
    };
    for (const std::string& bytes : {binaryStl(tris), asciiStl(tris)}) {
        const RawGeometry g = read(bytes);
        ASSERT_EQ(g.faceCount(), 3u);
        EXPECT_EQ(g.vertexCount(), 4u);
        EXPECT_EQ(g.faceIndices, (std::vector<std::uint32_t>{0, 0, 1, 2, 2, 2, 0, 1, 3}));
    }
}

TEST(ReadStl, TruncatedBinaryFailsWithTheSizeRule)
{
    std::string bytes = binaryStl(std::vector<Tri>(1000, kTetra[0]));
    bytes.resize(4000);
    EXPECT_EQ(inputErrorDetail([&] { read(bytes); }),
              "binary STL header says 1000 triangles (50084 bytes) but file has 4000 bytes");
    // One byte of padding breaks the rule as well: never guess.
    std::string padded = binaryStl(kTetra) + '\0';
    EXPECT_NE(
        inputErrorDetail([&] { read(padded); }).find("header says 4 triangles (284 bytes) but file has 285"),
        std::string::npos);
}

TEST(ReadStl, AbsurdTriangleCountFailsFast)
{
    std::string bytes = binaryStl({}, "", 1000000000u);
    bytes.resize(100, '\x7f');
    EXPECT_EQ(
        inputErrorDetail([&] { read(bytes); }),
        "binary STL header says 1000000000 triangles (50000000084 bytes) but file has 100 bytes");
}

TEST(ReadStl, BinaryStartingWithSolidButWrongSizeExplainsBoth)
{
    std::string bytes = binaryStl(kTetra, "solid part");
    bytes.pop_back();
    const std::string msg = inputErrorDetail([&] { read(bytes); });
    EXPECT_NE(msg.find("not a valid ASCII STL (line 1"), std::string::npos) << msg;
    EXPECT_NE(msg.find("header says 4 triangles, 284 bytes, but file has 283 bytes"),
              std::string::npos)
        << msg;
}

TEST(ReadStl, TooShortAndEmptyInputsFail)
{
    EXPECT_NE(inputErrorDetail([] { read(""); }).find("0 bytes is too short for a binary STL"),
              std::string::npos);
    EXPECT_NE(inputErrorDetail([] { read("hello"); }).find("does not start with 'solid'"),
              std::string::npos);
}

TEST(ReadStl, NonFiniteCoordinatesNameTheTriangle)
{
    std::vector<Tri> tris = kTetra;
    tris[2][1][2] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_EQ(inputErrorDetail([&] { read(binaryStl(tris)); }),
              "triangle 2 (byte 184): non-finite vertex coordinate");
    tris[2][1][2] = std::numeric_limits<float>::infinity();
    EXPECT_EQ(inputErrorDetail([&] { read(binaryStl(tris)); }),
              "triangle 2 (byte 184): non-finite vertex coordinate");

    std::string text = asciiStl(kTetra);
    const std::size_t at = text.find("vertex 0 0 1.5");
    text.replace(at, 14, "vertex 0 0 nan");
    EXPECT_EQ(inputErrorDetail([&] { read(text); }), "line 12: triangle 1: non-finite vertex coordinate");
}

TEST(ReadStl, AsciiSyntaxErrorsGiveTheLine)
{
    std::string text = asciiStl(kTetra);
    // Drop the first "endloop": the parser then meets "endfacet" on line 7.
    text.erase(text.find("    endloop\n"), 12);
    EXPECT_EQ(inputErrorDetail([&] { read(text); }), "line 7: expected 'endloop', found 'endfacet'");

    std::string noEnd = asciiStl(kTetra);
    noEnd.resize(noEnd.find("endsolid"));
    EXPECT_EQ(inputErrorDetail([&] { read(noEnd); }),
              "line 30: unexpected end of file, expected 'facet' or 'endsolid'");

    std::string badNumber = asciiStl(kTetra);
    badNumber.replace(badNumber.find("vertex 1 0 0"), 12, "vertex 1 x 0");
    EXPECT_EQ(inputErrorDetail([&] { read(badNumber); }),
              "line 5: triangle 0: expected a number for vertex coordinate, found 'x'");

    EXPECT_EQ(
        inputErrorDetail([] { read("solid a\nendsolid a\nsolid b\nfacet normal 0 0 1\nouter loop\n"); }),
        "line 6: unexpected end of file, expected 'vertex'");
    EXPECT_EQ(inputErrorDetail([] { read("solid a\nendsolid a\ngarbage\n"); }),
              "line 3: expected 'solid' or end of file, found 'garbage'");
}

TEST(ReadStl, ReportsProgressPerBatch)
{
    struct Sink : quadcrust::ProgressSink {
        int begins = 0, ends = 0;
        std::uint64_t total = 0, last = 0;
        void begin(const std::string&, std::uint64_t t) override { ++begins, total = t; }
        void update(std::uint64_t d) override { last = d; }
        void end() override { ++ends; }
    } sink;
    quadcrust::io::ReadOptions opts;
    opts.progress = &sink;
    const std::string bytes = binaryStl(std::vector<Tri>(70000, kTetra[0]));
    const RawGeometry g = readStl(bytes.data(), bytes.size(), "mem.stl", opts);
    EXPECT_EQ(g.vertexCount(), 3u);
    EXPECT_EQ(sink.begins, 1);
    EXPECT_EQ(sink.ends, 1);
    EXPECT_EQ(sink.total, 70000u);
    EXPECT_EQ(sink.last, 65536u);
}

TEST(ReadStl, MemoryBudgetRefusesLargeFiles)
{
    quadcrust::io::ReadOptions opts;
    const auto budgetError = [&](const std::string& bytes) {
        return inputErrorDetail([&] { readStl(bytes.data(), bytes.size(), "mem.stl", opts); });
    };
    // Indices alone (16 bytes a triangle) exceed 1000 bytes: refused before decoding.
    opts.memoryBudget = 1000;
    EXPECT_NE(budgetError(binaryStl(std::vector<Tri>(1000, kTetra[0]))).find("memory budget"),
              std::string::npos);
    // A soup whose corners are all distinct: the indices fit 4 MiB, the positions do not.
    std::vector<Tri> soup;
    for (int i = 0; i < 70000; ++i) {
        const float f = static_cast<float>(i);
        soup.push_back(Tri{{{f, 0, 0}, {f, 1, 0}, {f, 0, 1}}});
    }
    opts.memoryBudget = 4u << 20;
    EXPECT_NE(budgetError(binaryStl(soup)).find("more than the memory budget of 4 MiB"),
              std::string::npos);
    EXPECT_NE(budgetError(asciiStl(soup)).find("more than the memory budget of 4 MiB"),
              std::string::npos);
    // The same triangles welded into one are well inside the budget.
    EXPECT_EQ(readStl(binaryStl(std::vector<Tri>(70000, kTetra[0])).data(), 84 + 50 * 70000,
                      "mem.stl", opts)
                  .vertexCount(),
              3u);
}

// === Shared third-party models against stats.jsonl

TEST(ReadStl, SharedModelsMatchIndependentCounts)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const struct {
        const char* file;
        const char* format;
    } models[] = {
        {"defects/pig.stl", "stl-binary"},
        {"soups/conrod.stl", "stl-binary"},
        {"soups/abc_00000002_trimesh_001.stl", "stl-binary"},
        {"soups/thingi10k_138201.stl", "stl-ascii"},
        {"soups/thingi10k_63451.stl", "stl-ascii"},
        {"soups/thingi10k_68254.stl", "stl-ascii"},
        {"soups/thingi10k_73342.stl", "stl-ascii"},
    };
    for (const auto& m : models) {
        SCOPED_TRACE(m.file);
        const std::string bytes = quadcrust::test::readFile(dir + "/" + m.file);
        ASSERT_FALSE(bytes.empty());
        const RawGeometry g = readStl(bytes.data(), bytes.size(), m.file);
        const nlohmann::json stats = quadcrust::test::statsFor(m.file);
        const auto statOf = [&](const char* key) { return stats.is_object() ? stats.value(key, -1LL) : -1LL; };
        const long long v = statOf("V");
        const long long f = statOf("F");
        const long long corners = statOf("stl_corner_verts");
        ASSERT_GT(v, 0);
        EXPECT_EQ(g.report.format, m.format);
        EXPECT_EQ(static_cast<long long>(g.vertexCount()), v);
        EXPECT_EQ(static_cast<long long>(g.faceCount()), f);
        EXPECT_EQ(static_cast<long long>(g.fileFaces), f);
        EXPECT_EQ(static_cast<long long>(g.report.stlCorners), corners);
        EXPECT_EQ(static_cast<long long>(g.report.weldedCorners), corners - v);
        for (std::size_t i = 0; i < g.faceCount(); ++i) ASSERT_EQ(g.faceDegree(i), 3u);
        std::uint32_t maxIndex = 0;
        for (std::uint32_t i : g.faceIndices) maxIndex = std::max(maxIndex, i);
        EXPECT_EQ(static_cast<long long>(maxIndex) + 1, v); // no unreferenced vertex
    }
}
