// SPDX-License-Identifier: MPL-2.0
/// @file read_xyz_test.cpp
/// @brief Tests of readXyz(): separators, headers, comments, column counts, PTS, malformed input,
/// and the shared kitten.xyz point set.
#include "io/errors.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

using quadcrust::InputError;
using quadcrust::io::RawGeometry;
using quadcrust::io::readXyz;
using quadcrust::test::inputErrorDetail;

namespace {

RawGeometry read(const std::string& text, const std::string& path = "mem.xyz")
{
    return readXyz(text.data(), text.size(), path);
}

using P = std::array<double, 3>;
using N = std::array<float, 3>;

} // namespace

TEST(ReadXyz, SpaceSeparatedThreeColumns)
{
    const RawGeometry g = read("1 2 3\n-4.5 5e-3 +6\n\t7\t8 9  \n");
    EXPECT_EQ(g.report.format, "xyz");
    EXPECT_EQ(g.positions, (std::vector<P>{{1, 2, 3}, {-4.5, 5e-3, 6}, {7, 8, 9}}));
    EXPECT_FALSE(g.hasNormals());
    EXPECT_FALSE(g.hasColors());
    EXPECT_EQ(g.faceCount(), 0u);
    EXPECT_EQ(g.fileFaces, 0u);
    EXPECT_EQ(g.sourcePath, "mem.xyz");
}

TEST(ReadXyz, CommaSeparatedWithAndWithoutSpaces)
{
    const RawGeometry a = read("1,2,3\n4, 5, 6\r\n7 ,8 , 9\n");
    EXPECT_EQ(a.positions, (std::vector<P>{{1, 2, 3}, {4, 5, 6}, {7, 8, 9}}));
}

TEST(ReadXyz, ByteOrderMarkAndNonFiniteFirstLine)
{
    const RawGeometry g = read("\xEF\xBB\xBFx,y,z\n1,2,3\n", "excel.csv");
    EXPECT_EQ(g.positions, (std::vector<P>{{1, 2, 3}}));
    // "nan" reads as a number, so such a first line is data (and refused), not a header.
    EXPECT_EQ(inputErrorDetail([] { read("nan nan nan\n1 2 3\n"); }), "line 1: non-finite value 1");
}

TEST(ReadXyz, CommentsAndBlankLinesAreSkipped)
{
    const RawGeometry g = read("# exported points\n// another comment\n\n   \n1 2 3 # trailing\n"
                               "  # indented comment\n4 5 6\n");
    EXPECT_EQ(g.positions, (std::vector<P>{{1, 2, 3}, {4, 5, 6}}));
}

TEST(ReadXyz, SixColumnsGiveNormalsAndExtraColumnsAreIgnored)
{
    const RawGeometry g = read("0 0 0 0 0 1\n1 0 0 0.6 0.8 0\n");
    EXPECT_EQ(g.positions, (std::vector<P>{{0, 0, 0}, {1, 0, 0}}));
    EXPECT_EQ(g.normals, (std::vector<N>{{0, 0, 1}, {0.6f, 0.8f, 0}}));

    const RawGeometry h = read("0 0 0 0 0 1 0.25 7\n1 1 1 1 0 0 0.5 8\n");
    EXPECT_EQ(h.positions, (std::vector<P>{{0, 0, 0}, {1, 1, 1}}));
    EXPECT_EQ(h.normals, (std::vector<N>{{0, 0, 1}, {1, 0, 0}}));
}

TEST(ReadXyz, CsvHeaderNamesTheColumns)
{
    const RawGeometry g = read("x,y,z,nx,ny,nz\n1,2,3,0,0,1\n4,5,6,0,1,0\n", "mem.csv");
    EXPECT_EQ(g.positions, (std::vector<P>{{1, 2, 3}, {4, 5, 6}}));
    EXPECT_EQ(g.normals, (std::vector<N>{{0, 0, 1}, {0, 1, 0}}));

    // Columns are taken by name, in any order, quoted or not, any case.
    const RawGeometry r =
        read("\"NX\",\"NY\",\"NZ\",\"X\",\"Y\",\"Z\",\"id\"\n0,0,1,7,8,9,1\n", "mem.csv");
    EXPECT_EQ(r.positions, (std::vector<P>{{7, 8, 9}}));
    EXPECT_EQ(r.normals, (std::vector<N>{{0, 0, 1}}));

    const RawGeometry s = read("normal_x normal_y normal_z x y z\n1 0 0 3 2 1\n", "mem.txt");
    EXPECT_EQ(s.positions, (std::vector<P>{{3, 2, 1}}));
    EXPECT_EQ(s.normals, (std::vector<N>{{1, 0, 0}}));

    // A header without x/y/z names leaves the columns positional.
    const RawGeometry t = read("a,b,c\n1,2,3\n", "mem.csv");
    EXPECT_EQ(t.positions, (std::vector<P>{{1, 2, 3}}));
    // A header must match the data lines in width.
    EXPECT_EQ(inputErrorDetail([] { read("x,y,z,nx,ny,nz\n1,2,3\n", "mem.csv"); }),
              "line 2: 3 values, but earlier lines have 6");
}

TEST(ReadXyz, InconsistentColumnCountsFailWithTheLine)
{
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3\n4 5 6\n7 8 9 0 0 1\n"); }),
              "line 3: 6 values, but earlier lines have 3");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3 0 0 1\n4 5 6\n"); }),
              "line 2: 3 values, but earlier lines have 6");
}

TEST(ReadXyz, ColumnCountsOtherThanThreeOrSixPlusAreRefused)
{
    EXPECT_EQ(inputErrorDetail([] { read("# c\n1 2 3 4\n"); }),
              "line 2: 4 values; expected 3 (x y z) or at least 6 (x y z nx ny nz)");
    EXPECT_EQ(inputErrorDetail([] { read("1 2\n"); }),
              "line 1: 2 values; expected 3 (x y z) or at least 6 (x y z nx ny nz)");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3 4 5\n"); }),
              "line 1: 5 values; expected 3 (x y z) or at least 6 (x y z nx ny nz)");
}

TEST(ReadXyz, NonNumericAndNonFiniteValuesFail)
{
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3\n4 five 6\n"); }),
              "line 2: 'five' is not a number (value 2)");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3\n4 5 6abc\n"); }),
              "line 2: '6abc' is not a number (value 3)");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3\n4 nan 6\n"); }), "line 2: non-finite value 2");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 inf\n"); }), "line 1: non-finite value 3");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3\n0 0 0 0 -inf 1\n"); }).substr(0, 7), "line 2:");
    EXPECT_EQ(inputErrorDetail([] { read("1,,3\n"); }), "line 1: empty value after a comma (value 2)");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 1e999\n"); }), "line 1: number out of range");
    // A second text line is data, not a header.
    EXPECT_EQ(inputErrorDetail([] { read("x y z\nx y z\n"); }), "line 2: 'x' is not a number (value 1)");
    // Binary garbage is not a header either.
    EXPECT_EQ(inputErrorDetail([] { read(std::string("\x01\x02\xff\xfe 1 2\n", 10)); }).substr(0, 9),
              "line 1: '");
}

TEST(ReadXyz, EmptyOrCommentOnlyInputHasNoPoints)
{
    EXPECT_EQ(read("").vertexCount(), 0u);
    EXPECT_EQ(read("# nothing\n\n").vertexCount(), 0u);
}

TEST(ReadXyz, PtsCountLineIntensityAndColours)
{
    const RawGeometry g = read("2\n1 2 3 -1200 10 20 30\n4 5 6 7 255 0 128\n", "scan.pts");
    EXPECT_EQ(g.positions, (std::vector<P>{{1, 2, 3}, {4, 5, 6}}));
    EXPECT_FALSE(g.hasNormals());
    ASSERT_EQ(g.colors.size(), 2u);
    EXPECT_EQ(g.colors[0], (std::array<std::uint8_t, 4>{10, 20, 30, 255}));
    EXPECT_EQ(g.colors[1], (std::array<std::uint8_t, 4>{255, 0, 128, 255}));

    const RawGeometry i = read("1 2 3 0.5\n", "scan.PTS");
    EXPECT_EQ(i.positions, (std::vector<P>{{1, 2, 3}}));
    EXPECT_FALSE(i.hasColors());

    EXPECT_EQ(inputErrorDetail([] { read("3\n1 2 3\n", "scan.pts"); }),
              "line 1: point count 3 but the file has 1 points");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3 4 5\n", "scan.pts"); }).substr(0, 16), "line 1: 5 values");
    EXPECT_EQ(inputErrorDetail([] { read("1 2 3 9 300 0 0\n", "scan.pts"); }),
              "line 1: colour value 300.000000 outside [0, 255]");
}

TEST(ReadXyz, SharedKittenHas5210PointsWithNormals)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const std::string bytes = quadcrust::test::readFile(dir + "/points/kitten.xyz");
    ASSERT_FALSE(bytes.empty());
    const RawGeometry g = readXyz(bytes.data(), bytes.size(), "kitten.xyz");
    EXPECT_EQ(g.vertexCount(), 5210u);
    ASSERT_EQ(g.normals.size(), 5210u);
    EXPECT_EQ(g.faceCount(), 0u);
    // First line: -0.0721898 -0.159749 -0.108444 0.340472 0.937712 -0.0690972
    EXPECT_EQ(g.positions[0], (P{-0.0721898, -0.159749, -0.108444}));
    EXPECT_EQ(g.normals[0], (N{0.340472f, 0.937712f, -0.0690972f}));
    for (const N& n : g.normals) {
        const double len =
            std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
        ASSERT_NEAR(len, 1.0, 1e-4);
    }
}
