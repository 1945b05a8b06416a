// SPDX-License-Identifier: MPL-2.0
/// @file quad_extraction.cpp
/// @brief Patch charts and the quad mesh of a parameterised layout (thesis 6.4.2, 6.7).
#include "layout/quad_extraction.h"

#include "layout/detail/union_find.h"
#include "layout/primalize.h"
#include "layout/triangle_mesh_domain.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <set>
#include <tuple>

namespace quadcrust::layout {

namespace {

Vec2 rot(const Vec2& x, int q)
{
    switch (((q % 4) + 4) % 4) {
    case 0: return x;
    case 1: return {-x[1], x[0]};
    case 2: return {-x[0], -x[1]};
    default: return {x[1], -x[0]};
    }
}

Vec2 add(const Vec2& a, const Vec2& b) { return {a[0] + b[0], a[1] + b[1]}; }
Vec2 sub(const Vec2& a, const Vec2& b) { return {a[0] - b[0], a[1] - b[1]}; }
double cross2(const Vec2& a, const Vec2& b) { return a[0] * b[1] - a[1] * b[0]; }

/// A rigid chart map x ↦ R(k·π/2)·x + t.
struct Rigid {
    int k = 0;
    Vec2 t{0, 0};
    Vec2 operator()(const Vec2& x) const { return add(rot(x, k), t); }
};

/// The map from the chart of @p from into the chart of the other sample of link @p l.
Rigid acrossLink(const TriangleMeshDomain& d, const AlignedParam& p, std::uint32_t l, std::uint32_t from)
{
    if (!p.cutLink[l]) return {};
    const int q = p.transitionTurns[l];
    if (d.link(l).a == from) return {q, p.translation[l]};
    // Inverse of x ↦ R(q)x + t.
    const Vec2 t = rot(p.translation[l], -q);
    return {-q, {-t[0], -t[1]}};
}

/// f ∘ g.
Rigid compose(const Rigid& f, const Rigid& g) { return {f.k + g.k, add(rot(g.t, f.k), f.t)}; }

double polygonArea(const std::vector<Vec2>& poly)
{
    double a = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) a += cross2(poly[i], poly[(i + 1) % poly.size()]);
    return 0.5 * a;
}

/// Area of the intersection of a triangle (any orientation) with a convex counter-clockwise
/// quadrilateral (Sutherland–Hodgman clipping).
double overlapArea(const std::array<Vec2, 3>& tri, const std::array<Vec2, 4>& quad)
{
    std::vector<Vec2> poly(tri.begin(), tri.end());
    for (int e = 0; e < 4 && !poly.empty(); ++e) {
        const Vec2 a = quad[std::size_t(e)], b = quad[std::size_t((e + 1) % 4)];
        const auto side = [&](const Vec2& x) { return cross2(sub(b, a), sub(x, a)); };
        std::vector<Vec2> out;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const Vec2& p = poly[i];
            const Vec2& q = poly[(i + 1) % poly.size()];
            const double sp = side(p), sq = side(q);
            if (sp >= 0) out.push_back(p);
            if ((sp >= 0) != (sq >= 0)) {
                const double t = sp / (sp - sq);
                out.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])});
            }
        }
        poly = std::move(out);
    }
    return poly.size() < 3 ? 0 : std::abs(polygonArea(poly));
}

bool insideQuad(const Vec2& x, const std::array<Vec2, 4>& quad, double tol)
{
    for (int e = 0; e < 4; ++e) {
        const Vec2 a = quad[std::size_t(e)], b = quad[std::size_t((e + 1) % 4)];
        if (cross2(sub(b, a), sub(x, a)) < -tol) return false;
    }
    return true;
}

/// Barycentric coordinates of @p x in a parametric triangle (NaN if degenerate).
std::array<double, 3> barycentric(const std::array<Vec2, 3>& t, const Vec2& x)
{
    const double a = cross2(sub(t[1], t[0]), sub(t[2], t[0]));
    if (a == 0) return {NAN, NAN, NAN};
    const double b1 = cross2(sub(t[2], t[1]), sub(x, t[1])) / a;
    const double b2 = cross2(sub(t[0], t[2]), sub(x, t[2])) / a;
    return {b1, b2, 1 - b1 - b2};
}

} // namespace

LayoutExtraction extractLayout(const TriangleMeshDomain& d, const AlignedParam& param, const QuadLayoutGraph& graph,
                               const std::vector<DualLoop>& loops, const std::vector<std::uint32_t>& nodeCell,
                               const ExtractionOptions& opts)
{
    LayoutExtraction out;
    std::vector<std::set<std::pair<std::uint32_t, std::uint32_t>>> loopEdges(loops.size());
    for (std::size_t i = 0; i < loops.size(); ++i) {
        const auto& v = loops[i].vertices;
        for (std::size_t j = 0; j < v.size(); ++j) {
            const std::uint32_t a = v[j].cell, b = v[(j + 1) % v.size()].cell;
            loopEdges[i].insert({std::min(a, b), std::max(a, b)});
        }
    }
    const auto isLoopEdge = [&](std::uint32_t loop, std::uint32_t a, std::uint32_t b) {
        return loop < loops.size() && b != kNoIndex && loopEdges[loop].count({std::min(a, b), std::max(a, b)}) > 0;
    };
    const std::size_t S = d.sampleCount();
    const std::vector<std::uint32_t>& region = graph.regions.sampleRegion;
    const auto samplesAt = [&](std::uint32_t c) {
        std::vector<std::uint32_t> ring;
        for (const CellStep& st : d.cell(c).cycle) ring.push_back(st.forward ? d.link(st.link).a : d.link(st.link).b);
        return ring;
    };
    // Breadth-first chart transfer from @p start (chart map @p m0) to the first face @p goal
    // accepts, through faces @p allowed accepts; returns the goal face and its map.
    const auto transfer = [&](std::uint32_t start, const Rigid& m0, auto&& allowed, auto&& goal) {
        std::vector<char> seen(S, 0);
        std::vector<Rigid> map(S);
        std::deque<std::uint32_t> q{start};
        seen[start] = 1;
        map[start] = m0;
        while (!q.empty()) {
            const std::uint32_t f = q.front();
            q.pop_front();
            if (goal(f)) return std::make_pair(f, map[f]);
            for (std::uint32_t l : d.sampleLinks(f)) {
                const DomainLink& k = d.link(l);
                const std::uint32_t g = k.a == f ? k.b : k.a;
                if (seen[g] || !allowed(g)) continue;
                seen[g] = 1;
                // x_f = A(x_g), so seed ← f ← g composes map[f] ∘ A.
                map[g] = compose(map[f], acrossLink(d, param, l, g));
                q.push_back(g);
            }
        }
        return std::make_pair(kNoIndex, Rigid{});
    };

    // === Patch charts
    out.patches.resize(graph.patches.size());
    out.facePatch.assign(S, kNoIndex);
    std::vector<char> multiply(S, 0);
    for (std::size_t pi = 0; pi < graph.patches.size(); ++pi) {
        const LayoutPatch& lp = graph.patches[pi];
        PatchChart& pc = out.patches[pi];
        if (lp.cell == kNoIndex) continue;
        const std::vector<std::uint32_t> ring = samplesAt(lp.cell);
        if (ring.empty()) continue;
        // The ring round the crossing vertex falls into four quadrants, split by the spokes
        // along the patch's two loops; quadrant j holds corner (offset + j) of the patch (a
        // corner node can appear twice, e.g. round a handle, so regions alone do not tell).
        const std::vector<CellStep>& cyc = d.cell(lp.cell).cycle;
        std::vector<int> quadrant(ring.size(), -1);
        {
            std::vector<std::size_t> spokes;
            for (std::size_t i = 0; i < cyc.size(); ++i) {
                const std::uint32_t l = cyc[i].link;
                std::uint32_t other = kNoIndex;
                for (std::uint32_t c : d.sampleCells(d.link(l).a))
                    if (c != lp.cell && d.sampleHasCell(d.link(l).b, c)) other = c;
                if (isLoopEdge(lp.loops[0], lp.cell, other) || isLoopEdge(lp.loops[1], lp.cell, other)) spokes.push_back(i);
            }
            if (spokes.size() == 4) {
                // Faces after spoke j (cycle link j leads from ring[j] to ring[j + 1]).
                std::vector<std::uint32_t> runRegion(4);
                for (int j = 0; j < 4; ++j) {
                    for (std::size_t t = 1; t <= ring.size(); ++t) {
                        const std::size_t i = (spokes[std::size_t(j)] + t) % ring.size();
                        quadrant[i] = j;
                        if (i == spokes[std::size_t((j + 1) % 4)]) break;
                    }
                    runRegion[std::size_t(j)] = region[ring[(spokes[std::size_t(j)] + 1) % ring.size()]];
                }
                // The ring may run either way round relative to the patch's corner order.
                int offset = -1, dir = 1;
                for (int sgn : {1, -1})
                    for (int o = 0; o < 4 && offset < 0; ++o) {
                        bool ok = true;
                        for (int j = 0; j < 4; ++j)
                            ok = ok && runRegion[std::size_t(j)] ==
                                           graph.nodes[lp.corners[std::size_t(((o + sgn * j) % 4 + 4) % 4)]].region;
                        if (ok) offset = o, dir = sgn;
                    }
                for (int& qd : quadrant) qd = offset < 0 || qd < 0 ? -1 : ((offset + dir * qd) % 4 + 4) % 4;
            }
        }
        std::size_t seedAt = 0;
        for (std::size_t i = 0; i < ring.size(); ++i)
            if (quadrant[i] == 0) {
                seedAt = i;
                break;
            }
        pc.seed = ring[seedAt];
        std::vector<Rigid> ringMap(ring.size());
        for (std::size_t j = 1; j < ring.size(); ++j) {
            const std::size_t i = (seedAt + j) % ring.size(), prev = (seedAt + j - 1) % ring.size();
            // Step prev → i crosses the cycle's link prev (from its start sample).
            ringMap[i] = compose(ringMap[prev], acrossLink(d, param, cyc[prev].link, ring[i]));
        }
        pc.found = true;
        for (int k = 0; k < 4; ++k) {
            const std::uint32_t node = lp.corners[std::size_t(k)];
            const std::uint32_t r = graph.nodes[node].region;
            const std::uint32_t c = node < nodeCell.size() ? nodeCell[node] : kNoIndex;
            const std::uint32_t nodeFace = graph.nodes[node].sample;
            if (c == kNoIndex && nodeFace == kNoIndex) {
                pc.found = false;
                break;
            }
            const auto goal = [&](std::uint32_t f) { return c != kNoIndex ? d.sampleHasCell(f, c) : f == nodeFace; };
            std::pair<std::uint32_t, Rigid> hit{kNoIndex, {}};
            for (std::size_t i = 0; i < ring.size() && hit.first == kNoIndex; ++i)
                if (region[ring[i]] == r && (quadrant[i] == k || quadrant[i] < 0))
                    hit = transfer(ring[i], ringMap[i], [&](std::uint32_t f) { return region[f] == r; }, goal);
            if (hit.first == kNoIndex) // the node left its region during node optimisation
                hit = transfer(pc.seed, Rigid{}, [](std::uint32_t) { return true; }, goal);
            if (hit.first == kNoIndex) {
                pc.found = false;
                break;
            }
            const auto cells = d.sampleCells(hit.first);
            Vec2 x{0, 0};
            for (int i = 0; i < 3; ++i) {
                if (c == kNoIndex) x = add(x, {param.cornerUV[hit.first][i][0] / 3, param.cornerUV[hit.first][i][1] / 3});
                else if (cells[i] == c) x = param.cornerUV[hit.first][i];
            }
            pc.corners[std::size_t(k)] = hit.second(x);
        }
        if (!pc.found) {
            ++out.patchesWithoutCorners;
            continue;
        }
        std::array<Vec2, 4> quad = pc.corners;
        const double qa = polygonArea({quad.begin(), quad.end()});
        if (qa < 0) std::reverse(quad.begin(), quad.end());
        const double tol = 1e-9 * std::abs(qa);
        // Conquest: faces whose transferred triangle overlaps the quadrilateral.
        std::vector<char> seen(S, 0);
        std::vector<Rigid> map(S);
        std::deque<std::uint32_t> q{pc.seed};
        seen[pc.seed] = 1;
        while (!q.empty()) {
            const std::uint32_t f = q.front();
            q.pop_front();
            std::array<Vec2, 3> uv;
            for (int i = 0; i < 3; ++i) uv[std::size_t(i)] = map[f](param.cornerUV[f][std::size_t(i)]);
            if (f != pc.seed && !(overlapArea(uv, quad) > tol)) continue;
            pc.faces.push_back(f);
            pc.uv.push_back(uv);
            const Vec2 centroid{(uv[0][0] + uv[1][0] + uv[2][0]) / 3, (uv[0][1] + uv[1][1] + uv[2][1]) / 3};
            if (insideQuad(centroid, quad, 0)) {
                if (out.facePatch[f] != kNoIndex) multiply[f] = 1;
                else out.facePatch[f] = std::uint32_t(pi);
            }
            for (std::uint32_t l : d.sampleLinks(f)) {
                const DomainLink& k = d.link(l);
                const std::uint32_t g = k.a == f ? k.b : k.a;
                if (seen[g]) continue;
                seen[g] = 1;
                map[g] = compose(map[f], acrossLink(d, param, l, g));
                q.push_back(g);
            }
        }
    }
    for (std::uint32_t f = 0; f < S; ++f) {
        out.uncoveredFaces += out.facePatch[f] == kNoIndex;
        out.multiplyCoveredFaces += multiply[f] != 0;
    }
    if (!(opts.quadSize > 0)) return out;

    // === Quad counts: opposite sides of a patch, and so whole chords, share one count
    const std::size_t A = graph.arcs.size();
    detail::UnionFind chords(A);
    std::vector<double> arcLength(A, 0);
    for (std::size_t pi = 0; pi < graph.patches.size(); ++pi) {
        const LayoutPatch& lp = graph.patches[pi];
        const PatchChart& pc = out.patches[pi];
        if (!pc.found) continue;
        chords.unite(lp.arcs[0], lp.arcs[2]);
        chords.unite(lp.arcs[1], lp.arcs[3]);
        for (int k = 0; k < 4; ++k) {
            const Vec2 e = sub(pc.corners[std::size_t((k + 1) % 4)], pc.corners[std::size_t(k)]);
            arcLength[lp.arcs[std::size_t(k)]] = std::max(arcLength[lp.arcs[std::size_t(k)]], std::hypot(e[0], e[1]));
        }
    }
    std::vector<double> chordLength(A, 0);
    for (std::uint32_t a = 0; a < A; ++a) chordLength[chords.find(a)] = std::max(chordLength[chords.find(a)], arcLength[a]);
    const auto count = [&](std::uint32_t arc) {
        return std::max(1, int(std::ceil(chordLength[chords.find(arc)] / opts.quadSize - 1e-9)));
    };

    // === Grid points, shared along arcs and at nodes
    std::map<std::tuple<int, std::uint32_t, int>, std::uint32_t> shared; // (kind, id, index)
    QuadMesh& qm = out.quads;
    for (std::size_t pi = 0; pi < graph.patches.size(); ++pi) {
        const LayoutPatch& lp = graph.patches[pi];
        PatchChart& pc = out.patches[pi];
        if (!pc.found || pc.faces.empty()) continue;
        const int m = count(lp.arcs[0]), n = count(lp.arcs[1]);
        pc.m = m;
        pc.n = n;
        const auto surfacePoint = [&](const Vec2& x) {
            std::size_t best = 0;
            double bestMin = -1e300;
            std::array<double, 3> bestB{1, 0, 0};
            // Where folds make the map overlap itself, faces the patch owns come first.
            for (int pass = 0; pass < 2 && bestMin < -1e-9; ++pass)
                for (std::size_t i = 0; i < pc.faces.size(); ++i) {
                    if (pass == 0 && out.facePatch[pc.faces[i]] != pi) continue;
                    const auto b = barycentric(pc.uv[i], x);
                    if (std::isnan(b[0])) continue;
                    const double mn = std::min({b[0], b[1], b[2]});
                    if (mn > bestMin) bestMin = mn, best = i, bestB = b;
                }
            if (bestMin < -1e-6) {
                ++out.gridPointsOutside;
                for (double& v : bestB) v = std::max(0.0, v);
                const double s = bestB[0] + bestB[1] + bestB[2];
                for (double& v : bestB) v /= s;
            }
            const auto cells = d.sampleCells(pc.faces[best]);
            Vec3 p{0, 0, 0};
            for (int i = 0; i < 3; ++i)
                for (int k = 0; k < 3; ++k) p[std::size_t(k)] += bestB[std::size_t(i)] * d.cell(cells[std::size_t(i)]).position[std::size_t(k)];
            return p;
        };
        const auto side = [&](int k, int index, int len) -> std::tuple<int, std::uint32_t, int> {
            const LayoutArc& arc = graph.arcs[lp.arcs[std::size_t(k)]];
            const bool forward = arc.nodes[0] == lp.corners[std::size_t(k)];
            return {1, lp.arcs[std::size_t(k)], forward ? index : len - index};
        };
        std::vector<std::uint32_t> grid(std::size_t((m + 1) * (n + 1)));
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= m; ++i) {
                const double s = double(i) / m, t = double(j) / n;
                const auto& c = pc.corners;
                const Vec2 x{(1 - s) * (1 - t) * c[0][0] + s * (1 - t) * c[1][0] + s * t * c[2][0] + (1 - s) * t * c[3][0],
                             (1 - s) * (1 - t) * c[0][1] + s * (1 - t) * c[1][1] + s * t * c[2][1] + (1 - s) * t * c[3][1]};
                std::tuple<int, std::uint32_t, int> key{2, std::uint32_t(pi), j * (m + 1) + i};
                if (i == 0 && j == 0) key = {0, lp.corners[0], 0};
                else if (i == m && j == 0) key = {0, lp.corners[1], 0};
                else if (i == m && j == n) key = {0, lp.corners[2], 0};
                else if (i == 0 && j == n) key = {0, lp.corners[3], 0};
                else if (j == 0) key = side(0, i, m);
                else if (i == m) key = side(1, j, n);
                else if (j == n) key = side(2, m - i, m);
                else if (i == 0) key = side(3, n - j, n);
                const Vec3 p = surfacePoint(x);
                auto it = shared.find(key);
                std::uint32_t id;
                if (it == shared.end()) {
                    id = std::uint32_t(qm.positions.size());
                    qm.positions.push_back(p);
                    shared.emplace(key, id);
                } else {
                    id = it->second;
                    const Vec3& o = qm.positions[id];
                    out.maxSeamGap = std::max(out.maxSeamGap, std::hypot(p[0] - o[0], p[1] - o[1], p[2] - o[2]));
                }
                grid[std::size_t(j * (m + 1) + i)] = id;
            }
        const bool flip = polygonArea({pc.corners.begin(), pc.corners.end()}) < 0;
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < m; ++i) {
                const auto at = [&](int a, int b) { return grid[std::size_t(b * (m + 1) + a)]; };
                std::array<std::uint32_t, 4> quad{at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)};
                if (flip) std::swap(quad[1], quad[3]);
                qm.quads.push_back(quad);
                qm.quadPatch.push_back(std::uint32_t(pi));
            }
    }
    return out;
}

} // namespace quadcrust::layout
