// SPDX-License-Identifier: MPL-2.0
/// @file mesh_stats_test.cpp
/// @brief computeStats on analytic meshes with known counts, against a brute-force reference on
/// random soups, and on every shared model against the independent ../shared/data/stats.jsonl.
#include "io/mesh_stats.h"
#include "io/read.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using quadcrust::io::computeStats;
using quadcrust::io::GeometryKind;
using quadcrust::io::kindName;
using quadcrust::io::MeshStats;
using quadcrust::io::RawGeometry;
using Faces = std::vector<std::vector<std::uint32_t>>;
using Positions = std::vector<std::array<double, 3>>;
const double kPi = std::acos(-1.0);

RawGeometry makeGeometry(Positions positions, const Faces& faces)
{
    RawGeometry g;
    g.positions = std::move(positions);
    for (const auto& f : faces) g.addFace(f.begin(), f.end());
    g.fileFaces = g.faceCount();
    return g;
}

/// @brief n distinct positions on a helix, so that no two coincide unless a test wants them to.
Positions distinctPositions(std::size_t n)
{
    Positions p(n);
    for (std::size_t i = 0; i < n; ++i) p[i] = {std::cos(0.7 * i), std::sin(0.7 * i), 0.1 * i};
    return p;
}

RawGeometry makeGeometry(const Faces& faces)
{
    std::uint32_t n = 0;
    for (const auto& f : faces)
        for (auto v : f) n = std::max(n, v + 1);
    return makeGeometry(distinctPositions(n), faces);
}

/// @brief The counts a test states; every one of them is compared. The constructor takes the
/// topology (vertices, faces, edges, boundary edges, boundary loops, components, Euler); the
/// defect counts default to 0 and are set by name.
struct Expected {
    Expected(std::uint64_t v, std::uint64_t f, std::uint64_t e, std::uint64_t bnd, std::uint64_t loops,
             std::uint64_t comps, std::int64_t euler)
        : vertices(v), faces(f), edges(e), boundaryEdges(bnd), boundaryLoops(loops), components(comps),
          euler(euler)
    {}
    Expected& nmEdges(std::uint64_t n) { return nonmanifoldEdges = n, *this; }
    Expected& nmVertices(std::uint64_t n) { return nonmanifoldVertices = n, *this; }
    Expected& dupFaces(std::uint64_t n) { return duplicateFaces = n, *this; }
    Expected& degenerate(std::uint64_t n) { return degenerateFaces = n, *this; }
    Expected& inconsistent(std::uint64_t n) { return inconsistentEdges = n, *this; }
    Expected& unreferenced(std::uint64_t n) { return unreferencedVertices = n, *this; }
    Expected& dupPositions(std::uint64_t n) { return duplicatePositionVertices = n, *this; }

    std::uint64_t vertices, faces, edges, boundaryEdges, boundaryLoops, components;
    std::int64_t euler;
    std::uint64_t nonmanifoldEdges = 0, nonmanifoldVertices = 0, duplicateFaces = 0,
                  degenerateFaces = 0, inconsistentEdges = 0, unreferencedVertices = 0,
                  duplicatePositionVertices = 0;
};

void expectCounts(const MeshStats& s, const Expected& e)
{
    EXPECT_EQ(s.vertices, e.vertices);
    EXPECT_EQ(s.faces, e.faces);
    EXPECT_EQ(s.edges, e.edges);
    EXPECT_EQ(s.boundaryEdges, e.boundaryEdges);
    EXPECT_EQ(s.boundaryLoops, e.boundaryLoops);
    EXPECT_EQ(s.components, e.components);
    EXPECT_EQ(s.eulerCharacteristic, e.euler);
    EXPECT_EQ(s.nonmanifoldEdges, e.nonmanifoldEdges);
    EXPECT_EQ(s.nonmanifoldVertices, e.nonmanifoldVertices);
    EXPECT_EQ(s.duplicateFaces, e.duplicateFaces);
    EXPECT_EQ(s.degenerateFaces, e.degenerateFaces);
    EXPECT_EQ(s.inconsistentEdges, e.inconsistentEdges);
    EXPECT_EQ(s.unreferencedVertices, e.unreferencedVertices);
    EXPECT_EQ(s.duplicatePositionVertices, e.duplicatePositionVertices);
}

const Faces kTetrahedron = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

/// @brief n x m quads on a torus of radii 3 and 1, consistently oriented.
RawGeometry torus(std::uint32_t n, std::uint32_t m, bool triangles = false)
{
    Positions p;
    for (std::uint32_t i = 0; i < n; ++i) {
        for (std::uint32_t j = 0; j < m; ++j) {
            const double u = 2 * kPi * i / n, v = 2 * kPi * j / m;
            p.push_back({(3 + std::cos(v)) * std::cos(u), (3 + std::cos(v)) * std::sin(u), std::sin(v)});
        }
    }
    const auto id = [&](std::uint32_t i, std::uint32_t j) { return (i % n) * m + (j % m); };
    Faces f;
    for (std::uint32_t i = 0; i < n; ++i) {
        for (std::uint32_t j = 0; j < m; ++j) {
            const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            if (triangles) {
                f.push_back({a, b, c});
                f.push_back({a, c, d});
            } else {
                f.push_back({a, b, c, d});
            }
        }
    }
    return makeGeometry(std::move(p), f);
}

// === Analytic closed surfaces

TEST(MeshStats, ClosedTetrahedron)
{
    const auto s = computeStats(makeGeometry(kTetrahedron));
    expectCounts(s, Expected(4, 4, 6, 0, 0, 1, 2));
    EXPECT_EQ(s.facesByDegree, (std::map<std::uint32_t, std::uint64_t>{{3, 4}}));
    EXPECT_EQ(s.kind, GeometryKind::Mesh);
}

TEST(MeshStats, CubeOfQuads)
{
    Positions p;
    for (int i = 0; i < 8; ++i) p.push_back({double(i & 1), double((i >> 1) & 1), double(i >> 2)});
    const Faces f = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    const auto s = computeStats(makeGeometry(p, f));
    expectCounts(s, Expected(8, 6, 12, 0, 0, 1, 2));
    EXPECT_EQ(s.facesByDegree, (std::map<std::uint32_t, std::uint64_t>{{4, 6}}));
    EXPECT_EQ(s.kind, GeometryKind::Mesh);
    EXPECT_EQ(s.bboxMin, (std::array<double, 3>{0, 0, 0}));
    EXPECT_EQ(s.bboxMax, (std::array<double, 3>{1, 1, 1}));
    EXPECT_DOUBLE_EQ(s.diagonal, std::sqrt(3.0));
}

TEST(MeshStats, TorusGridOfQuadsHasEulerZero)
{
    const auto s = computeStats(torus(5, 7));
    expectCounts(s, Expected(35, 35, 70, 0, 0, 1, 0));
    EXPECT_EQ(s.kind, GeometryKind::Mesh);
    EXPECT_DOUBLE_EQ(s.bboxMax[0], 4.0);
}

TEST(MeshStats, LargeShuffledTriangulatedTorus)
{
    // Big enough for many vertex buckets and long union-find chains; the vertex order is
    // shuffled so that nothing depends on file locality.
    const std::uint32_t n = 300, m = 400;
    auto g = torus(n, m, true);
    std::vector<std::uint32_t> perm(g.vertexCount());
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(7));
    Positions moved(g.vertexCount());
    for (std::size_t v = 0; v < perm.size(); ++v) moved[perm[v]] = g.positions[v];
    g.positions = moved;
    for (auto& c : g.faceIndices) c = perm[c];
    const auto s = computeStats(g);
    expectCounts(s, Expected(n * m, 2 * n * m, 3 * n * m, 0, 0, 1, 0));
}

TEST(MeshStats, TwoClosedComponentsAreStillAMesh)
{
    Faces f = kTetrahedron;
    for (const auto& t : kTetrahedron) f.push_back({t[0] + 4, t[1] + 4, t[2] + 4});
    const auto s = computeStats(makeGeometry(f));
    expectCounts(s, Expected(8, 8, 12, 0, 0, 2, 4));
    EXPECT_EQ(s.kind, GeometryKind::Mesh);
}

// === Surfaces with boundary

TEST(MeshStats, SingleTriangle)
{
    const auto s = computeStats(makeGeometry({{0, 1, 2}}));
    expectCounts(s, Expected(3, 1, 3, 3, 1, 1, 1));
    EXPECT_EQ(s.kind, GeometryKind::Mesh);
}

TEST(MeshStats, TwoTrianglesSharingAnEdge)
{
    const auto s = computeStats(makeGeometry({{0, 1, 2}, {2, 1, 3}}));
    expectCounts(s, Expected(4, 2, 5, 4, 1, 1, 1));
}

TEST(MeshStats, DiskWithAHoleHasTwoLoops)
{
    const std::uint32_t n = 8; // inner ring 0..n-1, outer ring n..2n-1
    Positions p;
    for (std::uint32_t i = 0; i < 2 * n; ++i) {
        const double r = i < n ? 1 : 2, a = 2 * kPi * (i % n) / n;
        p.push_back({r * std::cos(a), r * std::sin(a), 0});
    }
    Faces f;
    for (std::uint32_t i = 0; i < n; ++i) f.push_back({i, n + i, n + (i + 1) % n, (i + 1) % n});
    const auto s = computeStats(makeGeometry(p, f));
    expectCounts(s, Expected(16, 8, 24, 16, 2, 1, 0));
    EXPECT_EQ(s.kind, GeometryKind::Mesh);
    EXPECT_DOUBLE_EQ(s.diagonal, std::sqrt(32.0)); // outer ring spans [-2, 2]^2
}

TEST(MeshStats, MoebiusStripHasOneLoopAndOneInconsistentEdge)
{
    // Quads t_i b_i b_i+1 t_i+1; the last one joins the ends with a half twist.
    const std::uint32_t n = 10;
    const auto t = [](std::uint32_t i) { return 2 * i; };
    const auto b = [](std::uint32_t i) { return 2 * i + 1; };
    Faces f;
    for (std::uint32_t i = 0; i + 1 < n; ++i) f.push_back({t(i), b(i), b(i + 1), t(i + 1)});
    f.push_back({t(n - 1), b(n - 1), t(0), b(0)});
    const auto s = computeStats(makeGeometry(f));
    expectCounts(s, Expected(2 * n, n, 3 * n, 2 * n, 1, 1, 0).inconsistent(1));
}

TEST(MeshStats, HighValenceFan)
{
    // Vertex 0 has 1000 wedges: its neighbours need the long-list sort.
    const std::uint32_t n = 1000;
    Faces open, closed;
    for (std::uint32_t i = 0; i < n; ++i) {
        if (i + 1 < n) open.push_back({0, i + 1, i + 2});
        closed.push_back({0, i + 1, (i + 1) % n + 1});
    }
    const auto s = computeStats(makeGeometry(open));
    expectCounts(s, Expected(n + 1, n - 1, 2 * n - 1, n + 1, 1, 1, 1));
    const auto c = computeStats(makeGeometry(closed));
    expectCounts(c, Expected(n + 1, n, 2 * n, n, 1, 1, 1));
}

// === Defects

TEST(MeshStats, BowtieSharingOnlyAVertex)
{
    const auto s = computeStats(makeGeometry({{0, 1, 2}, {0, 3, 4}}));
    expectCounts(s, Expected(5, 2, 6, 6, 1, 1, 1).nmVertices(1));
    EXPECT_EQ(s.kind, GeometryKind::Mesh);
}

TEST(MeshStats, FacePassingAVertexTwiceIsOneFan)
{
    // The same figure eight as the bowtie, drawn as one polygon: one face, so one fan at 0.
    const auto s = computeStats(makeGeometry({{0, 1, 2, 0, 3, 4}}));
    expectCounts(s, Expected(5, 1, 6, 6, 1, 1, 0));
    EXPECT_EQ(s.facesByDegree, (std::map<std::uint32_t, std::uint64_t>{{6, 1}}));
}

TEST(MeshStats, ThreeTrianglesOnOneEdge)
{
    const auto s = computeStats(makeGeometry({{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
    expectCounts(s, Expected(5, 3, 7, 6, 1, 1, 1).nmEdges(1).inconsistent(1));
    EXPECT_EQ(s.kind, GeometryKind::Soup);
}

TEST(MeshStats, DuplicateFaceReversedOrRotated)
{
    const auto rev = computeStats(makeGeometry({{0, 1, 2}, {2, 1, 0}}));
    expectCounts(rev, Expected(3, 2, 3, 0, 0, 1, 2).dupFaces(1));
    // Same orientation: every directed edge is used twice.
    const auto rot = computeStats(makeGeometry({{0, 1, 2}, {1, 2, 0}}));
    expectCounts(rot, Expected(3, 2, 3, 0, 0, 1, 2).dupFaces(1).inconsistent(3));
}

TEST(MeshStats, ManyCopiesOfOneTriangle)
{
    // 40 uses per edge: non-manifold; each directed edge repeats, counted once per edge.
    const auto s = computeStats(makeGeometry(Faces(40, {0, 1, 2})));
    expectCounts(s, Expected(3, 40, 3, 0, 0, 1, 40).nmEdges(3).dupFaces(39).inconsistent(3));
    EXPECT_EQ(s.kind, GeometryKind::Soup);
}

TEST(MeshStats, DuplicatePolygonsCompareVertexSetsNotOrder)
{
    // Quads and a 20-gon go through the hashed face keys (and the 20-gon the heap path).
    std::vector<std::uint32_t> ring(20), reversed(20);
    std::iota(ring.begin(), ring.end(), 10u);
    std::reverse_copy(ring.begin(), ring.end(), reversed.begin());
    const auto s = computeStats(makeGeometry({{0, 1, 2, 3}, {0, 2, 1, 3}, {0, 1, 2, 4}, ring, reversed}));
    EXPECT_EQ(s.duplicateFaces, 2u);
    EXPECT_EQ(s.facesByDegree, (std::map<std::uint32_t, std::uint64_t>{{4, 3}, {20, 2}}));
    EXPECT_EQ(s.degenerateFaces, 0u);
}

TEST(MeshStats, FlippedNeighbour)
{
    const auto s = computeStats(makeGeometry({{0, 1, 2}, {0, 1, 3}}));
    expectCounts(s, Expected(4, 2, 5, 4, 1, 1, 1).inconsistent(1));
}

TEST(MeshStats, DegenerateFaceSelfPairIsNoEdge)
{
    // [0,1,1] walks 0->1, 1->1, 1->0: one edge used twice, and (1,1) is no edge.
    const auto s = computeStats(makeGeometry({{0, 1, 1}}));
    expectCounts(s, Expected(2, 1, 1, 0, 0, 1, 2).degenerate(1));
    const auto point = computeStats(makeGeometry({{0, 0, 0}}));
    expectCounts(point, Expected(1, 1, 0, 0, 0, 1, 2).degenerate(1));
    // Attached to a closed tetrahedron it adds uses 0->1 and 1->0 to edge {0,1} only.
    Faces f = kTetrahedron;
    f.push_back({0, 1, 1});
    const auto t = computeStats(makeGeometry(f));
    expectCounts(t, Expected(4, 5, 6, 0, 0, 1, 3).nmEdges(1).degenerate(1).inconsistent(2));
}

TEST(MeshStats, DegenerateMeansFewerThanThreeDistinctVertices)
{
    // Collinear but distinct corners are not degenerate by this (combinatorial) definition.
    const auto flat = computeStats(makeGeometry({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}}));
    EXPECT_EQ(flat.degenerateFaces, 0u);
    // [0,0,1] and [0,1,1] share a vertex set but not a corner multiset: no duplicate.
    const auto two = computeStats(makeGeometry({{0, 0, 1}, {0, 1, 1}}));
    EXPECT_EQ(two.degenerateFaces, 2u);
    EXPECT_EQ(two.duplicateFaces, 0u);
    EXPECT_EQ(two.edges, 1u);
    EXPECT_EQ(two.nonmanifoldEdges, 1u); // four uses of {0,1}
}

TEST(MeshStats, EmptyFacesAreDegenerateDuplicates)
{
    auto g = makeGeometry({{0, 1, 2}});
    g.faceOffsets.push_back(g.faceOffsets.back());
    g.faceOffsets.push_back(g.faceOffsets.back());
    g.fileFaces = g.faceCount();
    const auto s = computeStats(g);
    EXPECT_EQ(s.faces, 3u);
    EXPECT_EQ(s.facesByDegree, (std::map<std::uint32_t, std::uint64_t>{{0, 2}, {3, 1}}));
    EXPECT_EQ(s.degenerateFaces, 2u);
    EXPECT_EQ(s.duplicateFaces, 1u);
    EXPECT_EQ(s.edges, 3u);
}

TEST(MeshStats, UnreferencedVertex)
{
    // Vertex 3 sits where vertex 0 is, but unused vertices are never duplicates.
    const auto s = computeStats(makeGeometry({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}}, {{0, 1, 2}}));
    expectCounts(s, Expected(4, 1, 3, 3, 1, 1, 1).unreferenced(1));
}

TEST(MeshStats, DuplicatePositionsMakeASoup)
{
    // Two triangles along one geometric edge, unwelded; -0.0 equals 0.0.
    const Positions p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, -0.0, 0}, {-0.0, 1, 0}, {1, 1, 0}};
    const auto s = computeStats(makeGeometry(p, {{0, 1, 2}, {4, 3, 5}}));
    expectCounts(s, Expected(6, 2, 6, 6, 2, 2, 2).dupPositions(2));
    EXPECT_EQ(s.kind, GeometryKind::Soup);
}

TEST(MeshStats, SeparateOpenPiecesMakeASoup)
{
    const auto s = computeStats(makeGeometry({{0, 1, 2}, {3, 4, 5}}));
    EXPECT_EQ(s.components, 2u);
    EXPECT_EQ(s.boundaryLoops, 2u);
    EXPECT_EQ(s.kind, GeometryKind::Soup);
}

// === Point sets and derived faces

TEST(MeshStats, PointsOnly)
{
    RawGeometry g;
    g.positions = {{1, 2, 3}, {-1, 5, 3}, {0, 2, 7}};
    const auto s = computeStats(g);
    EXPECT_EQ(s.kind, GeometryKind::Points);
    expectCounts(s, Expected(3, 0, 0, 0, 0, 0, 0));
    EXPECT_TRUE(s.facesByDegree.empty());
    EXPECT_EQ(s.bboxMin, (std::array<double, 3>{-1, 2, 3}));
    EXPECT_EQ(s.bboxMax, (std::array<double, 3>{1, 5, 7}));
    EXPECT_DOUBLE_EQ(s.diagonal, std::sqrt(4.0 + 9.0 + 16.0));

    const auto empty = computeStats(RawGeometry{});
    EXPECT_EQ(empty.kind, GeometryKind::Points);
    EXPECT_EQ(empty.vertices, 0u);
    EXPECT_EQ(empty.diagonal, 0.0);
}

TEST(MeshStats, DerivedFacesAreNotCounted)
{
    // Like a PLY range grid: the reader's own triangles follow the file's faces.
    auto g = makeGeometry(kTetrahedron);
    g.addTriangle(0, 1, 2);
    g.addTriangle(0, 1, 3);
    const auto s = computeStats(g);
    expectCounts(s, Expected(4, 4, 6, 0, 0, 1, 2));
    g.fileFaces = 0; // only derived faces: a point set
    const auto points = computeStats(g);
    EXPECT_EQ(points.kind, GeometryKind::Points);
    EXPECT_EQ(points.faces, 0u);
    EXPECT_TRUE(points.facesByDegree.empty());
    EXPECT_EQ(points.unreferencedVertices, 0u);
}

TEST(MeshStats, KindNames)
{
    EXPECT_STREQ(kindName(GeometryKind::Points), "points");
    EXPECT_STREQ(kindName(GeometryKind::Mesh), "mesh");
    EXPECT_STREQ(kindName(GeometryKind::Soup), "soup");
}

TEST(MeshStats, BrokenGeometryIsRefused)
{
    auto outOfRange = makeGeometry({{0, 1, 2}});
    outOfRange.faceIndices[1] = 3;
    EXPECT_THROW(computeStats(outOfRange), std::invalid_argument);

    auto tooManyFaces = makeGeometry({{0, 1, 2}});
    tooManyFaces.fileFaces = 2;
    EXPECT_THROW(computeStats(tooManyFaces), std::invalid_argument);

    auto badOffsets = makeGeometry({{0, 1, 2}, {0, 2, 1}});
    badOffsets.faceOffsets[1] = 7; // beyond faceIndices
    EXPECT_THROW(computeStats(badOffsets), std::invalid_argument);
    badOffsets.faceOffsets[1] = 2;
    badOffsets.faceOffsets[2] = 1; // decreasing
    EXPECT_THROW(computeStats(badOffsets), std::invalid_argument);

    RawGeometry noOffsets;
    noOffsets.faceOffsets.clear();
    EXPECT_THROW(computeStats(noOffsets), std::invalid_argument);
}

// === Brute-force reference on random soups

/// @brief The definitions of mesh_stats.h spelled out with std::map and std::set, without any
/// of computeStats' bucketing, to cross-check it on inputs nobody drew by hand.
MeshStats referenceStats(const RawGeometry& g)
{
    MeshStats s;
    const std::size_t nv = g.vertexCount(), nf = g.fileFaces;
    s.vertices = nv;
    s.faces = nf;
    std::vector<std::vector<std::uint32_t>> faces(nf);
    for (std::size_t f = 0; f < nf; ++f) faces[f].assign(g.faceBegin(f), g.faceBegin(f) + g.faceDegree(f));

    std::set<std::uint32_t> used;
    for (const auto& f : faces) used.insert(f.begin(), f.end());
    s.unreferencedVertices = nv - used.size();
    std::set<std::array<double, 3>> seen;
    for (auto v : used)
        if (!seen.insert(g.positions[v]).second) ++s.duplicatePositionVertices;

    // Components by repeated relabelling until nothing changes.
    std::vector<std::uint32_t> label(nv);
    std::iota(label.begin(), label.end(), 0u);
    for (bool changed = true; changed;) {
        changed = false;
        for (const auto& f : faces) {
            std::uint32_t m = label[f.empty() ? 0 : f[0]];
            for (auto v : f) m = std::min(m, label[v]);
            for (auto v : f)
                if (label[v] != m) label[v] = m, changed = true;
        }
    }
    std::set<std::uint32_t> comps;
    for (auto v : used) comps.insert(label[v]);
    s.components = comps.size();

    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses, directed;
    std::map<std::uint32_t, std::set<std::size_t>> facesAt;
    for (std::size_t fi = 0; fi < nf; ++fi) {
        const auto& f = faces[fi];
        for (std::size_t i = 0; i < f.size(); ++i) {
            const auto a = f[i], b = f[(i + 1) % f.size()];
            facesAt[a].insert(fi);
            if (a == b) continue;
            ++uses[{std::min(a, b), std::max(a, b)}];
            ++directed[{a, b}];
        }
    }
    s.edges = uses.size();
    std::vector<std::uint32_t> bl(nv);
    std::iota(bl.begin(), bl.end(), 0u);
    std::set<std::uint32_t> onBoundary;
    for (const auto& [e, n] : uses) {
        if (n == 1) ++s.boundaryEdges, onBoundary.insert(e.first), onBoundary.insert(e.second);
        if (n > 2) ++s.nonmanifoldEdges;
    }
    for (bool changed = true; changed;) {
        changed = false;
        for (const auto& [e, n] : uses) {
            if (n != 1) continue;
            const auto m = std::min(bl[e.first], bl[e.second]);
            if (bl[e.first] != m || bl[e.second] != m) bl[e.first] = bl[e.second] = m, changed = true;
        }
    }
    std::set<std::uint32_t> loops;
    for (auto v : onBoundary) loops.insert(bl[v]);
    s.boundaryLoops = loops.size();
    for (const auto& [e, n] : directed) s.inconsistentEdges += n > 1;

    std::set<std::vector<std::uint32_t>> faceKeys;
    for (const auto& f : faces) {
        auto key = f;
        std::sort(key.begin(), key.end());
        if (!faceKeys.insert(key).second) ++s.duplicateFaces;
        if (std::set<std::uint32_t>(f.begin(), f.end()).size() < 3) ++s.degenerateFaces;
    }

    // Fans: faces at v, joined when both contain an edge {v, w}.
    for (const auto& [v, fs] : facesAt) {
        std::vector<std::size_t> list(fs.begin(), fs.end());
        std::vector<std::size_t> fan(list.size());
        std::iota(fan.begin(), fan.end(), 0u);
        const auto hasEdge = [&](std::size_t fi, std::uint32_t w) {
            const auto& f = faces[fi];
            for (std::size_t i = 0; i < f.size(); ++i) {
                const auto a = f[i], b = f[(i + 1) % f.size()];
                if ((a == v && b == w) || (a == w && b == v)) return true;
            }
            return false;
        };
        for (bool changed = true; changed;) {
            changed = false;
            for (std::size_t i = 0; i < list.size(); ++i) {
                for (std::size_t j = i + 1; j < list.size(); ++j) {
                    if (fan[i] == fan[j]) continue;
                    bool shared = false;
                    for (auto w : faces[list[i]])
                        if (w != v && hasEdge(list[i], w) && hasEdge(list[j], w)) shared = true;
                    if (shared) fan[i] = fan[j] = std::min(fan[i], fan[j]), changed = true;
                }
            }
        }
        if (std::set<std::size_t>(fan.begin(), fan.end()).size() > 1) ++s.nonmanifoldVertices;
    }
    s.eulerCharacteristic = std::int64_t(used.size()) - std::int64_t(s.edges) + std::int64_t(nf);
    return s;
}

TEST(MeshStats, MatchesBruteForceOnRandomSoups)
{
    std::mt19937 rng(2024);
    for (int round = 0; round < 300; ++round) {
        SCOPED_TRACE("round " + std::to_string(round));
        // Few vertices and many faces, so that shared, repeated and degenerate cases abound.
        const std::uint32_t nv = 3 + rng() % 12;
        Positions p(nv);
        for (auto& x : p) x = {double(rng() % 3), double(rng() % 3), 0}; // coinciding positions too
        Faces f(1 + rng() % 20);
        for (auto& face : f) {
            const std::uint32_t deg = 1 + rng() % 5 + (rng() % 8 == 0 ? 15 : 0);
            for (std::uint32_t i = 0; i < deg; ++i) face.push_back(rng() % nv);
        }
        // Sometimes copy a face verbatim, reversed or rotated.
        if (rng() % 2) {
            auto copy = f[rng() % f.size()];
            if (rng() % 2) std::reverse(copy.begin(), copy.end());
            else std::rotate(copy.begin(), copy.begin() + rng() % copy.size(), copy.end());
            f.push_back(copy);
        }
        const auto g = makeGeometry(p, f);
        const auto got = computeStats(g);
        const auto want = referenceStats(g);
        expectCounts(got, Expected(want.vertices, want.faces, want.edges, want.boundaryEdges,
                                   want.boundaryLoops, want.components, want.eulerCharacteristic)
                              .nmEdges(want.nonmanifoldEdges)
                              .nmVertices(want.nonmanifoldVertices)
                              .dupFaces(want.duplicateFaces)
                              .degenerate(want.degenerateFaces)
                              .inconsistent(want.inconsistentEdges)
                              .unreferenced(want.unreferencedVertices)
                              .dupPositions(want.duplicatePositionVertices));
        if (testing::Test::HasFailure()) break;
    }
}

// === Shared models against stats.jsonl

TEST(MeshStatsSharedData, EveryModelWithFacesMatchesStatsJsonl)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const auto rows = quadcrust::test::sharedStats();
    ASSERT_GE(rows.size(), 30u) << "stats.jsonl is missing or short in " << dir;
    std::size_t checked = 0;
    for (const auto& row : rows) {
        if (!row.contains("faces_by_deg")) continue;
        const std::string file = row["file"];
        SCOPED_TRACE(file);
        RawGeometry g;
        try {
            g = quadcrust::io::read(dir + "/" + file);
        } catch (const std::exception& e) {
            ADD_FAILURE() << "read failed: " << e.what();
            continue;
        }
        const auto s = computeStats(g);
        std::map<std::uint32_t, std::uint64_t> degrees;
        for (const auto& [d, n] : row["faces_by_deg"].items())
            degrees[static_cast<std::uint32_t>(std::stoul(d))] = n.get<std::uint64_t>();
        EXPECT_EQ(s.vertices, row["V"].get<std::uint64_t>());
        EXPECT_EQ(s.faces, row["F"].get<std::uint64_t>());
        EXPECT_EQ(s.facesByDegree, degrees);
        EXPECT_EQ(s.unreferencedVertices, row["unref_v"].get<std::uint64_t>());
        EXPECT_EQ(s.duplicatePositionVertices, row["dup_pos_v"].get<std::uint64_t>());
        EXPECT_EQ(s.components, row["comps"].get<std::uint64_t>());
        EXPECT_EQ(s.boundaryEdges, row["bnd_edges"].get<std::uint64_t>());
        EXPECT_EQ(s.boundaryLoops, row["bnd_loops"].get<std::uint64_t>());
        EXPECT_EQ(s.nonmanifoldEdges, row["nonmanif_edges"].get<std::uint64_t>());
        EXPECT_EQ(s.nonmanifoldVertices, row["nonmanif_verts"].get<std::uint64_t>());
        EXPECT_EQ(s.duplicateFaces, row["dup_faces"].get<std::uint64_t>());
        EXPECT_EQ(s.degenerateFaces, row["degen_faces"].get<std::uint64_t>());
        EXPECT_EQ(s.inconsistentEdges, row["same_dir_halfedges"].get<std::uint64_t>());
        EXPECT_EQ(s.eulerCharacteristic, row["euler"].get<std::int64_t>());
        EXPECT_NE(s.kind, GeometryKind::Points);
        ++checked;
    }
    EXPECT_GE(checked, 30u);
}

TEST(MeshStatsSharedData, KindsOfKnownModels)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const auto kindOf = [&](const std::string& file) {
        return computeStats(quadcrust::io::read(dir + "/" + file)).kind;
    };
    EXPECT_EQ(kindOf("clean/fertility.off"), GeometryKind::Mesh);
    EXPECT_EQ(kindOf("scans/stanford-bunny_zipper.obj"), GeometryKind::Mesh); // holes, but one piece
    EXPECT_EQ(kindOf("soups/boeing.off"), GeometryKind::Soup);                 // unwelded
    EXPECT_EQ(kindOf("soups/conrod.stl"), GeometryKind::Soup);                 // non-manifold edges
    EXPECT_EQ(kindOf("soups/truck_shrec.obj"), GeometryKind::Soup);
    EXPECT_EQ(kindOf("points/kitten.xyz"), GeometryKind::Points);
}

TEST(MeshStatsSharedData, RangeScanIsAPointSetDespiteItsGridTriangles)
{
    const std::string dir = quadcrust::test::sharedDataDir();
    if (dir.empty()) return;
    const auto g = quadcrust::io::read(dir + "/scans/stanford_bun000.ply");
    const auto s = computeStats(g);
    EXPECT_EQ(s.kind, GeometryKind::Points);
    EXPECT_EQ(s.vertices, 40256u); // stats.jsonl: V 40256, F 0, point set
    EXPECT_EQ(s.faces, 0u);
    EXPECT_GT(s.diagonal, 0.0);
}

} // namespace
