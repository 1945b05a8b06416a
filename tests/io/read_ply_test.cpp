// SPDX-License-Identifier: MPL-2.0
/// @file read_ply_test.cpp
/// @brief Tests of readPly(): the three encodings, property layouts and types, range grids,
/// the shared PLY models against stats.jsonl, and malformed input.
#include "io/errors.h"
#include "io/progress.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace quadcrust::io {
namespace {

// === Helpers to build PLY files in memory

/// Binary record builder; every value is written in the chosen byte order.
struct Bytes {
    bool bigEndian = false;
    std::string data;

    template <typename T>
    Bytes& put(T v)
    {
        char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        if (bigEndian) std::reverse(b, b + sizeof(T));
        data.append(b, sizeof(T));
        return *this;
    }
};

RawGeometry readString(const std::string& s, const std::string& name = "test.ply")
{
    return readPly(s.data(), s.size(), name);
}

#define EXPECT_ERROR_HAS(text, ...)                                                                \
    do {                                                                                           \
        const std::string msg_ = test::inputErrorDetail([&] { readString(text); }, "test.ply");     \
        for (const std::string& part_ : std::vector<std::string>{__VA_ARGS__})                     \
            EXPECT_NE(msg_.find(part_), std::string::npos) << "message: " << msg_ << "\nmissing: " << part_; \
    } while (0)

using test::facesOf;

void expectSameGeometry(const RawGeometry& a, const RawGeometry& b)
{
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.colors, b.colors);
    EXPECT_EQ(a.faceOffsets, b.faceOffsets);
    EXPECT_EQ(a.faceIndices, b.faceIndices);
    EXPECT_EQ(a.fileFaces, b.fileFaces);
}

// A square pyramid: 5 vertices, one quad base and four triangles; exactly representable floats.
const double kPyr[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0.75}};
const std::vector<std::vector<int>> kPyrFaces = {{0, 3, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};

std::string pyramidHeader(const char* format)
{
    return std::string("ply\nformat ") + format +
           " 1.0\ncomment test pyramid\nelement vertex 5\nproperty float x\nproperty float y\n"
           "property float z\nelement face 5\nproperty list uchar int vertex_indices\nend_header\n";
}

std::string pyramidAscii()
{
    std::ostringstream s;
    s << pyramidHeader("ascii");
    for (const auto& p : kPyr) s << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
    for (const auto& f : kPyrFaces) {
        s << f.size();
        for (int i : f) s << ' ' << i;
        s << '\n';
    }
    return s.str();
}

std::string pyramidBinary(bool bigEndian)
{
    Bytes b{bigEndian, pyramidHeader(bigEndian ? "binary_big_endian" : "binary_little_endian")};
    for (const auto& p : kPyr) b.put(float(p[0])).put(float(p[1])).put(float(p[2]));
    for (const auto& f : kPyrFaces) {
        b.put(std::uint8_t(f.size()));
        for (int i : f) b.put(std::int32_t(i));
    }
    return b.data;
}

void expectPyramid(const RawGeometry& g)
{
    ASSERT_EQ(g.vertexCount(), 5u);
    for (int v = 0; v < 5; ++v)
        for (int k = 0; k < 3; ++k) EXPECT_EQ(g.positions[v][k], kPyr[v][k]) << "vertex " << v;
    ASSERT_EQ(g.faceCount(), 5u);
    EXPECT_EQ(g.fileFaces, 5u);
    for (std::size_t f = 0; f < 5; ++f)
        EXPECT_EQ(std::vector<int>(g.faceBegin(f), g.faceBegin(f) + g.faceDegree(f)), kPyrFaces[f]);
    EXPECT_FALSE(g.hasNormals());
    EXPECT_FALSE(g.hasColors());
    EXPECT_EQ(g.report.rangeGridTriangles, 0u);
    EXPECT_TRUE(g.report.skippedElements.empty());
}

// === The three encodings

TEST(ReadPly, AsciiBinaryLeAndBeGiveTheSameGeometry)
{
    const RawGeometry a = readString(pyramidAscii());
    const RawGeometry le = readString(pyramidBinary(false));
    const RawGeometry be = readString(pyramidBinary(true));
    expectPyramid(a);
    expectSameGeometry(a, le);
    expectSameGeometry(a, be);
    EXPECT_EQ(a.report.format, "ply-ascii");
    EXPECT_EQ(le.report.format, "ply-binary-le");
    EXPECT_EQ(be.report.format, "ply-binary-be");
    EXPECT_EQ(le.sourcePath, "test.ply");
}

TEST(ReadPly, CrlfHeaderAndDataAreTolerated)
{
    std::string s = pyramidAscii(), crlf;
    for (char c : s) {
        if (c == '\n') crlf += '\r';
        crlf += c;
    }
    expectPyramid(readString(crlf));

    // Binary with a CRLF header: the data starts right after "end_header\r\n".
    std::string bin = pyramidBinary(false);
    const std::size_t split = bin.find("end_header\n") + 11;
    std::string head = bin.substr(0, split), crlfBin;
    for (char c : head) {
        if (c == '\n') crlfBin += '\r';
        crlfBin += c;
    }
    expectPyramid(readString(crlfBin + bin.substr(split)));
}

TEST(ReadPly, ObjInfoAndCommentsAnywhereInTheHeader)
{
    std::string s = pyramidAscii();
    s.insert(s.find("element face"), "comment between elements\nobj_info anything 1 2 3\n");
    expectPyramid(readString(s));
}

// === Layouts and types

TEST(ReadPly, PropertyOrderPermutationsAndExtraPropertiesAreSkipped)
{
    // z first, an extra scalar and an extra list inside the vertex, an extra face scalar before
    // and after the index list.
    const std::string header = "element vertex 5\nproperty float z\nproperty double quality\n"
                               "property float x\nproperty list uchar float texlist\nproperty float y\n"
                               "element face 5\nproperty uchar flags\nproperty list uchar int vertex_indices\n"
                               "property int tag\nend_header\n";
    std::ostringstream a;
    a << "ply\nformat ascii 1.0\n" << header;
    for (const auto& p : kPyr) a << p[2] << " 7.5 " << p[0] << " 2 0.25 0.5 " << p[1] << '\n';
    for (const auto& f : kPyrFaces) {
        a << "3 " << f.size();
        for (int i : f) a << ' ' << i;
        a << " 99\n";
    }
    expectPyramid(readString(a.str()));

    for (bool be : {false, true}) {
        Bytes b{be, std::string("ply\nformat ") + (be ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" +
                        header};
        for (const auto& p : kPyr) {
            b.put(float(p[2])).put(7.5).put(float(p[0])).put(std::uint8_t(3));
            b.put(1.f).put(2.f).put(3.f).put(float(p[1]));
        }
        for (const auto& f : kPyrFaces) {
            b.put(std::uint8_t(0xAB)).put(std::uint8_t(f.size()));
            for (int i : f) b.put(std::int32_t(i));
            b.put(std::int32_t(-5));
        }
        expectPyramid(readString(b.data));
    }
}

TEST(ReadPly, MixedScalarTypesForPositions)
{
    // x double, y int16, z uchar; synonyms of the type names are accepted.
    const std::string header = "element vertex 3\nproperty float64 x\nproperty short y\nproperty uint8 z\n"
                               "element face 1\nproperty list uint8 int32 vertex_indices\nend_header\n";
    const double xs[3] = {0.1, -2.5, 1e-300};
    const std::int16_t ys[3] = {-32768, 0, 32767};
    const std::uint8_t zs[3] = {0, 128, 255};
    std::vector<RawGeometry> gs;
    {
        std::ostringstream a;
        a.precision(17);
        a << "ply\nformat ascii 1.0\n" << header;
        for (int i = 0; i < 3; ++i) a << xs[i] << ' ' << ys[i] << ' ' << int(zs[i]) << '\n';
        a << "3 0 1 2\n";
        gs.push_back(readString(a.str()));
    }
    for (bool be : {false, true}) {
        Bytes b{be, std::string("ply\nformat ") + (be ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" +
                        header};
        for (int i = 0; i < 3; ++i) b.put(xs[i]).put(ys[i]).put(zs[i]);
        b.put(std::uint8_t(3)).put(0).put(1).put(2);
        gs.push_back(readString(b.data));
    }
    for (const RawGeometry& g : gs) {
        ASSERT_EQ(g.vertexCount(), 3u);
        for (int i = 0; i < 3; ++i) {
            EXPECT_EQ(g.positions[i][0], xs[i]);
            EXPECT_EQ(g.positions[i][1], ys[i]);
            EXPECT_EQ(g.positions[i][2], zs[i]);
        }
        EXPECT_EQ(facesOf(g), (std::vector<std::vector<std::uint32_t>>{{0, 1, 2}}));
    }
}

template <typename Count, typename Index>
std::string listTypesFile(const char* countName, const char* indexName, bool be)
{
    Bytes b{be, std::string("ply\nformat ") + (be ? "binary_big_endian" : "binary_little_endian") +
                    " 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                    "element face 5\nproperty list " + countName + " " + indexName +
                    " vertex_indices\nend_header\n"};
    for (const auto& p : kPyr) b.put(float(p[0])).put(float(p[1])).put(float(p[2]));
    for (const auto& f : kPyrFaces) {
        b.put(Count(f.size()));
        for (int i : f) b.put(Index(i));
    }
    return b.data;
}

TEST(ReadPly, ListCountAndIndexTypes)
{
    for (bool be : {false, true}) {
        SCOPED_TRACE(be ? "big endian" : "little endian");
        expectPyramid(readString(listTypesFile<std::uint8_t, std::int32_t>("uchar", "int", be)));
        expectPyramid(readString(listTypesFile<std::uint8_t, std::uint32_t>("uchar", "uint", be)));
        expectPyramid(readString(listTypesFile<std::uint16_t, std::int32_t>("ushort", "int", be)));
        expectPyramid(readString(listTypesFile<std::int32_t, std::int32_t>("int", "int", be)));
        expectPyramid(readString(listTypesFile<std::uint32_t, std::uint16_t>("uint", "ushort", be)));
        expectPyramid(readString(listTypesFile<std::int8_t, std::uint8_t>("char", "uchar", be)));
        expectPyramid(readString(listTypesFile<std::int16_t, std::int16_t>("int16", "int16", be)));
    }
}

TEST(ReadPly, ElementsInAnyOrderAndUnknownElementsSkipped)
{
    // face before vertex, and two unknown elements (one with a list) around them.
    const std::string header = "element edge 2\nproperty int vertex1\nproperty int vertex2\n"
                               "element face 5\nproperty list uchar int vertex_indices\n"
                               "element material 2\nproperty list ushort uchar name\nproperty float shininess\n"
                               "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                               "end_header\n";
    {
        std::ostringstream a;
        a << "ply\nformat ascii 1.0\n" << header << "0 1\n1 2\n";
        for (const auto& f : kPyrFaces) {
            a << f.size();
            for (int i : f) a << ' ' << i;
            a << '\n';
        }
        a << "3 65 66 67 0.5\n0 1\n";
        for (const auto& p : kPyr) a << p[0] << ' ' << p[1] << ' ' << p[2] << '\n';
        const RawGeometry g = readString(a.str());
        expectPyramid(readString(pyramidAscii())); // reference
        EXPECT_EQ(g.positions, readString(pyramidAscii()).positions);
        EXPECT_EQ(g.faceIndices, readString(pyramidAscii()).faceIndices);
        EXPECT_EQ(g.report.skippedElements, (std::vector<std::string>{"edge", "material"}));
    }
    for (bool be : {false, true}) {
        Bytes b{be, std::string("ply\nformat ") + (be ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" +
                        header};
        b.put(0).put(1).put(1).put(2);
        for (const auto& f : kPyrFaces) {
            b.put(std::uint8_t(f.size()));
            for (int i : f) b.put(std::int32_t(i));
        }
        b.put(std::uint16_t(3)).put('A').put('B').put('C').put(0.5f);
        b.put(std::uint16_t(0)).put(1.f);
        for (const auto& p : kPyr) b.put(float(p[0])).put(float(p[1])).put(float(p[2]));
        RawGeometry g = readString(b.data);
        g.report.skippedElements.clear();
        expectPyramid(g);
        EXPECT_EQ(readString(b.data).report.skippedElements, (std::vector<std::string>{"edge", "material"}));
    }
}

TEST(ReadPly, NormalsAndUcharColoursWithAndWithoutAlpha)
{
    const std::string s = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                          "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                          "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n"
                          "end_header\n0 0 0 0 0 1 10 20 30 40\n1 2 3 0.6 0.8 0 255 0 7 255\n";
    const RawGeometry g = readString(s);
    ASSERT_TRUE(g.hasNormals());
    ASSERT_TRUE(g.hasColors());
    EXPECT_EQ(g.normals[0], (std::array<float, 3>{0, 0, 1}));
    EXPECT_EQ(g.normals[1], (std::array<float, 3>{0.6f, 0.8f, 0}));
    EXPECT_EQ(g.colors[0], (std::array<std::uint8_t, 4>{10, 20, 30, 40}));
    EXPECT_EQ(g.colors[1], (std::array<std::uint8_t, 4>{255, 0, 7, 255}));
    EXPECT_EQ(g.faceCount(), 0u);
    EXPECT_EQ(g.fileFaces, 0u);

    // No alpha: opaque. Big endian with the colour before the position.
    Bytes b{true, "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty uchar blue\n"
                  "property uchar green\nproperty uchar red\nproperty float x\nproperty float y\n"
                  "property float z\nend_header\n"};
    b.put(std::uint8_t(3)).put(std::uint8_t(2)).put(std::uint8_t(1)).put(1.f).put(2.f).put(3.f);
    const RawGeometry c = readString(b.data);
    ASSERT_TRUE(c.hasColors());
    EXPECT_FALSE(c.hasNormals());
    EXPECT_EQ(c.colors[0], (std::array<std::uint8_t, 4>{1, 2, 3, 255}));
    EXPECT_EQ(c.positions[0], (std::array<double, 3>{1, 2, 3}));
}

TEST(ReadPly, FloatColoursAreScaledAndPartialNormalsIgnored)
{
    // Only nx and ny: no normals. Float colours in [0, 1] map to 0..255, clamped outside.
    Bytes b{false, "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\n"
                   "property float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                   "property float red\nproperty float green\nproperty double blue\nproperty float alpha\n"
                   "end_header\n"};
    b.put(0.f).put(0.f).put(0.f).put(1.f).put(0.f).put(1.f).put(0.5f).put(0.0).put(0.25f);
    b.put(1.f).put(1.f).put(1.f).put(0.f).put(1.f).put(2.f).put(-1.f).put(1.0).put(1.f);
    const RawGeometry g = readString(b.data);
    EXPECT_FALSE(g.hasNormals());
    ASSERT_TRUE(g.hasColors());
    EXPECT_EQ(g.colors[0], (std::array<std::uint8_t, 4>{255, 128, 0, 64}));
    EXPECT_EQ(g.colors[1], (std::array<std::uint8_t, 4>{255, 0, 255, 255}));
}

TEST(ReadPly, DegenerateFacesAreKeptAndVertexIndexNameAccepted)
{
    const std::string s = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 5\nproperty list uchar uint vertex_index\nend_header\n"
                          "0 0 0\n1 0 0\n0 1 0\n0\n1 2\n2 0 0\n3 0 1 2\n3 0 1 2\n";
    const RawGeometry g = readString(s);
    EXPECT_EQ(g.fileFaces, 5u);
    EXPECT_EQ(facesOf(g), (std::vector<std::vector<std::uint32_t>>{{}, {2}, {0, 0}, {0, 1, 2}, {0, 1, 2}}));
}

TEST(ReadPly, LargeBinaryFaceDegree)
{
    // A 300-gon needs a ushort count.
    Bytes b{false, "ply\nformat binary_little_endian 1.0\nelement vertex 300\nproperty float x\n"
                   "property float y\nproperty float z\nelement face 1\nproperty list ushort int vertex_indices\n"
                   "end_header\n"};
    for (int i = 0; i < 300; ++i) b.put(float(std::cos(i * 0.02))).put(float(std::sin(i * 0.02))).put(0.f);
    b.put(std::uint16_t(300));
    for (int i = 0; i < 300; ++i) b.put(std::int32_t(i));
    const RawGeometry g = readString(b.data);
    ASSERT_EQ(g.faceCount(), 1u);
    ASSERT_EQ(g.faceDegree(0), 300u);
    EXPECT_EQ(g.faceBegin(0)[299], 299u);
}

TEST(ReadPly, EmptyElementsAreFine)
{
    const RawGeometry g = readString("ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\n"
                                     "property float y\nproperty float z\nelement face 0\n"
                                     "property list uchar int vertex_indices\nend_header\n");
    EXPECT_EQ(g.vertexCount(), 0u);
    EXPECT_EQ(g.faceCount(), 0u);
    const RawGeometry b = readString("ply\nformat binary_little_endian 1.0\nelement vertex 0\n"
                                     "property float x\nproperty float y\nproperty float z\nend_header\n");
    EXPECT_EQ(b.vertexCount(), 0u);
}

TEST(ReadPly, MemoryBudgetIsChecked)
{
    const std::string s = pyramidBinary(false);
    ReadOptions opts;
    opts.memoryBudget = 64; // 5 vertices x 24 bytes alone exceed it
    EXPECT_THROW(readPly(s.data(), s.size(), "test.ply", opts), InputError);
    opts.memoryBudget = 1 << 20;
    expectPyramid(readPly(s.data(), s.size(), "test.ply", opts));
}

/// Records the calls a reader makes on its progress sink.
struct RecordingSink : ProgressSink {
    std::vector<std::string> phases;
    std::vector<std::uint64_t> totals;
    int open = 0;
    std::uint64_t last = 0;
    bool monotone = true;
    void begin(const std::string& phase, std::uint64_t total) override
    {
        phases.push_back(phase);
        totals.push_back(total);
        ++open;
        last = 0;
    }
    void update(std::uint64_t done) override
    {
        monotone = monotone && done >= last;
        last = done;
    }
    void end() override { --open; }
};

TEST(ReadPly, ReportsProgressPerElement)
{
    RecordingSink sink;
    ReadOptions opts;
    opts.progress = &sink;
    const std::string s = pyramidAscii();
    expectPyramid(readPly(s.data(), s.size(), "test.ply", opts));
    EXPECT_EQ(sink.phases, (std::vector<std::string>{"reading vertex", "reading face"}));
    EXPECT_EQ(sink.totals, (std::vector<std::uint64_t>{5, 5}));
    EXPECT_EQ(sink.open, 0);
    EXPECT_TRUE(sink.monotone);
}

// === Range grids

/// A 3x3 range grid over a 3x3 lattice of points; @p invalid cells hold no sample.
std::string rangeGrid3x3(const std::vector<int>& invalid, bool binary)
{
    int n = 9 - static_cast<int>(invalid.size());
    std::string h = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
                    " 1.0\nobj_info num_cols 3\nobj_info num_rows 3\nelement vertex " + std::to_string(n) +
                    "\nproperty float x\nproperty float y\nproperty float z\nelement range_grid 9\n"
                    "property list uchar int vertex_indices\nend_header\n";
    Bytes b{false, h};
    std::ostringstream a;
    a << h;
    // As in the Stanford scans: the column runs along +x, the row along +y.
    for (int cell = 0; cell < 9; ++cell) {
        if (std::find(invalid.begin(), invalid.end(), cell) != invalid.end()) continue;
        const float x = float(cell % 3), y = float(cell / 3);
        b.put(x).put(y).put(0.f);
        a << x << ' ' << y << " 0\n";
    }
    int next = 0;
    for (int cell = 0; cell < 9; ++cell) {
        if (std::find(invalid.begin(), invalid.end(), cell) != invalid.end()) {
            b.put(std::uint8_t(0));
            a << "0\n";
        } else {
            b.put(std::uint8_t(1)).put(std::int32_t(next));
            a << "1 " << next++ << '\n';
        }
    }
    return binary ? b.data : a.str();
}

/// z component of the (unnormalised) normal of triangle f.
double normalZ(const RawGeometry& g, std::size_t f)
{
    const auto& a = g.positions[g.faceBegin(f)[0]];
    const auto& b = g.positions[g.faceBegin(f)[1]];
    const auto& c = g.positions[g.faceBegin(f)[2]];
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

TEST(ReadPly, RangeGridTriangulation)
{
    for (bool binary : {false, true}) {
        SCOPED_TRACE(binary ? "binary" : "ascii");
        // Full grid: 4 blocks x 2 triangles.
        const RawGeometry full = readString(rangeGrid3x3({}, binary));
        EXPECT_EQ(full.vertexCount(), 9u);
        EXPECT_EQ(full.fileFaces, 0u);
        EXPECT_EQ(full.report.rangeGridTriangles, 8u);
        EXPECT_EQ(full.faceCount(), 8u);
        EXPECT_TRUE(full.report.skippedElements.empty());
        // Corner (0,0) missing: one block with 3 samples (1 triangle), three full (6).
        const RawGeometry corner = readString(rangeGrid3x3({0}, binary));
        EXPECT_EQ(corner.vertexCount(), 8u);
        EXPECT_EQ(corner.report.rangeGridTriangles, 7u);
        EXPECT_EQ(corner.faceCount(), 7u);
        // Centre missing: every block has 3 samples.
        const RawGeometry centre = readString(rangeGrid3x3({4}, binary));
        EXPECT_EQ(centre.report.rangeGridTriangles, 4u);
        // Two opposite corners of every block missing: no triangles.
        const RawGeometry sparse = readString(rangeGrid3x3({1, 3, 4, 5, 7}, binary));
        EXPECT_EQ(sparse.report.rangeGridTriangles, 0u);
        EXPECT_EQ(sparse.vertexCount(), 4u);

        for (const RawGeometry* g : {&full, &corner, &centre}) {
            double area = 0;
            for (std::size_t f = 0; f < g->faceCount(); ++f) {
                ASSERT_EQ(g->faceDegree(f), 3u);
                // Consistent orientation: counter-clockwise as the scanner sees it (+z normal).
                EXPECT_GT(normalZ(*g, f), 0) << "triangle " << f;
                area += 0.5 * normalZ(*g, f);
            }
            // Full grid covers the 2x2 square; a missing corner cuts off half a cell; a missing
            // centre leaves the four corner triangles (each half a cell).
            const double expected = g == &full ? 4.0 : g == &corner ? 3.5 : 2.0;
            EXPECT_DOUBLE_EQ(area, expected);
        }
    }
}

TEST(ReadPly, RangeGridTrianglesComeAfterFileFaces)
{
    std::string s = "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\nelement vertex 4\n"
                    "property float x\nproperty float y\nproperty float z\nelement face 1\n"
                    "property list uchar int vertex_indices\nelement range_grid 4\n"
                    "property list uchar int vertex_indices\nend_header\n"
                    "0 0 0\n1 0 0\n0 1 0\n1 1 0\n2 3 1\n1 0\n1 1\n1 2\n1 3\n";
    const RawGeometry g = readString(s);
    EXPECT_EQ(g.fileFaces, 1u);
    EXPECT_EQ(g.report.rangeGridTriangles, 2u);
    ASSERT_EQ(g.faceCount(), 3u);
    EXPECT_EQ(facesOf(g)[0], (std::vector<std::uint32_t>{3, 1}));
    // Cells a=0, b=1 (row 0), d=2, e=3 (row 1) split along b-d into (a, b, d) and (b, e, d).
    EXPECT_EQ(facesOf(g)[1], (std::vector<std::uint32_t>{0, 1, 2}));
    EXPECT_EQ(facesOf(g)[2], (std::vector<std::uint32_t>{1, 3, 2}));
}

TEST(ReadPly, RangeGridErrors)
{
    const std::string body = "element vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
                             "element range_grid 4\nproperty list uchar int vertex_indices\nend_header\n"
                             "0 0 0\n1 0\n0\n0\n0\n";
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + body, "num_cols", "num_rows");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nobj_info num_cols 2\n" + body, "num_rows");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nobj_info num_cols 3\nobj_info num_rows 2\n" + body, "range_grid",
                     "4 cells", "3*2");
    EXPECT_NO_THROW(readString("ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\n" + body));
    // A cell with two indices, and an index out of range.
    std::string two = "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\n" + body;
    two.replace(two.find("1 0\n0\n"), 6, "1 0\n2 0 0\n");
    EXPECT_ERROR_HAS(two, "range_grid cell 1", "2 indices");
    std::string bad = "ply\nformat ascii 1.0\nobj_info num_cols 2\nobj_info num_rows 2\n" + body;
    bad.replace(bad.find("1 0\n"), 4, "1 5\n");
    EXPECT_ERROR_HAS(bad, "range_grid cell 0", "index 5 out of range");
}

// === Shared models

/// Counts of one file from stats.jsonl.
struct Stats {
    long long V = -1, F = -1;
    std::map<int, long long> facesByDeg;
};

Stats statsFor(const std::string& file)
{
    const nlohmann::json row = test::statsFor(file);
    Stats s;
    if (!row.is_object()) return s;
    s.V = row.value("V", -1LL);
    s.F = row.value("F", -1LL);
    if (row.contains("faces_by_deg"))
        for (const auto& [deg, count] : row.at("faces_by_deg").items()) s.facesByDeg[std::stoi(deg)] = count.get<long long>();
    return s;
}

RawGeometry readShared(const std::string& dir, const std::string& file)
{
    const std::string data = test::readFile(dir + "/" + file);
    EXPECT_FALSE(data.empty()) << "missing " << file;
    return readPly(data.data(), data.size(), file);
}

void expectMatchesStats(const std::string& file, const RawGeometry& g)
{
    const Stats s = statsFor(file);
    ASSERT_GE(s.V, 0) << file << " not in stats.jsonl";
    EXPECT_EQ(static_cast<long long>(g.vertexCount()), s.V) << file;
    EXPECT_EQ(static_cast<long long>(g.fileFaces), s.F) << file;
    std::map<int, long long> deg;
    for (std::size_t f = 0; f < g.fileFaces; ++f) ++deg[static_cast<int>(g.faceDegree(f))];
    EXPECT_EQ(deg, s.facesByDeg) << file;
}

TEST(ReadPlyShared, StanfordRangeScan)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const RawGeometry g = readShared(dir, "scans/stanford_bun000.ply");
    EXPECT_EQ(g.report.format, "ply-ascii");
    EXPECT_EQ(g.vertexCount(), 40256u);
    EXPECT_EQ(g.fileFaces, 0u);
    EXPECT_GT(g.report.rangeGridTriangles, 70000u);
    EXPECT_EQ(g.faceCount(), g.report.rangeGridTriangles);
    EXPECT_EQ(statsFor("scans/stanford_bun000.ply").V, 40256);
    // Every triangle is a real triangle of distinct samples, and they face the scanner (+z).
    std::size_t facing = 0;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        ASSERT_EQ(g.faceDegree(f), 3u);
        const std::uint32_t* t = g.faceBegin(f);
        ASSERT_TRUE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2]);
        if (normalZ(g, f) > 0) ++facing;
    }
    EXPECT_GT(facing, g.faceCount() * 9 / 10);
    EXPECT_FALSE(g.hasNormals());
    // The first sample as written in the file, rounded to its declared type (float).
    EXPECT_EQ(g.positions[0][0], double(-0.06325f));
    EXPECT_EQ(g.positions[0][1], double(0.0359793f));
    EXPECT_EQ(g.positions[0][2], double(0.0420873f));
}

TEST(ReadPlyShared, BinaryModelsMatchStats)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    for (const char* file : {"clean/bob_small.ply", "scans/Laurana50k.ply", "defects/two-boxes-bad-self-union.ply",
                             "defects/many_small_holes.ply", "defects/non_manif_hole.ply",
                             "defects/pymeshfix_StanfordBunny.ply"}) {
        SCOPED_TRACE(file);
        const RawGeometry g = readShared(dir, file);
        EXPECT_EQ(g.report.format, "ply-binary-le");
        EXPECT_EQ(g.report.rangeGridTriangles, 0u);
        EXPECT_EQ(g.faceCount(), g.fileFaces);
        expectMatchesStats(file, g);
    }
    const RawGeometry bob = readShared(dir, "clean/bob_small.ply");
    EXPECT_EQ(bob.vertexCount(), 250u);
    EXPECT_EQ(bob.fileFaces, 500u);
    EXPECT_FALSE(bob.hasColors());

    const RawGeometry laurana = readShared(dir, "scans/Laurana50k.ply");
    EXPECT_EQ(laurana.vertexCount(), 27861u);
    EXPECT_EQ(laurana.fileFaces, 49954u);
    ASSERT_TRUE(laurana.hasColors());
    bool anyColour = false;
    for (const auto& c : laurana.colors) anyColour = anyColour || c[0] != c[1] || c[0] != 0;
    EXPECT_TRUE(anyColour);

    // Double coordinates come through at full precision: some are not floats.
    const RawGeometry boxes = readShared(dir, "defects/two-boxes-bad-self-union.ply");
    EXPECT_EQ(boxes.vertexCount(), 486u);
    EXPECT_EQ(boxes.fileFaces, 708u);
    bool notFloat = false;
    for (const auto& p : boxes.positions)
        for (double c : p) notFloat = notFloat || static_cast<double>(static_cast<float>(c)) != c;
    EXPECT_TRUE(notFloat);
}

// === Malformed input

const std::string kVertexHeader = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";

TEST(ReadPlyMalformed, HeaderProblems)
{
    EXPECT_ERROR_HAS("", "empty file");
    EXPECT_ERROR_HAS("ply", "end_header");
    EXPECT_ERROR_HAS("ply\n", "end_header");
    EXPECT_ERROR_HAS("PLY\nformat ascii 1.0\n", "line 1", "not a PLY file");
    EXPECT_ERROR_HAS(std::string("\x7f\x45\x4c\x46\x02\x01\x01\x00\x00\x00", 10), "not a PLY file");
    EXPECT_ERROR_HAS("solid cube\nfacet normal 0 0 1\n", "not a PLY file");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + kVertexHeader + "0 0 0\n", "line 7", "missing 'end_header'");
    EXPECT_ERROR_HAS("ply\nformat binary_middle_endian 1.0\n" + kVertexHeader + "end_header\n", "line 2",
                     "unknown PLY format 'binary_middle_endian'");
    EXPECT_ERROR_HAS("ply\nformat ascii 2.0\n" + kVertexHeader + "end_header\n", "line 2", "version");
    EXPECT_ERROR_HAS("ply\n" + kVertexHeader + "end_header\n", "format");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n", "line 4",
                     "unknown PLY type 'float128'");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nelement face 1\nproperty list uchar long vertex_indices\nend_header\n",
                     "line 4", "unknown PLY type 'long'");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\nend_header\n",
                     "line 4", "not an integer type");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "line 3", "before any 'element'");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", "line 3", "count");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
                     "no property 'z'");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
                     "no 'element vertex'");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + kVertexHeader + "property float x\nend_header\n", "duplicate",
                     "'x'");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + kVertexHeader + "element face 0\nproperty int flags\nend_header\n",
                     "no 'vertex_indices' list");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + kVertexHeader + "frobnicate 3\nend_header\n", "line 7",
                     "unknown header keyword 'frobnicate'");
}

TEST(ReadPlyMalformed, AbsurdCountsFailFast)
{
    // 10^12 vertices claimed by a file of about 200 bytes: must fail before allocating.
    for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
        std::string s = std::string("ply\nformat ") + format +
                        " 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\n"
                        "property float z\nend_header\n";
        s += std::string(200 - s.size(), '\0');
        EXPECT_ERROR_HAS(s, "header claims 1000000000000 records of element vertex");
    }
    // Same for faces, and for an unknown element without properties.
    EXPECT_ERROR_HAS("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                     "property float z\nelement face 99999999999\nproperty list uchar int vertex_indices\n"
                     "end_header\n0123456789",
                     "99999999999", "face");
    EXPECT_ERROR_HAS("ply\nformat binary_little_endian 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
                     "property float z\nelement nothing 99999999999999\nend_header\n",
                     "nothing");
}

TEST(ReadPlyMalformed, TruncatedBinary)
{
    const std::string full = pyramidBinary(false);
    const std::size_t header = full.find("end_header\n") + 11;
    // Cut inside vertex 3 (each vertex 12 bytes).
    EXPECT_ERROR_HAS(full.substr(0, header + 3 * 12 + 5), "vertex 3", "record 3 of 5",
                     "byte " + std::to_string(header + 3 * 12) + ":");
    // Cut inside the face list of face 2: 1+16 bytes for the quad, 1+12 for face 1, then 5 bytes.
    EXPECT_ERROR_HAS(full.substr(0, header + 5 * 12 + 17 + 13 + 5), "face 2", "truncated");
    // Cut right before the count of the last face.
    EXPECT_ERROR_HAS(full.substr(0, full.size() - 13), "face 4", "record 4 of 5");
    // Big endian (generic path), cut in the middle of the faces and before a count.
    const std::string be = pyramidBinary(true);
    EXPECT_ERROR_HAS(be.substr(0, be.size() - 20), "face 3", "truncated");
    EXPECT_ERROR_HAS(be.substr(0, be.size() - 13), "face 4", "record 4 of 5");
    // Extra bytes after the last element: the counts disagree with the data.
    EXPECT_ERROR_HAS(full + "xyz", "3 bytes after the last element");
}

TEST(ReadPlyMalformed, AbsurdListCount)
{
    // A ushort count of 60000 indices in a tiny file: refused without reading past the end.
    Bytes b{false, "ply\nformat binary_little_endian 1.0\n" + kVertexHeader +
                       "element face 1\nproperty list ushort int vertex_indices\nend_header\n"};
    for (int i = 0; i < 9; ++i) b.put(0.f);
    b.put(std::uint16_t(60000)).put(0).put(1).put(2);
    EXPECT_ERROR_HAS(b.data, "face 0", "60000");
    // Negative int count.
    Bytes n{true, "ply\nformat binary_big_endian 1.0\n" + kVertexHeader +
                      "element face 1\nproperty list int int vertex_indices\nend_header\n"};
    for (int i = 0; i < 9; ++i) n.put(0.f);
    n.put(std::int32_t(-1)).put(0).put(1).put(2);
    EXPECT_ERROR_HAS(n.data, "face 0", "-1");
    // An absurd list in an unknown element of an ascii file.
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + kVertexHeader +
                         "element blob 1\nproperty list int int data\nend_header\n0 0 0\n0 0 0\n0 0 0\n"
                         "2000000000 1 2\n",
                     "line 13", "blob 0", "2000000000");
}

TEST(ReadPlyMalformed, FaceIndicesOutOfRange)
{
    const std::string ascii = "ply\nformat ascii 1.0\n" + kVertexHeader +
                              "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                              "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 3\n";
    EXPECT_ERROR_HAS(ascii, "line 14", "face 1", "index 3 out of range [0, 3)");
    std::string neg = ascii;
    neg.replace(neg.rfind("3 0 1 3"), 7, "3 0 -1 2");
    EXPECT_ERROR_HAS(neg, "line 14", "face 1", "index -1");
    for (bool be : {false, true}) {
        for (std::int32_t badIndex : {3, -1, -2147483647 - 1}) {
            Bytes b{be, std::string("ply\nformat ") + (be ? "binary_big_endian" : "binary_little_endian") +
                            " 1.0\n" + kVertexHeader +
                            "element face 2\nproperty list uchar int vertex_indices\nend_header\n"};
            for (int i = 0; i < 9; ++i) b.put(0.f);
            b.put(std::uint8_t(3)).put(0).put(1).put(2);
            const std::string recordByte = "byte " + std::to_string(b.data.size()) + ":";
            b.put(std::uint8_t(3)).put(0).put(badIndex).put(2);
            EXPECT_ERROR_HAS(b.data, "face 1", "index " + std::to_string(badIndex), recordByte);
        }
    }
}

TEST(ReadPlyMalformed, NonFiniteCoordinates)
{
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + kVertexHeader + "end_header\n0 0 0\n1 nan 0\n0 1 0\n", "line 9",
                     "vertex 1", "non-finite");
    EXPECT_ERROR_HAS("ply\nformat ascii 1.0\n" + kVertexHeader + "end_header\n0 0 0\n1 0 0\n0 1 -inf\n", "line 10",
                     "vertex 2", "non-finite");
    for (bool be : {false, true}) {
        Bytes b{be, std::string("ply\nformat ") + (be ? "binary_big_endian" : "binary_little_endian") + " 1.0\n" +
                        kVertexHeader + "end_header\n"};
        b.put(0.f).put(0.f).put(0.f).put(0.f).put(0.f).put(0.f);
        b.put(std::numeric_limits<float>::quiet_NaN()).put(0.f).put(0.f);
        EXPECT_ERROR_HAS(b.data, "vertex 2", "non-finite");
    }
    // Double positions and a layout off the fast path.
    Bytes d{false, "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n"
                   "property double y\nproperty double z\nend_header\n"};
    d.put(0.0).put(std::numeric_limits<double>::infinity()).put(0.0);
    EXPECT_ERROR_HAS(d.data, "vertex 0", "non-finite");
}

TEST(ReadPlyMalformed, AsciiTokens)
{
    const std::string head = "ply\nformat ascii 1.0\n" + kVertexHeader +
                             "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    EXPECT_ERROR_HAS(head + "0 0 0\n1 abc 0\n0 1 0\n3 0 1 2\n", "line 11", "vertex 1", "'abc'");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0\n0 1 0\n3 0 1 2\n", "line 11", "vertex 1", "too few values");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0 0 5\n0 1 0\n3 0 1 2\n", "line 11", "vertex 1", "more values");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "line 13", "face 0", "too few values",
                     "declares 3 items, found 2");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", "line 13", "face 0", "integer");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0 0\n0 1 0\n", "element face", "0 bytes");
    EXPECT_ERROR_HAS(head + "0.000 0.000 0.000\n1.000 0.000 0.000\n", "line 12", "file ends at vertex 2");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n7 7 7\n", "line 14", "after the last element");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", "line 13", "face 0", "negative list count");
    EXPECT_ERROR_HAS(head + "0 0 0\n1 0x10 0\n0 1 0\n3 0 1 2\n", "line 11", "vertex 1");
    // Trailing blank lines are fine.
    EXPECT_NO_THROW(readString(head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n\n \n"));
}

TEST(ReadPlyMalformed, BinaryGarbageAfterHeaderNeverCrashes)
{
    // Deterministic pseudo-random bodies behind a header with lists: each read either succeeds
    // with valid indices or throws InputError.
    const std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n"
                               "property float y\nproperty float z\nelement face 3\n"
                               "property list uchar int vertex_indices\nend_header\n";
    std::uint32_t state = 12345;
    for (int trial = 0; trial < 300; ++trial) {
        std::string s = header;
        const int n = 48 + static_cast<int>(state % 64);
        for (int i = 0; i < n; ++i) {
            state = state * 1664525u + 1013904223u;
            s += static_cast<char>(state >> 24);
        }
        try {
            const RawGeometry g = readString(s);
            for (std::uint32_t i : g.faceIndices) ASSERT_LT(i, g.vertexCount());
        } catch (const InputError&) {
        }
    }
}

} // namespace
} // namespace quadcrust::io
