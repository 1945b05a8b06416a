// SPDX-License-Identifier: MPL-2.0
/// @file fuzz_regressions_test.cpp
/// @brief Inputs the reader fuzzers (tests/fuzz, `make fuzz`) once broke, kept as regressions.
/// Each must read without a crash or sanitizer report (`make sanitize` runs this file too) and
/// give the counts its content implies.
#include "io/mesh_stats.h"
#include "io/read.h"

#include <gtest/gtest.h>

#include <string>

namespace {
const std::string kDir = std::string(QUADCRUST_SOURCE_DIR) + "/tests/io/regressions/";
}

// `f 1 1`: a two-corner face of one vertex. The statistics sorted an empty per-vertex list from
// a null pointer (UBSan: offset applied to null).
TEST(FuzzRegressions, ObjTwoCornerFaceOfOneVertex)
{
    const auto g = quadcrust::io::read(kDir + "fuzz_obj_two_corner_face.obj");
    EXPECT_EQ(g.vertexCount(), 5u);
    ASSERT_EQ(g.faceCount(), 1u);
    EXPECT_EQ(g.faceDegree(0), 2u);
    const auto s = quadcrust::io::computeStats(g);
    EXPECT_EQ(s.degenerateFaces, 1u);
    EXPECT_EQ(s.edges, 0u); // a vertex paired with itself is no edge
    EXPECT_EQ(s.unreferencedVertices, 4u);
    EXPECT_EQ(s.components, 1u);
}

// OFF with counts on the header line and a one-corner face; same code path as above.
TEST(FuzzRegressions, OffOneCornerFace)
{
    const auto g = quadcrust::io::read(kDir + "fuzz_off_one_corner_face.off");
    EXPECT_EQ(g.vertexCount(), 2u);
    ASSERT_EQ(g.faceCount(), 1u);
    EXPECT_EQ(g.faceDegree(0), 1u);
    const auto s = quadcrust::io::computeStats(g);
    EXPECT_EQ(s.degenerateFaces, 1u);
    EXPECT_EQ(s.edges, 0u);
    EXPECT_EQ(s.eulerCharacteristic, 1 - 0 + 1);
}
