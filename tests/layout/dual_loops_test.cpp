// SPDX-License-Identifier: MPL-2.0
/// @file dual_loops_test.cpp
/// @brief Dual loops on M4: circles on a cylinder and a torus with analytic fields (length and
/// alignment against the exact circles), belts on a cube (closed, simple on M2, separating the
/// eight corners into octants), and the M2 no-crossing constraint against a hand-made wavy loop
/// that an unconstrained loop must cross (checked in unrolled coordinates, not only by the
/// library's own crossing count), and the along-loop cost factor (a loop that would share
/// edges with an accepted one steps aside; the meta-graph's cost factors on their own).
#include "layout/dual_loops.h"

#include "geodesy/stvd_meta_graph.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "layout/cross_field.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <utility>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

constexpr double kDeg = 180 / M_PI;

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 sub3(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double norm3(const Vec3& a) { return std::sqrt(dot3(a, a)); }

/// A cross field with one direction along @p dir (evaluated at each triangle's centroid) and
/// period jumps from rounding each link's residual: exact, and independent of the solver.
CrossField analyticField(const TriangleMeshDomain& d, const std::function<Vec3(const Vec3&)>& dir)
{
    CrossField f;
    f.theta.resize(d.sampleCount());
    f.periodJump.resize(d.linkCount());
    f.constraint.assign(d.sampleCount(), CrossConstraint::Free);
    f.target.assign(d.sampleCount(), 0);
    f.alignTurns.assign(d.sampleCount(), 0);
    f.gaugeFixed.assign(d.sampleCount(), 0);
    f.treeLink.assign(d.linkCount(), 0);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) f.theta[s] = angleInFrame(d.frame(s), dir(d.frame(s).origin));
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const DomainLink& k = d.link(l);
        f.periodJump[l] = int(std::lround((f.theta[k.b] - f.theta[k.a] - k.transport) / (M_PI / 2)));
    }
    return f;
}

Vec3 circleTangent(const Vec3& p)
{
    const double r = std::hypot(p[0], p[1]);
    return {-p[1] / r, p[0] / r, 0};
}

/// Tangent of the tube circle (meridian) of a torus of centre-line radius R about z.
Vec3 meridianTangent(const Vec3& p, double R)
{
    const double u = std::atan2(p[1], p[0]);
    const double v = std::atan2(p[2], std::hypot(p[0], p[1]) - R);
    return {-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v)};
}

/// Largest angle (degrees) between a loop's edges and a line field evaluated at their midpoints.
double maxDeviationDeg(const DualLoop& loop, const std::function<Vec3(const Vec3&)>& dir)
{
    double worst = 0;
    const std::size_t n = loop.vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 a = loop.vertices[i].position, b = loop.vertices[(i + 1) % n].position;
        const Vec3 e = sub3(b, a);
        const Vec3 mid{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
        const double c = std::min(1.0, std::abs(dot3(e, dir(mid))) / norm3(e));
        worst = std::max(worst, std::acos(c) * kDeg);
    }
    return worst;
}

/// Undirected edges of a mesh, to check loops against the input connectivity.
std::set<std::pair<std::uint32_t, std::uint32_t>> edgesOf(const io::RawGeometry& g)
{
    std::set<std::pair<std::uint32_t, std::uint32_t>> e;
    for (std::size_t f = 0; f < g.faceCount(); ++f)
        for (std::uint32_t k = 0; k < g.faceDegree(f); ++k) {
            const std::uint32_t a = g.faceBegin(f)[k], b = g.faceBegin(f)[(k + 1) % g.faceDegree(f)];
            e.emplace(std::min(a, b), std::max(a, b));
        }
    return e;
}

void expectClosedOnMesh(const DualLoop& loop, const std::set<std::pair<std::uint32_t, std::uint32_t>>& edges,
                        const TriangleMeshDomain& d)
{
    const std::size_t n = loop.vertices.size();
    ASSERT_GE(n, 3u);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t a = d.cellVertex(loop.vertices[i].cell);
        const std::uint32_t b = d.cellVertex(loop.vertices[(i + 1) % n].cell);
        EXPECT_TRUE(edges.count({std::min(a, b), std::max(a, b)})) << "loop step " << i << " is no mesh edge";
    }
}

/// The M4 vertex over @p cell whose direction is sheet @p sheet of its first incident triangle.
std::uint32_t startVertex(const DualLoopBuilder& b, const TriangleMeshDomain& d, std::uint32_t cell, int sheet)
{
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        if (c[0] == cell || c[1] == cell || c[2] == cell) return b.m4Vertex(cell, s, sheet);
    }
    return kNoIndex;
}

} // namespace

TEST(DualLoops, CylinderLoopIsTheCircleThroughTheStart)
{
    const std::uint32_t nu = 48, nh = 16;
    const io::RawGeometry g = test::makeCylinder(1.0, 2.0, nu, nh);
    const TriangleMeshDomain d(g);
    const CrossField f = analyticField(d, circleTangent);
    const DualLoopBuilder b(d, f);
    const auto edges = edgesOf(g);
    const double circle = 2 * M_PI;
    for (std::uint32_t j : {3u, 8u, 13u})
        for (std::uint32_t i : {0u, 17u, 40u})
            for (int sheet : {0, 2}) {
                SCOPED_TRACE("start (" + std::to_string(i) + ", " + std::to_string(j) + ") sheet " + std::to_string(sheet));
                const std::uint32_t cell = j * nu + i; // vertex index = cell index here
                const DualLoop loop = b.build(startVertex(b, d, cell, sheet));
                ASSERT_TRUE(loop.found);
                EXPECT_NEAR(loop.length, circle, 0.03 * circle);
                EXPECT_LT(maxDeviationDeg(loop, circleTangent), 10.0);
                double dz = 0;
                for (const auto& v : loop.vertices) dz = std::max(dz, std::abs(v.position[2] - g.positions[cell][2]));
                EXPECT_LT(dz, 0.5 * 2.0 / nh); // the circle through the start
                EXPECT_EQ(b.selfCrossingsOnM2(loop), 0);
                expectClosedOnMesh(loop, edges, d);
                EXPECT_NEAR(loop.cost, circle, 0.03 * circle); // aligned: c_α ≈ length
            }
    // Along the axis (sheet 1) no admissible closed loop exists (the sector constraint has
    // teeth); the tube is open, so the fronts reach both ends: a boundary-to-boundary curve
    // along the axis, the full height (thesis 5.3).
    const DualLoop axis = b.build(startVertex(b, d, 8 * nu, 1));
    ASSERT_TRUE(axis.found);
    EXPECT_TRUE(axis.open);
    EXPECT_NEAR(axis.length, 2.0, 1e-9);
    EXPECT_TRUE(d.cell(axis.vertices.front().cell).boundary);
    EXPECT_TRUE(d.cell(axis.vertices.back().cell).boundary);
}

TEST(DualLoops, JitteredCylinderLoopFollowsTheCircle)
{
    // Vertices moved along the surface by up to 30% of the spacing in both directions: mesh
    // edges now zigzag (single edges deviate up to ~35° from the circles), but the loop, read
    // over chords of four edges, must stay within 10° of the circle direction and its length
    // within 5% of 2π.
    const std::uint32_t nu = 48, nh = 16;
    io::RawGeometry g = test::makeCylinder(1.0, 2.0, nu, nh);
    std::uint32_t seed = 12345;
    auto jitter = [&seed] {
        seed = seed * 1103515245u + 12345u;
        return 0.3 * (((seed >> 8) & 0xffff) / 65535.0 * 2 - 1);
    };
    for (std::uint32_t j = 1; j < nh; ++j)
        for (std::uint32_t i = 0; i < nu; ++i) {
            auto& p = g.positions[j * nu + i];
            const double a = std::atan2(p[1], p[0]) + jitter() * 2 * M_PI / nu;
            p = {std::cos(a), std::sin(a), p[2] + jitter() * 2.0 / nh};
        }
    const TriangleMeshDomain d(g);
    const CrossField f = analyticField(d, circleTangent);
    const DualLoopBuilder b(d, f);
    for (std::uint32_t j : {4u, 8u, 12u})
        for (std::uint32_t i : {0u, 20u}) {
            SCOPED_TRACE("start (" + std::to_string(i) + ", " + std::to_string(j) + ")");
            const std::uint32_t cell = j * nu + i;
            const DualLoop loop = b.build(startVertex(b, d, cell, 0));
            ASSERT_TRUE(loop.found);
            EXPECT_NEAR(loop.length, 2 * M_PI, 0.05 * 2 * M_PI);
            const std::size_t n = loop.vertices.size();
            double chordDev = 0, dz = 0;
            for (std::size_t k = 0; k < n; ++k) {
                const Vec3 a = loop.vertices[k].position, c = loop.vertices[(k + 4) % n].position;
                const Vec3 e = sub3(c, a);
                const Vec3 t = circleTangent({(a[0] + c[0]) / 2, (a[1] + c[1]) / 2, 0});
                chordDev = std::max(chordDev, std::acos(std::min(1.0, std::abs(dot3(e, t)) / norm3(e))) * kDeg);
                dz = std::max(dz, std::abs(a[2] - g.positions[cell][2]));
            }
            EXPECT_LT(chordDev, 10.0);
            EXPECT_LT(dz, 2.0 / nh); // within a row spacing of the circle through the start
            EXPECT_EQ(b.selfCrossingsOnM2(loop), 0);
        }
}

TEST(DualLoops, TorusLoopsAreMeridiansAndEquators)
{
    const double R = 1.0, r = 0.35;
    const std::uint32_t nu = 48, nv = 24;
    const io::RawGeometry g = io::makeTorus(R, r, nu, nv);
    const TriangleMeshDomain d(g);
    auto meridian = [R](const Vec3& p) { return meridianTangent(p, R); };
    const CrossField f = analyticField(d, meridian);
    const DualLoopBuilder b(d, f);
    const auto edges = edgesOf(g);
    for (std::uint32_t i : {0u, 13u, 30u})
        for (std::uint32_t j : {0u, 7u, 12u, 19u}) {
            SCOPED_TRACE("start (" + std::to_string(i) + ", " + std::to_string(j) + ")");
            const std::uint32_t cell = i * nv + j;
            const DualLoop loop = b.build(startVertex(b, d, cell, 0));
            ASSERT_TRUE(loop.found);
            EXPECT_NEAR(loop.length, 2 * M_PI * r, 0.03 * 2 * M_PI * r);
            EXPECT_LT(maxDeviationDeg(loop, meridian), 10.0);
            for (const auto& v : loop.vertices) EXPECT_EQ(v.cell / nv, i); // stays in its tube circle
            expectClosedOnMesh(loop, edges, d);
        }
    // The other sheet follows parallels; through the outer and inner equator they are geodesics.
    for (std::uint32_t j : {0u, nv / 2}) {
        const DualLoop loop = b.build(startVertex(b, d, 5 * nv + j, 1));
        ASSERT_TRUE(loop.found);
        const double expect = 2 * M_PI * (j == 0 ? R + r : R - r);
        EXPECT_NEAR(loop.length, expect, 0.03 * expect);
        EXPECT_EQ(b.selfCrossingsOnM2(loop), 0);
    }
}

namespace {

struct CubeSetup {
    static constexpr int n = 8;
    CubeSetup() : geom(test::makeCube(n)), domain(geom)
    {
        CrossFieldOptions o;
        o.featureAngleDeg = 45;
        field = computeCrossField(domain, o);
        report = findSingularities(domain, field, o);
    }
    /// Cell of the cube vertex at grid position (x, y, z) ∈ [0, n]³.
    std::uint32_t cellAt(int x, int y, int z) const
    {
        const Vec3 p{2.0 * x / n - 1, 2.0 * y / n - 1, 2.0 * z / n - 1};
        for (std::uint32_t c = 0; c < domain.cellCount(); ++c)
            if (norm3(sub3(domain.cell(c).position, p)) < 1e-9) return c;
        return kNoIndex;
    }
    io::RawGeometry geom;
    TriangleMeshDomain domain;
    CrossField field;
    SingularityReport report;
};

/// Regions of the base mesh cut by loops: faces flood-filled across edges no loop runs along.
std::vector<std::uint32_t> regions(const io::RawGeometry& g, const std::vector<DualLoop>& loops,
                                   const TriangleMeshDomain& d, std::uint32_t& count)
{
    std::set<std::pair<std::uint32_t, std::uint32_t>> cut;
    for (const DualLoop& l : loops)
        for (std::size_t i = 0; i < l.vertices.size(); ++i) {
            const std::uint32_t a = d.cellVertex(l.vertices[i].cell);
            const std::uint32_t b = d.cellVertex(l.vertices[(i + 1) % l.vertices.size()].cell);
            cut.emplace(std::min(a, b), std::max(a, b));
        }
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> edgeFaces;
    for (std::uint32_t f = 0; f < g.faceCount(); ++f)
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = g.faceBegin(f)[k], b = g.faceBegin(f)[(k + 1) % 3];
            edgeFaces[{std::min(a, b), std::max(a, b)}].push_back(f);
        }
    std::vector<std::uint32_t> region(g.faceCount(), kNoIndex);
    count = 0;
    for (std::uint32_t seed = 0; seed < g.faceCount(); ++seed) {
        if (region[seed] != kNoIndex) continue;
        std::vector<std::uint32_t> q{seed};
        region[seed] = count;
        for (std::size_t h = 0; h < q.size(); ++h)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = g.faceBegin(q[h])[k], b = g.faceBegin(q[h])[(k + 1) % 3];
                const auto key = std::make_pair(std::min(a, b), std::max(a, b));
                if (cut.count(key)) continue;
                for (std::uint32_t o : edgeFaces[key])
                    if (region[o] == kNoIndex) {
                        region[o] = count;
                        q.push_back(o);
                    }
            }
        ++count;
    }
    return region;
}

} // namespace

TEST(DualLoops, CubeBeltsAreSimpleOnM2AndSeparateTheCorners)
{
    const CubeSetup c;
    ASSERT_EQ(c.report.nodes.size(), 8u);
    DualLoopBuilder b(c.domain, c.field);
    const auto edges = edgesOf(c.geom);
    const int h = CubeSetup::n / 2;
    // Starts at the centres of three faces; the sheet whose direction is the one wanted.
    struct Start {
        std::uint32_t cell;
        Vec3 dir;
        int zeroAxis; // the belt lies in the plane where this coordinate is 0
    };
    const Start starts[] = {{c.cellAt(h, h, CubeSetup::n), {1, 0, 0}, 1},
                            {c.cellAt(h, h, CubeSetup::n), {0, 1, 0}, 0},
                            {c.cellAt(CubeSetup::n, h, h), {0, 1, 0}, 2}};
    for (const Start& s : starts) {
        // Pick the M4 vertex whose lifted direction is s.dir.
        std::uint32_t start = kNoIndex;
        for (std::uint32_t smp = 0; smp < c.domain.sampleCount() && start == kNoIndex; ++smp) {
            const auto cc = c.domain.sampleCells(smp);
            if (cc[0] != s.cell && cc[1] != s.cell && cc[2] != s.cell) continue;
            for (int sheet = 0; sheet < 4; ++sheet)
                if (dot3(b.m4().direction(b.m4().liftedSample(smp, sheet)), s.dir) > 0.9)
                    start = b.m4Vertex(s.cell, smp, sheet);
        }
        ASSERT_NE(start, kNoIndex);
        const DualLoop loop = b.build(start);
        ASSERT_TRUE(loop.found);
        EXPECT_NEAR(loop.length, 8.0, 1e-9); // the belt: four sides of length 2
        EXPECT_NEAR(loop.cost, 8.0, 0.02 * 8);
        for (const auto& v : loop.vertices) EXPECT_NEAR(v.position[std::size_t(s.zeroAxis)], 0, 1e-12);
        expectClosedOnMesh(loop, edges, c.domain);
        // Simple on M2 in the strong sense: no M2 vertex twice.
        std::set<std::uint32_t> m2;
        for (const auto& v : loop.vertices) m2.insert(v.m2Vertex);
        EXPECT_EQ(m2.size(), loop.vertices.size());
        EXPECT_EQ(b.selfCrossingsOnM2(loop), 0);
        for (const DualLoop& a : b.accepted()) {
            // Belts meet on the cube but on different sheets of M2: no crossing there.
            EXPECT_EQ(b.crossingsOnM2(a, loop), 0);
            int meet = 0;
            for (const auto& v : loop.vertices)
                for (const auto& w : a.vertices) meet += v.cell == w.cell;
            EXPECT_EQ(meet, 2);
        }
        b.accept(loop);
    }
    // Three belts cut the cube into eight octants, one corner singularity in each (D3, D4).
    std::uint32_t count = 0;
    const std::vector<std::uint32_t> region = regions(c.geom, b.accepted(), c.domain, count);
    EXPECT_EQ(count, 8u);
    std::set<std::uint32_t> seen;
    for (const Singularity& s : c.report.nodes) {
        for (std::uint32_t f = 0; f < c.geom.faceCount(); ++f) {
            const std::uint32_t* fc = c.geom.faceBegin(f);
            if (fc[0] == c.domain.cellVertex(s.cell) || fc[1] == c.domain.cellVertex(s.cell) ||
                fc[2] == c.domain.cellVertex(s.cell)) {
                seen.insert(region[f]);
                break;
            }
        }
    }
    EXPECT_EQ(seen.size(), 8u);
}

namespace {

/// Cylinder vertex (i, j) of makeCylinder: j·nu + i.
struct Wavy {
    static constexpr std::uint32_t nu = 48, nh = 24;
    Wavy() : geom(test::makeCylinder(1.0, 2.0, nu, nh)), domain(geom), field(analyticField(domain, circleTangent))
    {
        for (std::uint32_t i = 0; i < nu; ++i) row[i] = int(std::lround(12 + 4 * std::sin(2 * M_PI * i / nu)));
    }
    /// A staircase along mesh edges through rows row[i]: horizontal, diagonal and vertical steps.
    std::vector<std::uint32_t> cells() const
    {
        std::vector<std::uint32_t> out;
        for (std::uint32_t i = 0; i < nu; ++i) {
            int j = row[i];
            out.push_back(std::uint32_t(j) * nu + i);
            const int jt = row[(i + 1) % nu];
            while (j > jt) out.push_back(std::uint32_t(--j) * nu + i);
            while (j + 1 < jt) out.push_back(std::uint32_t(++j) * nu + i);
            // then a horizontal (jt == j) or diagonal (jt == j + 1) step to column i + 1
        }
        return out;
    }
    /// Rows the staircase occupies in column i.
    std::pair<int, int> span(std::uint32_t i) const
    {
        const int a = row[i], b = row[(i + 1) % nu];
        return {std::min(a, b + (b > a ? -1 : 0)), std::max(a, b > a ? b - 1 : a)};
    }
    io::RawGeometry geom;
    TriangleMeshDomain domain;
    CrossField field;
    int row[nu];
};

/// +1 if every loop vertex lies on or above the staircase, −1 if on or below, 0 if both sides
/// are visited (the loop crosses it), in unrolled (column, row) coordinates.
int sideOfStaircase(const DualLoop& loop, const Wavy& w)
{
    bool above = false, below = false;
    for (const auto& v : loop.vertices) {
        const std::uint32_t i = v.cell % Wavy::nu;
        const int j = int(v.cell / Wavy::nu);
        const auto [lo, hi] = w.span(i);
        above = above || j > hi;
        below = below || j < lo;
    }
    return above && below ? 0 : (above ? 1 : -1);
}

} // namespace

TEST(DualLoops, LoopsNeverCrossAcceptedLoopsOnM2)
{
    const Wavy w;
    const std::vector<std::uint32_t> wave = w.cells();
    const std::uint32_t startCell = 14 * Wavy::nu; // column 0, two rows above the wave there
    for (int sheet : {0, 2}) {
        SCOPED_TRACE("sheet " + std::to_string(sheet));
        for (bool forbid : {false, true}) {
            DualLoopOptions o;
            o.forbidCrossings = forbid;
            DualLoopBuilder b(w.domain, w.field, o);
            const DualLoop wavy = b.liftCycle(startVertex(b, w.domain, wave[0], 0), wave);
            ASSERT_TRUE(wavy.found);
            EXPECT_EQ(b.selfCrossingsOnM2(wavy), 0);
            b.accept(wavy);
            const DualLoop loop = b.build(startVertex(b, w.domain, startCell, sheet));
            ASSERT_TRUE(loop.found);
            if (!forbid) {
                // The circle through the start is cheapest and crosses the wave twice.
                EXPECT_EQ(sideOfStaircase(loop, w), 0);
                EXPECT_EQ(b.crossingsOnM2(wavy, loop), 2);
                EXPECT_NEAR(loop.length, 2 * M_PI, 0.03 * 2 * M_PI);
            } else {
                EXPECT_EQ(sideOfStaircase(loop, w), 1); // stays above, touching at most
                EXPECT_EQ(b.crossingsOnM2(wavy, loop), 0);
                EXPECT_EQ(b.crossingsOnM2(loop, wavy), 0);
                EXPECT_EQ(b.selfCrossingsOnM2(loop), 0);
                // The whisker flags kept the propagation itself from crossing: its cheapest
                // closing was valid, the final M2 checks had nothing to reject.
                EXPECT_EQ(loop.closingsTried, 1);
                EXPECT_GT(loop.cost, 2 * M_PI); // the detour costs
            }
        }
    }
}

TEST(DualLoops, InvalidOptionsAreInputErrors)
{
    const TriangleMeshDomain d(test::makeCube(2));
    const CrossField f = computeCrossField(d);
    for (auto bad : {std::function<void(DualLoopOptions&)>([](DualLoopOptions& o) { o.alpha = 0.5; }),
                     std::function<void(DualLoopOptions&)>([](DualLoopOptions& o) { o.k = 0; }),
                     std::function<void(DualLoopOptions&)>([](DualLoopOptions& o) { o.maxDeviationDeg = 90; }),
                     std::function<void(DualLoopOptions&)>([](DualLoopOptions& o) { o.alongLoopCostFactor = 0.5; })}) {
        DualLoopOptions o;
        bad(o);
        EXPECT_THROW(DualLoopBuilder(d, f, o), InputError);
    }
}

namespace {

/// Builds loops from spread-out starts, accepting each, and checks the arrangement: every loop
/// closed on the mesh, simple on M4, free of branch points and self-crossings on M2, and no two
/// loops crossing on M2 in either order.
void buildArrangement(const io::RawGeometry& g, const TriangleMeshDomain& d, const CrossField& f,
                      std::size_t wanted, std::size_t stride)
{
    DualLoopBuilder b(d, f);
    const auto edges = edgesOf(g);
    std::size_t tried = 0, rescued = 0;
    for (std::uint32_t cell = 0; cell < d.cellCount() && b.accepted().size() < wanted; cell += std::uint32_t(stride))
        for (int sheet : {0, 1}) {
            const std::uint32_t start = startVertex(b, d, cell, sheet);
            if (start == kNoIndex || b.isBranchPoint(start)) continue;
            ++tried;
            const DualLoop loop = b.build(start);
            if (!loop.found) continue;
            SCOPED_TRACE("loop " + std::to_string(b.accepted().size()) + " from cell " + std::to_string(cell));
            expectClosedOnMesh(loop, edges, d);
            std::set<std::uint32_t> m4;
            for (const auto& v : loop.vertices) {
                m4.insert(v.m4Vertex);
                EXPECT_FALSE(b.isBranchPoint(v.m4Vertex));
            }
            EXPECT_EQ(m4.size(), loop.vertices.size());
            EXPECT_EQ(b.selfCrossingsOnM2(loop), 0);
            for (const DualLoop& a : b.accepted()) {
                EXPECT_EQ(b.crossingsOnM2(a, loop), 0);
                EXPECT_EQ(b.crossingsOnM2(loop, a), 0);
            }
            rescued += loop.closingsTried > 1;
            b.accept(loop);
            std::cout << "  loop " << b.accepted().size() << ": " << loop.vertices.size() << " vertices, c_alpha "
                      << loop.cost << ", length " << loop.length << ", closings tried " << loop.closingsTried
                      << ", reconnections " << loop.reconnections << ", lassos " << loop.lassosRemoved << "\n";
        }
    EXPECT_EQ(b.accepted().size(), wanted) << "after " << tried << " starts";
    // The whisker flags, not the final M2 checks, keep loops apart: with the flags disabled,
    // 3 of the 8 sphere loops had their cheapest closings rejected (crossings), with them none.
    EXPECT_LE(rescued, 1u);
}

} // namespace

TEST(DualLoops, SphereArrangementIsM2Simple)
{
    const io::RawGeometry g = io::makeSphere(1.0, 32, 16);
    const TriangleMeshDomain d(g);
    CrossField f = computeCrossField(d);
    findSingularities(d, f);
    buildArrangement(g, d, f, 8, 37);
}

TEST(DualLoops, SharedModelArrangementIsM2Simple)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const io::RawGeometry g = io::read(dir + "/clean/eight.off");
    const TriangleMeshDomain d(g);
    CrossField f = computeCrossField(d);
    findSingularities(d, f);
    buildArrangement(g, d, f, 8, 23);
}

TEST(DualLoops, CutAndReconnectRemovesASelfCrossingOnM2)
{
    // A torus whose field turns by two quarter turns across one meridian ring (M4 → M2 is then
    // unbranched but each trip round the long way swaps deck sheets): a cycle that goes round
    // twice, on rows j0 and j0 + 1, lifts to a closed M4 cycle whose M2 image crosses itself
    // once, at vertex (nu − 1, j0).
    const double R = 1.0;
    const std::uint32_t nu = 32, nv = 16, j0 = 4;
    const io::RawGeometry g = io::makeTorus(R, 0.35, nu, nv);
    const TriangleMeshDomain d(g);
    CrossField f = analyticField(d, [](const Vec3& p) { return circleTangent(p); });
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const DomainLink& k = d.link(l);
        if (k.cells[0] / nv != 0 || k.cells[1] / nv != 0) continue;
        const Vec3& p = d.frame(k.a).origin;
        f.periodJump[l] += std::atan2(p[1], p[0]) > 0 ? 2 : -2;
    }
    const DualLoopBuilder b(d, f);
    std::vector<std::uint32_t> cells;
    for (std::uint32_t i = 0; i < nu; ++i) cells.push_back(i * nv + j0);
    for (std::uint32_t i = 0; i < nu; ++i) cells.push_back(i * nv + j0 + 1);
    cells.push_back((nu - 1) * nv + j0);
    const DualLoop twice = b.liftCycle(startVertex(b, d, cells[0], 0), cells);
    ASSERT_TRUE(twice.found);
    EXPECT_NE(twice.vertices[nu - 1].m4Vertex, twice.vertices.back().m4Vertex); // deck pair
    EXPECT_EQ(twice.vertices[nu - 1].m2Vertex, twice.vertices.back().m2Vertex);
    ASSERT_EQ(b.selfCrossingsOnM2(twice), 1);

    const DualLoop fixed = b.repairOnM2(twice);
    ASSERT_TRUE(fixed.found);
    EXPECT_EQ(fixed.reconnections, 1);
    EXPECT_EQ(b.selfCrossingsOnM2(fixed), 0);
    EXPECT_EQ(fixed.vertices.size(), twice.vertices.size());
    EXPECT_NEAR(fixed.length, twice.length, 1e-12);
    // Same edges on the surface, only traversed differently.
    auto edgeMultiset = [&](const DualLoop& l) {
        std::multiset<std::pair<std::uint32_t, std::uint32_t>> e;
        for (std::size_t i = 0; i < l.vertices.size(); ++i) {
            const std::uint32_t a = l.vertices[i].cell, c = l.vertices[(i + 1) % l.vertices.size()].cell;
            e.emplace(std::min(a, c), std::max(a, c));
        }
        return e;
    };
    EXPECT_EQ(edgeMultiset(fixed), edgeMultiset(twice));
    expectClosedOnMesh(fixed, edgesOf(g), d);
}

TEST(DualLoops, AlongLoopCostFactorKeepsLoopsOffAcceptedOnes)
{
    // Meridian field on a torus; the accepted loop A runs down column 0 over rows 0..5, then
    // on column 1 round the rest of the tube. The cheapest loop through (0, 12) is the column 0
    // meridian, which runs along A over its five edges in column 0 (a thin strip between the
    // two there). With steps along A five times dearer it steps aside (to column nu − 1) and
    // shares no edge with A; its plain c_α grows by the detour, and its cost stays below what
    // the meridian would cost with the factor, i.e. the factor, not a tie, moved it.
    const double R = 1.0;
    const std::uint32_t nu = 48, nv = 24;
    const io::RawGeometry g = io::makeTorus(R, 0.35, nu, nv);
    const TriangleMeshDomain d(g);
    auto meridian = [R](const Vec3& p) { return meridianTangent(p, R); };
    const CrossField f = analyticField(d, meridian);
    auto cell = [](std::uint32_t i, std::uint32_t j) { return i * nv + j % nv; };
    std::vector<std::uint32_t> along;
    for (std::uint32_t j = 0; j <= 5; ++j) along.push_back(cell(0, j));
    for (std::uint32_t j = 6; j <= nv; ++j) along.push_back(cell(1, j));
    auto run = [&](double factor) {
        DualLoopOptions o;
        o.alpha = 10; // detours of a column cost little enough for the factor to pay them off
        o.alongLoopCostFactor = factor;
        DualLoopBuilder b(d, f, o);
        const DualLoop a = b.liftCycle(startVertex(b, d, along[0], 0), along);
        EXPECT_TRUE(a.found);
        b.accept(a);
        DualLoop loop = b.build(startVertex(b, d, cell(0, 12), 0));
        EXPECT_TRUE(loop.found);
        EXPECT_EQ(b.crossingsOnM2(a, loop), 0);
        EXPECT_EQ(b.selfCrossingsOnM2(loop), 0);
        EXPECT_EQ(loop.sharedEdges, b.sharedEdges(loop));
        expectClosedOnMesh(loop, edgesOf(g), d);
        return loop;
    };
    const DualLoop plain = run(1), apart = run(5);
    ASSERT_TRUE(plain.found);
    ASSERT_TRUE(apart.found);
    EXPECT_EQ(plain.sharedEdges, 5);
    for (const auto& v : plain.vertices) EXPECT_EQ(v.cell / nv, 0u);
    EXPECT_DOUBLE_EQ(plain.cost, plain.alphaCost);
    EXPECT_EQ(apart.sharedEdges, 0);
    std::set<std::uint32_t> columns;
    for (const auto& v : apart.vertices) columns.insert(v.cell / nv);
    EXPECT_EQ(columns, (std::set<std::uint32_t>{0, nu - 1}));
    EXPECT_GT(apart.alphaCost, plain.alphaCost);
    EXPECT_DOUBLE_EQ(apart.cost, apart.alphaCost); // no step along A left
    // The meridian under factor 5: its length along A counted five times.
    double sharedLength = 0;
    for (std::uint32_t j = 0; j < 5; ++j) sharedLength += norm3(sub3(d.cell(cell(0, j + 1)).position, d.cell(cell(0, j)).position));
    EXPECT_LT(apart.cost, plain.alphaCost + 4 * sharedLength * 0.9);
    // Accepted loops the new one does not touch change nothing: a meridian far away is the same
    // loop with and without the factor.
    const DualLoop farPlain = [&] {
        DualLoopOptions o;
        o.alpha = 10;
        o.alongLoopCostFactor = 1;
        DualLoopBuilder b(d, f, o);
        b.accept(b.liftCycle(startVertex(b, d, along[0], 0), along));
        return b.build(startVertex(b, d, cell(20, 3), 0));
    }();
    const DualLoop farApart = [&] {
        DualLoopOptions o;
        o.alpha = 10;
        o.alongLoopCostFactor = 5;
        DualLoopBuilder b(d, f, o);
        b.accept(b.liftCycle(startVertex(b, d, along[0], 0), along));
        return b.build(startVertex(b, d, cell(20, 3), 0));
    }();
    ASSERT_TRUE(farPlain.found);
    ASSERT_TRUE(farApart.found);
    EXPECT_EQ(farApart.cost, farPlain.cost);
    EXPECT_EQ(farApart.vertices.size(), farPlain.vertices.size());
}

TEST(DualLoops, MetaGraphCostFactorsScaleSteps)
{
    // The hook on its own, on a cylinder under the Euclidean norm: factor 2 everywhere doubles
    // every distance exactly; factor 4 on the edges of one ring makes the front leave the ring;
    // a one-edge meta-edge takes its edge's factor, a longer one the length-weighted mean.
    const std::uint32_t nu = 32, nh = 8;
    const io::RawGeometry g = test::makeCylinder(1.0, 1.0, nu, nh);
    const geodesy::SurfaceMesh mesh(g);
    const geodesy::StandardNorm norm(mesh);
    geodesy::StvdMetaGraph graph(norm, 3);
    const std::uint32_t src = 4 * nu, dst = 4 * nu + nu / 4; // ring j = 4, a quarter turn apart
    const geodesy::MetaGraphResult d0 = graph.distance({src});
    graph.setMeshEdgeCostFactors(std::vector<double>(mesh.edgeCount(), 2.0));
    const geodesy::MetaGraphResult d2 = graph.distance({src});
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) EXPECT_EQ(d2.distance[v], 2 * d0.distance[v]);
    std::vector<double> ring(mesh.edgeCount(), 1.0);
    for (std::uint32_t i = 0; i < nu; ++i) {
        const std::uint32_t s = mesh.findSlot(4 * nu + i, 4 * nu + (i + 1) % nu);
        ASSERT_NE(s, geodesy::kNone);
        ring[mesh.slotEdge(s)] = 4.0;
    }
    graph.setMeshEdgeCostFactors(ring);
    const geodesy::MetaGraphResult d4 = graph.distance({src});
    EXPECT_GT(d4.distance[dst], d0.distance[dst] * 1.01);
    EXPECT_LT(d4.distance[dst], d0.distance[dst] * 2); // off the ring, not along it four times
    std::size_t onRing = 0, offRing = 0;
    for (std::uint32_t v = dst; v != src;) {
        const std::uint32_t e = d4.predecessorMetaEdge[v];
        for (const std::uint32_t* s = graph.chainBegin(e); s != graph.chainEnd(e); ++s)
            (ring[mesh.slotEdge(*s)] > 1 ? onRing : offRing)++;
        v = graph.origin(e);
    }
    EXPECT_EQ(onRing, 0u);
    EXPECT_GT(offRing, 0u);
    for (std::uint32_t e = 0; e < graph.metaEdgeCount(); ++e) {
        double len = 0, marked = 0;
        std::uint32_t x = graph.origin(e);
        for (const std::uint32_t* s = graph.chainBegin(e); s != graph.chainEnd(e); ++s) {
            const double l = norm3(sub3(mesh.position(mesh.slotTarget(*s)), mesh.position(x)));
            len += l;
            marked += ring[mesh.slotEdge(*s)] > 1 ? l : 0;
            x = mesh.slotTarget(*s);
        }
        ASSERT_NEAR(graph.costFactor(e), 1 + 3 * marked / len, 1e-6);
        ASSERT_NEAR(graph.cost(e), graph.weight(e) * graph.costFactor(e), 1e-12);
    }
    graph.clearCostFactors();
    EXPECT_EQ(graph.distance({src}).distance[dst], d0.distance[dst]);
    // Bad factors are input errors.
    EXPECT_THROW(graph.setMeshEdgeCostFactors(std::vector<double>(3, 1.0)), InputError);
    std::vector<double> bad(mesh.edgeCount(), 1.0);
    bad[7] = 0;
    EXPECT_THROW(graph.setMeshEdgeCostFactors(bad), InputError);
    bad[7] = std::numeric_limits<double>::infinity();
    EXPECT_THROW(graph.setMeshEdgeCostFactors(bad), InputError);
}

TEST(DualLoops, MetaGraphShortcutsKeepTheResults)
{
    // What the loop builder relies on for speed: the list of allowed meta-edges, a propagation
    // stopped by its settle hook, and cost factors updated only where they changed all give
    // exactly what the plain full computation gives.
    const std::uint32_t nu = 32, nh = 8;
    const io::RawGeometry g = test::makeCylinder(1.0, 1.0, nu, nh);
    const geodesy::SurfaceMesh mesh(g);
    const geodesy::StandardNorm norm(mesh);
    geodesy::StvdMetaGraph graph(norm, 3);
    const std::uint32_t src = 4 * nu;
    for (std::uint32_t e = 0; e < graph.metaEdgeCount(); e += 3) graph.setForbidden(e, true);
    const geodesy::MetaGraphResult scanned = graph.distance({src});
    graph.listAllowed();
    const geodesy::MetaGraphResult listed = graph.distance({src});
    EXPECT_EQ(listed.distance, scanned.distance);
    EXPECT_EQ(listed.predecessorMetaEdge, scanned.predecessorMetaEdge);
    graph.setForbidden(1, true); // drops the list: back to scanning, and the new edge counts
    const geodesy::MetaGraphResult again = graph.distance({src});
    graph.listAllowed();
    EXPECT_EQ(graph.distance({src}).distance, again.distance);

    // === Stopped after 40 vertices: those settled first, with their final values.
    geodesy::MetaGraphQuery q;
    std::vector<std::uint32_t> order;
    q.settled = [&](std::uint32_t v, double d, std::uint32_t pred, geodesy::VertexFlags) {
        EXPECT_EQ(d, again.distance[v]);
        EXPECT_EQ(pred, again.predecessorMetaEdge[v]);
        order.push_back(v);
        return order.size() == 40;
    };
    graph.distance({src}, q);
    ASSERT_EQ(order.size(), 40u);
    for (std::size_t i = 1; i < order.size(); ++i) EXPECT_LE(again.distance[order[i - 1]], again.distance[order[i]]);

    // === Factors changed on a few edges after a first set: as if set on a fresh graph.
    std::vector<double> first(mesh.edgeCount(), 1.0), second;
    for (std::uint32_t i = 0; i < mesh.edgeCount(); i += 5) first[i] = 3.0;
    second = first;
    for (std::uint32_t i = 0; i < mesh.edgeCount(); i += 7) second[i] = 2.0;
    graph.setMeshEdgeCostFactors(first);
    graph.setMeshEdgeCostFactors(second);
    geodesy::StvdMetaGraph fresh(norm, 3);
    fresh.setMeshEdgeCostFactors(second);
    for (std::uint32_t e = 0; e < graph.metaEdgeCount(); ++e) ASSERT_EQ(graph.costFactor(e), fresh.costFactor(e));
}
