// SPDX-License-Identifier: MPL-2.0
/// @file render_cli_test.cpp
/// @brief `quadcrust render` end to end on analytic scenes, judged by pixel statistics rather
/// than golden images: the covered fraction of a unit square from above and at a slant (an
/// orthographic projection scales area by the cosine), a field ramp as a monotone hue with
/// isolines, polylines in their colour, the (u, v) checkerboard and its orientation, and the
/// one-line errors with the exit codes of CLI.md; and io::readPlyVertexScalar(), which
/// `--field` and `--uv` read through.
#include "io/image.h"
#include "io/read.h"
#include "io/read_png.h"
#include "io/write.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace quadcrust::test {
namespace {

std::string planeMesh()
{
    const std::string path = tempDir() + "/render_plane.obj";
    io::writeObj(path, makePlaneGrid(20, 1.0, 0.0));
    return path;
}

bool oneLine(const std::string& s)
{
    return !s.empty() && std::count(s.begin(), s.end(), '\n') == 1 && s.back() == '\n';
}

bool isBackground(const std::uint8_t* p) { return p[0] == 255 && p[1] == 255 && p[2] == 255; }

double coveredFraction(io::Image& img)
{
    std::size_t n = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) n += !isBackground(img.pixel(x, y));
    return double(n) / (double(img.width) * img.height);
}

/// Hue in degrees [0, 360) of an RGB pixel (shading scales all channels and keeps the hue).
double hueOf(const std::uint8_t* p)
{
    const double r = p[0], g = p[1], b = p[2];
    const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
    if (c == 0) return -1;
    double h = mx == r ? std::fmod((g - b) / c, 6.0) : mx == g ? (b - r) / c + 2 : (r - g) / c + 4;
    h *= 60;
    return h < 0 ? h + 360 : h;
}

io::Image render(const std::vector<std::string>& args)
{
    const std::string out = tempDir() + "/render_out.png";
    std::vector<std::string> all = {"render"};
    all.insert(all.end(), args.begin(), args.end());
    all.push_back("-o");
    all.push_back(out);
    const auto r = runCli(all);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return r.exitCode == 0 ? io::readPng(out) : io::Image{};
}

TEST(RenderCli, UnitSquareCoversTheProjectedFraction)
{
    const std::string mesh = planeMesh();
    // The view fits the bounding sphere (radius √2/2) into 95% of the picture, so the square's
    // side is 0.95·200/√2 pixels from above; at elevation 30° its area shrinks by sin 30°.
    const double side = 0.95 * 200 / std::sqrt(2.0), top = side * side / (200.0 * 200.0);
    io::Image img = render({mesh, "--view", "-90,90", "--size", "200,200"});
    const double fromAbove = coveredFraction(img);
    img = render({mesh, "--view", "-90,30", "--size", "200,200"});
    const double slanted = coveredFraction(img);
    img = render({mesh, "--view", "-90,0", "--size", "200,200"});
    const double edgeOn = coveredFraction(img);
    std::printf("square: covered %.4f from above (expected %.4f), %.4f at 30 degrees (expected %.4f), %.4f edge-on\n",
                fromAbove, top, slanted, 0.5 * top, edgeOn);
    EXPECT_NEAR(fromAbove, top, 0.01);
    EXPECT_NEAR(slanted, 0.5 * top, 0.01);
    EXPECT_LT(edgeOn, 0.02);
    // Up axis y: the square (normal z) is then seen edge-on from elevation 90.
    img = render({mesh, "--view", "0,90", "--up", "y", "--size", "200,200"});
    EXPECT_LT(coveredFraction(img), 0.02);
}

TEST(RenderCli, FieldRampIsAMonotoneHueWithIsolines)
{
    io::RawGeometry g = makePlaneGrid(20, 1.0, 0.0);
    const std::string mesh = tempDir() + "/ramp_plane.obj", field = tempDir() + "/ramp.ply";
    io::writeObj(mesh, g);
    io::PlyWriteOptions po;
    io::VertexProperty ramp{"ramp", {}};
    for (const auto& p : g.positions) ramp.values.push_back(float(p[0]));
    po.properties.push_back(ramp);
    io::writePly(field, g, po);
    // From above with x to the right, the middle row runs along the ramp.
    for (const std::string& spec : {field + ":ramp", field}) {
        io::Image img = render({mesh, "--field", spec, "--isolines", "0", "--view", "-90,90", "--size", "200,200"});
        std::vector<double> hues;
        for (int x = 0; x < img.width; ++x) {
            const std::uint8_t* p = img.pixel(x, 100);
            if (!isBackground(p)) hues.push_back(hueOf(p));
        }
        ASSERT_GT(hues.size(), 120u);
        // Blue (about 230°) through teal, green and yellow to red (below 10°): the hue only falls.
        EXPECT_GT(hues.front(), 200);
        EXPECT_LT(hues.back(), 15);
        int rises = 0;
        for (std::size_t i = 1; i < hues.size(); ++i) rises += hues[i] > hues[i - 1] + 1.0;
        EXPECT_EQ(rises, 0) << spec;
    }
    // Isolines: 9 inner lines (the range's ends have none) cross the row as dark runs.
    io::Image img = render({mesh, "--field", field + ":ramp", "--isolines", "10", "--view", "-90,90", "--size", "200,200"});
    int runs = 0;
    bool inRun = false;
    for (int x = 0; x < img.width; ++x) {
        const std::uint8_t* p = img.pixel(x, 100);
        const bool dark = !isBackground(p) && std::max({p[0], p[1], p[2]}) < 110;
        runs += dark && !inRun;
        inRun = dark;
    }
    EXPECT_EQ(runs, 9);
}

TEST(RenderCli, PolylinesAreDrawnInTheirColour)
{
    const std::string mesh = planeMesh();
    const std::string line = tempDir() + "/render_line.obj";
    io::writePolylineObj(line, {{0.1, 0.5, 0.0}, {0.5, 0.6, 0.0}, {0.9, 0.5, 0.0}});
    auto magenta = [](io::Image& img) {
        std::size_t n = 0;
        for (int y = 0; y < img.height; ++y)
            for (int x = 0; x < img.width; ++x) {
                const std::uint8_t* p = img.pixel(x, y);
                n += p[0] > 170 && p[1] < 80 && p[2] > 140;
            }
        return n;
    };
    io::Image with = render({mesh, "--polyline", line, "--view", "-90,90", "--size", "200,200"});
    io::Image without = render({mesh, "--view", "-90,90", "--size", "200,200"});
    // Two pixels wide over about 0.82 of the model, 0.95·200/√2 pixels per unit.
    const double expected = 2 * 0.82 * 0.95 * 200 / std::sqrt(2.0);
    std::printf("polyline: %zu magenta pixels (about %.0f expected)\n", magenta(with), expected);
    EXPECT_GT(double(magenta(with)), 0.7 * expected);
    EXPECT_LT(double(magenta(with)), 2.0 * expected);
    EXPECT_EQ(magenta(without), 0u);
}

TEST(RenderCli, UvCheckerboardShowsItsOrientation)
{
    const io::RawGeometry g = makePlaneGrid(20, 1.0, 0.0);
    const std::string mesh = tempDir() + "/uv_plane.obj", uv = tempDir() + "/uv_plane_uv.obj";
    io::writeObj(mesh, g);
    io::ObjWriteOptions oo;
    for (const auto& p : g.positions) oo.texcoords.push_back({float(p[0]), float(p[1])});
    io::writeObj(uv, g, oo);
    io::Image img = render({mesh, "--uv", uv, "--view", "-90,90", "--size", "200,200"});
    // Orange (the (u, v) square at u < 1/8, v > 7/8) in the picture's top left; both checker
    // colours in about equal parts.
    double ox = 0, oy = 0;
    std::size_t orange = 0, teal = 0, white = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const std::uint8_t* p = img.pixel(x, y);
            if (isBackground(p)) continue;
            if (p[0] > 180 && p[1] > 110 && p[1] < 170 && p[2] < 110) ++orange, ox += x, oy += y;
            else if (p[1] > p[0] + 60 && p[2] > p[0] + 50) ++teal;
            else if (p[0] > 200 && p[1] > 200 && p[2] > 200) ++white;
        }
    ASSERT_GT(orange, 100u);
    ox /= double(orange);
    oy /= double(orange);
    std::printf("uv: orange centroid (%.1f, %.1f), %zu teal and %zu white pixels\n", ox, oy, teal, white);
    EXPECT_LT(ox, 60);
    EXPECT_LT(oy, 60);
    EXPECT_NEAR(double(teal) / double(white), 1.0, 0.2);
}

TEST(RenderCli, BadInputsGiveOneLineAndTheDocumentedExitCode)
{
    const std::string mesh = planeMesh();
    const std::string out = tempDir() + "/bad_render.png";
    io::RawGeometry small = makePlaneGrid(4, 1.0, 0.0);
    const std::string smallPly = tempDir() + "/small_field.ply";
    io::PlyWriteOptions po;
    po.properties.push_back({"distance", std::vector<float>(small.vertexCount(), 1.f)});
    io::writePly(smallPly, small, po);
    struct Case {
        std::vector<std::string> args;
        int code;
        std::string mentions;
    };
    const std::vector<Case> cases = {
        {{tempDir() + "/missing.obj"}, 3, "missing.obj"},
        {{mesh, "--field", tempDir() + "/missing.ply"}, 3, "missing.ply"},
        {{mesh, "--field", smallPly + ":nosuch"}, 3, "nosuch"},
        {{mesh, "--field", smallPly + ":distance"}, 3, "small_field.ply"}, // 25 vertices, not 441
        {{mesh, "--uv", smallPly}, 3, "small_field.ply"},                  // no u, v properties
        {{mesh, "--polyline", tempDir() + "/missing_line.obj"}, 3, "missing_line.obj"},
        {{mesh, "--view", "abc"}, 2, "--view"},
        {{mesh, "--view", "0,100"}, 2, "--view"},
        {{mesh, "--view", "0,nan"}, 2, "--view"},
        {{mesh, "--size", "5,5"}, 2, "--size"},
        {{mesh, "--up", "w"}, 2, "--up"},
        {{mesh, "--field", mesh}, 2, "--field"},
    };
    for (const auto& c : cases) {
        std::vector<std::string> args = {"render"};
        args.insert(args.end(), c.args.begin(), c.args.end());
        args.push_back("-o");
        args.push_back(out);
        const auto r = runCli(args);
        const std::string what = c.args.back();
        EXPECT_EQ(r.exitCode, c.code) << what << ": " << r.err;
        EXPECT_TRUE(oneLine(r.err)) << what << ": " << r.err;
        EXPECT_NE(r.err.find(c.mentions), std::string::npos) << what << ": " << r.err;
    }
    auto r = runCli({"render", mesh, "-o", tempDir() + "/picture.jpg"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_TRUE(readFile(out).empty());
}

TEST(ReadPlyVertexScalar, ReadsAnyScalarPropertyInAsciiAndBinary)
{
    const std::string ascii = writeTempFile("scalar_ascii.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"
                                                                "property float x\nproperty float y\nproperty float z\n"
                                                                "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                                                                "property double d\nproperty int k\nend_header\n"
                                                                "0 0 0 1 2 3 0.5 7\n1 0 0 1 2 3 nan -2\n0 1 0 1 2 3 2.25 9\n");
    auto f = io::readPlyVertexScalar(ascii);
    EXPECT_EQ(f.name, "d"); // the first property that is no position, normal or colour
    ASSERT_EQ(f.values.size(), 3u);
    EXPECT_EQ(f.values[0], 0.5);
    EXPECT_TRUE(std::isnan(f.values[1]));
    EXPECT_EQ(f.values[2], 2.25);
    EXPECT_EQ(f.geom.vertexCount(), 3u);
    EXPECT_TRUE(f.geom.hasColors());
    f = io::readPlyVertexScalar(ascii, "k");
    EXPECT_EQ(f.values, (std::vector<double>{7, -2, 9}));
    f = io::readPlyVertexScalar(ascii, "x"); // a property with a role of its own
    EXPECT_EQ(f.values, (std::vector<double>{0, 1, 0}));
    expectInputError([&] { io::readPlyVertexScalar(ascii, "nosuch"); }, ascii, {"nosuch", "x, y, z"});
    // Binary (what writePly writes), packed float positions: the fast path must keep the property.
    io::RawGeometry g;
    g.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const std::string bin = tempDir() + "/scalar_bin.ply";
    io::PlyWriteOptions po;
    po.properties.push_back({"distance", {0.f, 1.5f, 3.f}});
    io::writePly(bin, g, po);
    f = io::readPlyVertexScalar(bin, "distance");
    EXPECT_EQ(f.values, (std::vector<double>{0, 1.5, 3}));
    f = io::readPlyVertexScalar(bin, "y");
    EXPECT_EQ(f.values, (std::vector<double>{0, 0, 1}));
    expectInputError([&] { io::readPlyVertexScalar(bin, "u"); }, bin, {"'u'"});
    const std::string obj = writeTempFile("scalar.obj", "v 0 0 0\n");
    expectInputError([&] { io::readPlyVertexScalar(obj); }, obj, {"not a PLY"});
}

} // namespace
} // namespace quadcrust::test
