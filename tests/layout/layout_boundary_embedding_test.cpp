// SPDX-License-Identifier: MPL-2.0
/// @file layout_boundary_embedding_test.cpp
/// @brief Stage 3 on surfaces with boundary (thesis 6.3, 6.4, 6.7): the guiding field turns
/// against the boundary only at boundary nodes, the boundary is an iso-line of the constrained
/// map, and the quad mesh of a patch with a boundary side follows the mesh boundary. Shapes: a
/// flat square (χ = 1, the map is a rigid motion), an open cylinder (χ = 0, two boundary
/// loops), a hemisphere (χ = 1, four singularities in boundary regions), a larger spherical cap
/// (inner arcs) and an open box (a bowl).
#include "layout/layout_embedding.h"

#include "layout/aligned_param.h"
#include "layout/dual_loop_layout.h"
#include "layout/quad_extraction.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <utility>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Stages 1–3 and the quad mesh on one shape.
struct BoundaryRun : test::LayoutRun {
    explicit BoundaryRun(const io::RawGeometry& g, const LayoutEmbeddingOptions& eo = {})
        : LayoutRun(g), embedding(embedLayout(domain, field, report.nodes, layout, eo)),
          quads(extractQuadMesh(embedding.domain(domain), layout.graph, layout.loops, embedding.nodeCell,
                                embedding.arcChain, &embedding.param))
    {}
    LayoutEmbedding embedding;
    LayoutQuadMesh quads;
};

/// Combinatorics of a quad mesh: vertices used, edges, faces, and its boundary loops.
struct QuadTopology {
    long vertices = 0, edges = 0, faces = 0;
    std::size_t boundaryLoops = 0;
    bool conforming = true; ///< every edge in one or two quads, oppositely oriented; manifold boundary
    std::set<std::uint32_t> boundaryVertices;
    long euler() const { return vertices - edges + faces; }
};

QuadTopology topology(const QuadMesh& m)
{
    QuadTopology t;
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
    std::set<std::uint32_t> used;
    for (const auto& q : m.quads) {
        for (int i = 0; i < 4; ++i) {
            const std::uint32_t a = q[std::size_t(i)], b = q[std::size_t((i + 1) % 4)];
            used.insert(a);
            if (a == b || ++directed[{a, b}] > 1) t.conforming = false;
        }
    }
    std::map<std::uint32_t, std::uint32_t> next; // boundary: the edge without a twin
    std::set<std::pair<std::uint32_t, std::uint32_t>> undirected;
    for (const auto& [e, n] : directed) {
        undirected.insert({std::min(e.first, e.second), std::max(e.first, e.second)});
        if (directed.count({e.second, e.first})) continue;
        if (!next.emplace(e.first, e.second).second) t.conforming = false; // pinched boundary
        t.boundaryVertices.insert(e.first);
    }
    t.vertices = long(used.size());
    t.edges = long(undirected.size());
    t.faces = long(m.quads.size());
    std::set<std::uint32_t> seen;
    for (const auto& [v0, unused] : next) {
        if (seen.count(v0)) continue;
        ++t.boundaryLoops;
        for (std::uint32_t v = v0; !seen.count(v);) {
            seen.insert(v);
            const auto it = next.find(v);
            if (it == next.end()) {
                t.conforming = false;
                break;
            }
            v = it->second;
        }
    }
    return t;
}

double distanceToSegment(const Vec3& x, const Vec3& a, const Vec3& b)
{
    Vec3 ab, ax;
    double l2 = 0, t = 0;
    for (int k = 0; k < 3; ++k) {
        ab[std::size_t(k)] = b[std::size_t(k)] - a[std::size_t(k)];
        ax[std::size_t(k)] = x[std::size_t(k)] - a[std::size_t(k)];
        l2 += ab[std::size_t(k)] * ab[std::size_t(k)];
        t += ab[std::size_t(k)] * ax[std::size_t(k)];
    }
    t = l2 > 0 ? std::clamp(t / l2, 0.0, 1.0) : 0.0;
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
        const double r = ax[std::size_t(k)] - t * ab[std::size_t(k)];
        d2 += r * r;
    }
    return std::sqrt(d2);
}

/// The boundary edges of a triangle mesh domain (edges of one face only), as cell pairs.
std::vector<std::pair<std::uint32_t, std::uint32_t>> boundaryEdges(const TriangleMeshDomain& d)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        for (int i = 0; i < 3; ++i) ++uses[{std::min(c[std::size_t(i)], c[std::size_t((i + 1) % 3)]),
                                            std::max(c[std::size_t(i)], c[std::size_t((i + 1) % 3)])}];
    }
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (const auto& [e, n] : uses)
        if (n == 1) out.push_back(e);
    return out;
}

/// Largest distance of a quad-mesh boundary vertex from the mesh boundary (model units).
double quadBoundaryOffMeshBoundary(const TriangleMeshDomain& d, const QuadMesh& m, const QuadTopology& t)
{
    const auto edges = boundaryEdges(d);
    double worst = 0;
    for (std::uint32_t v : t.boundaryVertices) {
        double best = std::numeric_limits<double>::infinity();
        for (const auto& [a, b] : edges)
            best = std::min(best, distanceToSegment(m.positions[v], d.cell(a).position, d.cell(b).position));
        worst = std::max(worst, best);
    }
    return worst;
}

/// Per boundary edge of the map: the smaller parametric change along it over its length, the
/// largest over the boundary (0 where every boundary edge is an iso-line).
double boundaryIsoDeviation(const TriangleMeshDomain& d, const AlignedParam& p)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        for (int i = 0; i < 3; ++i) ++uses[{std::min(c[std::size_t(i)], c[std::size_t((i + 1) % 3)]),
                                            std::max(c[std::size_t(i)], c[std::size_t((i + 1) % 3)])}];
    }
    double worst = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        for (int i = 0; i < 3; ++i) {
            const std::uint32_t a = c[std::size_t(i)], b = c[std::size_t((i + 1) % 3)];
            if (uses[{std::min(a, b), std::max(a, b)}] != 1) continue;
            const Vec2 &x = p.cornerUV[s][std::size_t(i)], &y = p.cornerUV[s][std::size_t((i + 1) % 3)];
            double len = 0;
            for (int k = 0; k < 3; ++k) len += std::pow(d.cell(a).position[std::size_t(k)] - d.cell(b).position[std::size_t(k)], 2);
            worst = std::max(worst, std::min(std::abs(x[0] - y[0]), std::abs(x[1] - y[1])) / std::sqrt(len));
        }
    }
    return worst;
}

/// Boundary cells whose boundary index in @p f is not 0, with that index.
std::map<std::uint32_t, int> boundaryTurns(const TriangleMeshDomain& d, const CrossField& f)
{
    const std::vector<int> q = boundaryCellIndices(d, f);
    std::map<std::uint32_t, int> out;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c)
        if (q[c] != 0) out[c] = q[c];
    return out;
}

/// The checks every shape passes: a fold-free map, every boundary arc along the boundary, an
/// all-quad conforming mesh with the input's χ and boundary loops, its boundary on the input's.
void expectBoundaryEmbedding(const BoundaryRun& r, long chi, std::size_t loops)
{
    const QuadLayoutGraph& g = r.layout.graph;
    const LayoutEmbedding& e = r.embedding;
    const TriangleMeshDomain& d = e.domain(r.domain);
    ASSERT_EQ(r.domain.eulerCharacteristic(), chi);
    ASSERT_EQ(r.domain.boundaryLoops(), loops);
    EXPECT_EQ(e.topologyMismatches, 0);
    EXPECT_EQ(e.quality.folds, 0u);
    EXPECT_LT(e.param.maxConstraintResidual, 1e-9);
    EXPECT_GT(e.param.boundaryConstraints, 0u);
    EXPECT_EQ(e.param.unalignedBoundaryEdges, 0u);
    EXPECT_LT(boundaryIsoDeviation(d, e.param), 1e-9);
    std::size_t boundaryArcs = 0;
    for (const LayoutArc& a : g.arcs) boundaryArcs += a.boundary;
    EXPECT_EQ(e.boundaryArcs, boundaryArcs);
    EXPECT_EQ(e.constrainedArcs + e.unconstrainedArcs + e.boundaryArcs, g.arcs.size());
    EXPECT_EQ(e.unconstrainedArcs, 0u);
    // Boundary nodes stay on the boundary, in their stretch of it (inner nodes may move).
    for (std::size_t n = 0; n < g.nodes.size(); ++n) {
        if (!g.nodes[n].boundary) continue;
        ASSERT_NE(e.nodeCell[n], kNoIndex);
        EXPECT_TRUE(d.cell(e.nodeCell[n]).boundary);
        bool inStretch = false;
        for (const BoundarySegment& seg : g.regions.boundarySegments)
            if (seg.region == g.nodes[n].region)
                inStretch = inStretch || std::find(seg.cells.begin(), seg.cells.end(), e.nodeCell[n]) != seg.cells.end();
        EXPECT_TRUE(inStretch) << "node " << n;
    }

    const LayoutQuadMesh& q = r.quads;
    ASSERT_TRUE(q.failure.empty()) << q.failure;
    ASSERT_FALSE(q.mesh.quads.empty());
    EXPECT_EQ(q.arcsAlongBoundary, boundaryArcs);
    EXPECT_EQ(q.flippedQuads, 0u);
    EXPECT_EQ(q.degenerateQuads, 0u);
    const QuadTopology t = topology(q.mesh);
    EXPECT_TRUE(t.conforming);
    // Neighbouring patches share their points (no two vertices at one place, no T-junction).
    EXPECT_EQ(std::set<Vec3>(q.mesh.positions.begin(), q.mesh.positions.end()).size(), q.mesh.positions.size());
    EXPECT_EQ(t.euler(), chi);
    EXPECT_EQ(t.boundaryLoops, loops);
    EXPECT_LT(quadBoundaryOffMeshBoundary(d, q.mesh, t), 1e-9);
    // The drawn boundary arcs follow the boundary too (every point a boundary vertex).
    for (std::size_t a = 0; a < g.arcs.size(); ++a) {
        if (!g.arcs[a].boundary) continue;
        const std::vector<Vec3> pts = arcPolyline(d, g, a, e.nodeCell, e.arcChain, &r.layout.loops);
        ASSERT_GE(pts.size(), 2u);
        std::size_t onBoundary = 0;
        for (const Vec3& p : pts)
            for (std::uint32_t c = 0; c < d.cellCount(); ++c)
                if (d.cell(c).boundary && d.cell(c).position == p) {
                    ++onBoundary;
                    break;
                }
        EXPECT_EQ(onBoundary, pts.size()) << "arc " << a;
    }
}

} // namespace

/// The flat square's boundary-aligned field is constant, so the map with the four sides as
/// iso-lines is exactly a rigid motion: zero energy, conformal (2), aligned with the sides, and
/// the quad mesh of the one patch is the regular m × m grid of the square.
TEST(LayoutBoundaryEmbedding, SquareIsMappedByARigidMotionOntoARectangle)
{
    const std::uint32_t n = 24;
    const BoundaryRun r(test::makePlaneGrid(n, 1.0, 0.0));
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    ASSERT_EQ(g.patches.size(), 1u);
    expectBoundaryEmbedding(r, 1, 1);
    const LayoutEmbedding& e = r.embedding;
    // The corners of the square are its nodes, and the field turns there only.
    std::set<std::uint32_t> corners{0u, n, n * (n + 1), n * (n + 1) + n}, nodes;
    for (std::uint32_t c : e.nodeCell) nodes.insert(c);
    EXPECT_EQ(nodes, corners);
    const std::map<std::uint32_t, int> turns = boundaryTurns(r.domain, e.guidingField);
    EXPECT_EQ(turns.size(), 4u);
    for (const auto& [c, q] : turns) {
        EXPECT_TRUE(corners.count(c));
        EXPECT_EQ(q, 1);
    }
    // Measured: energy 2.7e-27 of area 1, conformal 2 exactly, misalignment 2.6e-13°: a rigid
    // motion up to rounding; the bounds leave room for the solver's rounding only.
    EXPECT_LT(e.param.energy / e.surfaceArea, 1e-18);
    EXPECT_NEAR(e.quality.conformal, 2.0, 1e-9);
    // E_angle against the square's sides (a flat square has no principal directions: the x axis
    // stands in for the maximum curvature direction).
    const TriangleMeshDomain& d = e.domain(r.domain);
    std::vector<double> kMax(d.sampleCount(), 1.0), kMin(d.sampleCount(), 0.0), axis(d.sampleCount());
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) axis[s] = angleInFrame(d.frame(s), Vec3{1, 0, 0});
    const ParamQuality sides = measureParamQuality(d, e.param, kMax, kMin, axis);
    EXPECT_LT(sides.angleDeg, 1e-9);
    // Teeth: against a direction 10° off the sides the same measure sees the 10°.
    for (double& a : axis) a += 10 * M_PI / 180;
    EXPECT_NEAR(measureParamQuality(d, e.param, kMax, kMin, axis).angleDeg, 10.0, 1e-6);

    // The input's boundary vertices lie on the parameter square's sides (vertexUV of the patch
    // chart), each side on its own: x = 0 and x = 1 at u or v ∈ {0, 1}, and the same for y.
    const LayoutQuadMesh& q = r.quads;
    ASSERT_EQ(q.patchesFromParameterisation, 1u);
    std::map<std::pair<int, double>, int> sideOf; // (side of the square, its parameter) → count
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i) {
            const std::uint32_t c = j * (n + 1) + i;
            const auto uv = q.vertexUV[c];
            ASSERT_GE(uv[0], 0.0) << "vertex " << c << " has no chart coordinates";
            // The chart is the square itself up to a symmetry: x, y ↦ uv (or swapped/flipped).
            const double x = double(i) / n, y = double(j) / n;
            const bool swap = std::abs(uv[0] - x) > 1e-6 && std::abs(uv[0] - (1 - x)) > 1e-6;
            const double a = swap ? uv[1] : uv[0], b = swap ? uv[0] : uv[1];
            EXPECT_NEAR(std::min(std::abs(a - x), std::abs(a - (1 - x))), 0.0, 1e-9) << c;
            EXPECT_NEAR(std::min(std::abs(b - y), std::abs(b - (1 - y))), 0.0, 1e-9) << c;
            if (i == 0 || i == n || j == 0 || j == n) {
                const bool onSide = std::abs(uv[0]) < 1e-9 || std::abs(uv[0] - 1) < 1e-9 || std::abs(uv[1]) < 1e-9 ||
                                    std::abs(uv[1] - 1) < 1e-9;
                EXPECT_TRUE(onSide) << "boundary vertex " << c << " at (" << uv[0] << ", " << uv[1] << ")";
            }
        }
    // The quad mesh is the regular grid: m = round(1 / q) quads per side, vertices at (i/m, j/m).
    const int m = int(std::lround(1 / q.quadSize));
    EXPECT_EQ(q.mesh.quads.size(), std::size_t(m * m));
    double off = 0;
    for (const Vec3& p : q.mesh.positions)
        for (int k = 0; k < 2; ++k) off = std::max(off, std::abs(p[std::size_t(k)] * m - std::round(p[std::size_t(k)] * m)) / m);
    EXPECT_LT(off, 1e-9);
}

/// The open cylinder's layout is one patch round the tube: its two boundary arcs are the two
/// end circles (each from its node back to it), iso-lines of the map, and the quad mesh is a
/// closed band with the two circles as its boundary loops.
TEST(LayoutBoundaryEmbedding, OpenCylinderIsOneBandBetweenItsEndCircles)
{
    const BoundaryRun r(test::makeCylinder(1, 2, 48, 24));
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    ASSERT_EQ(g.patches.size(), 1u);
    expectBoundaryEmbedding(r, 0, 2);
    const LayoutEmbedding& e = r.embedding;
    EXPECT_TRUE(boundaryTurns(r.domain, e.guidingField).empty()); // straight circles, T-nodes
    for (const LayoutNode& n : g.nodes) EXPECT_EQ(n.valence, 3);
    // Developable and aligned with the rulings: the map is an isometry (energy ≈ 0).
    EXPECT_LT(e.param.energy / e.surfaceArea, 1e-12);
    EXPECT_NEAR(e.quality.conformal, 2.0, 1e-9);
    EXPECT_LT(e.quality.angleDeg, 1e-6);
    // The patch meets itself along its inner arc: its chart is the tube cut open there, the
    // rectangle 2π × 2 with the node at two of its corners.
    const LayoutQuadMesh& q = r.quads;
    EXPECT_EQ(q.patchesFromParameterisation, 1u);
    // The quad grid: round the circles and along the axis, every quad vertex at a height that is
    // a multiple of H / rows.
    std::set<long> heights;
    for (const Vec3& p : q.mesh.positions) {
        // On the polygonal tube: between the circle and its chords (sag 1 − cos(π/48)).
        EXPECT_NEAR(std::hypot(p[0], p[1]), 1.0, 1 - std::cos(M_PI / 48) + 1e-9);
        heights.insert(std::lround(p[2] * 1e6));
    }
    const std::size_t rows = heights.size() - 1;
    EXPECT_EQ(q.mesh.quads.size() % rows, 0u);
}

/// The hemisphere's four singularities lie in the four boundary regions; the guiding field turns
/// against the equator by a quarter at each boundary node instead, so the one patch has its four
/// corners on the equator and its sides along it.
TEST(LayoutBoundaryEmbedding, HemisphereIsOnePatchWithItsCornersOnTheEquator)
{
    const BoundaryRun r(test::makeHoledSphere(48, 24, 0.0));
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    expectBoundaryEmbedding(r, 1, 1);
    const LayoutEmbedding& e = r.embedding;
    // Stage 1: four interior singularities, no turn against the boundary.
    EXPECT_EQ(r.report.nodes.size(), 4u);
    EXPECT_TRUE(boundaryTurns(r.domain, r.field).empty());
    // Stage 3: no interior singularity, a quarter turn at every boundary node of valence 2.
    const std::vector<int> inner = cellIndices(r.domain, e.guidingField);
    EXPECT_TRUE(std::all_of(inner.begin(), inner.end(), [](int i) { return i == 0; }));
    std::map<std::uint32_t, int> expected;
    for (std::size_t n = 0; n < g.nodes.size(); ++n)
        if (g.nodes[n].boundary && g.nodes[n].valence != 3) expected[g.nodes[n].cell] = 3 - g.nodes[n].valence;
    EXPECT_EQ(boundaryTurns(r.domain, e.guidingField), expected);
    EXPECT_EQ(e.movedSingularities, 4);
    // Measured: conformal 2.21, E_angle 6.6° (a sphere's discrete principal directions are
    // noise; the corners put 90° where the surface has 180°).
    EXPECT_LT(e.quality.conformal, 2.5);
}

/// The boundary rows have teeth: without them the hemisphere's boundary is no iso-line (the
/// free boundary of the least-squares map bulges), and the fold-free map still has no folds.
TEST(LayoutBoundaryEmbedding, WithoutBoundaryAlignmentTheBoundaryIsNoIsoLine)
{
    LayoutEmbeddingOptions eo;
    eo.param.alignBoundary = false;
    const BoundaryRun r(test::makeHoledSphere(48, 24, 0.0), eo);
    const LayoutEmbedding& e = r.embedding;
    EXPECT_EQ(e.param.boundaryConstraints, 0u);
    EXPECT_GT(boundaryIsoDeviation(e.domain(r.domain), e.param), 0.05);
}

/// Stage 2 places a boundary node on its region's boundary vertex farthest from the curves;
/// with the grid rounded to 6 decimals (as an OBJ file stores it) that is no corner of the
/// square for one region. Stage 3 moves such a node along the boundary onto the vertex where
/// the field turns (the corner: a one-triangle corner cannot give its turn away), so the map is
/// still the identity and no turn is left off the nodes.
TEST(LayoutBoundaryEmbedding, BoundaryNodesGoToTheCornersOfTheirStretch)
{
    const std::uint32_t n = 24;
    io::RawGeometry grid = test::makePlaneGrid(n, 1.0, 0.0);
    for (auto& p : grid.positions)
        for (auto& x : p) x = std::round(x * 1e6) / 1e6;
    const BoundaryRun r(grid);
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    const std::set<std::uint32_t> corners{0u, n, n * (n + 1), n * (n + 1) + n};
    std::set<std::uint32_t> before, after;
    for (const LayoutNode& node : g.nodes) before.insert(node.cell);
    ASSERT_NE(before, corners) << "stage 2 put every node on a corner: the case is not exercised";
    const LayoutEmbedding& e = r.embedding;
    EXPECT_GE(e.relocatedBoundaryNodes, 1);
    for (std::uint32_t c : e.nodeCell) after.insert(c);
    EXPECT_EQ(after, corners);
    expectBoundaryEmbedding(r, 1, 1);
    EXPECT_LT(e.param.energy / e.surfaceArea, 1e-18);
    EXPECT_NEAR(e.quality.conformal, 2.0, 1e-9);
}

/// A spherical cap larger than a hemisphere: two patches, so inner arcs run from boundary nodes
/// to an inner node, with node connection constraints next to the boundary rows; node
/// optimisation (6.5) lowers the residual.
TEST(LayoutBoundaryEmbedding, CapWithInnerArcsToTheBoundary)
{
    const BoundaryRun r(test::makeHoledSphere(48, 24, 0.5));
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    ASSERT_GE(g.patches.size(), 2u);
    expectBoundaryEmbedding(r, 1, 1);
    const LayoutEmbedding& e = r.embedding;
    EXPECT_GT(e.constrainedArcs, 0u);
    EXPECT_EQ(e.labelDisagreements, 0u);
    std::size_t inner = 0;
    for (const LayoutNode& n : g.nodes) inner += !n.boundary;
    EXPECT_GT(inner, 0u);
    // Measured: 4 accepted node steps, E/A 0.178 → 0.166, conformal 2.19.
    EXPECT_GT(e.nodeSteps, 0);
    EXPECT_LE(e.param.energy, e.initialEnergy);
    EXPECT_LT(e.quality.conformal, 2.5);
}

/// An open box (a cube without its top, sharp edges followed): a bowl whose rim is the
/// boundary, laid out as one patch. Its area is five times what its rim's arcs suggest, so
/// the patch is checked for leaks in its chart and its grid comes from the chart (a transfinite
/// grid of the rim would collapse onto the rim's plane).
TEST(LayoutBoundaryEmbedding, OpenBoxIsOneBowlPatchReadFromItsChart)
{
    const io::RawGeometry cube = test::makeCube(12);
    const io::RawGeometry box = test::keepFaces(cube, [&](std::size_t f) {
        const std::uint32_t* v = cube.faceBegin(f);
        return cube.positions[v[0]][2] + cube.positions[v[1]][2] + cube.positions[v[2]][2] < 2.999;
    });
    const test::LayoutRun base(box, 45);
    const QuadLayoutGraph& g = base.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    ASSERT_EQ(g.patches.size(), 1u);
    const LayoutEmbedding e = embedLayout(base.domain, base.field, base.report.nodes, base.layout);
    EXPECT_EQ(e.topologyMismatches, 0);
    EXPECT_EQ(e.quality.folds, 0u);
    const LayoutQuadMesh q = extractQuadMesh(e.domain(base.domain), g, base.layout.loops, e.nodeCell, e.arcChain, &e.param);
    EXPECT_EQ(q.patchesFromParameterisation, 1u);
    EXPECT_EQ(q.degenerateQuads, 0u);
    EXPECT_EQ(q.flippedQuads, 0u);
    const QuadTopology t = topology(q.mesh);
    EXPECT_TRUE(t.conforming);
    EXPECT_EQ(t.euler(), 1);
    EXPECT_EQ(t.boundaryLoops, 1u);
    EXPECT_LT(quadBoundaryOffMeshBoundary(e.domain(base.domain), q.mesh, t), 1e-9);
}

/// Boundary nodes of valence 3 slide along the boundary (6.5 restricted to it): on a coarse
/// tube stage 2 puts the two nodes a third of a turn apart, so the arc between them, an
/// iso-line, shears the map; sliding them towards each other's angle removes most of it.
TEST(LayoutBoundaryEmbedding, BoundaryNodesSlideAlongTheBoundary)
{
    const BoundaryRun r(test::makeCylinder(1, 3, 32, 30));
    const QuadLayoutGraph& g = r.layout.graph;
    ASSERT_TRUE(g.validity.valid) << g.validity.failure;
    ASSERT_EQ(g.nodes.size(), 2u);
    expectBoundaryEmbedding(r, 0, 2);
    const LayoutEmbedding& e = r.embedding;
    const auto angle = [&](std::uint32_t c) { return std::atan2(r.domain.cell(c).position[1], r.domain.cell(c).position[0]); };
    const auto apart = [&](std::uint32_t a, std::uint32_t b) {
        const double x = std::abs(angle(a) - angle(b));
        return std::min(x, 2 * M_PI - x);
    };
    const double before = apart(g.nodes[0].cell, g.nodes[1].cell), after = apart(e.nodeCell[0], e.nodeCell[1]);
    ASSERT_GT(before, 1.5 * 2 * M_PI / 32) << "stage 2 aligned the nodes: the case is not exercised";
    EXPECT_LT(after, before - 1.5 * 2 * M_PI / 32); // at least two vertices' worth closer
    EXPECT_GE(e.nodeSteps, 1);
    // Measured: E/A 0.0069 with the nodes held, 0.00078 after one step moving both.
    EXPECT_LT(e.param.energy, 0.2 * e.initialEnergy);
    EXPECT_EQ(r.quads.patchesFromParameterisation, 1u);
}
