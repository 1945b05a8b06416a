// SPDX-License-Identifier: MPL-2.0
/// @file write_table_test.cpp
/// @brief writeCsv() / writeTxt(): exact text, shortest round-trip numbers, inf/nan, validation,
/// atomic output.
#include "io/errors.h"
#include "io/write.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace quadcrust::io {
namespace {

namespace fs = std::filesystem;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string freshDir(const std::string& name)
{
    const std::string d = test::tempDir() + "/" + name;
    fs::create_directories(d);
    return d;
}

std::vector<std::string> dirEntries(const std::string& dir)
{
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

TEST(WriteCsv, ExactText)
{
    const std::string dir = freshDir("csv");
    writeCsv(dir + "/t.csv", {"vertex", "distance", "angle"},
             {{0, 1, 2, 3}, {0.0, 0.1, 1.0 / 3.0, kInf}, {-1.5, 1e-300, 6.02214076e23, -kInf}});
    EXPECT_EQ(test::readFile(dir + "/t.csv"), "vertex,distance,angle\n"
                                              "0,0,-1.5\n"
                                              "1,0.1,1e-300\n"
                                              "2,0.3333333333333333,6.02214076e+23\n"
                                              "3,inf,-inf\n");
    EXPECT_EQ(dirEntries(dir), std::vector<std::string>{"t.csv"}); // no temp file left
}

TEST(WriteCsv, NaNAndNegativeNaNAreNan)
{
    const std::string dir = freshDir("csv-nan");
    writeCsv(dir + "/n.csv", {"a"}, {{kNaN, -kNaN, -0.0}});
    EXPECT_EQ(test::readFile(dir + "/n.csv"), "a\nnan\nnan\n-0\n");
}

TEST(WriteCsv, HeaderFieldsAreQuotedOnlyWhenNeeded)
{
    const std::string dir = freshDir("csv-quote");
    writeCsv(dir + "/q.csv", {"plain", "with,comma", "say \"hi\""}, {{1}, {2}, {3}});
    EXPECT_EQ(test::readFile(dir + "/q.csv"), "plain,\"with,comma\",\"say \"\"hi\"\"\"\n1,2,3\n");
}

TEST(WriteCsv, EmptyColumnsGiveOnlyTheHeader)
{
    const std::string dir = freshDir("csv-empty");
    writeCsv(dir + "/e.csv", {"a", "b"}, {{}, {}});
    EXPECT_EQ(test::readFile(dir + "/e.csv"), "a,b\n");
}

TEST(WriteCsv, ValuesRoundTripExactly)
{
    const std::string dir = freshDir("csv-roundtrip");
    std::vector<double> values;
    double x = 0.7;
    for (int i = 0; i < 2000; ++i) {
        x = std::fmod(x * 3.7 + 0.123456789, 1.0) * std::pow(10.0, (i % 41) - 20);
        values.push_back(i % 2 ? -x : x);
        x = std::fabs(x) / std::pow(10.0, (i % 41) - 20);
    }
    writeCsv(dir + "/r.csv", {"v"}, {values});
    const std::string text = test::readFile(dir + "/r.csv");
    const char* p = text.data() + text.find('\n') + 1;
    const char* end = text.data() + text.size();
    for (std::size_t i = 0; i < values.size(); ++i) {
        double back = 0;
        const auto res = std::from_chars(p, end, back);
        ASSERT_EQ(res.ec, std::errc()) << i;
        EXPECT_EQ(back, values[i]) << i;
        ASSERT_EQ(*res.ptr, '\n');
        p = res.ptr + 1;
    }
    EXPECT_EQ(p, end);
}

TEST(WriteCsv, MismatchedColumnsThrowAndWriteNothing)
{
    const std::string dir = freshDir("csv-bad");
    EXPECT_THROW(writeCsv(dir + "/a.csv", {"a", "b"}, {{1, 2}, {3}}), InputError);
    EXPECT_THROW(writeCsv(dir + "/b.csv", {"a"}, {{1}, {2}}), InputError);
    EXPECT_THROW(writeCsv(dir + "/c.csv", {"a", "b"}, {{1}}), InputError);
    EXPECT_TRUE(dirEntries(dir).empty());
}

TEST(WriteCsv, UnwritableDestinationIsARuntimeError)
{
    EXPECT_THROW(writeCsv(test::tempDir() + "/no/such/folder/t.csv", {"a"}, {{1}}), RuntimeError);
}

TEST(WriteTxt, OneValuePerLine)
{
    const std::string dir = freshDir("txt");
    writeTxt(dir + "/d.txt", {0, 1.25, 0.1, kInf, -kInf, kNaN, 1e21, 123456789012345680.0, 5e-324});
    EXPECT_EQ(test::readFile(dir + "/d.txt"), "0\n1.25\n0.1\ninf\n-inf\nnan\n1e+21\n123456789012345680\n5e-324\n");
    EXPECT_EQ(dirEntries(dir), std::vector<std::string>{"d.txt"});
}

TEST(WriteTxt, EmptyAndOverwrite)
{
    const std::string dir = freshDir("txt-empty");
    writeTxt(dir + "/e.txt", {1, 2});
    writeTxt(dir + "/e.txt", {});
    EXPECT_EQ(test::readFile(dir + "/e.txt"), "");
    EXPECT_EQ(dirEntries(dir), std::vector<std::string>{"e.txt"});
}

TEST(WriteTxt, LargeOutputIsComplete)
{
    const std::string dir = freshDir("txt-large");
    std::vector<double> values(300000);
    for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<double>(i) + 0.5;
    writeTxt(dir + "/l.txt", values);
    const std::string text = test::readFile(dir + "/l.txt");
    EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')), values.size());
    EXPECT_EQ(text.substr(text.size() - 9), "299999.5\n");
}

TEST(WriteTxt, UnwritableDestinationIsARuntimeError)
{
    EXPECT_THROW(writeTxt(test::tempDir() + "/no/such/folder/t.txt", {1}), RuntimeError);
}

} // namespace
} // namespace quadcrust::io
