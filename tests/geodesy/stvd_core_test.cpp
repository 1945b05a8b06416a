// SPDX-License-Identifier: MPL-2.0
/// @file stvd_core_test.cpp
/// @brief The one STVD core (geodesy/detail/stvd_core.h, thesis 9.6 and 9.6.2) on its two kinds
/// of graphs: the edge graph of polygon (quad) meshes, without fan-splitting, and regular 3D
/// grids, where it must agree with the crust's STVD.
#include "geodesy/crust_distance.h"
#include "geodesy/detail/stvd_core.h"
#include "geodesy/stvd.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/raw_geometry.h"
#include "io/synthetic.h"
#include "tests/geodesy/crust_fixture.h"
#include "tests/geodesy/test_meshes.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <utility>
#include <vector>

namespace quadcrust::geodesy {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kPi = 3.14159265358979323846;

// === Meshes

/// @brief [0, 1]² as n×n quads (no triangles); interior vertices jittered by up to jitter·h,
/// which keeps every quad planar and convex.
io::RawGeometry makeQuadPlane(std::uint32_t n, double jitter, std::uint32_t seed = 11)
{
    io::RawGeometry g;
    const double h = 1.0 / n;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i) {
            const double dx = u(rng), dy = u(rng);
            g.positions.push_back({i * h + (i > 0 && i < n ? dx : 0.0), j * h + (j > 0 && j < n ? dy : 0.0), 0.0});
        }
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t a = j * (n + 1) + i;
            const std::uint32_t q[] = {a, a + 1, a + n + 2, a + n + 1};
            g.addFace(q, q + 4);
        }
    g.fileFaces = g.faceCount();
    return g;
}

/// @brief Half of a cylinder of radius 1 (angles [0, π], nu quads) and height 2 (nh quads):
/// planar rectangles, so the surface is developable and its development is a convex rectangle.
io::RawGeometry makeQuadHalfCylinder(std::uint32_t nu, std::uint32_t nh)
{
    io::RawGeometry g;
    for (std::uint32_t j = 0; j <= nh; ++j)
        for (std::uint32_t i = 0; i <= nu; ++i) {
            const double t = kPi * i / nu;
            g.positions.push_back({std::cos(t), std::sin(t), 2.0 * j / nh});
        }
    for (std::uint32_t j = 0; j < nh; ++j)
        for (std::uint32_t i = 0; i < nu; ++i) {
            const std::uint32_t a = j * (nu + 1) + i;
            const std::uint32_t q[] = {a, a + 1, a + nu + 2, a + nu + 1};
            g.addFace(q, q + 4);
        }
    g.fileFaces = g.faceCount();
    return g;
}

/// @brief The same mesh with every polygon split into the fan (c0, ci, ci+1), as SurfaceMesh's
/// own triangulation does.
io::RawGeometry fanSplit(const io::RawGeometry& g)
{
    io::RawGeometry t;
    t.positions = g.positions;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* c = g.faceBegin(f);
        for (std::uint32_t i = 1; i + 1 < g.faceDegree(f); ++i) t.addTriangle(c[0], c[i], c[i + 1]);
    }
    t.fileFaces = t.faceCount();
    return t;
}

/// @brief Plain Dijkstra over the sides of the input polygons, weights |w − v|. Written here
/// because edgeDijkstra() walks every SurfaceMesh edge, the fan diagonals included.
std::vector<double> polygonEdgeDijkstra(const io::RawGeometry& g, std::uint32_t src)
{
    std::vector<std::vector<std::uint32_t>> adj(g.vertexCount());
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* c = g.faceBegin(f);
        const std::uint32_t n = g.faceDegree(f);
        for (std::uint32_t i = 0; i < n; ++i) {
            adj[c[i]].push_back(c[(i + 1) % n]);
            adj[c[(i + 1) % n]].push_back(c[i]);
        }
    }
    std::vector<double> d(g.vertexCount(), kInf);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    d[src] = 0;
    q.push({0.0, src});
    while (!q.empty()) {
        const auto [dv, v] = q.top();
        q.pop();
        if (dv > d[v]) continue;
        for (std::uint32_t w : adj[v]) {
            const double t = dv + norm(g.positions[w] - g.positions[v]);
            if (t < d[w]) {
                d[w] = t;
                q.push({t, w});
            }
        }
    }
    return d;
}

double maxAbsDiff(const std::vector<double>& a, const std::vector<double>& b)
{
    double m = 0;
    for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
    return m;
}

// === SurfaceMesh: the polygon edge graph

TEST(SurfaceMeshPolygons, QuadGridKeepsSidesAndTrueCornerAngles)
{
    const auto g = makeQuadPlane(6, 0.2);
    SurfaceMesh m(g);
    // 2·6·7 sides; the fan adds one diagonal per quad.
    EXPECT_EQ(m.edgeCount(), 84u + 36u);
    EXPECT_EQ(m.diagonalCount(), 36u);
    for (std::uint32_t v = 0; v < m.vertexCount(); ++v) {
        const auto& p = m.position(v);
        const bool bx = p[0] == 0 || p[0] == 1, by = p[1] == 0 || p[1] == 1;
        const double ring = bx && by ? kPi / 2 : (bx || by) ? kPi : 2 * kPi;
        EXPECT_NEAR(m.polygonRingAngle(v), ring, 1e-12) << v;
        std::uint32_t s0 = kNone;
        for (std::uint32_t s = m.slotBegin(v); s < m.slotEnd(v); ++s) {
            if (!m.isPolygonEdge(m.slotEdge(s))) {
                EXPECT_TRUE(std::isnan(m.polygonSlotAngle(s)));
                continue;
            }
            if (s0 == kNone) s0 = s;
            const Vec3 d0 = m.position(m.slotTarget(s0)) - p, d = m.position(m.slotTarget(s)) - p;
            const double planar = std::atan2(d0[0] * d[1] - d0[1] * d[0], dot(d0, d));
            const double polar = m.polygonSlotAngle(s) - m.polygonSlotAngle(s0);
            EXPECT_NEAR(std::remainder(planar - polar, 2 * kPi), 0.0, 1e-9) << v << " slot " << s;
        }
    }
}

TEST(SurfaceMeshPolygons, ReflexCornerTakesTheLargerSector)
{
    // An L-shaped hexagon: the corner at (1, 1) is reflex (3π/2 inside the polygon).
    io::RawGeometry g;
    g.positions = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
    const std::uint32_t hex[] = {0, 1, 2, 3, 4, 5};
    g.addFace(hex, hex + 6);
    SurfaceMesh m(g);
    EXPECT_NEAR(m.polygonRingAngle(3), 1.5 * kPi, 1e-12);
    EXPECT_NEAR(m.polygonRingAngle(0), 0.5 * kPi, 1e-12);
    // Corner sums of a hexagon: 4π.
    double sum = 0;
    for (std::uint32_t v = 0; v < 6; ++v) sum += m.polygonRingAngle(v);
    EXPECT_NEAR(sum, 4 * kPi, 1e-12);
}

TEST(SurfaceMeshPolygons, TriangleMeshGraphsAreTheSame)
{
    const auto g = io::makeTorus(2.0, 0.7, 24, 12);
    SurfaceMesh m(g);
    EXPECT_EQ(m.diagonalCount(), 0u);
    for (std::uint32_t s = 0; s < m.slotCount(); ++s) {
        EXPECT_TRUE(m.isPolygonEdge(m.slotEdge(s)));
        EXPECT_EQ(m.polygonSlotAngle(s), m.slotAngle(s));
    }
}

// === (1) The core on a quad mesh of the plane

TEST(StvdCoreQuadMesh, LargeDepthIsEuclideanAndDepthOneIsQuadEdgeDijkstra)
{
    const std::uint32_t n = 24;
    const auto g = makeQuadPlane(n, 0.25);
    SurfaceMesh mesh(g);
    StandardNorm metric(mesh);
    const std::uint32_t src = test::nearestVertex(g, 0.3, 0.4);
    const double h = 1.0 / n;

    StvdOptions o;
    o.k = 1000; // deeper than any predecessor chain: every chain reaches back to the source
    const auto r = stvdDistance(metric, {src}, o);
    double maxErr = 0;
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        maxErr = std::max(maxErr, std::abs(r.distance[v] - norm(mesh.position(v) - mesh.position(src))));
    std::printf("quad plane %ux%u, k = %d: max |STVD - Euclidean| = %.3g (h = %.3g)\n", n, n, o.k, maxErr, h);
    // In exact arithmetic the error is 0: the quads' corner angles are the true planar angles
    // (interior rings sum to 2π), so a chain back to the source unfolds onto the plane itself,
    // its candidate is |w − s|, and no candidate is smaller (triangle inequality, convex domain).
    // What remains is rounding: each of the ≤ L unfolding steps turns by a difference of polar
    // angles off by a few ulps of 2π (~1e-15 rad), so a chain of L ≤ 2n = 48 edges of length
    // ≤ 1.5h drifts by at most ~L²·1e-15·1.5h ≈ 1.5e-13 here. Measured: a few 1e-16; the bound
    // 1e-12 leaves margin for other compilers and is still 10 orders below a wrong unfolding.
    EXPECT_LT(maxErr, 1e-12);

    // k = 1 is Dijkstra on the quad edge graph, bit for bit (no fan diagonal is walked).
    o.k = 1;
    const auto r1 = stvdDistance(metric, {src}, o);
    const auto dj = polygonEdgeDijkstra(g, src);
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) ASSERT_EQ(r1.distance[v], dj[v]) << "vertex " << v;
    // Negative checks: the edge paths are far from Euclidean, and walking the diagonals of the
    // fan triangulation gives other (shorter) paths, so both comparisons above can fail.
    double djErr = 0;
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        djErr = std::max(djErr, dj[v] - norm(mesh.position(v) - mesh.position(src)));
    EXPECT_GT(djErr, 3 * h);
    o.edges = StvdEdges::Triangulated;
    const auto t1 = stvdDistance(metric, {src}, o);
    EXPECT_GT(maxAbsDiff(t1.distance, dj), 0.1 * h);
}

// === (2) Quad mesh vs. the same mesh fan-split

TEST(StvdCoreQuadMesh, AgreesWithItsFanSplitWhereBothAreExact)
{
    // On a developable quad mesh with a convex development, STVD with chains that reach the
    // source is exact on both graphs (quad sides unfolded in the quad rings; all triangle
    // edges unfolded in the triangle rings), so the two must agree to rounding. They are
    // different computations: at k = 1 they differ by the diagonals.
    const std::uint32_t nu = 16, nh = 12;
    const auto quads = makeQuadHalfCylinder(nu, nh);
    const auto tris = fanSplit(quads);
    SurfaceMesh mq(quads), mt(tris);
    ASSERT_EQ(mq.diagonalCount(), std::size_t(nu * nh));
    ASSERT_EQ(mt.diagonalCount(), 0u);
    StandardNorm nq(mq), nt(mt);
    const std::uint32_t src = 3 * (nu + 1) + 5; // row 3, column 5
    const double chord = 2 * std::sin(kPi / nu / 2), dz = 2.0 / nh;

    StvdOptions o;
    o.k = 1000;
    const auto dq = stvdDistance(nq, {src}, o).distance;
    const auto dt = stvdDistance(nt, {src}, o).distance;
    double errQ = 0, errT = 0;
    for (std::uint32_t v = 0; v < mq.vertexCount(); ++v) {
        const double i = double(v % (nu + 1)) - 5, j = double(v / (nu + 1)) - 3;
        const double exact = std::hypot(i * chord, j * dz); // distance in the development
        errQ = std::max(errQ, std::abs(dq[v] - exact));
        errT = std::max(errT, std::abs(dt[v] - exact));
    }
    std::printf("half cylinder: max error vs development: quads %.3g, fan-split %.3g; |quads - fan| %.3g\n",
                errQ, errT, maxAbsDiff(dq, dt));
    // Rounding only, as for the plane (chains ≤ nu + nh = 28 edges): measured ~1e-15.
    EXPECT_LT(errQ, 1e-12);
    EXPECT_LT(errT, 1e-12);
    EXPECT_LT(maxAbsDiff(dq, dt), 2e-12);

    // Exactly equal: STVD on the triangulated graph of the quads is STVD on the fan-split mesh
    // (SurfaceMesh splits the same fans), here under an anisotropic metric and a short memory.
    const TensorNorm fq = directionFieldNorm(mq, projectedConstantField(mq, {0.3, 1, 0.4}), 8.0);
    const TensorNorm ft = directionFieldNorm(mt, projectedConstantField(mt, {0.3, 1, 0.4}), 8.0);
    StvdOptions a;
    a.k = 5;
    a.edges = StvdEdges::Triangulated;
    const auto aq = stvdDistance(fq, {src}, a);
    const auto at = stvdDistance(ft, {src}, a);
    EXPECT_EQ(aq.distance, at.distance);
    EXPECT_EQ(aq.predecessor, at.predecessor);

    // Negative check: with k = 1 the quad graph has no diagonals, the fan-split one has.
    o.k = 1;
    const auto q1 = stvdDistance(nq, {src}, o).distance;
    const auto t1 = stvdDistance(nt, {src}, o).distance;
    EXPECT_GT(maxAbsDiff(q1, t1), 0.5 * chord);
}

TEST(StvdCoreQuadMesh, TriangleMeshResultsDoNotDependOnTheEdgeChoice)
{
    // On a triangle mesh the polygon graph is the triangle graph: bitwise equal results.
    const auto g = io::makeTorus(2.0, 0.7, 40, 20);
    SurfaceMesh mesh(g);
    const TensorNorm n = curvatureNorm(mesh, 20.0);
    StvdOptions p, t;
    p.k = t.k = 6;
    t.edges = StvdEdges::Triangulated;
    const auto rp = stvdDistance(n, {0, 17}, p);
    const auto rt = stvdDistance(n, {0, 17}, t);
    EXPECT_EQ(rp.distance, rt.distance);
    EXPECT_EQ(rp.predecessor, rt.predecessor);
}

TEST(StvdCoreQuadMesh, AnisotropicErrorFallsWithDepthWithoutDiagonals)
{
    // Constant Riemannian metric on a quad plane: straight lines are geodesics, so the exact
    // distance is |d|·√(cos²θ + γ² sin²θ). The quad graph alone (no diagonals) must show the
    // behaviour of 9.6: Dijkstra far off, STVD converging with k.
    const auto g = makeQuadPlane(30, 0.2);
    SurfaceMesh mesh(g);
    const Vec3 u = normalized(Vec3{1, 0.35, 0}), b = cross(Vec3{0, 0, 1}, u);
    const double gamma = 10;
    const TensorNorm n = directionFieldNorm(mesh, projectedConstantField(mesh, u), gamma);
    const std::uint32_t src = test::nearestVertex(g, 0.5, 0.5);
    std::vector<double> exact(mesh.vertexCount());
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
        const Vec3 e = mesh.position(v) - mesh.position(src);
        exact[v] = std::hypot(dot(e, u), gamma * dot(e, b));
    }
    StvdSolver solver(n);
    std::vector<double> errors;
    for (int k : {1, 2, 4, 8, 16}) {
        StvdOptions o;
        o.k = k;
        errors.push_back(test::relativeError(solver.distance({src}, o).distance, exact, 2.0 / 30).mean);
    }
    std::printf("quad plane, gamma 10: mean relative error k=1 %.4f, k=16 %.4f\n", errors.front(), errors.back());
    for (std::size_t i = 1; i < errors.size(); ++i) EXPECT_LT(errors[i], errors[i - 1]) << "k index " << i;
    EXPECT_GT(errors.front(), 0.10);
    EXPECT_LT(errors.back(), 0.03);
}

// === (3) The core on regular 3D grids

/// @brief A regular 3D lattice as a StvdCore graph: nodes with positions and up to 6 axis
/// neighbours, Euclidean norm. The 3D edge vectors need no unfolding; their sum over a chain
/// telescopes to the chord between its end nodes.
struct LatticeGraph {
    using Node = std::uint32_t;
    struct Step {
        Node from, to;
    };
    using Link = std::uint32_t;
    static constexpr Link kNoLink = 0xFFFFFFFFu;

    std::vector<Vec3> position;
    std::vector<std::array<Node, 6>> neighbours; ///< kNoLink where absent

    template <class F>
    void forEachStep(Node v, F&& f) const
    {
        for (Node w : neighbours[v])
            if (w != kNoLink) f(w, Step{v, w});
    }
    double stepLength(const Step& s) const { return norm(position[s.to] - position[s.from]); }
    Link link(const Step& s) const { return s.from; }
    Node linkOrigin(Link l) const { return l; }
    struct Chain {
        const LatticeGraph* g;
        Node end = kNoLink, first = kNoLink;
        void start(const Step& s) { end = s.to; }
        void extend(Link l) { first = l; }
        double measure() const { return norm(g->position[end] - g->position[first]); }
    };
    Chain chain(int) const { return Chain{this}; }
};

/// @brief Label setting in (distance, node) order from initial values @p dist (+inf: unseeded),
/// relaxing with the core. Its own lazy-deletion queue rather than the crust's FrontQueue or
/// LabelSetting: the comparison with the crust then shares nothing with it but the core.
std::vector<double> runCore(const LatticeGraph& g, int k, std::vector<double> dist)
{
    const std::size_t n = g.position.size();
    std::vector<char> final(n, 0);
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
    for (std::uint32_t v = 0; v < n; ++v)
        if (dist[v] < kInf) q.push({dist[v], v});
    detail::StvdCore<LatticeGraph> core(g, n, k);
    while (!q.empty()) {
        const auto [d, v] = q.top();
        q.pop();
        if (final[v]) continue;
        final[v] = 1;
        core.relax(
            v, d, [&](std::uint32_t w) { return final[w] != 0; }, [&](std::uint32_t w) { return dist[w]; },
            [&](std::uint32_t w, double t, std::uint32_t) {
                if (!(t < dist[w])) return false;
                dist[w] = t;
                q.push({t, w});
                return true;
            });
    }
    return dist;
}

TEST(StvdCoreGrid, FullBoxIsEuclideanForLargeDepthAndManhattanForDepthOne)
{
    const int n = 12;
    LatticeGraph g;
    auto id = [n](int i, int j, int k) { return std::uint32_t(i + n * (j + n * k)); };
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                g.position.push_back({double(i), double(j), double(k)});
                std::array<std::uint32_t, 6> nb;
                nb.fill(LatticeGraph::kNoLink);
                if (i > 0) nb[0] = id(i - 1, j, k);
                if (i + 1 < n) nb[1] = id(i + 1, j, k);
                if (j > 0) nb[2] = id(i, j - 1, k);
                if (j + 1 < n) nb[3] = id(i, j + 1, k);
                if (k > 0) nb[4] = id(i, j, k - 1);
                if (k + 1 < n) nb[5] = id(i, j, k + 1);
                g.neighbours.push_back(nb);
            }
    const std::uint32_t src = id(2, 3, 4);
    std::vector<double> seed(g.position.size(), kInf);
    seed[src] = 0;
    const auto far = runCore(g, 1000, seed);
    const auto one = runCore(g, 1, seed);
    double maxErr = 0;
    for (std::uint32_t v = 0; v < g.position.size(); ++v) {
        const Vec3 d = g.position[v] - g.position[src];
        maxErr = std::max(maxErr, std::abs(far[v] - norm(d)));
        // Unit edges: Dijkstra's sums are exact integers, the L1 distance.
        ASSERT_EQ(one[v], std::abs(d[0]) + std::abs(d[1]) + std::abs(d[2])) << v;
    }
    std::printf("12^3 box, k = 1000: max |STVD - Euclidean| = %.3g\n", maxErr);
    // Every chain reaches the source and is measured as one chord; a chord from another chain
    // node can undercut it by a rounding of two terms only (distances < 20): measured ~1e-15.
    EXPECT_LT(maxErr, 1e-12);
    EXPECT_GT(maxAbsDiff(one, far), 5.0); // negative check: the depth matters
}

TEST(StvdCoreGrid, AgreesWithCrustStvdOnTheSameNodes)
{
    // The crust's nodes are corners of a regular lattice: rebuild the lattice graph from their
    // corner coordinates (not the crust's neighbour table), seed it as the crust seeds a point
    // source at a cell centre, and run the core; the crust's STVD must give the same values.
    const auto sphere = io::makeSphere(1.0, 48, 24);
    CrustDistanceOptions opts;
    opts.update = CrustUpdate::Stvd;
    opts.k = 8;
    opts.placement = NodePlacement::Lattice;
    opts.tangentPlaneInit = false;
    const test::CrustFixture fx(sphere, 24, 0, opts);
    const voxel::NodeComplex& nodes = *fx.nodes;
    const std::size_t nn = nodes.size();

    LatticeGraph g;
    g.position.resize(nn);
    g.neighbours.resize(nn);
    for (std::uint32_t v = 0; v < nn; ++v) {
        g.position[v] = nodes.position(v);
        const voxel::CellCoord c = nodes.corner(v);
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
                voxel::CellCoord q = c;
                q[axis] += side ? 1 : -1;
                const auto w = nodes.nodeAtCorner(q);
                g.neighbours[v][2 * axis + side] = w == voxel::NodeComplex::kNoNode ? LatticeGraph::kNoLink : w;
            }
    }
    // A crust cell; its centre seeds exactly its 8 corners with their Euclidean distances.
    voxel::CellCoord cell{};
    for (std::uint32_t v = 0; v < nn; ++v)
        if (fx.vox.crust.contains(nodes.cell(v))) {
            cell = nodes.cell(v);
            break;
        }
    const Vec3 p = nodes.grid().center(cell);
    std::vector<double> seed(nn, kInf);
    for (auto v : nodes.cellNodes(cell)) seed[v] = norm(g.position[v] - p);

    CrustSources src;
    src.points = {p};
    const auto crust = fx.solver->solve(src);
    ASSERT_EQ(crust.sourceNodes, 8u);
    const auto core = runCore(g, opts.k, seed);
    std::size_t differ = 0, reached = 0;
    for (std::size_t v = 0; v < nn; ++v) {
        differ += crust.node[v] != core[v];
        reached += core[v] < kInf;
    }
    EXPECT_EQ(differ, 0u); // bit for bit
    EXPECT_EQ(reached, crust.reachedNodes);
    EXPECT_GT(reached, nn / 2);
    // Negative check: a different depth gives a different field, so the comparison has teeth.
    const auto core1 = runCore(g, 1, seed);
    EXPECT_GT(maxAbsDiff(core1, crust.node), 0.5 * fx.voxelSize());
}

} // namespace
} // namespace quadcrust::geodesy
