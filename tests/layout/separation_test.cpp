// SPDX-License-Identifier: MPL-2.0
/// @file separation_test.cpp
/// @brief Separation indicators and heuristic I on the cube: a belt in the plane x_k = 0 cuts
/// exactly the indicators between corners on opposite sides (by geometry, the sign of x_k), three
/// belts cut all 28, and a hand-made indicator crossing a belt twice on one M4 pre-image is
/// not cut. Heuristic II's homotopy classes on a torus (winding numbers: the classes of a pair,
/// relative to its shortest path, and of the self-pairs generate the fundamental group) and on
/// the genus-2 eight.off (Z/2 independence by face 2-colouring, independent of the tree–cotree
/// the construction uses); a meridian that cuts a pair's shortest path but not the connection
/// around the handle; the layout on eight.off reaching disc regions without post-validation.
#include "layout/separation.h"

#include "io/read.h"
#include "io/synthetic.h"
#include "layout/cross_field.h"
#include "layout/dual_loop_layout.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <set>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

constexpr int kN = 8;

struct Cube {
    Cube() : domain(test::makeCube(kN))
    {
        CrossFieldOptions o;
        o.featureAngleDeg = 45;
        field = computeCrossField(domain, o);
        report = findSingularities(domain, field, o);
    }
    std::uint32_t cellAt(double x, double y, double z) const
    {
        for (std::uint32_t c = 0; c < domain.cellCount(); ++c) {
            const Vec3& p = domain.cell(c).position;
            if (std::abs(p[0] - x) + std::abs(p[1] - y) + std::abs(p[2] - z) < 1e-9) return c;
        }
        return kNoIndex;
    }
    /// The belt in the plane x_axis = 0 through the centre of face +z (axis 0, 1) or +x (axis 2).
    DualLoop belt(const DualLoopBuilder& b, int axis) const
    {
        const std::uint32_t cell = axis == 2 ? cellAt(1, 0, 0) : cellAt(0, 0, 1);
        Vec3 dir{0, 0, 0};
        dir[axis == 2 ? 1 : 1 - axis] = 1; // along the belt
        for (std::uint32_t s = 0; s < domain.sampleCount(); ++s) {
            const auto c = domain.sampleCells(s);
            if (c[0] != cell && c[1] != cell && c[2] != cell) continue;
            for (int sheet = 0; sheet < 4; ++sheet) {
                const Vec3 u = b.m4().direction(b.m4().liftedSample(s, sheet));
                if (u[0] * dir[0] + u[1] * dir[1] + u[2] * dir[2] > 0.9) return b.build(b.m4Vertex(cell, s, sheet));
            }
        }
        return {};
    }
    TriangleMeshDomain domain;
    CrossField field;
    SingularityReport report;
};

} // namespace

TEST(Separation, CubeBeltsCutExactlyThePairsTheySeparate)
{
    const Cube c;
    ASSERT_EQ(c.report.nodes.size(), 8u);
    const SeparationIndicators si(c.domain, c.report.nodes);
    EXPECT_TRUE(si.complete());
    ASSERT_EQ(si.indicators().size(), 28u);
    for (const SeparationIndicator& s : si.indicators()) {
        EXPECT_EQ(s.cells.front(), s.a);
        EXPECT_EQ(s.cells.back(), s.b);
        for (std::size_t k = 1; k + 1 < s.cells.size(); ++k)
            for (const Singularity& n : c.report.nodes) EXPECT_NE(s.cells[k], n.cell);
    }
    DualLoopBuilder b(c.domain, c.field);
    std::vector<int> cutCount(si.indicators().size(), 0);
    for (int axis : {1, 0, 2}) {
        const DualLoop loop = c.belt(b, axis);
        ASSERT_TRUE(loop.found) << "axis " << axis;
        for (std::size_t i = 0; i < si.indicators().size(); ++i) {
            const SeparationIndicator& s = si.indicators()[i];
            const bool apart = (c.domain.cell(s.a).position[axis] > 0) != (c.domain.cell(s.b).position[axis] > 0);
            const CutEstimate e = si.estimateCut(b, loop, i);
            EXPECT_EQ(e.cut, apart) << "axis " << axis << " indicator " << i;
            EXPECT_EQ(e.crossings % 2, apart ? 1 : 0);
            cutCount[i] += e.cut;
        }
        b.accept(loop);
    }
    for (int n : cutCount) EXPECT_GE(n, 1); // all singularities separated
}

TEST(Separation, EvenCrossingsOnOnePreimageDoNotCut)
{
    const Cube c;
    const SeparationIndicators si(c.domain, c.report.nodes);
    DualLoopBuilder b(c.domain, c.field);
    const DualLoop belt = c.belt(b, 1); // plane y = 0
    ASSERT_TRUE(belt.found);
    // Corner (1,1,1) to corner (−1,1,1) on face z = 1, dipping across y = 0 and back.
    const double h = 2.0 / kN;
    SeparationIndicator s;
    for (double y = 1; y > -h - 1e-9; y -= h) s.cells.push_back(c.cellAt(1, y, 1));
    s.cells.push_back(c.cellAt(1 - h, -h, 1));
    s.cells.push_back(c.cellAt(1 - h, 0, 1));
    for (double x = 1 - h; x > -1 - 1e-9; x -= h) s.cells.push_back(c.cellAt(x, h, 1));
    for (double y = 2 * h; y < 1 + 1e-9; y += h) s.cells.push_back(c.cellAt(-1, y, 1));
    for (std::uint32_t cell : s.cells) ASSERT_NE(cell, kNoIndex);
    s.a = s.cells.front();
    s.b = s.cells.back();
    const CutEstimate e = si.estimateCut(b, belt, s);
    EXPECT_EQ(e.crossings, 2);
    EXPECT_EQ(e.preimagesCrossed, 1);
    EXPECT_FALSE(e.cut);
}

TEST(Separation, CrossingAStemTwiceDoesNotCut)
{
    // Corner (1,1,1) to corner (−1,1,1) on face z = 1 with a detour: out along x = 1 − h across
    // the belt y = 0, once round the corner (1,−1,1) and back over the same vertices, then on at
    // y = 1 − h. Round a corner of index 1/4 the lift changes sheet, so the belt crosses the two
    // strands of the stem on two pre-images; yet the path is homotopic to one that stays on
    // the side y > 0 (the corner is a point of M). The two crossings are at one loop vertex
    // and do not count as a cut.
    const Cube c;
    const SeparationIndicators si(c.domain, c.report.nodes);
    DualLoopBuilder b(c.domain, c.field);
    const DualLoop belt = c.belt(b, 1); // plane y = 0
    ASSERT_TRUE(belt.found);
    const double h = 2.0 / kN;
    SeparationIndicator s;
    auto at = [&](double x, double y, double z) { s.cells.push_back(c.cellAt(x, y, z)); };
    at(1, 1, 1);
    for (double y = 1; y > -1 + h / 2; y -= h) at(1 - h, y, 1);
    at(1 - h, -1, 1), at(1 - h, -1, 1 - h), at(1, -1, 1 - h), at(1, -1 + h, 1 - h), at(1, -1 + h, 1); // round the corner
    for (double y = -1 + h; y < 1 - h / 2; y += h) at(1 - h, y, 1);
    for (double x = 1 - 2 * h; x > -1 + h / 2; x -= h) at(x, 1 - h, 1);
    at(-1 + h, 1, 1), at(-1, 1, 1);
    for (std::uint32_t cell : s.cells) ASSERT_NE(cell, kNoIndex);
    s.a = s.cells.front();
    s.b = s.cells.back();
    const CutEstimate e = si.estimateCut(b, belt, s);
    EXPECT_EQ(e.crossings, 2);
    EXPECT_EQ(e.preimagesCrossed, 0);
    EXPECT_FALSE(e.cut);
}

TEST(Separation, CandidatesAreCheapestCuttingLoopsAndRespectTheArrangement)
{
    const Cube c;
    const SeparationIndicators si(c.domain, c.report.nodes);
    DualLoopBuilder b(c.domain, c.field);
    auto indicatorOf = [&](const Vec3& pa, const Vec3& pb) {
        const std::uint32_t a = c.cellAt(pa[0], pa[1], pa[2]), bb = c.cellAt(pb[0], pb[1], pb[2]);
        for (std::size_t i = 0; i < si.indicators().size(); ++i) {
            const auto& s = si.indicators()[i];
            if ((s.a == a && s.b == bb) || (s.a == bb && s.b == a)) return i;
        }
        return si.indicators().size();
    };
    // Corners joined by a cube edge along y, then along x: each is cut by a belt across the
    // edge (c_α = its length 8, all such belts tie), and the second belt must not cross the first on M2.
    const std::size_t first = indicatorOf({1, 1, 1}, {1, -1, 1}), second = indicatorOf({1, 1, 1}, {-1, 1, 1});
    ASSERT_LT(first, si.indicators().size());
    ASSERT_LT(second, si.indicators().size());
    const DualLoop l1 = si.candidate(b, first);
    ASSERT_TRUE(l1.found);
    EXPECT_NEAR(l1.cost, 8.0, 0.02 * 8);
    EXPECT_TRUE(si.estimateCut(b, l1, first).cut);
    for (const auto& v : l1.vertices) EXPECT_NEAR(v.position[1], l1.vertices[0].position[1], 1e-9); // a belt y = const
    b.accept(l1);
    const DualLoop l2 = si.candidate(b, second);
    ASSERT_TRUE(l2.found);
    EXPECT_NEAR(l2.cost, 8.0, 0.02 * 8);
    EXPECT_TRUE(si.estimateCut(b, l2, second).cut);
    EXPECT_FALSE(si.estimateCut(b, l2, first).cut); // a belt x = const does not separate y = ±1
    EXPECT_EQ(b.crossingsOnM2(l1, l2), 0);
    // Deterministic for any thread count: the same candidate on one thread.
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const DualLoop again = si.candidate(b, second);
    ASSERT_EQ(again.vertices.size(), l2.vertices.size());
    for (std::size_t k = 0; k < l2.vertices.size(); ++k) EXPECT_EQ(again.vertices[k].m4Vertex, l2.vertices[k].m4Vertex);
}

namespace {

constexpr double kR = 1.0, kTube = 0.35;
constexpr std::uint32_t kNu = 48, kNv = 24; // segments around the axis, around the tube

Vec3 meridianTangent(const Vec3& p)
{
    const double u = std::atan2(p[1], p[0]);
    const double v = std::atan2(p[2], std::hypot(p[0], p[1]) - kR);
    return {-std::sin(v) * std::cos(u), -std::sin(v) * std::sin(u), std::cos(v)};
}

/// A torus of revolution with the cross field of its principal directions (meridians and
/// parallels), evaluated analytically so that loops follow them exactly.
struct Torus {
    Torus() : domain(io::makeTorus(kR, kTube, kNu, kNv))
    {
        field.theta.resize(domain.sampleCount());
        field.periodJump.resize(domain.linkCount());
        field.constraint.assign(domain.sampleCount(), CrossConstraint::Free);
        field.target.assign(domain.sampleCount(), 0);
        field.alignTurns.assign(domain.sampleCount(), 0);
        field.gaugeFixed.assign(domain.sampleCount(), 0);
        field.treeLink.assign(domain.linkCount(), 0);
        for (std::uint32_t s = 0; s < domain.sampleCount(); ++s)
            field.theta[s] = angleInFrame(domain.frame(s), meridianTangent(domain.frame(s).origin));
        for (std::uint32_t l = 0; l < domain.linkCount(); ++l) {
            const DomainLink& k = domain.link(l);
            field.periodJump[l] = int(std::lround((field.theta[k.b] - field.theta[k.a] - k.transport) / (M_PI / 2)));
        }
    }
    /// The cell at angle step i around the axis and j around the tube (j = 0: outer equator).
    std::uint32_t cellAt(std::uint32_t i, std::uint32_t j) const
    {
        const double u = 2 * M_PI * (i % kNu) / kNu, v = 2 * M_PI * (j % kNv) / kNv;
        const Vec3 p{(kR + kTube * std::cos(v)) * std::cos(u), (kR + kTube * std::cos(v)) * std::sin(u), kTube * std::sin(v)};
        for (std::uint32_t c = 0; c < domain.cellCount(); ++c) {
            const Vec3& q = domain.cell(c).position;
            if (std::abs(q[0] - p[0]) + std::abs(q[1] - p[1]) + std::abs(q[2] - p[2]) < 1e-9) return c;
        }
        return kNoIndex;
    }
    Singularity node(std::uint32_t i, std::uint32_t j) const
    {
        Singularity s;
        s.cell = cellAt(i, j);
        s.position = domain.cell(s.cell).position;
        return s;
    }
    /// Winding numbers (around the axis, around the tube) of a closed path of cells.
    std::array<long, 2> winding(const std::vector<std::uint32_t>& closed) const
    {
        double turn[2] = {0, 0};
        for (std::size_t k = 0; k < closed.size(); ++k) {
            const Vec3& p = domain.cell(closed[k]).position;
            const Vec3& q = domain.cell(closed[(k + 1) % closed.size()]).position;
            const double du = std::atan2(q[1], q[0]) - std::atan2(p[1], p[0]);
            const double dv = std::atan2(q[2], std::hypot(q[0], q[1]) - kR) - std::atan2(p[2], std::hypot(p[0], p[1]) - kR);
            turn[0] += std::remainder(du, 2 * M_PI);
            turn[1] += std::remainder(dv, 2 * M_PI);
        }
        return {std::lround(turn[0] / (2 * M_PI)), std::lround(turn[1] / (2 * M_PI))};
    }
    TriangleMeshDomain domain;
    CrossField field;
};

/// The closed path @p si then back along @p back (a pair's class 0): through a and b. For a
/// self-pair (@p back null) the path itself without its repeated end.
std::vector<std::uint32_t> closedPath(const SeparationIndicator& si, const SeparationIndicator* back)
{
    std::vector<std::uint32_t> c(si.cells.begin(), si.cells.end() - 1);
    if (back)
        for (std::size_t p = back->cells.size() - 1; p > 0; --p) c.push_back(back->cells[p]);
    return c;
}

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

/// Whether the Z/2 sum of closed paths bounds: the faces can be 2-coloured so that the colour
/// changes exactly across the edges the paths traverse an odd number of times. Independent of
/// any spanning tree.
bool bounds(const TriangleMeshDomain& d, const std::vector<std::vector<std::uint32_t>>& closed)
{
    std::set<std::uint64_t> odd;
    for (const auto& c : closed)
        for (std::size_t k = 0; k < c.size(); ++k) {
            const std::uint64_t e = edgeKey(c[k], c[(k + 1) % c.size()]);
            if (!odd.erase(e)) odd.insert(e);
        }
    std::map<std::uint64_t, std::vector<std::uint32_t>> faces;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto t = d.sampleCells(s);
        for (int k = 0; k < 3; ++k) faces[edgeKey(t[k], t[(k + 1) % 3])].push_back(s);
    }
    std::vector<int> colour(d.sampleCount(), -1);
    for (std::uint32_t seed = 0; seed < d.sampleCount(); ++seed) {
        if (colour[seed] >= 0) continue;
        colour[seed] = 0;
        std::vector<std::uint32_t> q{seed};
        for (std::size_t h = 0; h < q.size(); ++h) {
            const auto t = d.sampleCells(q[h]);
            for (int k = 0; k < 3; ++k) {
                const std::uint64_t e = edgeKey(t[k], t[(k + 1) % 3]);
                const int want = colour[q[h]] ^ int(odd.count(e));
                for (std::uint32_t o : faces[e]) {
                    if (o == q[h]) continue;
                    if (colour[o] < 0) {
                        colour[o] = want;
                        q.push_back(o);
                    } else if (colour[o] != want) {
                        return false;
                    }
                }
            }
        }
    }
    return true;
}

/// Every indicator runs from a to b over mesh edges and passes no singularity in between.
void expectWellFormed(const TriangleMeshDomain& d, const SeparationIndicators& si, const std::vector<Singularity>& nodes)
{
    std::set<std::uint64_t> edges;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto t = d.sampleCells(s);
        for (int k = 0; k < 3; ++k) edges.insert(edgeKey(t[k], t[(k + 1) % 3]));
    }
    std::set<std::uint32_t> singular;
    for (const Singularity& n : nodes) singular.insert(n.cell);
    for (const SeparationIndicator& s : si.indicators()) {
        ASSERT_GE(s.cells.size(), 2u);
        EXPECT_EQ(s.cells.front(), s.a);
        EXPECT_EQ(s.cells.back(), s.b);
        for (std::size_t k = 0; k + 1 < s.cells.size(); ++k)
            EXPECT_TRUE(edges.count(edgeKey(s.cells[k], s.cells[k + 1]))) << "step " << k << " is no mesh edge";
        for (std::size_t k = 1; k + 1 < s.cells.size(); ++k) EXPECT_FALSE(singular.count(s.cells[k]));
    }
}

/// The indicators of pair (a, b) (or the self-pairs of a, b == a) by class.
std::vector<const SeparationIndicator*> classesOf(const SeparationIndicators& si, std::uint32_t a, std::uint32_t b)
{
    std::vector<const SeparationIndicator*> out;
    for (const SeparationIndicator& s : si.indicators())
        if ((s.a == a && s.b == b) || (s.a == b && s.b == a)) out.push_back(&s);
    return out;
}

} // namespace

TEST(Separation, TorusPairHasThreeClassesThatGenerateTheFundamentalGroup)
{
    const Torus t;
    const std::vector<Singularity> nodes{t.node(0, 0), t.node(3, 0)};
    const SeparationIndicators si(t.domain, nodes);
    EXPECT_EQ(si.genus(), 1u);
    EXPECT_TRUE(si.complete());
    ASSERT_EQ(si.indicators().size(), 3u + 2 * 2); // 2g + 1 for the pair, 2g self-pairs each
    expectWellFormed(t.domain, si, nodes);

    const auto pair = classesOf(si, nodes[0].cell, nodes[1].cell);
    ASSERT_EQ(pair.size(), 3u);
    for (std::uint32_t k = 0; k < 3; ++k) EXPECT_EQ(pair[k]->homotopyClass, k);
    // Relative to class 0, classes 1 and 2 close to loops through a and b whose winding numbers
    // form a basis of Z² (determinant ±1): they generate the fundamental group.
    const std::vector<std::uint32_t> c1 = closedPath(*pair[1], pair[0]), c2 = closedPath(*pair[2], pair[0]);
    const auto w1 = t.winding(c1), w2 = t.winding(c2);
    EXPECT_EQ(std::abs(w1[0] * w2[1] - w1[1] * w2[0]), 1) << w1[0] << "," << w1[1] << " " << w2[0] << "," << w2[1];
    // Shortest first: around the tube (2πr ≈ 2.2), then around the axis (2π(R − r) ≈ 4.1 at best).
    EXPECT_EQ(w1[0], 0);
    EXPECT_EQ(std::abs(w1[1]), 1);
    EXPECT_EQ(std::abs(w2[0]), 1);
    // Class 0 itself is the short way: it winds around nothing.
    EXPECT_EQ(t.winding(closedPath(*pair[0], pair[0])), (std::array<long, 2>{0, 0}));
    // The library's Z/2 homology and the face 2-colouring agree with the winding numbers.
    for (const auto* c : {&c1, &c2}) {
        EXPECT_FALSE(bounds(t.domain, {*c}));
        const auto h = si.homology(*c);
        EXPECT_NE(h[0], 0u);
    }
    EXPECT_FALSE(bounds(t.domain, {c1, c2}));

    for (const Singularity& n : nodes) {
        const auto self = classesOf(si, n.cell, n.cell);
        ASSERT_EQ(self.size(), 2u);
        const auto s1 = t.winding(closedPath(*self[0], nullptr)), s2 = t.winding(closedPath(*self[1], nullptr));
        EXPECT_EQ(std::abs(s1[0] * s2[1] - s1[1] * s2[0]), 1);
        EXPECT_EQ(self[0]->homotopyClass, 1u);
    }

    // Without heuristic II's classes: the shortest path per pair only.
    SeparationOptions plain;
    plain.homotopyBasis = false;
    const SeparationIndicators one(t.domain, nodes, plain);
    EXPECT_FALSE(one.complete());
    ASSERT_EQ(one.indicators().size(), 1u);
    EXPECT_EQ(one.indicators()[0].cells, pair[0]->cells);
}

TEST(Separation, MeridianBetweenTwoNodesLeavesTheConnectionAroundTheHandle)
{
    // a and b on the outer equator 4 steps apart; the meridian halfway between them cuts the
    // short connection, but a and b stay connected the long way round the axis. Only an
    // indicator of that class can tell: with one shortest path per pair the pair looks separated.
    const Torus t;
    const std::vector<Singularity> nodes{t.node(0, 0), t.node(4, 0)};
    const DualLoopBuilder b(t.domain, t.field);
    std::uint32_t start = kNoIndex;
    const std::uint32_t mid = t.cellAt(2, 0);
    for (std::uint32_t s = 0; s < t.domain.sampleCount() && start == kNoIndex; ++s) {
        const auto c = t.domain.sampleCells(s);
        if (c[0] == mid || c[1] == mid || c[2] == mid) start = b.m4Vertex(mid, s, 0);
    }
    const DualLoop meridian = b.build(start);
    ASSERT_TRUE(meridian.found);
    for (const auto& v : meridian.vertices) {
        const Vec3& p = v.position;
        EXPECT_NEAR(std::atan2(p[1], p[0]), 2 * M_PI * 2 / kNu, 1e-9); // stays in its tube circle
    }
    // Ground truth: the meridian does not bound, so the faces off it form one region (an
    // annulus) holding both a and b.
    std::vector<std::uint32_t> onMeridian;
    for (const auto& v : meridian.vertices) onMeridian.push_back(v.cell);
    EXPECT_FALSE(bounds(t.domain, {onMeridian}));

    const SeparationIndicators si(t.domain, nodes);
    const auto pair = classesOf(si, nodes[0].cell, nodes[1].cell);
    ASSERT_EQ(pair.size(), 3u);
    EXPECT_TRUE(si.estimateCut(b, meridian, *pair[0]).cut);
    EXPECT_EQ(si.estimateCut(b, meridian, *pair[0]).crossings, 1);
    std::size_t uncut = 0;
    for (const auto* s : pair) {
        const CutEstimate e = si.estimateCut(b, meridian, *s);
        const auto w = t.winding(closedPath(*s, pair[0]));
        // Around the axis relative to class 0: the long way, past no meridian at angle step 2.
        if (w[0] != 0) {
            EXPECT_EQ(e.crossings % 2, 0);
            EXPECT_FALSE(e.cut);
        }
        uncut += !e.cut;
    }
    EXPECT_GE(uncut, 1u) << "the connection around the handle has no uncut indicator";

    SeparationOptions plain;
    plain.homotopyBasis = false;
    const SeparationIndicators one(t.domain, nodes, plain);
    for (std::size_t i = 0; i < one.indicators().size(); ++i) EXPECT_TRUE(one.estimateCut(b, meridian, i).cut);
}

TEST(Separation, GenusTwoPairsHaveFiveIndependentClasses)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const TriangleMeshDomain d(io::read(dir + "/clean/eight.off"));
    CrossField f = computeCrossField(d);
    const std::vector<Singularity> nodes = findSingularities(d, f).nodes;
    ASSERT_GE(nodes.size(), 2u);
    const SeparationIndicators si(d, nodes);
    ASSERT_EQ(si.genus(), 2u);
    EXPECT_TRUE(si.complete());
    const std::size_t n = nodes.size();
    EXPECT_EQ(si.indicators().size(), n * (n - 1) / 2 * 5 + n * 4);
    expectWellFormed(d, si, nodes);
    auto expectBasis = [&](const std::vector<std::vector<std::uint32_t>>& loops) {
        ASSERT_EQ(loops.size(), 4u);
        // Every non-empty Z/2 combination of the four is non-bounding: they are independent
        // in H1(M; Z/2), which has rank 4, so they form a basis.
        for (unsigned mask = 1; mask < 16; ++mask) {
            std::vector<std::vector<std::uint32_t>> sum;
            for (unsigned k = 0; k < 4; ++k)
                if (mask >> k & 1) sum.push_back(loops[k]);
            EXPECT_FALSE(bounds(d, sum)) << "combination " << mask;
        }
    };
    for (std::size_t i = 0; i < n; ++i) {
        for (std::size_t j = i + 1; j < n; ++j) {
            SCOPED_TRACE("pair " + std::to_string(i) + " " + std::to_string(j));
            const auto pair = classesOf(si, nodes[i].cell, nodes[j].cell);
            ASSERT_EQ(pair.size(), 5u);
            EXPECT_TRUE(bounds(d, {closedPath(*pair[0], pair[0])}));
            std::vector<std::vector<std::uint32_t>> loops;
            for (std::size_t k = 1; k < 5; ++k) loops.push_back(closedPath(*pair[k], pair[0]));
            expectBasis(loops);
        }
        const auto self = classesOf(si, nodes[i].cell, nodes[i].cell);
        ASSERT_EQ(self.size(), 4u);
        std::vector<std::vector<std::uint32_t>> loops;
        for (const auto* s : self) loops.push_back(closedPath(*s, nullptr));
        expectBasis(loops);
    }
    // The same indicators on one thread.
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const SeparationIndicators again(d, nodes);
    ASSERT_EQ(again.indicators().size(), si.indicators().size());
    for (std::size_t k = 0; k < si.indicators().size(); ++k) EXPECT_EQ(again.indicators()[k].cells, si.indicators()[k].cells);
}

TEST(Separation, HomotopyClassesSeparateEightWithoutPostValidation)
{
    // On the genus-2 eight.off, one shortest path per pair leaves non-disc regions to
    // post-validation (cycle indicators); with the 2g + 1 classes per pair and the self-pairs
    // the greedy steps alone make every region a disc. Both layouts are valid.
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const TriangleMeshDomain d(io::read(dir + "/clean/eight.off"));
    CrossField f = computeCrossField(d);
    const std::vector<Singularity> nodes = findSingularities(d, f).nodes;
    DualLoopLayoutOptions off;
    off.indicators.homotopyBasis = false;
    const DualLoopLayout with = buildDualLoopLayout(d, f, nodes), without = buildDualLoopLayout(d, f, nodes, off);
    ASSERT_TRUE(with.graph.validity.valid) << with.graph.validity.failure;
    ASSERT_TRUE(without.graph.validity.valid) << without.graph.validity.failure;
    const std::size_t n = nodes.size();
    EXPECT_EQ(with.stats.homotopyIndicators, n * (n - 1) / 2 * 4);
    EXPECT_EQ(with.stats.selfPairIndicators, n * 4);
    EXPECT_EQ(without.stats.homotopyIndicators + without.stats.selfPairIndicators, 0u);
    EXPECT_GT(without.stats.cycleIndicators, 0u);
    EXPECT_EQ(with.stats.cycleIndicators, 0u);
    EXPECT_EQ(with.stats.postValidationRounds, 0);
    EXPECT_TRUE(with.separated);
}
