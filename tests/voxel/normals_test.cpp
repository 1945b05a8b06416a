// SPDX-License-Identifier: MPL-2.0
/// @file normals_test.cpp
/// @brief Node normals (10.2.1): exact on planes, outward on a consistently oriented closed
/// surface, coherent on a soup with randomly flipped faces (Propagate) where the thesis' plain
/// average fails (Input), rejected at sharp ridges, PCA on bare point sets, thread-independent.
#include "voxel/normals.h"

#include "voxel/crust.h"
#include "voxel/node_complex.h"
#include "voxel_test_util.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <map>
#include <random>

using namespace quadcrust;
using namespace quadcrust::voxel;
using namespace quadcrust::voxel::test;

namespace {

GridSpec cube(std::int64_t n, double origin = 0)
{
    GridSpec g;
    g.origin = {origin, origin, origin};
    g.dims = {n, n, n};
    return g;
}

// Outward-oriented surface of the box [lo, hi]³, each face as an n×n grid of quads.
io::RawGeometry boxSurface(double lo, double hi, int n)
{
    io::RawGeometry g;
    const double s = (hi - lo) / n;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            const int u = (axis + 1) % 3, v = (axis + 2) % 3;
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    auto at = [&](int a, int b) {
                        Vec p;
                        p[axis] = side ? hi : lo;
                        p[u] = lo + s * a;
                        p[v] = lo + s * b;
                        return p;
                    };
                    std::uint32_t q[4] = {addVertex(g, at(i, j)), addVertex(g, at(i + 1, j)), addVertex(g, at(i + 1, j + 1)),
                                          addVertex(g, at(i, j + 1))};
                    // (u, v, axis) is right-handed, so u→v is counter-clockwise seen from +axis.
                    if (!side) std::swap(q[1], q[3]);
                    g.addFace(q, q + 4);
                }
        }
    g.fileFaces = g.faceCount();
    return g;
}

void flipRandomFaces(io::RawGeometry& g, std::uint64_t seed)
{
    std::mt19937_64 rng(seed);
    for (std::size_t f = 0; f < g.faceCount(); ++f)
        if (rng() & 1) std::reverse(g.faceIndices.begin() + g.faceOffsets[f], g.faceIndices.begin() + g.faceOffsets[f + 1]);
}

// The box face a node position is closest to (its outward normal).
Vec outward(const Vec& p, double lo, double hi)
{
    Vec best{0, 0, 0};
    double d = 1e300;
    for (int a = 0; a < 3; ++a) {
        if (p[a] - lo < d) {
            d = p[a] - lo;
            best = {0, 0, 0};
            best[a] = -1;
        }
        if (hi - p[a] < d) {
            d = hi - p[a];
            best = {0, 0, 0};
            best[a] = 1;
        }
    }
    return best;
}

double dot3(const std::array<float, 3>& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Nodes at least 2 cells from every edge of the box [lo, hi]³ (so only one face is incident).
bool awayFromEdges(const Vec& p, double lo, double hi)
{
    int near = 0;
    for (int a = 0; a < 3; ++a)
        if (p[a] < lo + 2 || p[a] > hi - 2) ++near;
    return near <= 1;
}

} // namespace

TEST(NodeNormals, PlaneGivesItsNormalAtEveryNode)
{
    io::RawGeometry g;
    addRect(g, 1.3, 1.7, 14.2, 13.9, [](const Vec& p) { return Vec{p[0], p[1], 6.4}; });
    const Crust crust = Crust::rasterize(g, cube(16));
    const NodeComplex nodes(crust);
    for (auto mode : {NormalOrientation::Input, NormalOrientation::Propagate}) {
        NodeNormalOptions opts;
        opts.orientation = mode;
        const NodeNormals nn = computeNodeNormals(g, crust, nodes, opts);
        EXPECT_STREQ(nn.source, "faces");
        EXPECT_EQ(nn.incoherent, 0u);
        EXPECT_EQ(nn.stored + nn.empty, nodes.size());
        EXPECT_GT(nn.stored, nodes.size() / 2);
        for (std::size_t i = 0; i < nodes.size(); ++i)
            if (nn.has(std::uint32_t(i))) {
                EXPECT_NEAR(nn.normals[i][2], 1.0, 1e-6) << "the rectangle is counter-clockwise seen from +z";
            }
    }
}

TEST(NodeNormals, ClosedBoxIsOrientedOutward)
{
    const io::RawGeometry g = boxSurface(4.3, 19.6, 8);
    const Crust crust = Crust::rasterize(g, cube(24));
    const NodeComplex nodes(crust);
    for (auto mode : {NormalOrientation::Input, NormalOrientation::Propagate}) {
        NodeNormalOptions opts;
        opts.orientation = mode;
        const NodeNormals nn = computeNodeNormals(g, crust, nodes, opts);
        std::size_t checked = 0;
        for (std::size_t i = 0; i < nodes.size(); ++i) {
            if (!nn.has(std::uint32_t(i))) continue;
            const Vec p = nodes.position(NodeComplex::NodeId(i));
            EXPECT_GT(dot3(nn.normals[i], outward(p, 4.3, 19.6)), 0.5) << "node " << i;
            if (awayFromEdges(p, 4.3, 19.6)) {
                EXPECT_GT(dot3(nn.normals[i], outward(p, 4.3, 19.6)), 0.9999);
                ++checked;
            }
        }
        EXPECT_GT(checked, 1000u);
        // Box corners and edges are 90°: all pairs pass the 120° cone test.
        EXPECT_EQ(nn.incoherent, 0u);
        if (mode == NormalOrientation::Propagate) {
            EXPECT_EQ(nn.regions, 1);
            EXPECT_EQ(nn.flipped, 0u) << "a consistently oriented input needs no flips";
        }
    }
}

TEST(NodeNormals, SoupWithRandomlyFlippedFacesStaysCoherentWhenPropagated)
{
    const io::RawGeometry clean = boxSurface(4.3, 19.6, 8);
    io::RawGeometry soup = clean;
    flipRandomFaces(soup, 9);
    const Crust crust = Crust::rasterize(soup, cube(24));
    const NodeComplex nodes(crust);

    NodeNormalOptions input;
    input.orientation = NormalOrientation::Input;
    const NodeNormals raw = computeNodeNormals(soup, crust, nodes, input);
    const NodeNormals prop = computeNodeNormals(soup, crust, nodes);
    // The thesis' plain average: opposite neighbours cancel or fail the cone test.
    EXPECT_GT(raw.incoherent, nodes.size() / 10);
    EXPECT_LT(prop.incoherent, raw.incoherent / 10);
    // Away from the box edges (one face plane per node) the propagated normals are the face
    // normals up to sign, and each side of the box has one sign. Across the 90° creases the
    // orientation of a soup cannot be recovered locally (normals.h), so sides may differ.
    std::map<int, std::pair<int, int>> perSide; // outward axis -> (agree, disagree)
    std::size_t checked = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const Vec p = nodes.position(NodeComplex::NodeId(i));
        if (!awayFromEdges(p, 4.3, 19.6)) continue;
        ASSERT_TRUE(prop.has(std::uint32_t(i))) << "node " << i;
        const Vec o = outward(p, 4.3, 19.6);
        const double d = dot3(prop.normals[i], o);
        EXPECT_GT(std::fabs(d), 0.9999) << "node " << i;
        const int side = o[0] != 0 ? int(o[0]) * 1 : (o[1] != 0 ? int(o[1]) * 2 : int(o[2]) * 3);
        (d > 0 ? perSide[side].first : perSide[side].second)++;
        ++checked;
    }
    EXPECT_GT(checked, 1000u);
    EXPECT_EQ(perSide.size(), 6u);
    for (const auto& kv : perSide)
        EXPECT_TRUE(kv.second.first == 0 || kv.second.second == 0)
            << "side " << kv.first << ": " << kv.second.first << " agree, " << kv.second.second << " disagree";
}

TEST(NodeNormals, SharpRidgeIsNotStored)
{
    // Two faces meeting at a 30° ridge: their normals are 150° apart, more than 2π/3.
    io::RawGeometry g;
    const double t = std::tan(75.0 * 3.14159265358979323846 / 180.0); // each face 75° from horizontal
    const Vec ridgeA{8.3, 2.2, 12.4}, ridgeB{8.3, 13.7, 12.4};
    const double drop = 6, run = drop / t;
    addTriangle(g, ridgeA, ridgeB, {8.3 - run, 13.7, 12.4 - drop});
    addTriangle(g, ridgeA, {8.3 - run, 13.7, 12.4 - drop}, {8.3 - run, 2.2, 12.4 - drop});
    addTriangle(g, ridgeB, ridgeA, {8.3 + run, 2.2, 12.4 - drop});
    addTriangle(g, ridgeB, {8.3 + run, 2.2, 12.4 - drop}, {8.3 + run, 13.7, 12.4 - drop});
    const Crust crust = Crust::rasterize(g, cube(16));
    const NodeComplex nodes(crust);
    NodeNormalOptions opts;
    opts.orientation = NormalOrientation::Input;
    const NodeNormals nn = computeNodeNormals(g, crust, nodes, opts);
    EXPECT_GT(nn.incoherent, 0u);
    EXPECT_GT(nn.stored, nn.incoherent);
    // No stored normal at a node whose 8 cells meet the ridge line x = 8.3, z = 12.4.
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        const Vec p = nodes.position(NodeComplex::NodeId(i));
        if (std::fabs(p[0] - 8.3) < 0.6 && std::fabs(p[2] - 12.4) < 0.6 && p[1] > 3 && p[1] < 13) {
            EXPECT_FALSE(nn.has(std::uint32_t(i))) << "node at " << p[0] << "," << p[1] << "," << p[2];
        }
    }
}

TEST(NodeNormals, PointCloudWithoutNormalsGetsRadialPcaNormals)
{
    io::RawGeometry g;
    std::mt19937_64 rng(3);
    std::normal_distribution<double> gauss;
    const Vec c{16, 16, 16};
    const double r = 11;
    for (int i = 0; i < 30000; ++i) {
        Vec d{gauss(rng), gauss(rng), gauss(rng)};
        const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        addVertex(g, {c[0] + r * d[0] / len, c[1] + r * d[1] / len, c[2] + r * d[2] / len});
    }
    const Crust crust = Crust::rasterize(g, cube(32));
    const NodeComplex nodes(crust);
    const NodeNormals nn = computeNodeNormals(g, crust, nodes);
    EXPECT_STREQ(nn.source, "pca");
    EXPECT_GT(nn.stored, nodes.size() * 9 / 10);
    int outwardCount = 0, inwardCount = 0;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
        if (!nn.has(std::uint32_t(i))) continue;
        Vec p = nodes.position(NodeComplex::NodeId(i));
        Vec radial{p[0] - c[0], p[1] - c[1], p[2] - c[2]};
        const double len = std::sqrt(radial[0] * radial[0] + radial[1] * radial[1] + radial[2] * radial[2]);
        for (double& x : radial) x /= len;
        const double d = dot3(nn.normals[i], radial);
        EXPECT_GT(std::fabs(d), 0.95);
        (d > 0 ? outwardCount : inwardCount)++;
    }
    EXPECT_EQ(nn.regions, 1);
    EXPECT_TRUE(outwardCount == 0 || inwardCount == 0) << "one orientation for the whole sphere";
}

TEST(NodeNormals, SameResultForOneAndTwoThreads)
{
    io::RawGeometry soup = boxSurface(2.1, 29.4, 12);
    flipRandomFaces(soup, 4);
    const Crust crust = Crust::rasterize(soup, cube(32));
    const NodeComplex nodes(crust);
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
        return computeNodeNormals(soup, crust, nodes).normals;
    };
    EXPECT_EQ(run(1), run(2));
}
