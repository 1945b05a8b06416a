// SPDX-License-Identifier: MPL-2.0
/// @file quad_extraction.cpp
/// @brief The quad mesh of a layout (see quad_extraction.h).
#include "layout/quad_extraction.h"

#include "geodesy/detail/closest_point.h"
#include "layout/aligned_param.h"
#include "layout/detail/chart_map.h"
#include "layout/detail/union_find.h"
#include "layout/dual_loops.h"
#include "layout/primalize.h"
#include "layout/triangle_mesh_domain.h"

#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace quadcrust::layout {

namespace {

using geodesy::cross;
using geodesy::dot;
using geodesy::norm;
using geodesy::operator+;
using geodesy::operator-;
using geodesy::operator*;

/// The mesh for projections: faces, the faces round every vertex, unit normals.
struct Surface {
    explicit Surface(const TriangleMeshDomain& d) : d(d), tri(d.sampleCount()), faceNormal(d.sampleCount()), vertexFaces(d.cellCount())
    {
        for (std::uint32_t f = 0; f < tri.size(); ++f) {
            tri[f] = d.sampleCells(f);
            for (std::uint32_t c : tri[f]) vertexFaces[c].push_back(f);
            const Vec3 n = cross(at(tri[f][1]) - at(tri[f][0]), at(tri[f][2]) - at(tri[f][0]));
            const double l = norm(n);
            faceNormal[f] = l > 0 ? (1 / l) * n : Vec3{0, 0, 0};
        }
    }
    const Vec3& at(std::uint32_t c) const { return d.cell(c).position; }
    /// The face across edge i (corners i, i + 1) of face f; kNoIndex on the boundary.
    std::uint32_t across(std::uint32_t f, int i) const
    {
        const std::uint32_t u = tri[f][std::size_t(i)], v = tri[f][std::size_t((i + 1) % 3)];
        for (std::uint32_t g : vertexFaces[u])
            if (g != f)
                for (int k = 0; k < 3; ++k)
                    if (tri[g][std::size_t(k)] == v && tri[g][std::size_t((k + 1) % 3)] == u) return g;
        return kNoIndex;
    }
    Vec3 closest(const Vec3& x, std::uint32_t f) const
    {
        return geodesy::detail::closestOnTriangle(x, at(tri[f][0]), at(tri[f][1]), at(tri[f][2]));
    }
    /// The nearest point of the surface reached by descending from face @p f over faces that
    /// share a vertex (a local search: it keeps to the sheet @p f lies on).
    std::pair<Vec3, std::uint32_t> project(const Vec3& x, std::uint32_t f) const
    {
        Vec3 best = closest(x, f);
        double bd = dot(x - best, x - best);
        for (std::size_t step = 0; step < tri.size(); ++step) {
            std::uint32_t next = f;
            for (std::uint32_t c : tri[f])
                for (std::uint32_t g : vertexFaces[c]) {
                    if (g == f) continue;
                    const Vec3 q = closest(x, g);
                    const double dd = dot(x - q, x - q);
                    if (dd < bd * (1 - 1e-12)) bd = dd, best = q, next = g;
                }
            if (next == f) break;
            f = next;
        }
        return {best, f};
    }
    const TriangleMeshDomain& d;
    std::vector<std::array<std::uint32_t, 3>> tri;
    std::vector<Vec3> faceNormal;
    std::vector<std::vector<std::uint32_t>> vertexFaces;
};

/// A point of the quad mesh with the face it lies on.
struct Placed {
    Vec3 x{};
    std::uint32_t face = 0;
};

/// A polyline resampled to @p points points at equal arc length (ends kept).
std::vector<Placed> resample(const Surface& surf, const std::vector<Placed>& L, std::size_t points)
{
    double total = 0;
    for (std::size_t i = 0; i + 1 < L.size(); ++i) total += norm(L[i + 1].x - L[i].x);
    std::vector<Placed> out{L.front()};
    std::size_t seg = 0;
    double before = 0;
    for (std::size_t i = 1; i + 1 < points; ++i) {
        const double s = total * double(i) / double(points - 1);
        while (seg + 2 < L.size() && before + norm(L[seg + 1].x - L[seg].x) < s) before += norm(L[seg + 1].x - L[seg].x), ++seg;
        const double l = norm(L[seg + 1].x - L[seg].x);
        const double t = l > 0 ? std::clamp((s - before) / l, 0.0, 1.0) : 0.0;
        const auto [x, f] = surf.project(L[seg].x + t * (L[seg + 1].x - L[seg].x), L[seg].face);
        out.push_back({x, f});
    }
    out.push_back(L.back());
    return out;
}

/// Curve shortening of an arc on the surface with its ends held: the face chains zig-zag and
/// detour through their loop crossing, the arcs of a layout should be near-geodesic. Coarse to
/// fine (5, 9, 17, 33 points), @p steps relaxation steps on each level.
std::vector<Placed> straighten(const Surface& surf, const std::vector<Placed>& chain, int steps)
{
    std::vector<Placed> L = chain;
    double length = 0;
    for (std::size_t i = 0; i + 1 < chain.size(); ++i) length += norm(chain[i + 1].x - chain[i].x);
    // An arc that comes back near its start (round a handle) starts finer: the chords of a
    // coarse polygon would cut through the handle and the projection let the loop slip off it.
    const bool closed = norm(chain.back().x - chain.front().x) < 0.5 * length;
    for (std::size_t points : {5u, 9u, 17u, 33u}) {
        if (closed && points < 17) continue;

        L = resample(surf, L, points);
        for (int step = 0; step < steps; ++step)
            for (std::size_t i = 1; i + 1 < L.size(); ++i) { // Gauss–Seidel, in order: deterministic
                const Vec3 target = 0.5 * (L[i - 1].x + L[i + 1].x);
                const auto [x, f] = surf.project(target, L[i].face);
                L[i] = {x, f};
            }
    }
    return L;
}

using Vec2 = std::array<double, 2>;

/// The corner of triangle @p t at vertex @p c, or −1.
int cornerIndexOf(const std::array<std::uint32_t, 3>& t, std::uint32_t c)
{
    for (int i = 0; i < 3; ++i)
        if (t[std::size_t(i)] == c) return i;
    return -1;
}

double cross2(const Vec2& a, const Vec2& b, const Vec2& c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

using detail::acrossLink;
using detail::compose;
using detail::Rigid;

/// One patch read in one chart of the parameterisation: its faces (those between its arcs,
/// found by flood fill on the mesh) with their corners' (u, v) in the chart, and its corners.
struct PatchChart {
    bool ok = false;
    std::vector<std::uint32_t> interiorFaces; ///< the flood fill's faces (inside the arc barriers)
    std::vector<std::uint32_t> sideFaces;     ///< the barrier faces beside them
    std::vector<std::uint32_t> faces;
    std::vector<std::array<Vec2, 3>> uv;
    std::array<Vec2, 4> corner{};
    bool besideBoundary = false; ///< a side on the mesh boundary (its grid is checked for flips)
};

/// (s, t) ∈ [0, 1]² of @p x in the bilinear quadrilateral @p c (Newton steps from the centre,
/// clamped), the inverse of the grid's bilinear map.
Vec2 inverseBilinear(const std::array<Vec2, 4>& c, const Vec2& x)
{
    double s = 0.5, t = 0.5;
    for (int it = 0; it < 8; ++it) {
        Vec2 b, ds, dt;
        for (int k = 0; k < 2; ++k) {
            const std::size_t q = std::size_t(k);
            b[q] = (1 - s) * (1 - t) * c[0][q] + s * (1 - t) * c[1][q] + s * t * c[2][q] + (1 - s) * t * c[3][q] - x[q];
            ds[q] = (1 - t) * (c[1][q] - c[0][q]) + t * (c[2][q] - c[3][q]);
            dt[q] = (1 - s) * (c[3][q] - c[0][q]) + s * (c[2][q] - c[1][q]);
        }
        const double det = ds[0] * dt[1] - ds[1] * dt[0];
        if (!(std::abs(det) > 0)) break;
        s -= (b[0] * dt[1] - b[1] * dt[0]) / det;
        t -= (ds[0] * b[1] - ds[1] * b[0]) / det;
    }
    return {std::clamp(s, 0.0, 1.0), std::clamp(t, 0.0, 1.0)};
}

/// The surface point of chart coordinates @p x (the face holding it, or none).
/// Where a point lies among parametric triangles: the first that holds it, else the one it is
/// least outside of (largest smallest barycentric coordinate); triangles of non-positive area
/// are skipped.
struct Location {
    std::size_t triangle = 0;
    std::array<double, 3> bary{};
    double minBary = -1e300; ///< ≥ 0 inside
};

/// @param corners(i) the (u, v) of triangle i's corners, for i < count
template <class Corners> Location locateAmong(std::size_t count, Corners&& corners, const Vec2& x)
{
    Location at;
    for (std::size_t i = 0; i < count; ++i) {
        const std::array<Vec2, 3> t = corners(i);
        const double a = cross2(t[0], t[1], t[2]);
        if (!(a > 0)) continue;
        const double l0 = cross2(x, t[1], t[2]) / a, l1 = cross2(t[0], x, t[2]) / a, l2 = 1 - l0 - l1;
        const double mn = std::min({l0, l1, l2});
        if (mn > at.minBary) at = {i, {l0, l1, l2}, mn};
        if (mn >= 0) break;
    }
    return at;
}

bool locateInChart(const Surface& surf, const PatchChart& c, const Vec2& x, Placed& out)
{
    const Location at = locateAmong(c.faces.size(), [&](std::size_t i) { return c.uv[i]; }, x);
    if (at.minBary < -1e-6) return false;
    const std::uint32_t f = c.faces[at.triangle];
    const auto& bb = at.bary;
    out = {bb[0] * surf.at(surf.tri[f][0]) + bb[1] * surf.at(surf.tri[f][1]) + bb[2] * surf.at(surf.tri[f][2]), f};
    return true;
}

/// A patch's grid from a Tutte map (mean-value weights, Floater 2003: a bijection onto a
/// convex boundary) of its faces onto the unit square: boundary vertices placed at their
/// nearest point's position along the four sides (arc polylines from corner k to k + 1). The
/// interior points (row-major, j then i) are found in the mapped triangles. False where the
/// faces are not a disc, the boundary does not run once round the sides in order, or the map
/// folds.
bool tutteGrid(const Surface& surf, const std::vector<std::uint32_t>& faces, const std::array<std::vector<Vec3>, 4>& sides,
               int m, int n, std::vector<Placed>& out)
{
    if (faces.empty() || m < 2 || n < 2) return false;
    std::unordered_map<std::uint32_t, std::uint32_t> local;
    std::vector<std::uint32_t> cell;
    std::vector<std::array<std::uint32_t, 3>> tri;
    for (std::uint32_t f : faces) {
        std::array<std::uint32_t, 3> t;
        for (int j = 0; j < 3; ++j) {
            const std::uint32_t c = surf.tri[f][std::size_t(j)];
            const auto [it, fresh] = local.emplace(c, std::uint32_t(cell.size()));
            if (fresh) cell.push_back(c);
            t[std::size_t(j)] = it->second;
        }
        tri.push_back(t);
    }
    const std::size_t V = cell.size();
    std::unordered_map<std::uint64_t, int> uses;
    const auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
    for (const auto& t : tri)
        for (int j = 0; j < 3; ++j) ++uses[key(t[std::size_t(j)], t[std::size_t((j + 1) % 3)])];
    std::vector<std::uint32_t> next(V, kNoIndex);
    std::size_t boundaryEdges = 0;
    for (const auto& t : tri)
        for (int j = 0; j < 3; ++j) {
            const std::uint32_t a = t[std::size_t(j)], b = t[std::size_t((j + 1) % 3)];
            if (uses[key(a, b)] != 1) continue;
            if (next[a] != kNoIndex) return false; // pinched
            next[a] = b;
            ++boundaryEdges;
        }
    if (long(V) - long((3 * tri.size() + boundaryEdges) / 2) + long(tri.size()) != 1) return false;
    std::vector<std::uint32_t> cycle;
    for (std::uint32_t v = 0; v < V && cycle.empty(); ++v)
        if (next[v] != kNoIndex)
            for (std::uint32_t w = v; cycle.size() <= boundaryEdges; w = next[w]) {
                cycle.push_back(w);
                if (next[w] == v) break;
            }
    if (cycle.size() != boundaryEdges) return false;
    // Position along the sides (0..4) of every boundary vertex's nearest side point.
    std::array<std::vector<double>, 4> cum;
    for (int k = 0; k < 4; ++k) {
        cum[std::size_t(k)].push_back(0);
        for (std::size_t i = 0; i + 1 < sides[std::size_t(k)].size(); ++i)
            cum[std::size_t(k)].push_back(cum[std::size_t(k)].back() + norm(sides[std::size_t(k)][i + 1] - sides[std::size_t(k)][i]));
        if (!(cum[std::size_t(k)].back() > 0)) return false;
    }
    std::vector<double> tau(cycle.size());
    for (std::size_t i = 0; i < cycle.size(); ++i) {
        const Vec3& x = surf.at(cell[cycle[i]]);
        double best = 1e300;
        for (int k = 0; k < 4; ++k) {
            const auto& L = sides[std::size_t(k)];
            for (std::size_t j = 0; j + 1 < L.size(); ++j) {
                const Vec3 q = geodesy::detail::closestOnSegment(x, L[j], L[j + 1]);
                const double dd = dot(x - q, x - q);
                if (dd < best) {
                    best = dd;
                    tau[i] = k + (cum[std::size_t(k)][j] + norm(q - L[j])) / cum[std::size_t(k)].back();
                }
            }
        }
    }
    // Once round in order, from the vertex nearest the first corner: steps back (vertices a
    // little off the arcs, whose nearest side point runs back) are held at the furthest
    // position reached, which keeps the boundary weakly convex.
    const std::size_t B = cycle.size();
    std::size_t i0 = 0;
    for (std::size_t i = 1; i < B; ++i)
        if (tau[i] < tau[i0]) i0 = i;
    std::vector<double> unwrapped(B);
    double pos = 0, reach = 0;
    for (std::size_t r = 0; r < B; ++r) {
        const std::size_t i = (i0 + r) % B;
        if (r > 0) {
            double step = tau[i] - tau[(i + B - 1) % B];
            if (step > 2) step -= 4;
            if (step < -2) step += 4;
            pos += step;
        }
        reach = std::max(reach, pos);
        unwrapped[i] = tau[i0] + reach;
    }
    {
        double step = tau[i0] - tau[(i0 + B - 1) % B];
        if (step > 2) step -= 4;
        if (step < -2) step += 4;
        if (std::abs(pos + step - 4) > 0.1 || reach > 4.05) return false;
    }
    for (std::size_t i = 0; i < B; ++i) tau[i] = std::min(unwrapped[i], tau[i0] + 4) - (unwrapped[i] >= 4 ? 4 : 0);
    std::vector<Vec2> uv(V, {0, 0});
    std::vector<char> fixed(V, 0);
    for (std::size_t i = 0; i < cycle.size(); ++i) {
        const double t = tau[i];
        const int k = std::min(3, int(t));
        const double f = t - k;
        uv[cycle[i]] = k == 0 ? Vec2{f, 0} : k == 1 ? Vec2{1, f} : k == 2 ? Vec2{1 - f, 1} : Vec2{0, 1 - f};
        fixed[cycle[i]] = 1;
    }
    // Mean-value weights on the surface's angles.
    std::vector<std::int64_t> col(V, -1);
    std::int64_t unknowns = 0;
    for (std::uint32_t v = 0; v < V; ++v)
        if (!fixed[v]) col[v] = unknowns++;
    if (unknowns > 0) {
        std::vector<std::unordered_map<std::uint32_t, double>> w(V);
        for (const auto& t : tri)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t i = t[std::size_t(k)], j = t[std::size_t((k + 1) % 3)], l = t[std::size_t((k + 2) % 3)];
                if (col[i] < 0) continue;
                const Vec3 a = surf.at(cell[j]) - surf.at(cell[i]), b = surf.at(cell[l]) - surf.at(cell[i]);
                const double la = norm(a), lb = norm(b);
                if (!(la > 0) || !(lb > 0)) continue;
                const double h = std::tan(0.5 * std::acos(std::clamp(dot(a, b) / (la * lb), -1.0, 1.0)));
                w[i][j] += h / la;
                w[i][l] += h / lb;
            }
        std::vector<Eigen::Triplet<double>> T;
        Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(unknowns, 2);
        for (std::uint32_t i = 0; i < V; ++i) {
            if (col[i] < 0) continue;
            // Sorted neighbours: the same sums in the same order on every run.
            std::vector<std::pair<std::uint32_t, double>> nb(w[i].begin(), w[i].end());
            std::sort(nb.begin(), nb.end());
            double sum = 0;
            for (const auto& [j, wij] : nb) {
                sum += wij;
                if (col[j] >= 0) T.emplace_back(col[i], col[j], -wij);
                else rhs(col[i], 0) += wij * uv[j][0], rhs(col[i], 1) += wij * uv[j][1];
            }
            T.emplace_back(col[i], col[i], sum > 0 ? sum : 1.0);
        }
        Eigen::SparseMatrix<double> L(unknowns, unknowns);
        L.setFromTriplets(T.begin(), T.end());
        Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
        lu.compute(L);
        if (lu.info() != Eigen::Success) return false;
        const Eigen::MatrixXd x = lu.solve(rhs);
        for (std::uint32_t v = 0; v < V; ++v)
            if (col[v] >= 0) uv[v] = {x(col[v], 0), x(col[v], 1)};
    }
    for (const auto& t : tri)
        if (cross2(uv[t[0]], uv[t[1]], uv[t[2]]) < -1e-12) return false;
    out.clear();
    for (int j = 1; j < n; ++j)
        for (int i = 1; i < m; ++i) {
            const Location at = locateAmong(
                tri.size(), [&](std::size_t f) { return std::array<Vec2, 3>{uv[tri[f][0]], uv[tri[f][1]], uv[tri[f][2]]}; },
                {double(i) / m, double(j) / n});
            if (at.minBary < -0.5) return false;
            const std::size_t bf = at.triangle;
            std::array<double, 3> bb = at.bary;
            for (double& b : bb) b = std::max(0.0, b);
            const double sum = bb[0] + bb[1] + bb[2];
            const Vec3 p = (bb[0] / sum) * surf.at(cell[tri[bf][0]]) + (bb[1] / sum) * surf.at(cell[tri[bf][1]]) +
                           (bb[2] / sum) * surf.at(cell[tri[bf][2]]);
            out.push_back({p, faces[bf]});
        }
    return true;
}

std::uint32_t nodeFace(const Surface& s, const QuadLayoutGraph& g, std::uint32_t n, std::uint32_t cell)
{
    if (cell != kNoIndex && !s.vertexFaces[cell].empty()) return s.vertexFaces[cell].front();
    if (g.nodes[n].sample != kNoIndex) return g.nodes[n].sample;
    for (const LayoutArc& a : g.arcs)
        if (!a.faceChain.empty() && (a.nodes[0] == n || a.nodes[1] == n))
            return a.nodes[0] == n ? a.faceChain.front() : a.faceChain.back();
    return 0;
}

std::uint32_t cellOf(const QuadLayoutGraph& g, const std::vector<std::uint32_t>& nodeCell, std::uint32_t n)
{
    return n < nodeCell.size() && nodeCell[n] != kNoIndex ? nodeCell[n] : g.nodes[n].cell;
}

Vec3 nodePoint(const TriangleMeshDomain& d, const QuadLayoutGraph& g, const std::vector<std::uint32_t>& nodeCell,
               std::uint32_t n)
{
    const std::uint32_t c = cellOf(g, nodeCell, n);
    return c != kNoIndex ? d.cell(c).position : g.nodes[n].position;
}

const std::vector<std::uint32_t>& chainOf(const QuadLayoutGraph& g, const std::vector<std::vector<std::uint32_t>>& arcChain,
                                          std::size_t a)
{
    return a < arcChain.size() && !arcChain[a].empty() ? arcChain[a] : g.arcs[a].faceChain;
}

/// A face chain for an arc that has none (its loop segment runs along other loops over its
/// whole length): from its first node's face through the first node's region, across an edge
/// of the arc's loop with the two nodes' regions on its sides, through the second region to
/// the second node's face — the crossing edge chosen for the shortest such chain.
std::vector<std::uint32_t> fallbackChain(const Surface& surf, const QuadLayoutGraph& g, const std::vector<DualLoop>& loops,
                                         std::uint32_t a, std::uint32_t face0, std::uint32_t face1)
{
    const LayoutArc& arc = g.arcs[a];
    const std::vector<std::uint32_t>& region = g.regions.sampleRegion;
    const std::uint32_t r0 = g.nodes[arc.nodes[0]].region, r1 = g.nodes[arc.nodes[1]].region;
    const auto bfs = [&](std::uint32_t from, std::uint32_t r) {
        std::vector<std::uint32_t> parent(surf.tri.size(), kNoIndex), depth(surf.tri.size(), kNoIndex);
        if (from == kNoIndex || region[from] != r) return std::make_pair(parent, depth);
        std::vector<std::uint32_t> queue{from};
        depth[from] = 0;
        for (std::size_t h = 0; h < queue.size(); ++h)
            for (int i = 0; i < 3; ++i) {
                const std::uint32_t n = surf.across(queue[h], i);
                if (n == kNoIndex || region[n] != r || depth[n] != kNoIndex) continue;
                depth[n] = depth[queue[h]] + 1;
                parent[n] = queue[h];
                queue.push_back(n);
            }
        return std::make_pair(parent, depth);
    };
    const auto [p0, d0] = bfs(face0, r0);
    const auto [p1, d1] = bfs(face1, r1);
    if (arc.loop >= loops.size()) return {};
    const auto& vs = loops[arc.loop].vertices;
    std::uint32_t bestF = kNoIndex, bestG = kNoIndex, best = kNoIndex;
    for (std::size_t j = 0; j < vs.size(); ++j) {
        const std::uint32_t u = vs[j].cell, v = vs[(j + 1) % vs.size()].cell;
        for (std::uint32_t f : surf.vertexFaces[u]) {
            int e = -1;
            for (int i = 0; i < 3; ++i) {
                const std::uint32_t x = surf.tri[f][std::size_t(i)], y = surf.tri[f][std::size_t((i + 1) % 3)];
                if ((x == u && y == v) || (x == v && y == u)) e = i;
            }
            if (e < 0) continue;
            const std::uint32_t h = surf.across(f, e);
            if (h == kNoIndex || d0[f] == kNoIndex || d1[h] == kNoIndex) continue;
            if (d0[f] + d1[h] < best) best = d0[f] + d1[h], bestF = f, bestG = h;
        }
    }
    if (bestF == kNoIndex) return {};
    std::vector<std::uint32_t> chain;
    for (std::uint32_t f = bestF; f != kNoIndex; f = p0[f]) chain.push_back(f);
    std::reverse(chain.begin(), chain.end());
    for (std::uint32_t f = bestG; f != kNoIndex; f = p1[f]) chain.push_back(f);
    return chain;
}

/// The surface boundary as walks: per boundary vertex the next and previous boundary vertex
/// with the surface on the left, and the face of the edge to the next one (kNoIndex inside).
struct BoundaryWalk {
    explicit BoundaryWalk(const Surface& surf)
        : next(surf.vertexFaces.size(), kNoIndex), prev(surf.vertexFaces.size(), kNoIndex),
          edgeFace(surf.vertexFaces.size(), kNoIndex)
    {
        for (std::uint32_t f = 0; f < surf.tri.size(); ++f)
            for (int i = 0; i < 3; ++i) {
                if (surf.across(f, i) != kNoIndex) continue;
                const std::uint32_t a = surf.tri[f][std::size_t(i)], b = surf.tri[f][std::size_t((i + 1) % 3)];
                next[a] = b;
                prev[b] = a;
                edgeFace[a] = f;
            }
    }
    bool any() const
    {
        return std::any_of(next.begin(), next.end(), [](std::uint32_t v) { return v != kNoIndex; });
    }
    std::vector<std::uint32_t> next, prev, edgeFace;
};

/// The polyline of a boundary arc: the mesh boundary from its first node's vertex to its
/// second's, through the end of its curve (nodes[0] lies left of the curve's segment: after the
/// curve's start, before its end when walking with the surface on the left). Empty where the
/// nodes are not boundary vertices round that curve end.
std::vector<Placed> boundaryLine(const Surface& surf, const BoundaryWalk& walk, const QuadLayoutGraph& g,
                                 const std::vector<DualLoop>& loops, const std::vector<std::uint32_t>& nodeCell,
                                 const std::vector<char>& isNodeCell, const std::vector<std::uint32_t>& chain,
                                 std::uint32_t a)
{
    const LayoutArc& arc = g.arcs[a];
    if (arc.loop >= loops.size() || !loops[arc.loop].open || loops[arc.loop].vertices.empty()) return {};
    const std::uint32_t c0 = cellOf(g, nodeCell, arc.nodes[0]), c1 = cellOf(g, nodeCell, arc.nodes[1]);
    if (c0 == kNoIndex || c1 == kNoIndex || walk.next[c0] == kNoIndex || walk.next[c1] == kNoIndex) return {};
    const std::size_t limit = surf.vertexFaces.size();
    // The first node cell met walking from @p e (forward or back), kNoIndex if none.
    const auto nearestNode = [&](std::uint32_t e, bool forward) {
        std::uint32_t v = e;
        for (std::size_t k = 0; k < limit; ++k) {
            v = forward ? walk.next[v] : walk.prev[v];
            if (v == kNoIndex) return kNoIndex;
            if (isNodeCell[v]) return v;
        }
        return kNoIndex;
    };
    struct Candidate {
        std::uint32_t end;
        bool forward; // the walk from nodes[0] to nodes[1]
    };
    std::vector<Candidate> fits;
    const DualLoop& curve = loops[arc.loop];
    for (int side = 0; side < 2; ++side) {
        const std::uint32_t e = side == 0 ? curve.vertices.front().cell : curve.vertices.back().cell;
        if (walk.next[e] == kNoIndex) continue;
        const bool forward = side == 0;
        if (nearestNode(e, !forward) == c0 && nearestNode(e, forward) == c1) fits.push_back({e, forward});
    }
    if (fits.empty()) return {};
    std::size_t pick = 0;
    if (fits.size() > 1 && !chain.empty()) {
        // Both curve ends fit (the same two nodes round both ends): the one the face chain passes.
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < fits.size(); ++i)
            for (std::uint32_t f : chain) {
                const Vec3 r = surf.d.frame(f).origin - surf.at(fits[i].end);
                if (dot(r, r) < best) best = dot(r, r), pick = i;
            }
    }
    const bool forward = fits[pick].forward;
    std::vector<Placed> out;
    std::uint32_t v = c0;
    for (std::size_t k = 0; k <= limit; ++k) {
        const std::uint32_t w = forward ? walk.next[v] : walk.prev[v];
        if (w == kNoIndex) return {};
        out.push_back({surf.at(v), forward ? walk.edgeFace[v] : walk.edgeFace[w]});
        v = w;
        if (v == c1) break;
    }
    if (v != c1) return {};
    out.push_back({surf.at(c1), out.back().face});
    return out;
}

} // namespace

std::vector<Vec3> arcPolyline(const TriangleMeshDomain& d, const QuadLayoutGraph& g, std::size_t arc,
                              const std::vector<std::uint32_t>& nodeCell,
                              const std::vector<std::vector<std::uint32_t>>& arcChain, const std::vector<DualLoop>* loops)
{
    if (loops && g.arcs[arc].boundary) {
        const Surface surf(d);
        const BoundaryWalk walk(surf);
        std::vector<char> isNodeCell(d.cellCount(), 0);
        for (std::uint32_t n = 0; n < g.nodes.size(); ++n)
            if (const std::uint32_t c = cellOf(g, nodeCell, n); c != kNoIndex) isNodeCell[c] = 1;
        const std::vector<Placed> line =
            boundaryLine(surf, walk, g, *loops, nodeCell, isNodeCell, chainOf(g, arcChain, arc), std::uint32_t(arc));
        if (!line.empty()) {
            std::vector<Vec3> pts;
            for (const Placed& p : line) pts.push_back(p.x);
            return pts;
        }
    }
    std::vector<Vec3> pts{nodePoint(d, g, nodeCell, g.arcs[arc].nodes[0])};
    for (std::uint32_t s : chainOf(g, arcChain, arc)) pts.push_back(d.frame(s).origin);
    pts.push_back(nodePoint(d, g, nodeCell, g.arcs[arc].nodes[1]));
    return pts;
}

double defaultQuadSize(const TriangleMeshDomain& d)
{
    double area = 0;
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) area += d.sampleArea(s);
    return std::sqrt(area / 4000);
}

LayoutQuadMesh extractQuadMesh(const TriangleMeshDomain& d, const QuadLayoutGraph& g, const std::vector<DualLoop>& loops,
                               const std::vector<std::uint32_t>& nodeCell,
                               const std::vector<std::vector<std::uint32_t>>& arcChain, const AlignedParam* param,
                               const QuadMeshOptions& opts)
{
    LayoutQuadMesh out;
    if (!g.validity.valid) {
        out.failure = "the layout is not valid (" + g.validity.failure + ")";
        return out;
    }
    const Surface surf(d);
    out.quadSize = opts.quadSize > 0 ? opts.quadSize : defaultQuadSize(d);
    const std::size_t N = g.nodes.size(), A = g.arcs.size();
    QuadMesh& qm = out.mesh;
    std::vector<std::uint32_t> pointFace;
    const auto add = [&](const Placed& p) {
        qm.positions.push_back(p.x);
        pointFace.push_back(p.face);
        return std::uint32_t(qm.positions.size() - 1);
    };

    // === Nodes
    std::vector<std::uint32_t> nodeId(N);
    for (std::uint32_t n = 0; n < N; ++n) {
        const std::uint32_t c = cellOf(g, nodeCell, n);
        nodeId[n] = add({nodePoint(d, g, nodeCell, n), nodeFace(surf, g, n, c)});
    }

    // === Arc polylines (with the face each segment starts in) and chord counts. Boundary arcs
    // follow the mesh boundary between their nodes (thesis 6.3: the boundary is an iso-line of
    // the boundary-aligned map), the others their face chains, straightened.
    const BoundaryWalk walk(surf);
    const bool open = walk.any();
    std::vector<char> isNodeCell(open ? d.cellCount() : 0, 0);
    if (open)
        for (std::uint32_t n = 0; n < N; ++n)
            if (const std::uint32_t c = cellOf(g, nodeCell, n); c != kNoIndex) isNodeCell[c] = 1;
    std::vector<std::vector<Placed>> line(A);
    std::vector<double> length(A, 0);
    for (std::uint32_t a = 0; a < A; ++a) {
        const std::uint32_t f0 = pointFace[nodeId[g.arcs[a].nodes[0]]], f1 = pointFace[nodeId[g.arcs[a].nodes[1]]];
        if (g.arcs[a].boundary) {
            line[a] = boundaryLine(surf, walk, g, loops, nodeCell, isNodeCell, chainOf(g, arcChain, a), a);
            if (!line[a].empty()) {
                ++out.arcsAlongBoundary;
                for (std::size_t i = 0; i + 1 < line[a].size(); ++i) length[a] += norm(line[a][i + 1].x - line[a][i].x);
                continue;
            }
        }
        std::vector<std::uint32_t> ch = chainOf(g, arcChain, a);
        if (ch.empty()) {
            ch = fallbackChain(surf, g, loops, a, f0, f1);
            out.arcsWithoutChain += 1;
        }
        line[a].push_back({qm.positions[nodeId[g.arcs[a].nodes[0]]], f0});
        for (std::uint32_t f : ch) line[a].push_back({d.frame(f).origin, f});
        line[a].push_back({qm.positions[nodeId[g.arcs[a].nodes[1]]], f1});
        line[a] = straighten(surf, line[a], opts.arcSmoothingSteps);
        for (std::size_t i = 0; i + 1 < line[a].size(); ++i) length[a] += norm(line[a][i + 1].x - line[a][i].x);
    }
    detail::UnionFind chords(A);
    for (const LayoutPatch& p : g.patches) {
        chords.unite(p.arcs[0], p.arcs[2]);
        chords.unite(p.arcs[1], p.arcs[3]);
    }
    std::vector<double> chordSum(A, 0);
    std::vector<int> chordArcs(A, 0);
    for (std::uint32_t a = 0; a < A; ++a) {
        chordSum[chords.find(a)] += length[a];
        ++chordArcs[chords.find(a)];
    }
    std::vector<int> count(A);
    for (std::uint32_t a = 0; a < A; ++a) {
        const std::uint32_t r = chords.find(a);
        count[a] = std::max(1, int(std::lround(chordSum[r] / chordArcs[r] / out.quadSize)));
    }

    // === Patch charts of the parameterisation: faces between the straightened arcs (flood
    // fill from the patch's loop crossing, bounded by the faces the arcs pass through), the
    // parameterisation transferred breadth first into one chart (the FIFO transfer of 6.4.2);
    // used where the chart is injective and its corners form a convex quadrilateral.
    const std::size_t S = d.sampleCount();
    std::vector<PatchChart> charts(g.patches.size());
    const bool haveParam = param && param->cornerUV.size() == S;
    {
        double meanEdge = 0;
        for (std::uint32_t f = 0; f < S; ++f) meanEdge += norm(surf.at(surf.tri[f][1]) - surf.at(surf.tri[f][0]));
        meanEdge /= double(std::max<std::size_t>(S, 1));
        std::vector<char> barrier(S, 0);
        // Consecutive samples in faces that share only a vertex: the arc passed the faces
        // between them on the shorter way round that vertex; faces that share nothing had one
        // skipped between them: close that gap generously.
        const auto markAround = [&](std::uint32_t f0, std::uint32_t f1) {
            int shared = 0;
            std::uint32_t v = kNoIndex;
            for (std::uint32_t c : surf.tri[f0])
                if (std::find(surf.tri[f1].begin(), surf.tri[f1].end(), c) != surf.tri[f1].end()) ++shared, v = c;
            if (shared == 2) return;
            if (shared == 1) {
                std::array<std::vector<std::uint32_t>, 2> fan;
                for (int dir = 0; dir < 2; ++dir)
                    for (std::uint32_t f = f0; fan[std::size_t(dir)].size() <= surf.vertexFaces[v].size();) {
                        int j = 0;
                        while (surf.tri[f][std::size_t(j)] != v) ++j;
                        // Edge (v, next) turns one way round v, edge (prev, v) the other.
                        f = surf.across(f, dir == 0 ? j : (j + 2) % 3);
                        if (f == kNoIndex || f == f1) break;
                        fan[std::size_t(dir)].push_back(f);
                    }
                for (std::uint32_t h : fan[fan[0].size() <= fan[1].size() ? 0 : 1]) barrier[h] = 1;
                return;
            }
            for (std::uint32_t f : {f0, f1})
                for (std::uint32_t c : surf.tri[f])
                    for (std::uint32_t h : surf.vertexFaces[c]) barrier[h] = 1;
        };
        for (std::uint32_t a = 0; a < A; ++a) {
            const std::vector<Placed>& L = line[a];
            std::uint32_t prev = L.front().face;
            for (std::size_t i = 0; i + 1 < L.size(); ++i) {
                const int samples = 1 + int(norm(L[i + 1].x - L[i].x) / (0.25 * meanEdge));
                for (int k = 0; k <= samples; ++k) {
                    const double t = double(k) / samples;
                    const std::uint32_t f = surf.project(L[i].x + t * (L[i + 1].x - L[i].x), prev).second;
                    barrier[f] = 1;
                    if (f != prev) markAround(prev, f);
                    prev = f;
                }
            }
        }
        for (std::uint32_t pi = 0; pi < g.patches.size(); ++pi) {
            const LayoutPatch& P = g.patches[pi];
            PatchChart& C = charts[pi];
            std::vector<char> in(S, 0);
            std::vector<std::uint32_t> flood;
            for (std::uint32_t f : surf.vertexFaces[P.cell])
                if (!barrier[f]) in[f] = 1, flood.push_back(f);
            for (std::size_t h = 0; h < flood.size(); ++h)
                for (int i = 0; i < 3; ++i) {
                    const std::uint32_t n = surf.across(flood[h], i);
                    if (n == kNoIndex || in[n] || barrier[n]) continue;
                    in[n] = 1;
                    flood.push_back(n);
                }
            if (flood.empty()) continue;
            // The barrier faces beside the patch and two rings beyond: the parameterisation's
            // iso-lines run near the straightened arcs, not on them.
            const std::size_t interior = flood.size();
            std::size_t firstRing = interior; // end of the barrier faces beside the patch
            for (int ring = 0, from = 0; ring < 3; ++ring) {
                const std::size_t to = flood.size();
                if (ring == 1) firstRing = to;
                for (std::size_t h = std::size_t(from); h < to; ++h)
                    for (int i = 0; i < 3; ++i) {
                        const std::uint32_t n = surf.across(flood[h], i);
                        if (n != kNoIndex && !in[n]) in[n] = 1, flood.push_back(n);
                    }
                from = int(to);
            }
            double patchArea = 0;
            for (std::size_t h = 0; h < interior; ++h) patchArea += d.sampleArea(flood[h]);
            const double expected = double(count[P.arcs[0]]) * count[P.arcs[1]] * out.quadSize * out.quadSize;
            // A patch with a side on the mesh boundary may hold far more area than its arcs'
            // lengths suggest (a bowl whose rim is the boundary); with a parameterisation its
            // flood fill is checked in the chart instead (below).
            bool besideBoundary = false;
            for (std::uint32_t a : P.arcs) besideBoundary = besideBoundary || g.arcs[a].boundary;
            const bool checkInChart = besideBoundary && haveParam;
            C.besideBoundary = besideBoundary;
            if (!checkInChart && patchArea > 3 * expected + 1e-300) continue; // leaked through a gap in the barrier
            C.interiorFaces.assign(flood.begin(), flood.begin() + std::ptrdiff_t(interior));
            C.sideFaces.assign(flood.begin() + std::ptrdiff_t(interior), flood.begin() + std::ptrdiff_t(firstRing));
            if (!haveParam) continue;
            // Breadth-first transfer of the charts into the first face's.
            std::vector<std::int64_t> slot(S, -1);
            std::vector<Rigid> map(S);
            std::vector<std::uint32_t> queue{flood.front()};
            slot[flood.front()] = 0;
            std::vector<char> isInterior;
            if (checkInChart) {
                isInterior.assign(S, 0);
                for (std::size_t h = 0; h < interior; ++h) isInterior[flood[h]] = 1;
            }
            // Beside the boundary the interior is conquered first, through its own links only (a
            // patch that meets itself along an arc, round a tube, is cut open along it), then the
            // faces round it ring by ring from every side they are reached from: a face on an arc
            // the patch meets itself along gets a copy from each side.
            for (std::size_t h = 0; h < queue.size(); ++h) {
                const std::uint32_t f = queue[h];
                for (std::uint32_t l : d.sampleLinks(f)) {
                    const std::uint32_t n = d.link(l).a == f ? d.link(l).b : d.link(l).a;
                    if (!in[n] || slot[n] >= 0 || (checkInChart && !isInterior[n])) continue;
                    slot[n] = std::int64_t(queue.size());
                    map[n] = compose(map[f], acrossLink(d, *param, l, n));
                    queue.push_back(n);
                }
            }
            bool injective = queue.size() == (checkInChart ? interior : flood.size());
            for (std::size_t h = 0; h < queue.size() && injective; ++h) {
                const std::uint32_t f = queue[h];
                std::array<Vec2, 3> t;
                for (int i = 0; i < 3; ++i) t[std::size_t(i)] = map[f](param->cornerUV[f][std::size_t(i)]);
                if (!(cross2(t[0], t[1], t[2]) > 0) && h < interior) injective = false;
                C.faces.push_back(f);
                C.uv.push_back(t);
            }
            if (!injective) continue;
            if (checkInChart) {
                std::vector<std::pair<std::uint32_t, Rigid>> layer;
                for (std::uint32_t f : queue) layer.push_back({f, map[f]});
                std::vector<std::vector<Vec2>> placed(S); // per face: its copies' first corner
                for (int ring = 0; ring < 3; ++ring) {
                    std::vector<std::pair<std::uint32_t, Rigid>> next;
                    for (const auto& [f, m] : layer)
                        for (std::uint32_t l : d.sampleLinks(f)) {
                            const std::uint32_t n = d.link(l).a == f ? d.link(l).b : d.link(l).a;
                            if (!in[n] || isInterior[n]) continue;
                            const Rigid mn = compose(m, acrossLink(d, *param, l, n));
                            std::array<Vec2, 3> t;
                            for (int i = 0; i < 3; ++i) t[std::size_t(i)] = mn(param->cornerUV[n][std::size_t(i)]);
                            bool known = false;
                            for (const Vec2& y : placed[n])
                                known = known || std::hypot(t[0][0] - y[0], t[0][1] - y[1]) <= 1e-9 * (1 + std::hypot(y[0], y[1]));
                            if (known) continue;
                            placed[n].push_back(t[0]);
                            next.push_back({n, mn});
                            C.faces.push_back(n);
                            C.uv.push_back(t);
                        }
                    layer = std::move(next);
                }
            }
            if (checkInChart) {
                // Corners: the copies of each corner's vertex among the patch's faces and those
                // beside it (two where the patch meets itself, e.g. round a tube), the choice
                // that makes the largest counter-clockwise convex quadrilateral; then the leak
                // check: the interior's parametric area against that quadrilateral's.
                std::array<std::vector<Vec2>, 4> copies;
                double size = 0;
                for (std::size_t h = 0; h < C.faces.size(); ++h)
                    for (int i = 0; i < 3; ++i)
                        size = std::max(size, std::max(std::abs(C.uv[h][std::size_t(i)][0]), std::abs(C.uv[h][std::size_t(i)][1])));
                for (int k = 0; k < 4; ++k) {
                    const std::uint32_t c = cellOf(g, nodeCell, P.corners[std::size_t(k)]);
                    if (c == kNoIndex) continue;
                    for (std::size_t h = 0; h < C.faces.size(); ++h) {
                        const int j = cornerIndexOf(surf.tri[C.faces[h]], c);
                        if (j < 0) continue;
                        const Vec2& x = C.uv[h][std::size_t(j)];
                        bool known = false;
                        for (const Vec2& y : copies[std::size_t(k)])
                            known = known || std::hypot(x[0] - y[0], x[1] - y[1]) <= 1e-6 * size;
                        if (!known) copies[std::size_t(k)].push_back(x);
                    }
                }
                double inside = 0;
                for (std::size_t h = 0; h < interior; ++h) inside += 0.5 * cross2(C.uv[h][0], C.uv[h][1], C.uv[h][2]);
                std::size_t combinations = 1;
                for (const auto& cs : copies) combinations *= cs.size();
                double bestMiss = std::numeric_limits<double>::infinity(), bestArea = 0;
                for (std::size_t m = 0; m < combinations && combinations <= 4096; ++m) {
                    std::array<Vec2, 4> q;
                    for (std::size_t k = 0, r = m; k < 4; r /= copies[k].size(), ++k) q[k] = copies[k][r % copies[k].size()];
                    bool convex = true;
                    for (int k = 0; k < 4; ++k)
                        convex = convex && cross2(q[std::size_t(k)], q[std::size_t((k + 1) % 4)], q[std::size_t((k + 2) % 4)]) > 0;
                    const double area = 0.5 * (cross2(q[0], q[1], q[2]) + cross2(q[0], q[2], q[3]));
                    // The interior fills the quadrilateral up to the arcs' barrier strips.
                    if (convex && std::abs(area - inside) < bestMiss) bestMiss = std::abs(area - inside), bestArea = area, C.corner = q;
                }
                // Leaked through a gap in the barrier, or no quadrilateral the interior fills.
                C.ok = bestArea > 0 && inside <= 1.5 * bestArea && inside >= 0.5 * bestArea;
                continue;
            }
            // Corners: each node's vertex reached from the patch's faces by the shortest chain
            // of faces (so from the patch's side of the node), its chart carried along.
            bool corners = true;
            for (int k = 0; k < 4 && corners; ++k) {
                const std::uint32_t c = cellOf(g, nodeCell, P.corners[std::size_t(k)]);
                corners = false;
                if (c == kNoIndex) break;
                // From the face of the arc's first point after the corner where that lies in
                // the chart: a node met at two corners (round a handle) then gets both copies.
                const std::vector<Placed>& L = line[P.arcs[std::size_t(k)]];
                const std::uint32_t near = L[P.forward[std::size_t(k)] ? 1 : L.size() - 2].face;
                // Only from the patch and the faces beside it: the outer rings can reach round
                // another node, where their charts differ by that node's rotation.
                std::vector<std::uint32_t> front(flood.begin(), flood.begin() + std::ptrdiff_t(firstRing));
                if (std::find(front.begin(), front.end(), near) != front.end()) front = {near};
                std::vector<char> seen(S, 0);
                for (std::uint32_t f : front) seen[f] = 1;
                std::vector<Rigid> fmap(S);
                for (std::uint32_t f : queue) fmap[f] = map[f];
                for (int depth = 0; depth < 6 && !corners; ++depth) {
                    for (std::uint32_t f : front)
                        for (int j = 0; j < 3 && !corners; ++j)
                            if (surf.tri[f][std::size_t(j)] == c) {
                                C.corner[std::size_t(k)] = fmap[f](param->cornerUV[f][std::size_t(j)]);
                                corners = true;
                            }
                    std::vector<std::uint32_t> next;
                    for (std::uint32_t f : front)
                        for (std::uint32_t l : d.sampleLinks(f)) {
                            const std::uint32_t n = d.link(l).a == f ? d.link(l).b : d.link(l).a;
                            if (seen[n]) continue;
                            seen[n] = 1;
                            fmap[n] = compose(fmap[f], acrossLink(d, *param, l, n));
                            next.push_back(n);
                        }
                    front = std::move(next);
                }
            }
            for (int k = 0; k < 4 && corners; ++k)
                corners = cross2(C.corner[std::size_t(k)], C.corner[std::size_t((k + 1) % 4)], C.corner[std::size_t((k + 2) % 4)]) > 0;
            C.ok = corners;
        }
    }
    if (opts.parametricUnit > 0) {
        // Integer sizes (6.7): a chord's count is its patches' side in the map, in units (the
        // map's sizes are whole multiples of it with LayoutEmbeddingOptions::integerSize).
        std::vector<int> chordCount(A, 0);
        for (std::uint32_t pi = 0; pi < g.patches.size(); ++pi) {
            if (!charts[pi].ok) continue;
            for (std::size_t k = 0; k < 4; ++k) {
                const Vec2 &p = charts[pi].corner[k], &q = charts[pi].corner[(k + 1) % 4];
                const double side = std::hypot(q[0] - p[0], q[1] - p[1]);
                int& c = chordCount[chords.find(g.patches[pi].arcs[k])];
                if (c == 0) c = std::max(1, int(std::lround(side / opts.parametricUnit)));
            }
        }
        for (std::uint32_t a = 0; a < A; ++a)
            if (const int c = chordCount[chords.find(a)]; c > 0) {
                count[a] = c;
            }
    }
    const auto chartPoint = [&](const PatchChart& C, double s, double t, Placed& p) {
        const auto& c = C.corner;
        const Vec2 x{(1 - s) * (1 - t) * c[0][0] + s * (1 - t) * c[1][0] + s * t * c[2][0] + (1 - s) * t * c[3][0],
                     (1 - s) * (1 - t) * c[0][1] + s * (1 - t) * c[1][1] + s * t * c[2][1] + (1 - s) * t * c[3][1]};
        return locateInChart(surf, C, x, p);
    };

    // === Points along arcs, shared by the patches on both sides: from the chart of a patch
    // beside the arc where one holds them all, else at equal arc length along the arc
    std::vector<std::vector<std::uint32_t>> arcPoints(A);
    std::vector<std::vector<std::pair<std::uint32_t, int>>> besideArc(A);
    for (std::uint32_t pi = 0; pi < g.patches.size(); ++pi)
        for (int k = 0; k < 4; ++k) besideArc[g.patches[pi].arcs[std::size_t(k)]].push_back({pi, k});
    for (std::uint32_t a = 0; a < A; ++a) {
        std::vector<Placed> fromChart;
        for (const auto& [pi, k] : besideArc[a]) {
            if (!charts[pi].ok) continue;
            const LayoutPatch& P = g.patches[pi];
            fromChart.clear();
            for (int i = 1; i < count[a]; ++i) {
                const double f = double(i) / count[a];
                const double along = P.forward[std::size_t(k)] ? f : 1 - f; // from corner k
                const double s = k == 0 ? along : k == 1 ? 1.0 : k == 2 ? 1 - along : 0.0;
                const double t = k == 0 ? 0.0 : k == 1 ? along : k == 2 ? 1.0 : 1 - along;
                Placed q;
                if (!chartPoint(charts[pi], s, t, q)) break;
                fromChart.push_back(q);
            }
            if (int(fromChart.size()) == count[a] - 1) break;
            fromChart.clear();
        }
        if (!fromChart.empty() || count[a] == 1) {
            arcPoints[a].push_back(nodeId[g.arcs[a].nodes[0]]);
            for (const Placed& q : fromChart) arcPoints[a].push_back(add(q));
            arcPoints[a].push_back(nodeId[g.arcs[a].nodes[1]]);
            ++out.arcsFromParameterisation;
            continue;
        }
        const std::vector<Placed>& L = line[a];
        arcPoints[a].push_back(nodeId[g.arcs[a].nodes[0]]);
        std::size_t seg = 0;
        double before = 0; // length of the segments before seg
        for (int i = 1; i < count[a]; ++i) {
            const double s = length[a] * i / count[a];
            while (seg + 2 < L.size() && before + norm(L[seg + 1].x - L[seg].x) < s) before += norm(L[seg + 1].x - L[seg].x), ++seg;
            const double l = norm(L[seg + 1].x - L[seg].x);
            const double t = l > 0 ? std::clamp((s - before) / l, 0.0, 1.0) : 0.0;
            const auto [x, f] = surf.project(L[seg].x + t * (L[seg + 1].x - L[seg].x), L[seg].face);
            arcPoints[a].push_back(add({x, f}));
        }
        arcPoints[a].push_back(nodeId[g.arcs[a].nodes[1]]);
    }

    std::vector<char> usedChart(g.patches.size(), 0);
    // Per patch its grid of quad-mesh points, (m + 1) × (n + 1) row-major, for (u, v) below.
    struct PatchGrid {
        int m = 0, n = 0;
        std::vector<std::uint32_t> point;
    };
    std::vector<PatchGrid> grids(g.patches.size());
    // A quad faces against the surface beneath when its diagonals' normal points away from
    // the normals of the faces its corners lie on.
    const auto facesAgainst = [&](const std::array<std::uint32_t, 4>& q) {
        const Vec3 nq = cross(qm.positions[q[2]] - qm.positions[q[0]], qm.positions[q[3]] - qm.positions[q[1]]);
        Vec3 ns{0, 0, 0};
        for (std::uint32_t v : q) ns = ns + surf.faceNormal[pointFace[v]];
        return norm(nq) > 1e-12 * out.quadSize * out.quadSize && dot(nq, ns) < 0;
    };

    // === Patches: m × n grids, Coons interiors projected and smoothed
    for (std::uint32_t pi = 0; pi < g.patches.size(); ++pi) {
        const LayoutPatch& P = g.patches[pi];
        const std::array<bool, 4>& forward = P.forward;
        const int m = count[P.arcs[0]], n = count[P.arcs[1]];
        const auto side = [&](int k, int index) { // index-th point of side k from corner k
            const std::vector<std::uint32_t>& pts = arcPoints[P.arcs[std::size_t(k)]];
            const int len = int(pts.size()) - 1;
            return pts[std::size_t(forward[std::size_t(k)] ? index : len - index)];
        };
        std::vector<std::uint32_t> grid(std::size_t((m + 1) * (n + 1)));
        std::vector<Placed> chartGrid; // a chart grid beside the boundary that faces against the surface somewhere
        const auto at = [&](int i, int j) -> std::uint32_t& { return grid[std::size_t(j * (m + 1) + i)]; };
        for (int i = 0; i <= m; ++i) {
            at(i, 0) = side(0, i);
            at(i, n) = side(2, m - i);
        }
        for (int j = 0; j <= n; ++j) {
            at(m, j) = side(1, j);
            at(0, j) = side(3, n - j);
        }
        // Interior: from the patch's chart where every point lies in it; else transfinite
        // interpolation of the four arcs, projected from the face of the point before it in
        // its row, then Laplacian steps each followed by projection.
        if (charts[pi].ok) {
            std::vector<Placed> inside;
            for (int j = 1; j < n; ++j)
                for (int i = 1; i < m; ++i) {
                    Placed q;
                    if (!chartPoint(charts[pi], double(i) / m, double(j) / n, q)) break;
                    inside.push_back(q);
                }
            // Beside the boundary a chart grid with quads facing against the surface (where the
            // barrier of an arc and the map's iso-line part) competes with the transfinite one.
            std::size_t chartFlips = 0;
            if (inside.size() == std::size_t((m - 1) * (n - 1)) && charts[pi].besideBoundary) {
                const auto point = [&](int i, int j) -> std::pair<Vec3, std::uint32_t> {
                    if (i > 0 && i < m && j > 0 && j < n) {
                        const Placed& q = inside[std::size_t((j - 1) * (m - 1) + (i - 1))];
                        return {q.x, q.face};
                    }
                    return {qm.positions[at(i, j)], pointFace[at(i, j)]};
                };
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < m; ++i) {
                        const auto p0 = point(i, j), p1 = point(i + 1, j), p2 = point(i + 1, j + 1), p3 = point(i, j + 1);
                        const Vec3 nq = cross(p2.first - p0.first, p3.first - p1.first);
                        const Vec3 ns = surf.faceNormal[p0.second] + surf.faceNormal[p1.second] + surf.faceNormal[p2.second] +
                                        surf.faceNormal[p3.second];
                        chartFlips += norm(nq) > 1e-12 * out.quadSize * out.quadSize && dot(nq, ns) < 0;
                    }
                if (chartFlips > 0) chartGrid = inside;
            }
            if (inside.size() == std::size_t((m - 1) * (n - 1)) && chartFlips == 0) {
                std::size_t k = 0;
                for (int j = 1; j < n; ++j)
                    for (int i = 1; i < m; ++i) at(i, j) = add(inside[k++]);
                ++out.patchesFromParameterisation;
                usedChart[pi] = 1;
                for (int j = 0; j < n; ++j)
                    for (int i = 0; i < m; ++i) {
                        qm.quads.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
                        qm.quadPatch.push_back(pi);
                    }
                grids[pi] = {m, n, grid};
                continue;
            }
        }
        const auto X = [&](int i, int j) { return qm.positions[at(i, j)]; };
        for (int j = 1; j < n; ++j)
            for (int i = 1; i < m; ++i) {
                const double s = double(i) / m, t = double(j) / n;
                const Vec3 c = (1 - t) * X(i, 0) + t * X(i, n) + (1 - s) * X(0, j) + s * X(m, j) -
                               ((1 - s) * (1 - t) * X(0, 0) + s * (1 - t) * X(m, 0) + s * t * X(m, n) + (1 - s) * t * X(0, n));
                const auto [x, f] = surf.project(c, pointFace[at(i - 1, j)]);
                at(i, j) = add({x, f});
            }
        for (int step = 0; step < opts.smoothingSteps && m > 1 && n > 1; ++step) {
            std::vector<Placed> next;
            for (int j = 1; j < n; ++j)
                for (int i = 1; i < m; ++i) {
                    const Vec3 c = 0.25 * (X(i - 1, j) + X(i + 1, j) + X(i, j - 1) + X(i, j + 1));
                    const auto [x, f] = surf.project(c, pointFace[at(i, j)]);
                    next.push_back({x, f});
                }
            std::size_t k = 0;
            for (int j = 1; j < n; ++j)
                for (int i = 1; i < m; ++i, ++k) {
                    qm.positions[at(i, j)] = next[k].x;
                    pointFace[at(i, j)] = next[k].face;
                }
        }
        // Where that leaves quads facing against the surface, a Tutte map of the patch's faces
        // (those between its arcs and beside them) onto the square, if it does better.
        const auto flipped = [&] {
            std::size_t count = 0;
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < m; ++i) count += facesAgainst({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
            return count;
        };
        if (const std::size_t coonsFlipped = flipped(); coonsFlipped > 0) {
            std::vector<std::uint32_t> faces = charts[pi].interiorFaces;
            faces.insert(faces.end(), charts[pi].sideFaces.begin(), charts[pi].sideFaces.end());
            std::array<std::vector<Vec3>, 4> sides;
            for (int k = 0; k < 4; ++k) {
                for (const Placed& q : line[P.arcs[std::size_t(k)]]) sides[std::size_t(k)].push_back(q.x);
                if (!forward[std::size_t(k)]) std::reverse(sides[std::size_t(k)].begin(), sides[std::size_t(k)].end());
            }
            std::vector<Placed> inside;
            if (tutteGrid(surf, faces, sides, m, n, inside)) {
                std::vector<Placed> coons;
                for (int j = 1; j < n; ++j)
                    for (int i = 1; i < m; ++i) coons.push_back({qm.positions[at(i, j)], pointFace[at(i, j)]});
                const auto place = [&](const std::vector<Placed>& pts) {
                    std::size_t k = 0;
                    for (int j = 1; j < n; ++j)
                        for (int i = 1; i < m; ++i, ++k) qm.positions[at(i, j)] = pts[k].x, pointFace[at(i, j)] = pts[k].face;
                };
                place(inside);
                if (flipped() < coonsFlipped) ++out.patchesFromTutte;
                else place(coons);
            }
        }
        if (!chartGrid.empty()) {
            // The chart's grid where it faces against the surface less than the other one.
            std::vector<Placed> other;
            for (int j = 1; j < n; ++j)
                for (int i = 1; i < m; ++i) other.push_back({qm.positions[at(i, j)], pointFace[at(i, j)]});
            const std::size_t otherFlips = flipped();
            std::size_t k = 0;
            for (int j = 1; j < n; ++j)
                for (int i = 1; i < m; ++i, ++k) qm.positions[at(i, j)] = chartGrid[k].x, pointFace[at(i, j)] = chartGrid[k].face;
            if (flipped() < otherFlips) {
                ++out.patchesFromParameterisation;
                usedChart[pi] = 1;
            } else {
                k = 0;
                for (int j = 1; j < n; ++j)
                    for (int i = 1; i < m; ++i, ++k) qm.positions[at(i, j)] = other[k].x, pointFace[at(i, j)] = other[k].face;
            }
        }
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < m; ++i) {
                qm.quads.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
                qm.quadPatch.push_back(pi);
            }
        grids[pi] = {m, n, grid};
    }

    // (u, v) of a point of a patch whose grid did not come from its chart: in the grid quad
    // nearest to it, the inverse of the quad's bilinear map in the quad's plane.
    const auto gridUV = [&](const PatchGrid& G, const Vec3& x) {
        std::array<double, 2> best{-1, -1};
        double bestDist = std::numeric_limits<double>::infinity();
        for (int j = 0; j < G.n; ++j)
            for (int i = 0; i < G.m; ++i) {
                const std::array<Vec3, 4> c{qm.positions[G.point[std::size_t(j * (G.m + 1) + i)]],
                                            qm.positions[G.point[std::size_t(j * (G.m + 1) + i + 1)]],
                                            qm.positions[G.point[std::size_t((j + 1) * (G.m + 1) + i + 1)]],
                                            qm.positions[G.point[std::size_t((j + 1) * (G.m + 1) + i)]]};
                Vec3 e1 = c[1] - c[0] + (c[2] - c[3]);
                const Vec3 nq = cross(c[2] - c[0], c[3] - c[1]);
                if (!(norm(nq) > 0) || !(norm(e1) > 0)) continue;
                const Vec3 nn = (1 / norm(nq)) * nq;
                e1 = e1 - dot(e1, nn) * nn;
                if (!(norm(e1) > 0)) continue;
                e1 = (1 / norm(e1)) * e1;
                const Vec3 e2 = cross(nn, e1);
                const auto flat = [&](const Vec3& q) { return Vec2{dot(q - c[0], e1), dot(q - c[0], e2)}; };
                const Vec2 st = inverseBilinear({flat(c[0]), flat(c[1]), flat(c[2]), flat(c[3])}, flat(x));
                const double s0 = st[0], t0 = st[1];
                const Vec3 back = (1 - s0) * (1 - t0) * c[0] + s0 * (1 - t0) * c[1] + s0 * t0 * c[2] + (1 - s0) * t0 * c[3];
                const double dist = norm(back - x);
                if (dist < bestDist) bestDist = dist, best = {(i + s0) / G.m, (j + t0) / G.n};
            }
        return best;
    };

    // === Per vertex of the mesh: its patch (the flood fill that reached it first, else the
    // nearest such vertex's) and, where the patch came from its chart, (u, v) in [0, 1]².
    out.vertexPatch.assign(d.cellCount(), kNoIndex);
    out.vertexUV.assign(d.cellCount(), {-1, -1});
    for (std::uint32_t pi = 0; pi < g.patches.size(); ++pi) {
        const PatchChart& C = charts[pi];
        std::unordered_map<std::uint32_t, std::size_t> chartSlot;
        if (usedChart[pi])
            for (std::size_t i = 0; i < C.faces.size(); ++i) chartSlot.emplace(C.faces[i], i);
        for (std::uint32_t f : C.interiorFaces)
            for (int j = 0; j < 3; ++j) {
                const std::uint32_t c = surf.tri[f][std::size_t(j)];
                if (out.vertexPatch[c] != kNoIndex) continue;
                out.vertexPatch[c] = pi;
                const auto it = chartSlot.find(f);
                if (it == chartSlot.end()) continue;
                out.vertexUV[c] = inverseBilinear(C.corner, C.uv[it->second][std::size_t(j)]);
            }
    }
    if (open) {
        // Vertices on the mesh boundary lie only on the barrier faces of the boundary arcs: the
        // patch whose chart holds them inside its rectangle (any copy of the faces round it),
        // else the first patch beside them.
        std::vector<char> before(d.cellCount(), 0);
        for (std::uint32_t c = 0; c < d.cellCount(); ++c) before[c] = out.vertexPatch[c] != kNoIndex;
        for (std::uint32_t pi = 0; pi < g.patches.size(); ++pi) {
            if (!usedChart[pi]) continue;
            const PatchChart& C = charts[pi];
            const auto& k = C.corner;
            const double size = std::hypot(k[2][0] - k[0][0], k[2][1] - k[0][1]);
            for (std::size_t h = 0; h < C.faces.size(); ++h)
                for (int j = 0; j < 3; ++j) {
                    const std::uint32_t c = surf.tri[C.faces[h]][std::size_t(j)];
                    if (!d.cell(c).boundary || before[c] || out.vertexPatch[c] != kNoIndex) continue;
                    const Vec2& x = C.uv[h][std::size_t(j)];
                    const std::array<double, 2> st = inverseBilinear(k, x);
                    const double s0 = st[0], t0 = st[1];
                    const Vec2 back{(1 - s0) * (1 - t0) * k[0][0] + s0 * (1 - t0) * k[1][0] + s0 * t0 * k[2][0] + (1 - s0) * t0 * k[3][0],
                                    (1 - s0) * (1 - t0) * k[0][1] + s0 * (1 - t0) * k[1][1] + s0 * t0 * k[2][1] + (1 - s0) * t0 * k[3][1]};
                    if (std::hypot(back[0] - x[0], back[1] - x[1]) > 1e-6 * size) continue;
                    out.vertexPatch[c] = pi;
                    out.vertexUV[c] = st;
                }
        }
        for (std::uint32_t pi = 0; pi < g.patches.size(); ++pi)
            for (std::uint32_t f : charts[pi].sideFaces)
                for (std::uint32_t c : surf.tri[f])
                    if (d.cell(c).boundary && out.vertexPatch[c] == kNoIndex) out.vertexPatch[c] = pi;
    }
    {
        std::vector<std::uint32_t> queue;
        for (std::uint32_t c = 0; c < d.cellCount(); ++c)
            if (out.vertexPatch[c] != kNoIndex) queue.push_back(c);
        for (std::size_t h = 0; h < queue.size(); ++h)
            for (std::uint32_t f : surf.vertexFaces[queue[h]])
                for (std::uint32_t c : surf.tri[f])
                    if (out.vertexPatch[c] == kNoIndex) out.vertexPatch[c] = out.vertexPatch[queue[h]], queue.push_back(c);
    }
    // Where the chart gave no (u, v) (patches with a transfinite or Tutte grid, the faces along
    // arcs), the grid of the vertex's patch does.
    tbb::parallel_for(std::uint32_t(0), std::uint32_t(d.cellCount()), [&](std::uint32_t c) {
        if (out.vertexPatch[c] != kNoIndex && out.vertexUV[c][0] < 0) out.vertexUV[c] = gridUV(grids[out.vertexPatch[c]], surf.at(c));
    });

    // === Checks against the surface beneath
    for (const auto& q : qm.quads) {
        const Vec3 nq = cross(qm.positions[q[2]] - qm.positions[q[0]], qm.positions[q[3]] - qm.positions[q[1]]);
        if (norm(nq) <= 1e-12 * out.quadSize * out.quadSize) ++out.degenerateQuads;
        else out.flippedQuads += facesAgainst(q);
    }
    return out;
}

} // namespace quadcrust::layout
