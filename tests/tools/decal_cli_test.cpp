// SPDX-License-Identifier: MPL-2.0
/// @file decal_cli_test.cpp
/// @brief `quadcrust param` and `quadcrust decal` end to end: outputs that reopen in our own
/// readers with one (u, v) per vertex, colours baked from the right image texels (centre,
/// orientation, outside the square), JSON distortion keys, the corner-point and boundary-curve
/// modes (--corners, --curves), and one-line errors with the exit codes of CLI.md.
#include "io/image.h"
#include "io/read.h"
#include "io/read_png.h"
#include "io/write.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

namespace quadcrust::test {
namespace {

using Rgb = std::array<int, 3>;
const Rgb kTopLeft{250, 10, 10}, kTopRight{10, 250, 10}, kBottomLeft{10, 10, 250}, kBottomRight{250, 250, 10};
const Rgb kCentre{128, 0, 128};

/// A 15×15 test decal: four coloured quadrants (row 0 at the top) and a 5×5 centre block.
std::string writeDecalImage()
{
    io::Image img(15, 15);
    for (int y = 0; y < 15; ++y)
        for (int x = 0; x < 15; ++x) {
            Rgb c = y < 7 ? (x < 7 ? kTopLeft : kTopRight) : (x < 7 ? kBottomLeft : kBottomRight);
            if (std::abs(x - 7) <= 2 && std::abs(y - 7) <= 2) c = kCentre;
            std::uint8_t* p = img.pixel(x, y);
            for (int q = 0; q < 3; ++q) p[q] = std::uint8_t(c[q]);
            p[3] = 255;
        }
    const std::string path = tempDir() + "/decal.png";
    io::writePng(path, img);
    return path;
}

std::string planeMesh()
{
    const std::string path = tempDir() + "/plane.obj";
    io::writeObj(path, makePlaneGrid(24, 1.0, 0.25));
    return path;
}

/// Regular grid points of the unit square (spacing 0.02, z = 0), no faces.
std::string planePoints()
{
    io::RawGeometry g;
    for (int j = 0; j <= 50; ++j)
        for (int i = 0; i <= 50; ++i) g.positions.push_back({0.02 * i, 0.02 * j, 0.0});
    const std::string path = tempDir() + "/points.ply";
    io::writePly(path, g);
    return path;
}

std::size_t pointAt(const io::RawGeometry& g, double x, double y)
{
    return nearestVertex(g, x, y, 0);
}

Rgb colorOf(const io::RawGeometry& g, std::size_t i)
{
    return {g.colors[i][0], g.colors[i][1], g.colors[i][2]};
}

bool oneLine(const std::string& s)
{
    return !s.empty() && std::count(s.begin(), s.end(), '\n') == 1 && s.back() == '\n';
}

TEST(DecalCli, ObjReopensWithOneTexcoordPerVertexAndATexture)
{
    const std::string mesh = planeMesh(), image = writeDecalImage();
    const std::string out = tempDir() + "/decal_mesh.obj", preview = tempDir() + "/decal_mesh_preview.png";
    const auto r = runCli({"decal", mesh, "--image", image, "--center", "0.5,0.5,0", "--up", "0,1,0",
                           "--size", "0.5", "--resolution", "96", "-o", out, "--preview", preview, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    const io::RawGeometry in = io::read(mesh), back = io::read(out);
    EXPECT_EQ(back.vertexCount(), in.vertexCount());
    EXPECT_EQ(back.faceCount(), in.faceCount());
    EXPECT_EQ(back.report.texcoords, in.vertexCount());
    // The JSON keys of CLI.md, with an isometry on the plane.
    EXPECT_GT(j.at("covered_vertices").get<int>(), 100);
    EXPECT_LT(j.at("angle_distortion").at("mean").get<double>(), 1.03);
    EXPECT_GE(j.at("angle_distortion").at("max").get<double>(), j.at("angle_distortion").at("mean").get<double>());
    EXPECT_LT(j.at("area_distortion").at("mean").get<double>(), 1.03);
    for (const char* k : {"seconds", "peak_rss_mb", "resolution", "voxel_size", "nodes"}) EXPECT_TRUE(j.contains(k)) << k;
    // The MTL names the texture beside the OBJ; the texture is the image with a transparent
    // border, so its interior reproduces the decal.
    const std::string mtl = readFile(tempDir() + "/decal_mesh.mtl");
    EXPECT_NE(mtl.find("map_Kd -clamp on decal_mesh_decal.png"), std::string::npos) << mtl;
    const io::Image tex = io::readPng(tempDir() + "/decal_mesh_decal.png");
    ASSERT_EQ(tex.width, 17);
    ASSERT_EQ(tex.height, 17);
    io::Image t = tex;
    EXPECT_EQ(t.pixel(0, 0)[3], 0);
    EXPECT_EQ(t.pixel(8, 8)[0], kCentre[0]);
    EXPECT_EQ(t.pixel(1, 1)[0], kTopLeft[0]);
    EXPECT_EQ(t.pixel(1, 1)[3], 255);
    // Every texture coordinate is inside the padded texture.
    std::istringstream objText(readFile(out));
    std::string line;
    int vt = 0, outside = 0;
    while (std::getline(objText, line))
        if (line.rfind("vt ", 0) == 0) {
            double s = -1, tt = -1;
            std::istringstream(line.substr(3)) >> s >> tt;
            ++vt;
            if (!(s > 0 && s < 1 && tt > 0 && tt < 1)) ++outside;
        }
    EXPECT_EQ(vt, int(in.vertexCount()));
    EXPECT_EQ(outside, 0);
    // The preview shows the decal's colours somewhere.
    io::Image pv = io::readPng(preview);
    int reddish = 0;
    for (int y = 0; y < pv.height; ++y)
        for (int x = 0; x < pv.width; ++x) {
            const std::uint8_t* p = pv.pixel(x, y);
            if (p[0] > 120 && p[1] < 60 && p[2] < 60) ++reddish;
        }
    EXPECT_GT(reddish, 200);
}

TEST(DecalCli, PointCloudPlyBakesTheImageTexels)
{
    const std::string pts = planePoints(), image = writeDecalImage();
    const std::string out = tempDir() + "/decal_points.ply";
    const auto r = runCli({"decal", pts, "--image", image, "--center", "0.5,0.5,0", "--up", "0,1,0", "--normal",
                           "0,0,1", "--size", "0.4", "--resolution", "96", "-o", out, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("distortion_from"), "points");
    EXPECT_LT(j.at("angle_distortion").at("mean").get<double>(), 1.05);
    const io::RawGeometry g = io::read(out);
    ASSERT_TRUE(g.hasColors());
    EXPECT_EQ(colorOf(g, pointAt(g, 0.5, 0.5)), kCentre);
    // Image up = +y, image right = +x (seen from +z): (u, v) = (0.25, 0.75) is the top left.
    EXPECT_EQ(colorOf(g, pointAt(g, 0.4, 0.6)), kTopLeft);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.6, 0.6)), kTopRight);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.4, 0.4)), kBottomLeft);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.6, 0.4)), kBottomRight);
    // Outside the square: the light grey base.
    EXPECT_EQ(colorOf(g, pointAt(g, 0.1, 0.1)), (Rgb{204, 204, 204}));
}

TEST(ParamCli, WritesUvAsCsvPlyAndObj)
{
    const std::string mesh = planeMesh();
    const std::string csv = tempDir() + "/uv.csv", ply = tempDir() + "/uv.ply", obj = tempDir() + "/uv.obj";
    for (const auto& out : {csv, ply, obj}) {
        const auto r = runCli({"param", mesh, "--center", "0.5,0.5,0", "--tangent", "1,0,0", "--normal", "0,0,1",
                               "--size", "0.5", "--rotate", "90", "--resolution", "96", "-o", out, "--json"});
        ASSERT_EQ(r.exitCode, 0) << out << ": " << r.err;
    }
    const io::RawGeometry in = io::read(mesh);
    EXPECT_EQ(io::read(obj).report.texcoords, in.vertexCount());
    // CSV: x,y,z,u,v with u = 0.5 + (y − 0.5)/S after the 90° rotation.
    std::istringstream text(readFile(csv));
    std::string line;
    std::getline(text, line);
    EXPECT_EQ(line, "x,y,z,u,v");
    int rows = 0, checked = 0;
    while (std::getline(text, line)) {
        ++rows;
        std::replace(line.begin(), line.end(), ',', ' ');
        double x, y, z, u, v;
        std::istringstream(line) >> x >> y >> z >> u >> v;
        if (std::abs(x - 0.5) > 0.2 || std::abs(y - 0.5) > 0.2) continue;
        EXPECT_NEAR(u, 0.5 + (y - 0.5) / 0.5, 0.03);
        EXPECT_NEAR(v, 0.5 - (x - 0.5) / 0.5, 0.03);
        ++checked;
    }
    EXPECT_EQ(rows, int(in.vertexCount()));
    EXPECT_GT(checked, 50);
    EXPECT_NE(readFile(ply).find("property float u"), std::string::npos);
}

TEST(DecalCli, BadInputsGiveOneLineAndTheDocumentedExitCode)
{
    const std::string mesh = planeMesh(), image = writeDecalImage();
    const std::string notPng = writeTempFile("fake.png", "this is not a png\n");
    const std::string out = tempDir() + "/bad.obj";
    // Not a PNG → input error.
    auto r = runCli({"decal", mesh, "--image", notPng, "--center", "0.5,0.5,0", "--resolution", "48", "-o", out});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(oneLine(r.err)) << r.err;
    EXPECT_NE(r.err.find("fake.png"), std::string::npos) << r.err;
    // Missing image → input error.
    r = runCli({"decal", mesh, "--image", tempDir() + "/none.png", "--center", "0.5,0.5,0", "--resolution", "48",
                "-o", out});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(oneLine(r.err)) << r.err;
    // Centre far from the input → input error.
    r = runCli({"decal", mesh, "--image", image, "--center", "0.5,0.5,4", "--resolution", "48", "-o", out});
    EXPECT_EQ(r.exitCode, 3) << r.err;
    EXPECT_TRUE(oneLine(r.err)) << r.err;
    // --up along the normal → usage error.
    r = runCli({"decal", mesh, "--image", image, "--center", "0.5,0.5,0", "--up", "0,0,1", "--resolution", "48",
                "-o", out});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(oneLine(r.err)) << r.err;
    EXPECT_NE(r.err.find("parallel"), std::string::npos) << r.err;
    // Usage errors at parse time.
    r = runCli({"decal", mesh, "--image", image, "--center", "0.5,0.5", "-o", out});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    r = runCli({"decal", mesh, "--image", image, "--center", "0.5,0.5,0", "--size", "-1", "-o", out});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    r = runCli({"decal", mesh, "--image", image, "--center", "0.5,0.5,0", "--up", "0,1,0", "--tangent", "1,0,0",
                "-o", out});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    r = runCli({"param", mesh, "--center", "0.5,0.5,0", "-o", tempDir() + "/uv.txt"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    // Nothing half-written.
    EXPECT_TRUE(readFile(out).empty());
    EXPECT_TRUE(readFile(tempDir() + "/bad_decal.png").empty());
}

TEST(ParamCli, CornersMapToTheUnitSquareCorners)
{
    const std::string mesh = tempDir() + "/corner_plane.obj";
    io::writeObj(mesh, makePlaneGrid(40, 1.0, 0.0)); // vertices every 0.025, on the corners
    const std::string csv = tempDir() + "/corners_uv.csv";
    const auto r = runCli({"param", mesh, "--corners", "0.2,0.2,0;0.8,0.25,0;0.75,0.8,0;0.2,0.7,0", "--resolution",
                           "128", "-o", csv, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("mode"), "corners");
    EXPECT_EQ(j.at("corners").size(), 4u);
    EXPECT_EQ(j.at("side_lengths").size(), 4u);
    EXPECT_GT(j.at("covered_vertices").get<int>(), 300);
    EXPECT_LT(j.at("angle_distortion").at("median").get<double>(), 1.3);
    for (const char* k : {"mean", "median", "max"}) EXPECT_TRUE(j.at("area_distortion").contains(k)) << k;
    const double lambda = j.at("voxel_size").get<double>();
    // The CSV rows at the four corners.
    std::istringstream text(readFile(csv));
    std::string line;
    std::getline(text, line);
    const double corner[4][2] = {{0.2, 0.2}, {0.8, 0.25}, {0.75, 0.8}, {0.2, 0.7}};
    const double unit[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    int found = 0;
    while (std::getline(text, line)) {
        std::replace(line.begin(), line.end(), ',', ' ');
        double x, y, z, u, v;
        std::istringstream(line) >> x >> y >> z >> u >> v;
        for (int k = 0; k < 4; ++k)
            if (std::abs(x - corner[k][0]) < 1e-6 && std::abs(y - corner[k][1]) < 1e-6) {
                ++found;
                EXPECT_LT(std::hypot(u - unit[k][0], v - unit[k][1]) * 0.5, 1.5 * lambda) << k;
            }
    }
    EXPECT_EQ(found, 4);
}

TEST(ParamCli, CurvesFileGivesTheAffineMapOfARectangle)
{
    const std::string mesh = planeMesh();
    // u0, v0, u1, v1 of [0.2, 0.8] × [0.3, 0.7]; u0 and v1 written backwards, with a comment.
    const std::string curves = writeTempFile("rect_curves.obj", "# u0 v0 u1 v1\n"
                                                                "v 0.2 0.7 0\nv 0.2 0.3 0\nv 0.8 0.3 0\nv 0.8 0.7 0\n"
                                                                "l 1 2\nl 2 3\nl 3 4\nl 1 4\n");
    const std::string csv = tempDir() + "/curves_uv.csv";
    const auto r = runCli({"param", mesh, "--curves", curves, "--resolution", "96", "-o", csv, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("mode"), "curves");
    // The affine map of a 0.6 × 0.4 rectangle: σ1/σ2 = 1.5, no area distortion.
    EXPECT_NEAR(j.at("angle_distortion").at("median").get<double>(), 1.5, 0.05);
    EXPECT_LT(j.at("area_distortion").at("mean").get<double>(), 1.05);
    std::istringstream text(readFile(csv));
    std::string line;
    std::getline(text, line);
    int checked = 0;
    while (std::getline(text, line)) {
        std::replace(line.begin(), line.end(), ',', ' ');
        double x, y, z, u, v;
        std::istringstream(line) >> x >> y >> z >> u >> v;
        if (x < 0.2 || x > 0.8 || y < 0.3 || y > 0.7) {
            EXPECT_FALSE(u >= 0 && u <= 1 && v >= 0 && v <= 1 && (x < 0.17 || x > 0.83 || y < 0.27 || y > 0.73))
                << x << " " << y << ": outside the rectangle but covered";
            continue;
        }
        EXPECT_NEAR(u, (x - 0.2) / 0.6, 0.03);
        EXPECT_NEAR(v, (y - 0.3) / 0.4, 0.03);
        ++checked;
    }
    EXPECT_GT(checked, 100);
}

TEST(DecalCli, CornersBakeTheImageQuadrants)
{
    const std::string pts = planePoints(), image = writeDecalImage();
    const std::string out = tempDir() + "/decal_corners.ply";
    const auto r = runCli({"decal", pts, "--image", image, "--corners", "0.3,0.3,0;0.7,0.3,0;0.7,0.7,0;0.3,0.7,0",
                           "--resolution", "96", "-o", out, "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j.at("distortion_from"), "points");
    EXPECT_LT(j.at("angle_distortion").at("mean").get<double>(), 1.1);
    const io::RawGeometry g = io::read(out);
    ASSERT_TRUE(g.hasColors());
    // Corners (0,0) (1,0) (1,1) (0,1) at the image's bottom left ... top left.
    EXPECT_EQ(colorOf(g, pointAt(g, 0.5, 0.5)), kCentre);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.36, 0.64)), kTopLeft);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.64, 0.64)), kTopRight);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.36, 0.36)), kBottomLeft);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.64, 0.36)), kBottomRight);
    EXPECT_EQ(colorOf(g, pointAt(g, 0.1, 0.1)), (Rgb{204, 204, 204}));
    EXPECT_EQ(colorOf(g, pointAt(g, 0.9, 0.5)), (Rgb{204, 204, 204}));
}

TEST(DecalCli, BadCornersAndCurvesGiveOneLineAndTheDocumentedExitCode)
{
    const std::string mesh = planeMesh(), image = writeDecalImage();
    const std::string out = tempDir() + "/bad_corners.ply";
    const std::string square = "0.2,0.2,0;0.8,0.2,0;0.8,0.8,0;0.2,0.8,0";
    const std::string threeCurves =
        writeTempFile("three_curves.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2\nl 2 3\nl 3 1\n");
    const std::string badIndex = writeTempFile("bad_index.obj", "v 0 0 0\nl 1 7\n");
    struct Case {
        std::vector<std::string> args;
        int code;
        std::string mentions;
    };
    const std::vector<Case> cases = {
        {{"--corners", "0.2,0.2,0;0.8,0.2,0;0.8,0.8,0"}, 2, "--corners"},
        {{"--corners", "0.2,0.2,0;0.8,0.2,0;0.8,0.8,0;0.2,x,0"}, 2, "--corners"},
        {{"--corners", square, "--size", "0.3"}, 2, "--size"},
        {{"--corners", square, "--center", "0.5,0.5,0"}, 2, "--c"},
        {{}, 2, "--center"},
        {{"--corners", "0.2,0.2,0;0.2,0.2,0;0.8,0.8,0;0.2,0.8,0"}, 3, "coincide"},
        {{"--corners", "0.2,0.2,0;0.5,0.2,0;0.8,0.2,0;0.5,0.8,0"}, 3, "on the geodesic"},
        {{"--corners", "0.2,0.2,0;0.8,0.2,0;0.8,0.8,0;0.2,0.8,3"}, 3, "corner 4"},
        {{"--corners", "0.2,0.2,0;0.8,0.8,0;0.8,0.2,0;0.2,0.8,0"}, 3, "touch"},
        {{"--curves", tempDir() + "/no_curves.obj"}, 3, "no_curves.obj"},
        {{"--curves", threeCurves}, 3, "three_curves.obj"},
        {{"--curves", badIndex}, 3, "bad_index.obj"},
    };
    for (const auto& c : cases) {
        std::vector<std::string> args = {"decal", mesh, "--image", image, "--resolution", "48", "-o", out};
        args.insert(args.end(), c.args.begin(), c.args.end());
        const auto r = runCli(args);
        const std::string what = c.args.empty() ? "(no mode)" : c.args.back();
        EXPECT_EQ(r.exitCode, c.code) << what << ": " << r.err;
        EXPECT_TRUE(oneLine(r.err)) << what << ": " << r.err;
        EXPECT_NE(r.err.find(c.mentions), std::string::npos) << what << ": " << r.err;
    }
    EXPECT_TRUE(readFile(out).empty());
}

TEST(ParamCli, CornersAreIndependentOfTheThreadCount)
{
    const std::string mesh = planeMesh();
    std::string first;
    for (const char* threads : {"1", "2"}) {
        const std::string out = tempDir() + "/corners_threads_" + threads + ".ply";
        const auto r = runCli({"--threads", threads, "param", mesh, "--corners", "0.2,0.2,0;0.8,0.3,0;0.7,0.8,0;0.3,0.7,0",
                               "--resolution", "96", "-o", out, "--quiet"});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        const std::string bytes = readFile(out);
        ASSERT_FALSE(bytes.empty());
        if (first.empty()) first = bytes;
        else EXPECT_TRUE(bytes == first) << "the output differs between 1 and 2 threads";
    }
}

} // namespace
} // namespace quadcrust::test
