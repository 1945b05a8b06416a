// SPDX-License-Identifier: MPL-2.0
/// @file read_test.cpp
/// @brief Tests of the dispatcher: formatFromExtension(), content confirmation and fallback in
/// read(), and the errors for empty, missing, unrecognised and garbage files.
#include "io/errors.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <string>
#include <vector>

using quadcrust::InputError;
using quadcrust::io::Format;
using quadcrust::io::formatFromExtension;
using quadcrust::io::RawGeometry;
using quadcrust::test::writeTempFile;
using quadcrust::test::inputErrorDetail;

namespace {

RawGeometry readFile(const std::string& name, const std::string& content)
{
    return quadcrust::io::read(writeTempFile(name, content));
}

const std::string kOffTriangle = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
const std::string kPlyTriangle = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                 "property float y\nproperty float z\nelement face 1\n"
                                 "property list uchar int vertex_indices\nend_header\n"
                                 "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
const std::string kPcdPoints =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
    "COUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
const std::string kAsciiStl =
    "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
    "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n";

std::string binaryStlTriangle(const std::string& header80)
{
    std::string out(80, ' ');
    std::memcpy(out.data(), header80.data(), std::min<std::size_t>(80, header80.size()));
    const std::uint32_t n = 1;
    out.append(reinterpret_cast<const char*>(&n), 4);
    const float rec[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0};
    out.append(reinterpret_cast<const char*>(rec), sizeof rec);
    out.append(2, '\0');
    return out;
}

} // namespace

TEST(FormatFromExtension, IsCaseInsensitiveAndCoversEveryAlias)
{
    EXPECT_EQ(formatFromExtension("a/b/model.obj"), Format::Obj);
    EXPECT_EQ(formatFromExtension("MODEL.OBJ"), Format::Obj);
    EXPECT_EQ(formatFromExtension("m.Off"), Format::Off);
    EXPECT_EQ(formatFromExtension("m.PLY"), Format::Ply);
    EXPECT_EQ(formatFromExtension("m.StL"), Format::Stl);
    EXPECT_EQ(formatFromExtension("m.PCD"), Format::Pcd);
    for (const char* p : {"p.xyz", "p.XYZ", "p.pwn", "p.csv", "p.CSV", "p.txt", "p.pts"})
        EXPECT_EQ(formatFromExtension(p), Format::Xyz) << p;
    EXPECT_EQ(formatFromExtension("m.foo"), Format::Unknown);
    EXPECT_EQ(formatFromExtension("noextension"), Format::Unknown);
    EXPECT_EQ(formatFromExtension("dir.ply/noextension"), Format::Unknown);
    EXPECT_EQ(formatFromExtension("m.ply.gz"), Format::Unknown);
    EXPECT_EQ(formatFromExtension(""), Format::Unknown);
}

TEST(Read, ExtensionAndContentAgree)
{
    const RawGeometry off = readFile("tri.OFF", kOffTriangle);
    EXPECT_EQ(off.report.format, "off");
    EXPECT_EQ(off.vertexCount(), 3u);
    EXPECT_EQ(off.faceCount(), 1u);
    const std::string path = writeTempFile("tri.ply", kPlyTriangle);
    const RawGeometry ply = quadcrust::io::read(path);
    EXPECT_EQ(ply.report.format, "ply-ascii");
    EXPECT_EQ(ply.sourcePath, path);
    EXPECT_EQ(readFile("tri.Stl", kAsciiStl).report.format, "stl-ascii");
    EXPECT_EQ(readFile("pts.pcd", kPcdPoints).report.format, "pcd-ascii");
    EXPECT_EQ(readFile("pts.csv", "x,y,z\n1,2,3\n").report.format, "xyz");
    EXPECT_EQ(readFile("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").report.format, "obj");
    // Column names that merely contain "OFF" are no OFF keyword.
    EXPECT_EQ(readFile("offsets.csv", "OFFSET_X,OFFSET_Y,OFFSET_Z\n1,2,3\n").report.format, "xyz");
    EXPECT_EQ(readFile("noff.ply", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n")
                  .report.format,
              "off");
}

// Policy: the extension proposes, unambiguous content decides. A .ply holding OFF text is OFF.
TEST(Read, UnambiguousContentWinsOverAWrongExtension)
{
    EXPECT_EQ(readFile("really_off.ply", kOffTriangle).report.format, "off");
    EXPECT_EQ(readFile("really_ply.off", kPlyTriangle).report.format, "ply-ascii");
    EXPECT_EQ(readFile("really_pcd.xyz", kPcdPoints).report.format, "pcd-ascii");
    EXPECT_EQ(readFile("really_ply.obj", kPlyTriangle).report.format, "ply-ascii");
    EXPECT_EQ(readFile("really_stl.txt", kAsciiStl).report.format, "stl-ascii");
    // A binary STL that starts with "solid" and sits behind a wrong extension: the size rule.
    const RawGeometry stl = readFile("really_stl.ply", binaryStlTriangle("solid but binary"));
    EXPECT_EQ(stl.report.format, "stl-binary");
    EXPECT_EQ(stl.vertexCount(), 3u);
}

TEST(Read, UnknownExtensionIsReadByContent)
{
    EXPECT_EQ(readFile("model.dat", kPlyTriangle).report.format, "ply-ascii");
    EXPECT_EQ(readFile("model", kOffTriangle).report.format, "off");
    EXPECT_EQ(readFile("model.bin", binaryStlTriangle("")).report.format, "stl-binary");
    EXPECT_EQ(readFile("cloud.foo", kPcdPoints).vertexCount(), 2u);
    EXPECT_EQ(readFile("model.asc", kAsciiStl).report.format, "stl-ascii");
}

TEST(Read, UnknownExtensionWithUnrecognisedContentFails)
{
    EXPECT_EQ(inputErrorDetail([] { readFile("data.foo", "hello world\n"); }),
              "unrecognised format (extension '.foo'); expected one of obj, off, ply, stl, pcd, "
              "xyz/pwn/csv");
    EXPECT_EQ(
        inputErrorDetail([] { readFile("noext", "1 2 3\n"); }),
        "unrecognised format (no extension); expected one of obj, off, ply, stl, pcd, xyz/pwn/csv");
}

TEST(Read, KnownExtensionWithDisagreeingContentGetsTheReadersOwnMessage)
{
    // A truncated binary STL: no other format claims it, so the STL reader explains the size.
    std::string stl = binaryStlTriangle("");
    stl.resize(120);
    EXPECT_EQ(inputErrorDetail([&] { readFile("cut.stl", stl); }),
              "binary STL header says 1 triangles (134 bytes) but file has 120 bytes");
    EXPECT_FALSE(inputErrorDetail([] { readFile("bad.ply", "plyx\n"); }).empty());
    EXPECT_FALSE(inputErrorDetail([] { readFile("bad.pcd", "garbage\n"); }).empty());
}

TEST(Read, EmptyMissingAndDirectoryFail)
{
    EXPECT_EQ(inputErrorDetail([] { readFile("empty.obj", ""); }), "file is empty");
    EXPECT_EQ(inputErrorDetail([] { readFile("empty.foo", ""); }), "file is empty");
    EXPECT_EQ(inputErrorDetail([] { readFile("empty.pcd", ""); }), "file is empty");
    const std::string missing = quadcrust::test::tempDir() + "/does_not_exist.obj";
    try {
        quadcrust::io::read(missing);
        ADD_FAILURE() << "no error for a missing file";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), missing);
        EXPECT_NE(e.detail().find("cannot open"), std::string::npos) << e.detail();
    }
    const std::string dir = quadcrust::test::tempDir() + "/a_dir.ply";
    std::filesystem::create_directories(dir);
    EXPECT_EQ(inputErrorDetail([&] { quadcrust::io::read(dir); }), "is a directory, not a file");
}

TEST(Read, BinaryGarbageFailsCleanlyWhateverTheExtension)
{
    std::mt19937 rng(12345);
    std::string garbage(4096, '\0');
    for (char& c : garbage) c = static_cast<char>(rng() & 0xFF);
    for (const char* name :
         {"g.obj", "g.off", "g.ply", "g.stl", "g.pcd", "g.xyz", "g.csv", "g.pts", "g.foo"}) {
        SCOPED_TRACE(name);
        EXPECT_FALSE(inputErrorDetail([&] { readFile(name, garbage); }).empty());
    }
}

TEST(Read, FilesWithoutAnyVertexFail)
{
    EXPECT_EQ(inputErrorDetail([] { readFile("none.stl", "solid empty\nendsolid empty\n"); }),
              "no vertices");
    EXPECT_EQ(inputErrorDetail([] { readFile("none.xyz", "# only a comment\n"); }), "no vertices");
    EXPECT_EQ(inputErrorDetail([] {
                  readFile("none.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nHEIGHT 1\n"
                                       "POINTS 0\nDATA ascii\n");
              }),
              "no vertices");
    EXPECT_EQ(inputErrorDetail([] {
                  readFile("allnan.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nHEIGHT 1\n"
                                         "POINTS 1\nDATA ascii\nnan nan nan\n");
              }),
              "no vertices");
}

TEST(Read, SharedModelsThroughTheDispatcher)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const struct {
        const char* file;
        const char* format;
        std::size_t vertices;
    } cases[] = {
        {"defects/pig.stl", "stl-binary", 8642},
        {"soups/thingi10k_63451.stl", "stl-ascii", 240},
        {"points/kitten.xyz", "xyz", 5210},
        {"points/pcl_milk.pcd", "pcd-binary_compressed", 13704},
        {"points/pcl_bun0.pcd", "pcd-ascii", 397},
    };
    for (const auto& c : cases) {
        SCOPED_TRACE(c.file);
        const std::string path = dir + "/" + c.file;
        const RawGeometry g = quadcrust::io::read(path);
        EXPECT_EQ(g.report.format, c.format);
        EXPECT_EQ(g.vertexCount(), c.vertices);
        EXPECT_EQ(g.sourcePath, path);
    }
}
