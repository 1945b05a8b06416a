// SPDX-License-Identifier: MPL-2.0
/// @file write_obj_test.cpp
/// @brief writeObj(): exact round trip through readObj, face forms for vt/vn, the MTL file,
/// validation, and atomic output (no temp file, no partial file).
#include "io/errors.h"
#include "io/read.h"
#include "io/write.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

namespace quadcrust::io {
namespace {

namespace fs = std::filesystem;

RawGeometry readBack(const std::string& path)
{
    const std::string text = test::readFile(path);
    return readObj(text.data(), text.size(), path);
}

/// @brief Five awkward vertices (values with no short decimal form, huge and tiny magnitudes),
/// a quad, a triangle, a 7-gon using repeats and a degenerate 2-corner face.
RawGeometry sample()
{
    RawGeometry g;
    g.positions = {{0.1, 0.2, 0.3},
                   {1.0 / 3.0, -2.0 / 7.0, 1e-300},
                   {123456789.123456789, -0.0, 6.02214076e23},
                   {std::nextafter(1.0, 2.0), 5e-324, -1.7976931348623157e308},
                   {4, 5, 6}};
    const std::vector<std::vector<std::uint32_t>> faces{{0, 1, 2, 3}, {1, 2, 4}, {0, 1, 2, 3, 4, 0, 2}, {3, 4}};
    for (const auto& f : faces) g.addFace(f.begin(), f.end());
    g.fileFaces = g.faceCount();
    return g;
}

std::vector<std::string> dirEntries(const std::string& dir)
{
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

std::string freshDir(const std::string& name)
{
    const std::string d = test::tempDir() + "/" + name;
    fs::create_directories(d);
    return d;
}

TEST(WriteObj, PositionsAndFacesRoundTripExactly)
{
    const std::string dir = freshDir("plain");
    const RawGeometry g = sample();
    writeObj(dir + "/m.obj", g);
    const RawGeometry r = readBack(dir + "/m.obj");
    ASSERT_EQ(r.vertexCount(), g.vertexCount());
    for (std::size_t i = 0; i < g.vertexCount(); ++i)
        for (int k = 0; k < 3; ++k) {
            EXPECT_EQ(r.positions[i][k], g.positions[i][k]) << i << "," << k;
            EXPECT_EQ(std::signbit(r.positions[i][k]), std::signbit(g.positions[i][k])) << i << "," << k;
        }
    EXPECT_EQ(r.faceOffsets, g.faceOffsets);
    EXPECT_EQ(r.faceIndices, g.faceIndices);
    EXPECT_FALSE(r.hasNormals());
    EXPECT_FALSE(r.hasColors());
    EXPECT_EQ(r.report.texcoords, 0u);
    EXPECT_EQ(dirEntries(dir), std::vector<std::string>{"m.obj"}); // no temp file, no MTL
    const std::string text = test::readFile(dir + "/m.obj");
    EXPECT_NE(text.find("\nv 0.1 0.2 0.3\n"), std::string::npos); // shortest form, not %.17g
    EXPECT_NE(text.find("\nf 1 2 3 4\n"), std::string::npos);
    EXPECT_NE(text.find("\nf 4 5\n"), std::string::npos);
}

TEST(WriteObj, FaceFormsFollowWhatIsWritten)
{
    const std::string dir = freshDir("forms");
    RawGeometry g = sample();
    ObjWriteOptions tex;
    for (std::size_t i = 0; i < g.vertexCount(); ++i) tex.texcoords.push_back({0.1f * float(i), 1.0f / 3.0f});

    writeObj(dir + "/vt.obj", g, tex);
    std::string text = test::readFile(dir + "/vt.obj");
    EXPECT_NE(text.find("\nf 1/1 2/2 3/3 4/4\n"), std::string::npos) << text;
    EXPECT_NE(text.find("\nvt 0.1 0.33333334\n"), std::string::npos) << text;
    RawGeometry r = readBack(dir + "/vt.obj");
    EXPECT_EQ(r.report.texcoords, g.vertexCount());
    EXPECT_EQ(r.faceIndices, g.faceIndices);

    g.normals = {{0, 0, 1}, {0, 0.6f, 0.8f}, {1, 0, 0}, {0.1f, 0.2f, 0.3f}, {-1, 0, 0}};
    writeObj(dir + "/vn.obj", g);
    text = test::readFile(dir + "/vn.obj");
    EXPECT_NE(text.find("\nf 1//1 2//2 3//3 4//4\n"), std::string::npos) << text;
    r = readBack(dir + "/vn.obj");
    EXPECT_EQ(r.normals, g.normals); // indexed like the vertices: read back exactly

    writeObj(dir + "/both.obj", g, tex);
    text = test::readFile(dir + "/both.obj");
    EXPECT_NE(text.find("\nf 2/2/2 3/3/3 5/5/5\n"), std::string::npos) << text;
    r = readBack(dir + "/both.obj");
    EXPECT_EQ(r.normals, g.normals);
    EXPECT_EQ(r.report.texcoords, g.vertexCount());
    EXPECT_EQ(r.faceIndices, g.faceIndices);

    ObjWriteOptions noNormals;
    noNormals.writeNormals = false;
    writeObj(dir + "/nonormals.obj", g, noNormals);
    text = test::readFile(dir + "/nonormals.obj");
    EXPECT_EQ(text.find("vn "), std::string::npos);
    EXPECT_NE(text.find("\nf 1 2 3 4\n"), std::string::npos);
}

TEST(WriteObj, VertexColoursRoundTrip)
{
    const std::string dir = freshDir("colours");
    RawGeometry g = sample();
    for (std::uint8_t i = 0; i < 5; ++i) g.colors.push_back({std::uint8_t(i * 63), std::uint8_t(255 - i), 7, 255});
    writeObj(dir + "/c.obj", g);
    const RawGeometry r = readBack(dir + "/c.obj");
    EXPECT_EQ(r.colors, g.colors);
    EXPECT_EQ(r.positions, g.positions);
}

TEST(WriteObj, MaterialWritesMtlNextToTheObj)
{
    const std::string dir = freshDir("material");
    ObjWriteOptions opts;
    opts.material = "decal";
    opts.textureImage = "decal texture.png";
    writeObj(dir + "/model.obj", sample(), opts);
    EXPECT_EQ(dirEntries(dir), (std::vector<std::string>{"model.mtl", "model.obj"}));
    const std::string obj = test::readFile(dir + "/model.obj");
    EXPECT_NE(obj.find("\nmtllib model.mtl\n"), std::string::npos) << obj;
    const auto use = obj.find("\nusemtl decal\n");
    ASSERT_NE(use, std::string::npos);
    EXPECT_LT(use, obj.find("\nf ")); // the material applies to the faces
    EXPECT_EQ(test::readFile(dir + "/model.mtl"), "# written by quadcrust\n"
                                                  "newmtl decal\n"
                                                  "Ka 0.2 0.2 0.2\n"
                                                  "Kd 1 1 1\n"
                                                  "Ks 0 0 0\n"
                                                  "Ns 1\n"
                                                  "d 1\n"
                                                  "illum 1\n"
                                                  "map_Kd decal texture.png\n");
    // The OBJ still reads (mtllib/usemtl are ignored by the reader).
    EXPECT_EQ(readBack(dir + "/model.obj").faceIndices, sample().faceIndices);

    ObjWriteOptions plain;
    plain.material = "grey";
    writeObj(dir + "/noext", sample(), plain);
    const std::string mtl = test::readFile(dir + "/noext.mtl");
    EXPECT_NE(mtl.find("newmtl grey\n"), std::string::npos);
    EXPECT_NE(mtl.find("Kd 0.8 0.8 0.8\n"), std::string::npos);
    EXPECT_EQ(mtl.find("map_Kd"), std::string::npos);
}

TEST(WriteObj, InvalidInputThrowsAndWritesNothing)
{
    const std::string dir = freshDir("invalid");
    const RawGeometry g = sample();
    ObjWriteOptions tex;
    tex.texcoords.resize(g.vertexCount() - 1);
    EXPECT_THROW(writeObj(dir + "/a.obj", g, tex), InputError);

    RawGeometry badNormals = g;
    badNormals.normals.resize(2);
    EXPECT_THROW(writeObj(dir + "/b.obj", badNormals), InputError);

    RawGeometry badIndex = g;
    badIndex.faceIndices[3] = 5;
    EXPECT_THROW(writeObj(dir + "/c.obj", badIndex), InputError);

    ObjWriteOptions badName;
    badName.material = "two words";
    EXPECT_THROW(writeObj(dir + "/d.obj", g, badName), InputError);
    ObjWriteOptions badTexture;
    badTexture.material = "m";
    badTexture.textureImage = "a\nb.png";
    EXPECT_THROW(writeObj(dir + "/e.obj", g, badTexture), InputError);

    EXPECT_TRUE(dirEntries(dir).empty());
}

TEST(WriteObj, UnwritableDestinationIsARuntimeError)
{
    EXPECT_THROW(writeObj(test::tempDir() + "/no/such/folder/m.obj", sample()), RuntimeError);
    const std::string dir = freshDir("folder-target");
    EXPECT_THROW(writeObj(dir + "/", sample()), RuntimeError);
}

TEST(WriteObj, OverwritesAnExistingFileAndEmptyGeometry)
{
    const std::string dir = freshDir("overwrite");
    const std::string path = test::writeTempFile("overwrite/m.obj", "old content that is longer than the new one\n");
    writeObj(path, RawGeometry{});
    EXPECT_EQ(test::readFile(path), "# written by quadcrust\n");
    EXPECT_EQ(dirEntries(dir), std::vector<std::string>{"m.obj"});
}

} // namespace
} // namespace quadcrust::io
