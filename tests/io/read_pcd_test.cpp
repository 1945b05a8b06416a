// SPDX-License-Identifier: MPL-2.0
/// @file read_pcd_test.cpp
/// @brief Tests of readPcd(): the four shared PCL files, ASCII/binary/binary_compressed files
/// written here, and malformed headers and data that must fail before PCL sees them.
#include "io/errors.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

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
using quadcrust::io::readPcd;
using quadcrust::test::writeTempFile;
using quadcrust::test::inputErrorDetail;

namespace {

using P = std::array<double, 3>;
using N = std::array<float, 3>;
using C = std::array<std::uint8_t, 4>;

bool contains(const std::string& s, const std::string& part)
{
    return s.find(part) != std::string::npos;
}

std::string header(const std::string& fields, const std::string& sizes, const std::string& types,
                   const std::string& counts, std::uint64_t width, std::uint64_t height,
                   std::uint64_t points, const std::string& data)
{
    return "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS " + fields + "\nSIZE " +
           sizes + "\nTYPE " + types + "\nCOUNT " + counts + "\nWIDTH " + std::to_string(width) +
           "\nHEIGHT " + std::to_string(height) + "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
           std::to_string(points) + "\nDATA " + data + "\n";
}

template <typename T>
void put(std::string& out, T v)
{
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

float packedColorAsFloat(std::uint32_t rgb)
{
    float f;
    std::memcpy(&f, &rgb, 4);
    return f;
}

/// @brief LZF stream of literal runs only (valid LZF, no compression): enough to build
/// binary_compressed files whose content the test controls byte by byte.
std::string lzfLiterals(const std::string& raw)
{
    std::string out;
    for (std::size_t i = 0; i < raw.size(); i += 32) {
        const std::size_t n = std::min<std::size_t>(32, raw.size() - i);
        out.push_back(static_cast<char>(n - 1));
        out.append(raw, i, n);
    }
    return out;
}

std::string compressedBlock(const std::string& raw)
{
    const std::string lzf = lzfLiterals(raw);
    std::string out;
    put(out, static_cast<std::uint32_t>(lzf.size()));
    put(out, static_cast<std::uint32_t>(raw.size()));
    return out + lzf;
}

const float kNaN = std::numeric_limits<float>::quiet_NaN();

} // namespace

// === Shared PCL test files

TEST(ReadPcd, SharedBunnyAscii)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const RawGeometry g = readPcd(dir + "/points/pcl_bunny.pcd");
    EXPECT_EQ(g.report.format, "pcd-ascii");
    EXPECT_EQ(g.vertexCount(), 397u);
    EXPECT_EQ(g.report.skippedNaN, 0u);
    EXPECT_FALSE(g.hasNormals());
    EXPECT_FALSE(g.hasColors());
    EXPECT_EQ(g.faceCount(), 0u);
    // First data line: 0.0054216 0.11349 0.040749 (TYPE F: stored as float)
    EXPECT_EQ(g.positions[0], (P{double(0.0054216f), double(0.11349f), double(0.040749f)}));
}

TEST(ReadPcd, SharedBun0HasNormals)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const RawGeometry g = readPcd(dir + "/points/pcl_bun0.pcd");
    EXPECT_EQ(g.report.format, "pcd-ascii");
    ASSERT_EQ(g.vertexCount(), 397u);
    ASSERT_EQ(g.normals.size(), 397u);
    EXPECT_EQ(g.normals[0], (N{-0.16884723f, -0.45159745f, -0.87609947f}));
    EXPECT_EQ(g.positions[1], (P{double(-0.0017447f), double(0.11425f), double(0.041273002f)}));
}

TEST(ReadPcd, SharedMilkBinaryCompressed)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const RawGeometry g = readPcd(dir + "/points/pcl_milk.pcd");
    EXPECT_EQ(g.report.format, "pcd-binary_compressed");
    EXPECT_EQ(g.vertexCount() + g.report.skippedNaN, 13704u);
    EXPECT_EQ(g.report.skippedNaN, 0u);
    for (const P& p : g.positions)
        for (double c : p) ASSERT_TRUE(std::isfinite(c));
}

TEST(ReadPcd, SharedOrganisedCloudSkipsNaNAndKeepsColours)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const RawGeometry g = readPcd(dir + "/points/pcl_milk_cartoon_all_small_clorox.pcd");
    EXPECT_EQ(g.report.format, "pcd-binary_compressed");
    EXPECT_EQ(g.vertexCount() + g.report.skippedNaN, 640u * 480u);
    EXPECT_GT(g.report.skippedNaN, 0u);
    EXPECT_GT(g.vertexCount(), 0u);
    ASSERT_EQ(g.colors.size(), g.vertexCount());
    // A real photo: the colours are not all one value.
    bool varied = false;
    for (const C& c : g.colors) varied = varied || c != g.colors[0];
    EXPECT_TRUE(varied);
}

// === Files written here

TEST(ReadPcd, HandWrittenAsciiWithNormalsColoursAndNaN)
{
    const std::string text = header("x y z normal_x normal_y normal_z rgb", "4 4 4 4 4 4 4",
                                    "F F F F F F U", "1 1 1 1 1 1 1", 3, 1, 3, "ascii") +
                             "0.5 1.25 -2 0 0 1 16744512\n"
                             "nan nan nan 0 0 1 0\n"
                             "\n" // PCL skips empty lines; so do we
                             "3 4 5 nan nan nan 255\n";
    const RawGeometry g = readPcd(writeTempFile("hand.pcd", text));
    EXPECT_EQ(g.report.format, "pcd-ascii");
    EXPECT_EQ(g.positions, (std::vector<P>{{0.5, 1.25, -2}, {3, 4, 5}}));
    EXPECT_EQ(g.report.skippedNaN, 1u);
    // A NaN normal on a valid point becomes the zero vector ("no normal").
    EXPECT_EQ(g.normals, (std::vector<N>{{0, 0, 1}, {0, 0, 0}}));
    // 16744512 = 0xFF8040; "rgb" has no alpha, so it is opaque.
    EXPECT_EQ(g.colors, (std::vector<C>{{0xFF, 0x80, 0x40, 255}, {0, 0, 0xFF, 255}}));
}

TEST(ReadPcd, BinaryWrittenByTheTest)
{
    // x y z float, 3 padding bytes, rgba uint32, one double field: irregular offsets.
    std::string data;
    const std::vector<std::array<float, 3>> pts = {{1, 2, 3}, {kNaN, 0, 0}, {-1.5f, 0.25f, 8}};
    const std::uint32_t rgba[3] = {0x80102030u, 0u, 0xFFFFFFFFu};
    for (int i = 0; i < 3; ++i) {
        for (float c : pts[i]) put(data, c);
        data.append(3, '\x55');
        put(data, rgba[i]);
        put(data, 1.0e300);
    }
    const std::string file =
        header("x y z _ rgba big", "4 4 4 1 4 8", "F F F U U F", "1 1 1 3 1 1", 3, 1, 3, "binary") +
        data;
    const RawGeometry g = readPcd(writeTempFile("bin.pcd", file));
    EXPECT_EQ(g.report.format, "pcd-binary");
    EXPECT_EQ(g.positions, (std::vector<P>{{1, 2, 3}, {-1.5, 0.25, 8}}));
    EXPECT_EQ(g.report.skippedNaN, 1u);
    EXPECT_FALSE(g.hasNormals());
    EXPECT_EQ(g.colors, (std::vector<C>{{0x10, 0x20, 0x30, 0x80}, {0xFF, 0xFF, 0xFF, 0xFF}}));
}

TEST(ReadPcd, BinaryWithDoubleCoordinates)
{
    std::string data;
    put(data, 123456789.125);
    put(data, -0.1);
    put(data, 1e-300);
    const std::string file = header("x y z", "8 8 8", "F F F", "1 1 1", 1, 1, 1, "binary") + data;
    const RawGeometry g = readPcd(writeTempFile("double.pcd", file));
    EXPECT_EQ(g.positions, (std::vector<P>{{123456789.125, -0.1, 1e-300}}));
}

TEST(ReadPcd, BinaryCompressedWrittenByTheTest)
{
    // binary_compressed stores each field for all points in turn (x x x ... rgb rgb ...).
    const float xs[4] = {0, 1, 2, kNaN}, ys[4] = {0, 0, 1, 0}, zs[4] = {5, 5, 5, 5};
    const float rgb[4] = {packedColorAsFloat(0xFF0000), packedColorAsFloat(0x00FF00),
                          packedColorAsFloat(0x0000FF), 0};
    std::string raw;
    for (float v : xs) put(raw, v);
    for (float v : ys) put(raw, v);
    for (float v : zs) put(raw, v);
    for (float v : rgb) put(raw, v);
    const std::string head =
        header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 2, 2, 4, "binary_compressed");
    const RawGeometry g = readPcd(writeTempFile("lzf.pcd", head + compressedBlock(raw)));
    EXPECT_EQ(g.report.format, "pcd-binary_compressed");
    EXPECT_EQ(g.positions, (std::vector<P>{{0, 0, 5}, {1, 0, 5}, {2, 1, 5}}));
    EXPECT_EQ(g.report.skippedNaN, 1u);
    EXPECT_EQ(g.colors, (std::vector<C>{{255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255}}));

    // Size words that disagree with the header or the file, and corrupt LZF, all fail.
    std::string block = compressedBlock(raw);
    std::string wrongSize = block;
    wrongSize[4] = static_cast<char>(wrongSize[4] + 4);
    EXPECT_TRUE(contains(inputErrorDetail([&] { readPcd(writeTempFile("lzf1.pcd", head + wrongSize)); }),
                         "says 68 uncompressed bytes but POINTS x record size is 64"));
    std::string tooLong = block;
    tooLong[1] = '\x10';
    EXPECT_TRUE(contains(inputErrorDetail([&] { readPcd(writeTempFile("lzf2.pcd", head + tooLong)); }),
                         "compressed bytes but only 66 follow"));
    std::string corrupt = block;
    corrupt[8] = '\xE0'; // a back-reference before the start of the output
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("lzf3.pcd", head + corrupt)); }),
              "corrupt binary_compressed (LZF) data");
    EXPECT_TRUE(contains(inputErrorDetail([&] { readPcd(writeTempFile("lzf4.pcd", head + "\x01\x00")); }),
                         "binary_compressed data is truncated"));
    // 10 compressed bytes can never expand to 64 MB.
    const std::string hugeHead = header("x y z rgb", "4 4 4 4", "F F F F", "1 1 1 1", 4194304, 1,
                                        4194304, "binary_compressed");
    std::string hugeBlock;
    put(hugeBlock, std::uint32_t(10));
    put(hugeBlock, std::uint32_t(4194304u * 16u));
    hugeBlock.append(10, '\0');
    EXPECT_TRUE(contains(inputErrorDetail([&] { readPcd(writeTempFile("lzf5.pcd", hugeHead + hugeBlock)); }),
                         "cannot expand"));
}

// === Malformed headers and data

TEST(ReadPcd, MissingOrInconsistentHeaderLinesFail)
{
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile("nofields.pcd",
                                        "VERSION 0.7\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n"
                                        "HEIGHT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"));
              }),
              "line 2: SIZE before FIELDS");
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile("nofields2.pcd",
                                        "VERSION 0.7\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n"
                                        "DATA ascii\n1 2 3\n"));
              }),
              "PCD header has no FIELDS line");
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile("nopoints.pcd",
                                        "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\n"
                                        "HEIGHT 1\nDATA ascii\n1 2 3\n"));
              }),
              "PCD header has no POINTS line");
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile(
                      "wh.pcd", header("x y z", "4 4 4", "F F F", "1 1 1", 5, 1, 10, "ascii")));
              }),
              "PCD header: POINTS 10 != WIDTH 5 x HEIGHT 1");
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile(
                      "sizes.pcd", header("x y z", "4 4", "F F F", "1 1 1", 1, 1, 1, "ascii")));
              }),
              "line 4: SIZE has 2 entries but FIELDS has 3");
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile(
                      "type.pcd", header("x y z", "4 4 2", "F F F", "1 1 1", 1, 1, 1, "ascii")));
              }),
              "line 5: TYPE 'F' with SIZE 2 of field 'z' (expected F with 4/8, or I/U)");
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile(
                      "count.pcd", header("x y z", "4 4 4", "F F F", "1 0 1", 1, 1, 1, "ascii")));
              }),
              "line 6: COUNT of field 'y' must be in [1, 1048576], found '0'");
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile(
                      "noxyz.pcd",
                      header("a b c", "4 4 4", "F F F", "1 1 1", 1, 1, 1, "ascii") + "1 2 3\n"));
              }),
              "PCD header has no 'x' field (FIELDS must include x y z)");
    EXPECT_EQ(
        inputErrorDetail([] {
            readPcd(writeTempFile("enc.pcd",
                                  header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, 1, "BINARY")));
        }),
        "line 11: unknown DATA encoding 'BINARY' (expected ascii, binary or binary_compressed)");
    EXPECT_EQ(inputErrorDetail([] { readPcd(writeTempFile("nodata.pcd", "FIELDS x y z\nSIZE 4 4 4\n")); }),
              "PCD header ends (line 2) without a DATA line");
    EXPECT_EQ(inputErrorDetail([] { readPcd(writeTempFile("empty.pcd", "")); }), "file is empty");
    EXPECT_TRUE(contains(inputErrorDetail([] { readPcd(quadcrust::test::tempDir() + "/missing.pcd"); }),
                         "cannot open"));
}

TEST(ReadPcd, AbsurdPointCountsFailFast)
{
    EXPECT_EQ(inputErrorDetail([] {
                  readPcd(writeTempFile(
                      "tera.pcd",
                      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                      "WIDTH 1000000\nHEIGHT 1000000\nPOINTS 1000000000000\nDATA binary\n"));
              }),
              "line 7: POINTS needs one integer in [0, 2^32), found '1000000000000'");
    // 4e9 fits the field but not the file: refused before anything is allocated.
    EXPECT_TRUE(contains(
        inputErrorDetail([] {
            readPcd(writeTempFile("giga.pcd", header("x y z", "4 4 4", "F F F", "1 1 1",
                                                     4000000000u, 1, 4000000000u, "binary") +
                                                  std::string(100, '\0')));
        }),
        "claims 4000000000 points of 12 bytes (48000000000 bytes) but only 100 bytes"));
    EXPECT_TRUE(contains(inputErrorDetail([] {
                             readPcd(writeTempFile("gigaa.pcd",
                                                   header("x y z", "4 4 4", "F F F", "1 1 1",
                                                          4000000000u, 1, 4000000000u, "ascii") +
                                                       "1 2 3\n"));
                         }),
                         "header claims 4000000000 points"));
}

TEST(ReadPcd, TruncatedBinaryDataFails)
{
    std::string data;
    for (int i = 0; i < 10; ++i) put(data, float(i));
    const std::string file = header("x y z", "4 4 4", "F F F", "1 1 1", 4, 1, 4, "binary") + data;
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("trunc.pcd", file)); }),
              "PCD header claims 4 points of 12 bytes (48 bytes) but only 40 bytes of binary data "
              "follow (truncated file?)");
}

TEST(ReadPcd, GarbageInHeaderOrAfterItFails)
{
    const std::string head = header("x y z", "4 4 4", "F F F", "1 1 1", 2, 1, 2, "ascii");
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("g1.pcd", head + "hello world\n")); }),
              "line 12: 'hello' is not a number");
    EXPECT_EQ(inputErrorDetail([&] {
                  readPcd(writeTempFile(
                      "g2.pcd", head + std::string("\x89PNG\r\n\x1a\n\0\0\0\0\0\0\0\0", 16)));
              }),
              "line 12: '?PNG' is not a number");
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("g3.pcd", head + "1 2 3\n4    5\n")); }),
              "line 13: 2 values, but the fields need 3");
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("g4.pcd", head + "1.000 2.000 3.000\n")); }),
              "PCD data has 1 points but POINTS says 2 (truncated file?)");
    // Too short to hold POINTS lines at all: caught by the size bound before any parsing.
    EXPECT_EQ(
        inputErrorDetail([&] { readPcd(writeTempFile("g4b.pcd", head + "1 2 3\n")); }),
        "header claims 2 points but only 7 bytes of data follow (truncated or corrupt header)");
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("g5.pcd", head + "1 2 3\n4 5 6\n7 8 9\n")); }),
              "line 14: more data lines than POINTS 2");
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("g6.pcd", head + "1 2 3\n   \n4 5 6\n")); }),
              "line 13: 0 values, but the fields need 3");
    EXPECT_EQ(
        inputErrorDetail([&] { readPcd(writeTempFile("g7.pcd", "VERSION 0.7\nFIELDS x y z\nBOGUS 1\n")); }),
        "line 3: unknown PCD header keyword 'BOGUS'");
    EXPECT_EQ(inputErrorDetail([&] {
                  readPcd(writeTempFile("g8.pcd", std::string("VERSION 0.7\nFIE\0LDS x\n", 22)));
              }),
              "line 2: binary bytes in the PCD header (corrupt file, or not a PCD file)");
    EXPECT_EQ(inputErrorDetail([&] { readPcd(writeTempFile("g9.pcd", head + "1 2 3\n4 5 inf\n")); }),
              "point 1: infinite coordinate");
    // Trailing blank lines after the last point are fine.
    EXPECT_EQ(readPcd(writeTempFile("g10.pcd", head + "1 2 3\n4 5 6\n\n  \n")).vertexCount(), 2u);
}

TEST(ReadPcd, PclStaysQuietOnErrors)
{
    const std::string head =
        header("x y z", "4 4 4", "F F F", "1 1 1", 1, 1, 1, "binary_compressed");
    std::string raw(12, '\0');
    std::string block = compressedBlock(raw);
    block[8] = '\xE0';
    const std::string path = writeTempFile("quiet.pcd", head + block);
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    const std::string msg = inputErrorDetail([&] { readPcd(path); });
    const std::string out = testing::internal::GetCapturedStdout();
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_EQ(msg, "corrupt binary_compressed (LZF) data");
    EXPECT_EQ(out, "");
    EXPECT_EQ(err, "");
}
