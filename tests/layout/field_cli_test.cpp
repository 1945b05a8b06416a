// SPDX-License-Identifier: MPL-2.0
/// @file field_cli_test.cpp
/// @brief `quadcrust field`: JSON keys and values, OBJ/PLY outputs, preview, and failures.
#include "io/read.h"
#include "io/synthetic.h"
#include "io/write.h"
#include "tests/layout/shapes.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <sstream>

using namespace quadcrust;

TEST(FieldCli, CubeGivesEightValence3NodesInJsonAndObj)
{
    const std::string dir = test::tempDir();
    io::writeObj(dir + "/cube.obj", test::makeCube(5));
    const auto r = test::runCli({"field", dir + "/cube.obj", "--align-features", "45", "-o", dir + "/f.obj",
                                 "--json", "--quiet", "--preview", dir + "/f.png"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["singularities"], 8);
    EXPECT_EQ(j["valences"], nlohmann::json({{"3", 8}}));
    EXPECT_EQ(j["index_sum"], 2.0);
    EXPECT_EQ(j["euler_characteristic"], 2);
    EXPECT_TRUE(j["seconds"].contains("cross_field"));
    // OBJ: four end points per face, two segments per face, one point per singularity.
    const std::string obj = test::readFile(dir + "/f.obj");
    std::istringstream in(obj);
    std::string line;
    std::size_t v = 0, l = 0, p = 0;
    while (std::getline(in, line)) {
        v += line.rfind("v ", 0) == 0;
        l += line.rfind("l ", 0) == 0;
        p += line.rfind("p ", 0) == 0;
    }
    const std::size_t faces = 6 * 5 * 5 * 2;
    EXPECT_EQ(v, 4 * faces + 8);
    EXPECT_EQ(l, 2 * faces);
    EXPECT_EQ(p, 8u);
    const std::string png = test::readFile(dir + "/f.png");
    ASSERT_GT(png.size(), 8u);
    EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST(FieldCli, TorusPlyHasNoSingularities)
{
    const std::string dir = test::tempDir();
    io::writePly(dir + "/torus.ply", io::makeTorus(1.0, 0.35, 48, 24));
    const auto r = test::runCli({"field", dir + "/torus.ply", "-o", dir + "/f.ply", "--anisotropy", "0.1", "--json", "--quiet"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["singularities"], 0);
    EXPECT_EQ(j["valences"], nlohmann::json::object());
    EXPECT_EQ(j["index_sum"], 0.0);
    EXPECT_EQ(j["euler_characteristic"], 0);
    // One vertex per face centre, each with a unit cross direction.
    const io::RawGeometry g = io::read(dir + "/f.ply");
    EXPECT_EQ(g.vertexCount(), 2u * 48 * 24);
    EXPECT_EQ(g.faceCount(), 0u);
}

TEST(FieldCli, FailuresAreOneLineWithExitCodes)
{
    const std::string dir = test::tempDir();
    io::writeObj(dir + "/cube.obj", test::makeCube(2));
    auto r = test::runCli({"field", dir + "/cube.obj", "-o", dir + "/f.txt"});
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(".obj or .ply"), std::string::npos) << r.err;

    r = test::runCli({"field", dir + "/missing.obj", "-o", dir + "/f.obj"});
    EXPECT_EQ(r.exitCode, 3);

    // Three triangles on one edge: the triangle-mesh domain refuses it with one line.
    const std::string fin = test::writeTempFile("fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\n"
                                                           "f 1 2 3\nf 2 1 4\nf 1 2 5\n");
    r = test::runCli({"field", fin, "-o", dir + "/fin_field.obj"});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_NE(r.err.find("non-manifold"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(test::readFile(dir + "/fin_field.obj").empty()); // nothing half-written
}

/// The whole pipeline (curvature in parallel, solves sequential) gives byte-identical files
/// for 1 and 2 threads on a real model.
TEST(FieldCli, IdenticalOutputForOneAndTwoThreads)
{
    const std::string data = test::sharedDataDir();
    if (data.empty()) return;
    const std::string dir = test::tempDir();
    const std::string model = data + "/clean/fertility.off";
    const auto one = test::runCli({"--threads", "1", "field", model, "-o", dir + "/one.obj", "--quiet"});
    const auto two = test::runCli({"--threads", "2", "field", model, "-o", dir + "/two.obj", "--quiet"});
    ASSERT_EQ(one.exitCode, 0) << one.err;
    ASSERT_EQ(two.exitCode, 0) << two.err;
    const std::string a = test::readFile(dir + "/one.obj"), b = test::readFile(dir + "/two.obj");
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << "outputs differ between 1 and 2 threads";
}
