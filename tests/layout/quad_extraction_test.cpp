// SPDX-License-Identifier: MPL-2.0
/// @file quad_extraction_test.cpp
/// @brief The quad mesh of a layout (thesis 6.7): all quads, closed and conforming, with the
/// surface's Euler characteristic, enclosing the surface's volume with every quad facing out.
#include "layout/quad_extraction.h"

#include "io/read.h"
#include "io/synthetic.h"
#include "layout/dual_loop_layout.h"
#include "layout/layout_embedding.h"
#include "layout/layout_embedding.h"
#include "layout/primalize.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

using test::LayoutRun;

/// V − E + F of a quad mesh, and whether every edge has exactly two quads, once each way
/// (closed, conforming, consistently oriented).
long quadEuler(const QuadMesh& q, bool& closedConforming)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    for (const auto& f : q.quads)
        for (int k = 0; k < 4; ++k) ++directed[{f[std::size_t(k)], f[std::size_t((k + 1) % 4)]}];
    closedConforming = true;
    std::size_t edges = 0;
    for (const auto& [e, n] : directed) {
        const auto back = directed.find({e.second, e.first});
        closedConforming = closedConforming && n == 1 && back != directed.end() && back->second == 1 && e.first != e.second;
        edges += e.first < e.second;
    }
    return long(q.positions.size()) - long(edges) + long(q.quads.size());
}

/// Signed volume enclosed by a closed oriented polygon mesh (each quad as two triangles).
double volume(const std::vector<Vec3>& p, const std::vector<std::array<std::uint32_t, 4>>& quads)
{
    double v = 0;
    const auto tet = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
        return (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) / 6;
    };
    for (const auto& q : quads) v += tet(p[q[0]], p[q[1]], p[q[2]]) + tet(p[q[0]], p[q[2]], p[q[3]]);
    return v;
}

double meshVolume(const TriangleMeshDomain& d)
{
    std::vector<Vec3> p(d.cellCount());
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) p[c] = d.cell(c).position;
    std::vector<std::array<std::uint32_t, 4>> q;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto t = d.sampleCells(s);
        q.push_back({t[0], t[1], t[2], t[2]});
    }
    return volume(p, q);
}

/// Quads whose normal points against the surface they sample: the quad's two diagonals'
/// cross product against the outward direction @p out at its centre.
template <class Out> std::size_t inwardQuads(const QuadMesh& q, Out&& out)
{
    std::size_t bad = 0;
    for (const auto& f : q.quads) {
        const Vec3 &a = q.positions[f[0]], &b = q.positions[f[1]], &c = q.positions[f[2]], &e = q.positions[f[3]];
        const Vec3 d1{c[0] - a[0], c[1] - a[1], c[2] - a[2]}, d2{e[0] - b[0], e[1] - b[1], e[2] - b[2]};
        const Vec3 n{d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2], d1[0] * d2[1] - d1[1] * d2[0]};
        const Vec3 m{(a[0] + b[0] + c[0] + e[0]) / 4, (a[1] + b[1] + c[1] + e[1]) / 4, (a[2] + b[2] + c[2] + e[2]) / 4};
        const Vec3 o = out(m);
        bad += n[0] * o[0] + n[1] * o[1] + n[2] * o[2] <= 0;
    }
    return bad;
}

} // namespace

/// The cube's layout: 8 corner nodes of valence 3, 6 patches; with q = 1/4 of its side 2 every
/// patch gets 8 × 8 quads or a few more, all on the cube, facing out, enclosing its volume.
TEST(QuadExtraction, CubeGivesSixGridPatchesOnTheCube)
{
    const LayoutRun r(test::makeCube(8), 45);
    ASSERT_TRUE(r.layout.graph.validity.valid);
    ASSERT_EQ(r.layout.graph.patches.size(), 6u);
    QuadMeshOptions o;
    o.quadSize = 0.25;
    const LayoutQuadMesh x = extractQuadMesh(r.layout.domain(r.domain), r.layout.graph, r.layout.loops, {}, {}, nullptr, o);
    ASSERT_TRUE(x.failure.empty()) << x.failure;
    EXPECT_EQ(x.flippedQuads, 0u);
    EXPECT_EQ(x.degenerateQuads, 0u);
    // Arcs run along the face centres near the cube's edges (length 2 and a little more).
    std::map<std::uint32_t, int> perPatch;
    for (std::uint32_t p : x.mesh.quadPatch) ++perPatch[p];
    EXPECT_EQ(perPatch.size(), 6u);
    for (const auto& pp : perPatch) {
        EXPECT_GE(pp.second, 64) << "patch " << pp.first;
        EXPECT_LE(pp.second, 100) << "patch " << pp.first;
    }
    bool conforming = false;
    EXPECT_EQ(quadEuler(x.mesh, conforming), 2);
    EXPECT_TRUE(conforming);
    // On the cube, at its lattice points (multiples of 1/4): arcs straightened onto the edges.
    for (const Vec3& p : x.mesh.positions) {
        EXPECT_NEAR(std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}), 1.0, 1e-9);
        for (double c : p) EXPECT_NEAR(c * 4, std::round(c * 4), 1e-3);
    }
    EXPECT_EQ(inwardQuads(x.mesh, [](const Vec3& m) { return m; }), 0u);
    EXPECT_NEAR(volume(x.mesh.positions, x.mesh.quads), 8.0, 0.02);
    // Without a parameterisation every patch grid is transfinite, and every vertex reads its
    // (u, v) from its patch's grid: on a side of the cube, its two other coordinates mapped
    // affinely onto [0, 1]² (multiples of 1/8 at the mesh's lattice points). With 7 quads per
    // side the mesh vertices lie inside grid quads, not on their corners.
    o.quadSize = 2.0 / 7;
    const LayoutQuadMesh x7 = extractQuadMesh(r.layout.domain(r.domain), r.layout.graph, r.layout.loops, {}, {}, nullptr, o);
    EXPECT_EQ(x7.patchesFromParameterisation, 0u);
    EXPECT_EQ(x7.mesh.quads.size(), 6u * 49u);
    const TriangleMeshDomain& d = r.layout.domain(r.domain);
    ASSERT_EQ(x7.vertexUV.size(), d.cellCount());
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        const auto uv = x7.vertexUV[c];
        ASSERT_GE(uv[0], 0.0) << "vertex " << c;
        ASSERT_GE(uv[1], 0.0) << "vertex " << c;
        EXPECT_LE(uv[0], 1.0);
        EXPECT_LE(uv[1], 1.0);
        EXPECT_NEAR(uv[0] * 8, std::round(uv[0] * 8), 1e-6) << "vertex " << c;
        EXPECT_NEAR(uv[1] * 8, std::round(uv[1] * 8), 1e-6) << "vertex " << c;
    }
}

/// A torus: χ = 0, closed and conforming, with few quads facing in (where long patches wrap
/// round the tube the smoothing still pulls some across; 141 of 5042 when this was written).
TEST(QuadExtraction, TorusIsClosedConformingAndMostlyFacesOut)
{
    const double R = 2.0, rr = 0.7;
    const LayoutRun r(io::makeTorus(R, rr, 48, 24));
    ASSERT_TRUE(r.layout.graph.validity.valid) << r.layout.graph.validity.failure;
    const TriangleMeshDomain& d = r.layout.domain(r.domain);
    const LayoutQuadMesh x = extractQuadMesh(d, r.layout.graph, r.layout.loops);
    ASSERT_TRUE(x.failure.empty()) << x.failure;
    bool conforming = false;
    EXPECT_EQ(quadEuler(x.mesh, conforming), 0);
    EXPECT_TRUE(conforming);
    const std::size_t inward = inwardQuads(x.mesh, [&](const Vec3& m) {
        const double l = std::hypot(m[0], m[1]);
        return Vec3{m[0] - R * m[0] / l, m[1] - R * m[1] / l, m[2]};
    });
    std::printf("[ quads ] torus: %zu quads, %zu facing in, %zu flipped against their faces, volume ratio %.3f\n",
                x.mesh.quads.size(), inward, x.flippedQuads, volume(x.mesh.positions, x.mesh.quads) / meshVolume(d));
    EXPECT_LT(inward, x.mesh.quads.size() / 20);
    EXPECT_LT(x.flippedQuads, x.mesh.quads.size() / 20);
    // About 4000 quads by default.
    EXPECT_GT(x.mesh.quads.size(), 2000u);
    EXPECT_LT(x.mesh.quads.size(), 8000u);
}

/// Shared clean models: every valid layout gives a closed conforming all-quad mesh with the
/// surface's χ, of about the default size. Geometry is only bounded loosely: large patches
/// that wrap round bends still get quads pulled across (block 2%, eight, bob_small and joint
/// about a fifth, when this was written); a reversed orientation would give most.
TEST(QuadExtraction, SharedModels)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    for (const char* file : {"clean/eight.off", "clean/block.off", "clean/bob_small.ply", "clean/joint.off"}) {
        SCOPED_TRACE(file);
        const LayoutRun r(io::read(dir + "/" + file));
        ASSERT_TRUE(r.layout.graph.validity.valid);
        const TriangleMeshDomain& d = r.layout.domain(r.domain);
        const LayoutQuadMesh x = extractQuadMesh(d, r.layout.graph, r.layout.loops);
        std::printf("[ quads ] %-18s %zu patches -> %zu quads, flipped %zu, degenerate %zu, arcs without chain %zu, volume ratio %.3f\n",
                    file, r.layout.graph.patches.size(), x.mesh.quads.size(), x.flippedQuads, x.degenerateQuads,
                    x.arcsWithoutChain, volume(x.mesh.positions, x.mesh.quads) / meshVolume(d));
        ASSERT_TRUE(x.failure.empty()) << x.failure;
        bool conforming = false;
        EXPECT_EQ(quadEuler(x.mesh, conforming), r.domain.eulerCharacteristic());
        EXPECT_TRUE(conforming);
        EXPECT_EQ(x.mesh.quadPatch.size(), x.mesh.quads.size());
        EXPECT_GT(x.mesh.quads.size(), 2000u);
        EXPECT_LT(x.mesh.quads.size(), 8000u);
        EXPECT_LT(x.flippedQuads, x.mesh.quads.size() / 3);
    }
}

/// LayoutPatch::forward agrees with the arcs' nodes wherever those tell the direction.
TEST(QuadExtraction, PatchArcDirectionsMatchTheirNodes)
{
    for (const auto& g : {test::makeCube(6), io::makeTorus(2.0, 0.7, 48, 24)}) {
        const LayoutRun r(g, 45);
        ASSERT_TRUE(r.layout.graph.validity.valid);
        const QuadLayoutGraph& lg = r.layout.graph;
        int checked = 0;
        for (const LayoutPatch& p : lg.patches)
            for (int k = 0; k < 4; ++k) {
                const LayoutArc& a = lg.arcs[p.arcs[std::size_t(k)]];
                const std::uint32_t c0 = p.corners[std::size_t(k)], c1 = p.corners[std::size_t((k + 1) % 4)];
                if (a.nodes[0] == a.nodes[1]) continue;
                EXPECT_EQ(p.forward[std::size_t(k)], a.nodes[0] == c0 && a.nodes[1] == c1);
                ++checked;
            }
        EXPECT_GT(checked, 0);
    }
}

/// With the stage-3 parameterisation, patches whose chart is injective take their grid from it
/// (principal-direction aligned): on the cube every patch, on the exact lattice; on eight (no
/// folds) at least a third of them, with fewer quads facing against the surface than without.
TEST(QuadExtraction, ParameterisationChartsGiveTheGrid)
{
    {
        const LayoutRun r(test::makeCube(8), 45);
        const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
        QuadMeshOptions o;
        o.quadSize = 0.25;
        const LayoutQuadMesh x =
            extractQuadMesh(e.domain(r.domain), r.layout.graph, r.layout.loops, e.nodeCell, e.arcChain, &e.param, o);
        ASSERT_TRUE(x.failure.empty()) << x.failure;
        EXPECT_EQ(x.patchesFromParameterisation, 6u);
        EXPECT_EQ(x.arcsFromParameterisation, 12u);
        EXPECT_EQ(x.mesh.quads.size(), 6u * 64);
        EXPECT_EQ(x.flippedQuads, 0u);
        for (const Vec3& p : x.mesh.positions)
            for (double c : p) EXPECT_NEAR(c * 4, std::round(c * 4), 1e-6);
    }
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const LayoutRun r(io::read(dir + "/clean/eight.off"));
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    ASSERT_EQ(e.quality.folds, 0u);
    const TriangleMeshDomain& d = e.domain(r.domain);
    const LayoutQuadMesh with = extractQuadMesh(d, r.layout.graph, r.layout.loops, e.nodeCell, e.arcChain, &e.param);
    const LayoutQuadMesh without = extractQuadMesh(d, r.layout.graph, r.layout.loops, e.nodeCell, e.arcChain);
    std::printf("[ quads ] eight with the parameterisation: %zu of %zu patches from charts, %zu of %zu quads flipped "
                "(%zu without)\n",
                with.patchesFromParameterisation, r.layout.graph.patches.size(), with.flippedQuads,
                with.mesh.quads.size(), without.flippedQuads);
    bool conforming = false;
    EXPECT_EQ(quadEuler(with.mesh, conforming), -2);
    EXPECT_TRUE(conforming);
    EXPECT_GE(3 * with.patchesFromParameterisation, r.layout.graph.patches.size());
    EXPECT_LT(with.flippedQuads, without.flippedQuads / 2);
}
