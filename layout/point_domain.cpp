// SPDX-License-Identifier: MPL-2.0
/// @file point_domain.cpp
/// @brief PointDomain: kd-tree neighbourhoods, PCA normals oriented over a minimum spanning
/// tree (Hoppe, DeRose, Duchamp, McDonald, Stuetzle 1992), per-point tangent-plane Delaunay
/// rings (Gopi, Krishnan, Silva 2000) voted into a consistent, manifold triangle complex, and
/// the triangle-mesh operators on it ([CDS10]).
#include "layout/point_domain.h"

#include "io/errors.h"
#include "layout/detail/vec.h"
#include "layout/triangle_mesh_domain.h"
#include "layout/detail/union_find.h"
#include "voxel/crust.h"

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <queue>
#include <string>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

namespace quadcrust::layout {

namespace {

using detail::add;
using detail::cross;
using detail::dot;
using detail::norm;
using detail::normalized;
using detail::scale;
using detail::sub;

using Tri = std::array<std::uint32_t, 3>;
using Hit = std::pair<double, std::uint32_t>; // (squared distance, point id)

/// A static kd-tree over a subset of points. Written here rather than taken from PCL (which the
/// tree already uses, privately, in io/ and geodesy/): PCL would add its include paths, flags
/// and libraries to the layout target for two queries, and its results on distance ties depend
/// on its internal order; here ties break by point id, so neighbourhoods are reproducible.
class KdTree {
public:
    KdTree(const std::vector<Vec3>& pts, std::vector<std::uint32_t> ids) : mPts(pts), mIds(std::move(ids))
    {
        if (!mIds.empty()) build(0, std::uint32_t(mIds.size()));
    }

    /// The k nearest points other than @p exclude, ascending by (distance, id).
    void knn(const Vec3& q, int k, std::uint32_t exclude, std::vector<Hit>& out) const
    {
        out.clear();
        if (mNodes.empty() || k <= 0) return;
        searchKnn(0, q, std::size_t(k), exclude, out);
        std::sort_heap(out.begin(), out.end());
    }

    /// All points within distance @p r of @p q (any order).
    void radius(const Vec3& q, double r, std::vector<std::uint32_t>& out) const
    {
        out.clear();
        if (!mNodes.empty()) searchRadius(0, q, r * r, out);
    }

private:
    struct Node {
        std::uint32_t begin = 0, end = 0;
        int dim = -1; // -1: leaf
        double split = 0;
        std::uint32_t left = 0, right = 0;
    };
    static constexpr std::uint32_t kLeafSize = 8;

    std::uint32_t build(std::uint32_t begin, std::uint32_t end)
    {
        const std::uint32_t id = std::uint32_t(mNodes.size());
        mNodes.push_back(Node{begin, end});
        if (end - begin <= kLeafSize) return id;
        Vec3 lo = mPts[mIds[begin]], hi = lo;
        for (std::uint32_t i = begin; i < end; ++i)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], mPts[mIds[i]][a]);
                hi[a] = std::max(hi[a], mPts[mIds[i]][a]);
            }
        int dim = 0;
        for (int a = 1; a < 3; ++a)
            if (hi[a] - lo[a] > hi[dim] - lo[dim]) dim = a;
        const std::uint32_t mid = begin + (end - begin) / 2;
        std::nth_element(mIds.begin() + begin, mIds.begin() + mid, mIds.begin() + end,
                         [&](std::uint32_t x, std::uint32_t y) {
                             return std::make_pair(mPts[x][dim], x) < std::make_pair(mPts[y][dim], y);
                         });
        const double split = mPts[mIds[mid]][dim];
        const std::uint32_t left = build(begin, mid);
        const std::uint32_t right = build(mid, end);
        Node& n = mNodes[id];
        n.dim = dim;
        n.split = split;
        n.left = left;
        n.right = right;
        return id;
    }

    void searchKnn(std::uint32_t ni, const Vec3& q, std::size_t k, std::uint32_t exclude, std::vector<Hit>& heap) const
    {
        const Node& n = mNodes[ni];
        if (n.dim < 0) {
            for (std::uint32_t i = n.begin; i < n.end; ++i) {
                const std::uint32_t id = mIds[i];
                if (id == exclude) continue;
                const Vec3 d = sub(mPts[id], q);
                const Hit h{dot(d, d), id};
                if (heap.size() < k) {
                    heap.push_back(h);
                    std::push_heap(heap.begin(), heap.end());
                } else if (h < heap.front()) {
                    std::pop_heap(heap.begin(), heap.end());
                    heap.back() = h;
                    std::push_heap(heap.begin(), heap.end());
                }
            }
            return;
        }
        const double diff = q[n.dim] - n.split;
        const std::uint32_t first = diff < 0 ? n.left : n.right;
        const std::uint32_t second = diff < 0 ? n.right : n.left;
        searchKnn(first, q, k, exclude, heap);
        if (heap.size() < k || diff * diff <= heap.front().first) searchKnn(second, q, k, exclude, heap);
    }

    void searchRadius(std::uint32_t ni, const Vec3& q, double r2, std::vector<std::uint32_t>& out) const
    {
        const Node& n = mNodes[ni];
        if (n.dim < 0) {
            for (std::uint32_t i = n.begin; i < n.end; ++i) {
                const Vec3 d = sub(mPts[mIds[i]], q);
                if (dot(d, d) <= r2) out.push_back(mIds[i]);
            }
            return;
        }
        const double diff = q[n.dim] - n.split;
        if (diff <= 0 || diff * diff <= r2) searchRadius(n.left, q, r2, out);
        if (diff >= 0 || diff * diff <= r2) searchRadius(n.right, q, r2, out);
    }

    const std::vector<Vec3>& mPts;
    std::vector<std::uint32_t> mIds;
    std::vector<Node> mNodes;
};

/// Two unit vectors spanning the plane orthogonal to unit @p n, right-handed (u × v = n).
void tangentBasis(const Vec3& n, Vec3& u, Vec3& v)
{
    u = normalized(std::abs(n[0]) < 0.9 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
    v = cross(n, u);
}

/// True if a 6-connected path of crust cells joins the cells of @p p and @p q inside the box
/// the two cells span, grown by one cell.
bool crustConnects(const voxel::Crust& crust, const Vec3& p, const Vec3& q)
{
    const voxel::GridSpec& g = crust.grid();
    auto cellOf = [&](const Vec3& x) {
        voxel::CellCoord c{};
        for (int a = 0; a < 3; ++a) {
            const double t = std::floor((x[a] - g.origin[a]) / g.voxelSize);
            c[a] = std::int32_t(std::clamp(t, -2.0e9, 2.0e9));
        }
        return c;
    };
    const voxel::CellCoord a = cellOf(p), b = cellOf(q);
    if (!crust.contains(a) || !crust.contains(b)) return false;
    if (a == b) return true;
    voxel::CellCoord lo{}, dims{};
    std::int64_t volume = 1;
    for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(a[k], b[k]) - 1;
        dims[k] = std::max(a[k], b[k]) + 1 - lo[k] + 1;
        volume *= dims[k];
    }
    // Neighbours many cells apart: the crust is much finer than the sampling; its thin band
    // cannot be trusted to connect them within a box, and the search would be costly.
    if (volume > (std::int64_t(1) << 16)) return false;
    auto flat = [&](const voxel::CellCoord& c) {
        return (std::int64_t(c[2] - lo[2]) * dims[1] + (c[1] - lo[1])) * dims[0] + (c[0] - lo[0]);
    };
    std::vector<char> seen(std::size_t(volume), 0);
    std::vector<voxel::CellCoord> stack{a};
    seen[flat(a)] = 1;
    while (!stack.empty()) {
        const voxel::CellCoord c = stack.back();
        stack.pop_back();
        for (int k = 0; k < 3; ++k)
            for (int s : {-1, 1}) {
                voxel::CellCoord d = c;
                d[k] += s;
                if (d[k] < lo[k] || d[k] >= lo[k] + dims[k]) continue;
                const std::int64_t f = flat(d);
                if (seen[f] || !crust.contains(d)) continue;
                if (d == b) return true;
                seen[f] = 1;
                stack.push_back(d);
            }
    }
    return false;
}

/// Rotates a triangle so that its smallest id comes first, keeping its orientation.
Tri canonical(Tri t)
{
    const int m = t[0] < t[1] ? (t[0] < t[2] ? 0 : 2) : (t[1] < t[2] ? 1 : 2);
    return {t[m], t[(m + 1) % 3], t[(m + 2) % 3]};
}

std::uint64_t directed(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; }
std::uint64_t undirected(std::uint32_t a, std::uint32_t b) { return a < b ? directed(a, b) : directed(b, a); }

double minAngle(const std::vector<Vec3>& pos, const Tri& t)
{
    double best = M_PI;
    for (int k = 0; k < 3; ++k) {
        const Vec3 a = sub(pos[t[(k + 1) % 3]], pos[t[k]]);
        const Vec3 b = sub(pos[t[(k + 2) % 3]], pos[t[k]]);
        best = std::min(best, std::atan2(norm(cross(a, b)), dot(a, b)));
    }
    return best;
}

/// The growing complex: oriented triangles with at most one use per directed edge.
struct Complex {
    std::vector<Tri> tris;
    std::vector<char> alive;
    std::unordered_set<std::uint64_t> used;    // directed edges of alive triangles
    struct TriHash {
        std::size_t operator()(const Tri& t) const
        {
            std::uint64_t h = t[0];
            h = h * 0x9E3779B97F4A7C15ull ^ t[1];
            h = h * 0x9E3779B97F4A7C15ull ^ t[2];
            return std::size_t(h ^ (h >> 29));
        }
    };
    std::unordered_set<Tri, TriHash> keys;     // canonical corners of alive triangles

    bool hasEdge(std::uint32_t a, std::uint32_t b) const
    {
        return used.count(directed(a, b)) || used.count(directed(b, a));
    }
    bool fits(const Tri& t) const
    {
        for (int k = 0; k < 3; ++k)
            if (used.count(directed(t[k], t[(k + 1) % 3]))) return false;
        return !keys.count(canonical({t[0], t[2], t[1]}));
    }
    void add(const Tri& t)
    {
        tris.push_back(canonical(t));
        alive.push_back(1);
        for (int k = 0; k < 3; ++k) used.insert(directed(t[k], t[(k + 1) % 3]));
        keys.insert(canonical(t));
    }
    void drop(std::size_t i)
    {
        if (!alive[i]) return;
        alive[i] = 0;
        const Tri& t = tris[i];
        for (int k = 0; k < 3; ++k) used.erase(directed(t[k], t[(k + 1) % 3]));
        keys.erase(t);
    }
};

} // namespace

struct PointDomain::Impl {
    std::unique_ptr<TriangleMeshDomain> mesh;
    io::RawGeometry complex;
    std::vector<Vec3> normals;
    PointDomainStats stats;

    /// Fills the holes of at most @p maxEdges edges; returns the triangles added. With
    /// @p folded, ears that are not convex in the loop's plane may be clipped too.
    std::size_t fillHoles(Complex& cx, const std::vector<Vec3>& pos, int maxEdges, bool folded);
    /// Drops, at every point, all fans but the largest; returns the triangles dropped.
    std::size_t dropExtraFans(Complex& cx, std::size_t pointCount);
};

std::size_t PointDomain::Impl::fillHoles(Complex& cx, const std::vector<Vec3>& pos, int maxEdges, bool folded)
{
    if (maxEdges < 3) return 0;
    // === Boundary half-edges the holes' triangles would use: y→x for every x→y without a twin.
    std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> out;
    for (std::size_t i = 0; i < cx.tris.size(); ++i) {
        if (!cx.alive[i]) continue;
        const Tri& t = cx.tris[i];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t x = t[k], y = t[(k + 1) % 3];
            if (!cx.used.count(directed(y, x))) out[y].push_back(x);
        }
    }
    std::vector<std::uint32_t> starts;
    for (const auto& [v, o] : out)
        if (o.size() == 1) starts.push_back(v);
    std::sort(starts.begin(), starts.end());

    std::size_t added = 0;
    std::unordered_set<std::uint32_t> visited;
    for (std::uint32_t s : starts) {
        if (visited.count(s)) continue;
        // === Trace one loop (only through points with a single boundary gap).
        std::vector<std::uint32_t> loop;
        bool ok = false;
        for (std::uint32_t cur = s; int(loop.size()) <= maxEdges;) {
            loop.push_back(cur);
            visited.insert(cur);
            const auto it = out.find(cur);
            if (it == out.end() || it->second.size() != 1) break;
            const std::uint32_t next = it->second[0];
            if (next == s) {
                ok = true;
                break;
            }
            if (visited.count(next)) break;
            cur = next;
        }
        if (!ok || int(loop.size()) > maxEdges || loop.size() < 3) continue;

        // === Ear clipping in the plane of the loop's mean normal (best smallest angle first).
        // With `folded`, where no ear is convex there (a hole across a crease, or a sliver
        // folded over its neighbours), the best ear that is a proper triangle in space and adds
        // no existing edge is clipped anyway: its orientation follows the loop, so the closure
        // stays consistent, and an open complex would stop stage 2 altogether.
        Vec3 nrm{0, 0, 0};
        for (std::uint32_t v : loop) nrm = add(nrm, normals[v]);
        nrm = normalized(nrm);
        if (norm(nrm) == 0) continue;
        Vec3 u, w;
        tangentBasis(nrm, u, w);
        auto flat = [&](std::uint32_t v) { return Vec2{dot(pos[v], u), dot(pos[v], w)}; };
        auto orient = [](const Vec2& a, const Vec2& b, const Vec2& c) {
            return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
        };
        std::vector<std::uint32_t> poly = loop;
        std::vector<Tri> fill;
        std::unordered_set<std::uint64_t> newEdges;
        bool failed = false;
        constexpr double kMinFoldedEarAngle = 1e-3; // radians: below this an ear is degenerate
        // cos 120°: an ear turned further from the loop's normal would fold back onto its
        // neighbours (a closed "pillow" over two triangles, say) rather than close a hole. A
        // three-edge hole has only one closure, which fits() keeps from being such a pillow.
        constexpr double kMinFoldedEarFacing = -0.5;
        while (poly.size() >= 3 && !failed) {
            const std::size_t m = poly.size();
            int best = -1;
            double bestScore = -1;
            for (int relaxed = 0; relaxed < (folded ? 2 : 1) && best < 0; ++relaxed)
                for (std::size_t k = 0; k < m; ++k) {
                    const std::uint32_t a = poly[(k + m - 1) % m], b = poly[k], c = poly[(k + 1) % m];
                    if (m > 3 && (cx.hasEdge(a, c) || newEdges.count(undirected(a, c)))) continue;
                    const double score = minAngle(pos, {a, b, c});
                    if (relaxed) {
                        const Vec3 tn = normalized(cross(sub(pos[b], pos[a]), sub(pos[c], pos[a])));
                        if (score < kMinFoldedEarAngle || (loop.size() > 3 && dot(tn, nrm) < kMinFoldedEarFacing))
                            continue;
                    } else {
                        const Vec2 pa = flat(a), pb = flat(b), pc = flat(c);
                        if (orient(pa, pb, pc) <= 0) continue;
                        bool inside = false;
                        for (std::uint32_t x : poly) {
                            if (x == a || x == b || x == c) continue;
                            const Vec2 px = flat(x);
                            if (orient(pa, pb, px) >= 0 && orient(pb, pc, px) >= 0 && orient(pc, pa, px) >= 0)
                                inside = true;
                        }
                        if (inside) continue;
                    }
                    if (score > bestScore) {
                        bestScore = score;
                        best = int(k);
                    }
                }
            if (best < 0) {
                failed = true;
                break;
            }
            const std::size_t k = std::size_t(best);
            const std::uint32_t a = poly[(k + m - 1) % m], b = poly[k], c = poly[(k + 1) % m];
            fill.push_back({a, b, c});
            newEdges.insert(undirected(a, c));
            if (m == 3) break;
            poly.erase(poly.begin() + std::ptrdiff_t(k));
        }
        if (failed && folded) {
            // Ear clipping in one plane fails on a loop far from planar (fertility.off's
            // vertices with mesh vertex normals leave a 13-edge hole across a bend whose last
            // ear faces away). The minimum-area triangulation of the loop (dynamic
            // programming over its sub-polygons, after Barequet & Sharir) needs no plane; its
            // triangles keep the loop's order, may not repeat an existing edge as a diagonal,
            // nor be degenerate.
            const std::size_t m = loop.size();
            constexpr double kInf = std::numeric_limits<double>::infinity();
            std::vector<double> cost(m * m, kInf);
            std::vector<std::size_t> split(m * m, 0);
            auto diagonalOk = [&](std::size_t i, std::size_t j) {
                return j == i + 1 || (i == 0 && j == m - 1) || !cx.hasEdge(loop[i], loop[j]);
            };
            for (std::size_t i = 0; i + 1 < m; ++i) cost[i * m + i + 1] = 0;
            for (std::size_t len = 2; len < m; ++len)
                for (std::size_t i = 0; i + len < m; ++i) {
                    const std::size_t j = i + len;
                    if (!diagonalOk(i, j)) continue;
                    for (std::size_t k = i + 1; k < j; ++k) {
                        const double inner = cost[i * m + k] + cost[k * m + j];
                        if (!(inner < kInf)) continue;
                        const Tri t{loop[i], loop[k], loop[j]};
                        if (minAngle(pos, t) < kMinFoldedEarAngle) continue;
                        // Not facing away from its own points' normals: that would fold it
                        // back over its neighbours (a closed pillow over two triangles).
                        const Vec3 tn = cross(sub(pos[t[1]], pos[t[0]]), sub(pos[t[2]], pos[t[0]]));
                        if (dot(tn, add(add(normals[t[0]], normals[t[1]]), normals[t[2]])) <= 0) continue;
                        const double area = 0.5 * norm(cross(sub(pos[t[1]], pos[t[0]]), sub(pos[t[2]], pos[t[0]])));
                        if (inner + area < cost[i * m + j]) {
                            cost[i * m + j] = inner + area;
                            split[i * m + j] = k;
                        }
                    }
                }
            if (cost[m - 1] < kInf) {
                fill.clear();
                std::vector<std::pair<std::size_t, std::size_t>> stack{{0, m - 1}};
                while (!stack.empty()) {
                    const auto [i, j] = stack.back();
                    stack.pop_back();
                    if (j < i + 2) continue;
                    const std::size_t k = split[i * m + j];
                    fill.push_back({loop[i], loop[k], loop[j]});
                    stack.push_back({i, k});
                    stack.push_back({k, j});
                }
                failed = false;
            }
        }
        if (failed) continue;
        for (const Tri& t : fill)
            if (!cx.fits(t)) failed = true;
        if (failed) continue;
        for (const Tri& t : fill) cx.add(t);
        added += fill.size();
        ++stats.filledHoles;
    }
    return added;
}

std::size_t PointDomain::Impl::dropExtraFans(Complex& cx, std::size_t pointCount)
{
    std::size_t dropped = 0;
    for (bool changed = true; changed;) {
        changed = false;
        std::vector<std::vector<std::uint32_t>> incident(pointCount);
        for (std::uint32_t i = 0; i < cx.tris.size(); ++i)
            if (cx.alive[i])
                for (std::uint32_t v : cx.tris[i]) incident[v].push_back(i);
        for (std::uint32_t v = 0; v < pointCount; ++v) {
            const auto& ts = incident[v];
            if (ts.size() < 2) continue;
            // Fans: triangles around v joined across the edges v–x they share.
            std::vector<std::uint32_t> comp(ts.size());
            std::iota(comp.begin(), comp.end(), 0u);
            auto root = [&](std::uint32_t x) {
                while (comp[x] != x) x = comp[x] = comp[comp[x]];
                return x;
            };
            for (std::size_t i = 0; i < ts.size(); ++i)
                for (std::size_t j = i + 1; j < ts.size(); ++j) {
                    int shared = 0;
                    for (std::uint32_t x : cx.tris[ts[i]])
                        for (std::uint32_t y : cx.tris[ts[j]]) shared += (x == y && x != v);
                    if (shared) comp[root(std::uint32_t(i))] = root(std::uint32_t(j));
                }
            std::unordered_map<std::uint32_t, std::size_t> size;
            for (std::size_t i = 0; i < ts.size(); ++i) ++size[root(std::uint32_t(i))];
            if (size.size() < 2) continue;
            // Keep the largest fan; on a tie the one holding the lowest triangle id.
            std::uint32_t keep = root(0);
            for (std::size_t i = 0; i < ts.size(); ++i)
                if (size[root(std::uint32_t(i))] > size[keep]) keep = root(std::uint32_t(i));
            for (std::size_t i = 0; i < ts.size(); ++i)
                if (root(std::uint32_t(i)) != keep && cx.alive[ts[i]]) {
                    cx.drop(ts[i]);
                    ++dropped;
                    changed = true;
                }
        }
    }
    return dropped;
}

PointDomain::~PointDomain() = default;

PointDomain::PointDomain(const io::RawGeometry& geom, const PointDomainOptions& opts, const voxel::Crust* crust)
    : mImpl(std::make_unique<Impl>())
{
    Impl& m = *mImpl;
    const std::string& file = geom.sourcePath;
    const std::size_t n = geom.vertexCount();
    const std::vector<Vec3>& pos = geom.positions;

    // === Validate.
    if (n < 4) throw InputError(file, "point domain: " + std::to_string(n) + " points; at least 4 are needed");
    if (n >= (std::size_t(1) << 31)) throw InputError(file, "point domain: too many points (" + std::to_string(n) + ")");
    for (std::size_t i = 0; i < n; ++i)
        for (double x : pos[i])
            if (!std::isfinite(x))
                throw InputError(file, "point domain: point " + std::to_string(i) + " has a non-finite coordinate");
    if (opts.normalNeighbours < 3 || opts.normalNeighbours > 256)
        throw InputError(file, "point domain: normalNeighbours " + std::to_string(opts.normalNeighbours) +
                                   " outside [3, 256]");
    if (opts.ringNeighbours < 4 || opts.ringNeighbours > 256)
        throw InputError(file, "point domain: ringNeighbours " + std::to_string(opts.ringNeighbours) +
                                   " outside [4, 256]");
    if (!(opts.maxCircumradius > 0) || !std::isfinite(opts.maxCircumradius))
        throw InputError(file, "point domain: maxCircumradius " + std::to_string(opts.maxCircumradius) +
                                   " is not positive and finite");
    if (opts.maxHoleEdges < 0)
        throw InputError(file, "point domain: maxHoleEdges " + std::to_string(opts.maxHoleEdges) + " is negative");
    if (!(opts.weldDistance >= 0) || !std::isfinite(opts.weldDistance))
        throw InputError(file, "point domain: weldDistance " + std::to_string(opts.weldDistance) +
                                   " is negative or not finite");
    if (!(opts.cocircularTolerance >= 0 && opts.cocircularTolerance < 0.5))
        throw InputError(file, "point domain: cocircularTolerance " + std::to_string(opts.cocircularTolerance) +
                                   " outside [0, 0.5)");
    if (!(opts.maxElevationDeg > 0 && opts.maxElevationDeg <= 90))
        throw InputError(file, "point domain: maxElevationDeg " + std::to_string(opts.maxElevationDeg) +
                                   " outside (0, 90]");
    if (!(opts.maxNormalAngleDeg > 0 && opts.maxNormalAngleDeg <= 180))
        throw InputError(file, "point domain: maxNormalAngleDeg " + std::to_string(opts.maxNormalAngleDeg) +
                                   " outside (0, 180]");
    const bool given = geom.normals.size() == n;
    m.stats.points = n;
    m.stats.givenNormals = given;

    // === Weld coincident points into the lowest index.
    std::vector<std::uint32_t> rep(n);
    std::vector<std::uint32_t> reps;
    {
        Vec3 lo = pos[0], hi = pos[0];
        for (const Vec3& p : pos)
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], p[a]);
                hi[a] = std::max(hi[a], p[a]);
            }
        // The triangle-mesh domain the complex becomes takes models of this range only; refuse
        // here, as an input error, rather than let it refuse the complex.
        double largest = 0, longest = 0;
        for (int a = 0; a < 3; ++a) {
            largest = std::max({largest, std::abs(lo[a]), std::abs(hi[a])});
            longest = std::max(longest, hi[a] - lo[a]);
        }
        if (largest > 1e30 || (longest > 0 && longest < 1e-30)) {
            char msg[160];
            std::snprintf(msg, sizeof msg, "point domain: model size %.3g, largest coordinate %.3g: outside "
                          "[1e-30, 1e30] model units; rescale the model", longest, largest);
            throw InputError(file, msg);
        }
        const double weld = opts.weldDistance > 0 ? opts.weldDistance : 1e-9 * norm(sub(hi, lo));
        std::vector<std::uint32_t> all(n);
        std::iota(all.begin(), all.end(), 0u);
        const KdTree tree(pos, all);
        std::vector<std::uint32_t> hits;
        for (std::uint32_t i = 0; i < n; ++i) {
            rep[i] = i;
            tree.radius(pos[i], weld, hits);
            for (std::uint32_t j : hits)
                if (j < i) rep[i] = std::min(rep[i], rep[j]);
            if (rep[i] == i)
                reps.push_back(i);
            else
                ++m.stats.welded;
        }
    }
    const std::size_t nr = reps.size();
    if (nr < 4) throw InputError(file, "point domain: only " + std::to_string(nr) + " distinct points");

    // === Neighbours (kNN among representatives, restricted to crust connectivity).
    const int kq = std::max(opts.normalNeighbours, opts.ringNeighbours);
    std::vector<std::vector<std::uint32_t>> nbrs(n); // by input id; only representatives filled
    std::vector<std::size_t> rejected(nr, 0);
    {
        const KdTree tree(pos, reps);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nr, 64), [&](const tbb::blocked_range<std::size_t>& r) {
            std::vector<Hit> hits;
            for (std::size_t k = r.begin(); k != r.end(); ++k) {
                const std::uint32_t i = reps[k];
                tree.knn(pos[i], kq, i, hits);
                auto& list = nbrs[i];
                for (const Hit& h : hits) {
                    if (crust && !crustConnects(*crust, pos[i], pos[h.second])) {
                        ++rejected[k];
                        continue;
                    }
                    list.push_back(h.second);
                }
            }
        });
    }
    for (std::size_t r : rejected) m.stats.crustRejected += r;

    // === Normals: the PCA plane fit, oriented by the given normal if any; and each point's local
    // least-squares plane (centroid).
    std::vector<Vec3> nrm(n, Vec3{0, 0, 0});
    std::vector<char> oriented(n, 0);
    std::vector<Vec3> centre(pos);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nr, 64), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
            const std::uint32_t i = reps[k];
            const auto& list = nbrs[i];
            const std::size_t cnt = std::min<std::size_t>(list.size(), std::size_t(opts.normalNeighbours));
            Eigen::Vector3d c = Eigen::Vector3d(pos[i][0], pos[i][1], pos[i][2]);
            for (std::size_t j = 0; j < cnt; ++j) c += Eigen::Vector3d(pos[list[j]][0], pos[list[j]][1], pos[list[j]][2]);
            c /= double(cnt + 1);
            centre[i] = {c[0], c[1], c[2]};
            // A given normal orients the plane fit; it does not replace it. Vertex normals of a
            // mesh turn abruptly at creases and differ from the fit plane elsewhere, and rings
            // built in such planes disagree between neighbours: fertility.off's vertices with
            // area-weighted normals gave 12 boundary loops, without normals a closed complex.
            Vec3 givenNormal{0, 0, 0};
            if (given) {
                const auto& g = geom.normals[i];
                givenNormal = normalized(Vec3{g[0], g[1], g[2]});
                if (!(norm(givenNormal) > 0) || !std::isfinite(givenNormal[0])) givenNormal = {0, 0, 0};
                nrm[i] = givenNormal;
                oriented[i] = norm(givenNormal) > 0;
            }
            if (cnt < 2) continue;
            Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
            auto accumulate = [&](const Vec3& p) {
                const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - c;
                cov += d * d.transpose();
            };
            accumulate(pos[i]);
            for (std::size_t j = 0; j < cnt; ++j) accumulate(pos[list[j]]);
            const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
            const Eigen::Vector3d e = es.eigenvectors().col(0);
            const Vec3 fit = normalized(Vec3{e[0], e[1], e[2]});
            if (!(norm(fit) > 0) || !std::isfinite(fit[0])) continue;
            const double agree = dot(fit, givenNormal);
            nrm[i] = agree < 0 ? scale(fit, -1) : fit;
            // Within 60° the given normal decides the side; else the propagation below does.
            oriented[i] = std::abs(agree) >= 0.5;
        }
    });

    // === Orientation: minimum spanning tree on 1 − |nᵢ·nⱼ| (Hoppe et al.), grown from every
    // point a given normal orients, then (components without one) from roots at the top.
    if (std::find(oriented.begin(), oriented.end(), 0) != oriented.end()) {
        std::vector<std::vector<std::uint32_t>> graph(n);
        for (std::uint32_t i : reps) {
            const auto& list = nbrs[i];
            const std::size_t cnt = std::min<std::size_t>(list.size(), std::size_t(opts.normalNeighbours));
            for (std::size_t j = 0; j < cnt; ++j) {
                graph[i].push_back(list[j]);
                graph[list[j]].push_back(i);
            }
        }
        for (auto& g : graph) {
            std::sort(g.begin(), g.end());
            g.erase(std::unique(g.begin(), g.end()), g.end());
        }
        std::vector<std::uint32_t> order = reps;
        std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
            return pos[a][2] != pos[b][2] ? pos[a][2] > pos[b][2] : a < b;
        });
        std::vector<char> done(n, 0);
        using Item = std::tuple<double, std::uint32_t, std::uint32_t>; // (weight, point, parent)
        std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
        for (std::uint32_t i : reps)
            if (oriented[i] && norm(nrm[i]) > 0) heap.push({0.0, i, i});
        for (std::size_t r = 0; r <= order.size(); ++r) {
            if (r > 0) { // the first round grows from the oriented points alone
                const std::uint32_t root = order[r - 1];
                if (done[root] || norm(nrm[root]) == 0) continue;
                if (nrm[root][2] < 0) nrm[root] = scale(nrm[root], -1);
                heap.push({0.0, root, root});
            }
            while (!heap.empty()) {
                const auto [w, v, parent] = heap.top();
                heap.pop();
                if (done[v]) continue;
                done[v] = 1;
                if (!oriented[v] && dot(nrm[v], nrm[parent]) < 0) {
                    nrm[v] = scale(nrm[v], -1);
                    ++m.stats.flippedNormals;
                }
                for (std::uint32_t x : graph[v])
                    if (!done[x] && norm(nrm[x]) > 0) heap.push({1 - std::abs(dot(nrm[v], nrm[x])), x, v});
            }
        }
    }

    // Where the rings are built: on noisy input, each point moved onto its own least-squares
    // plane (one step of plane projection), so that the rings of neighbours see similar
    // configurations; the complex keeps the input positions.
    std::vector<Vec3> ringPos(pos);
    if (opts.projectToPlanes)
        for (std::uint32_t i : reps)
            if (norm(nrm[i]) > 0) ringPos[i] = sub(pos[i], scale(nrm[i], dot(sub(pos[i], centre[i]), nrm[i])));

    // === Tangent-plane Delaunay rings (the Voronoi cell of the point among its projected
    // neighbours, by half-plane clipping: its edges name the Delaunay neighbours in CCW order).
    const double cosMax = std::cos(opts.maxNormalAngleDeg * M_PI / 180);
    const double sinElevation = std::sin(opts.maxElevationDeg * M_PI / 180);
    std::vector<std::vector<Tri>> rings(nr);
    std::vector<char> closed(n, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nr, 32), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<std::uint32_t> cand;
        std::vector<Vec2> q;
        std::vector<Vec2> poly, next;
        std::vector<int> label, nextLabel;
        std::vector<std::pair<double, std::uint32_t>> fan;
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
            const std::uint32_t i = reps[k];
            const Vec3& ni = nrm[i];
            if (norm(ni) == 0) continue;
            Vec3 u, v;
            tangentBasis(ni, u, v);
            cand.clear();
            q.clear();
            double spacing = 0;
            const auto& list = nbrs[i];
            for (std::size_t j = 0; j < list.size() && j < std::size_t(opts.ringNeighbours); ++j) {
                const std::uint32_t o = list[j];
                if (norm(nrm[o]) == 0 || dot(nrm[o], ni) < cosMax) continue;
                const Vec3 d = sub(ringPos[o], ringPos[i]);
                const double len = norm(d);
                // Steeper than this above the plane: another layer, not this sheet's neighbour.
                if (std::abs(dot(d, ni)) > sinElevation * len) continue;
                Vec2 p2{dot(d, u), dot(d, v)};
                const double tangential = std::hypot(p2[0], p2[1]);
                if (tangential <= 1e-9 * len) continue;
                if (opts.unfold) p2 = {p2[0] * len / tangential, p2[1] * len / tangential};
                if (cand.size() < 6) spacing += len;
                cand.push_back(o);
                q.push_back(p2);
            }
            if (cand.size() < 3) continue;
            spacing /= double(std::min<std::size_t>(cand.size(), 6));
            const double rmax = opts.maxCircumradius * spacing;
            const double box = 2 * rmax;
            const double delta = opts.cocircularTolerance * spacing;
            poly = {{-box, -box}, {box, -box}, {box, box}, {-box, box}};
            label = {-1, -1, -1, -1};
            for (std::size_t j = 0; j < q.size(); ++j) {
                const double c = 0.5 * (q[j][0] * q[j][0] + q[j][1] * q[j][1]);
                auto h = [&](const Vec2& x) { return x[0] * q[j][0] + x[1] * q[j][1] - c; };
                next.clear();
                nextLabel.clear();
                const std::size_t mm = poly.size();
                for (std::size_t e = 0; e < mm; ++e) {
                    const Vec2& a = poly[e];
                    const Vec2& b = poly[(e + 1) % mm];
                    const double ha = h(a), hb = h(b);
                    if (ha <= 0) {
                        next.push_back(a);
                        nextLabel.push_back(label[e]);
                    }
                    if ((ha <= 0) != (hb <= 0)) {
                        const double t = ha / (ha - hb);
                        next.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
                        nextLabel.push_back(ha <= 0 ? int(j) : label[e]);
                    }
                }
                poly.swap(next);
                label.swap(nextLabel);
                if (poly.size() < 3) break;
            }
            if (poly.size() < 3) continue;
            bool isClosed = true;
            const std::size_t mm = poly.size();
            for (std::size_t e = 0; e < mm; ++e) {
                const int before = label[(e + mm - 1) % mm], after = label[e];
                const bool near = std::hypot(poly[e][0], poly[e][1]) <= rmax;
                if (before < 0 || after < 0 || !near || before == after) {
                    isClosed = false;
                    continue;
                }
                const std::uint32_t b = std::uint32_t(before), a = std::uint32_t(after);
                rings[k].push_back(canonical({i, cand[b], cand[a]}));
                // Near-cocircular neighbours of this Voronoi vertex (their bisector passes within
                // δ of it): also propose the fan through them. The rings of a near-cocircular
                // quad's corners otherwise each choose the diagonal not through themselves, and
                // no triangle gets more than one vote; with the alternatives every triangle of
                // both triangulations gets three, and the greedy pass keeps one of them.
                const Vec2& x = poly[e];
                const double a0 = std::atan2(q[b][1], q[b][0]);
                auto turn = [&](std::uint32_t j) {
                    double t = std::atan2(q[j][1], q[j][0]) - a0;
                    while (t <= 0) t += 2 * M_PI;
                    return t;
                };
                const double end = turn(a);
                fan.clear();
                for (std::uint32_t j = 0; j < q.size(); ++j) {
                    if (j == a || j == b) continue;
                    const double len = std::hypot(q[j][0], q[j][1]);
                    const double dist = (0.5 * len * len - (x[0] * q[j][0] + x[1] * q[j][1])) / len;
                    if (dist >= delta) continue;
                    const double t = turn(j);
                    if (t < end) fan.push_back({t, j});
                }
                if (fan.empty()) continue;
                std::sort(fan.begin(), fan.end());
                std::uint32_t prev = b;
                for (const auto& [t, j] : fan) {
                    rings[k].push_back(canonical({i, cand[prev], cand[j]}));
                    prev = j;
                }
                rings[k].push_back(canonical({i, cand[prev], cand[a]}));
            }
            std::sort(rings[k].begin(), rings[k].end());
            rings[k].erase(std::unique(rings[k].begin(), rings[k].end()), rings[k].end());
            closed[i] = isClosed;
        }
    });
    for (std::uint32_t i : reps) m.stats.openRings += !closed[i];

    // === Votes: a triangle counts once per ring it is in, with its orientation.
    std::vector<Tri> all;
    for (const auto& r : rings) all.insert(all.end(), r.begin(), r.end());
    std::sort(all.begin(), all.end());
    std::vector<std::pair<Tri, int>> voted;
    for (std::size_t a = 0; a < all.size();) {
        std::size_t b = a;
        while (b < all.size() && all[b] == all[a]) ++b;
        voted.push_back({all[a], int(b - a)});
        a = b;
    }
    m.stats.ringTriangles = voted.size();

    // === Consistent complex: three votes, then two-vote triangles that fit, best-shaped first.
    Complex cx;
    for (int need : {3, 2}) {
        std::vector<std::pair<double, Tri>> take;
        for (const auto& [t, votes] : voted)
            if (need == 3 ? votes >= 3 : votes == 2) take.push_back({-minAngle(pos, t), t});
        std::sort(take.begin(), take.end());
        for (const auto& [score, t] : take)
            if (cx.fits(t)) {
                cx.add(t);
                ++(need == 3 ? m.stats.consistent : m.stats.twoVotes);
            }
    }

    // === Manifold: fill small holes, keep one fan per point (twice: dropping opens holes),
    // then once more with folded ears for the holes convex ears cannot close.
    m.normals = nrm;
    // Further folded passes while they still change something: on resampled crusts (creases of
    // CAD soups) the last drop opens three-edge holes the next fill closes. A complex that is
    // closed after the third pass is left as it was.
    for (int pass = 0; pass < 8; ++pass) {
        const std::size_t filled = m.fillHoles(cx, pos, opts.maxHoleEdges, pass >= 2);
        const std::size_t dropped = m.dropExtraFans(cx, n);
        m.stats.filled += filled;
        m.stats.droppedFans += dropped;
        if (pass >= 2 && filled == 0 && dropped == 0) break;
    }

    // === Open components far smaller than the largest are flaps left where rings disagreed (at
    // the creases of resampled CAD soups): dropped. Closed components are surfaces and stay, so
    // a complex without boundary is never changed here.
    if (opts.minOpenComponentFraction > 0) {
        detail::UnionFind uf(n);
        for (std::size_t i = 0; i < cx.tris.size(); ++i)
            if (cx.alive[i]) uf.unite(cx.tris[i][0], cx.tris[i][1]), uf.unite(cx.tris[i][0], cx.tris[i][2]);
        std::unordered_map<std::uint32_t, std::size_t> size, open;
        for (std::size_t i = 0; i < cx.tris.size(); ++i) {
            if (!cx.alive[i]) continue;
            const Tri& t = cx.tris[i];
            const std::uint32_t r = uf.find(t[0]);
            ++size[r];
            for (int k = 0; k < 3; ++k)
                if (!cx.used.count(directed(t[(k + 1) % 3], t[k]))) ++open[r];
        }
        std::size_t largest = 0;
        for (const auto& [r, c] : size) largest = std::max(largest, c);
        for (std::size_t i = 0; i < cx.tris.size(); ++i) {
            if (!cx.alive[i]) continue;
            const std::uint32_t r = uf.find(cx.tris[i][0]);
            if (open.count(r) && double(size[r]) < opts.minOpenComponentFraction * double(largest)) {
                cx.drop(i);
                ++m.stats.droppedFlaps;
            }
        }
    }

    // === Triangles in breadth-first order over shared edges (OpenMesh inserts a connected
    // front without temporarily non-manifold vertices).
    std::vector<std::uint32_t> aliveIds;
    for (std::uint32_t i = 0; i < cx.tris.size(); ++i)
        if (cx.alive[i]) aliveIds.push_back(i);
    if (aliveIds.empty())
        throw InputError(file, "point domain: no triangle survived the local Delaunay rings of " +
                                   std::to_string(nr) + " points (no surface recognised)");
    {
        std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> byEdge;
        for (std::uint32_t i : aliveIds)
            for (int k = 0; k < 3; ++k) byEdge[undirected(cx.tris[i][k], cx.tris[i][(k + 1) % 3])].push_back(i);
        std::vector<char> queued(cx.tris.size(), 0);
        m.complex.positions = pos;
        m.complex.sourcePath = file;
        for (std::uint32_t seed : aliveIds) {
            if (queued[seed]) continue;
            std::queue<std::uint32_t> bfs;
            bfs.push(seed);
            queued[seed] = 1;
            while (!bfs.empty()) {
                const std::uint32_t t = bfs.front();
                bfs.pop();
                const Tri& tri = cx.tris[t];
                m.complex.addTriangle(tri[0], tri[1], tri[2]);
                for (int k = 0; k < 3; ++k)
                    for (std::uint32_t o : byEdge[undirected(tri[k], tri[(k + 1) % 3])])
                        if (!queued[o]) {
                            queued[o] = 1;
                            bfs.push(o);
                        }
            }
        }
        m.complex.fileFaces = m.complex.faceCount();
    }
    m.stats.triangles = m.complex.faceCount();

    try {
        m.mesh = std::make_unique<TriangleMeshDomain>(m.complex);
    } catch (const InputError& e) {
        // The complex was made manifold above; a refusal here is a bug of this file.
        throw RuntimeError(file, std::string("point domain: the consistent complex is not manifold: ") + e.what());
    }
    m.stats.unusedPoints = nr - m.mesh->cellCount();
    for (std::size_t i = 0; i < n; ++i) m.normals[i] = m.normals[rep[i]];
}

std::size_t PointDomain::sampleCount() const { return mImpl->mesh->sampleCount(); }
const TangentFrame& PointDomain::frame(std::uint32_t s) const { return mImpl->mesh->frame(s); }
double PointDomain::sampleArea(std::uint32_t s) const { return mImpl->mesh->sampleArea(s); }
bool PointDomain::boundaryTangent(std::uint32_t s, Vec3& t) const { return mImpl->mesh->boundaryTangent(s, t); }
std::size_t PointDomain::linkCount() const { return mImpl->mesh->linkCount(); }
const DomainLink& PointDomain::link(std::uint32_t l) const { return mImpl->mesh->link(l); }
std::vector<std::uint32_t> PointDomain::sampleLinks(std::uint32_t s) const { return mImpl->mesh->sampleLinks(s); }
std::size_t PointDomain::cellCount() const { return mImpl->mesh->cellCount(); }
const DomainCell& PointDomain::cell(std::uint32_t c) const { return mImpl->mesh->cell(c); }
long PointDomain::eulerCharacteristic() const { return mImpl->mesh->eulerCharacteristic(); }
Vec2 PointDomain::gradient(std::uint32_t s, const std::vector<double>& v) const { return mImpl->mesh->gradient(s, v); }

const TriangleMeshDomain& PointDomain::triangleDomain() const { return *mImpl->mesh; }
const io::RawGeometry& PointDomain::complex() const { return mImpl->complex; }
std::uint32_t PointDomain::cellPoint(std::uint32_t c) const { return mImpl->mesh->cellVertex(c); }
std::array<std::uint32_t, 3> PointDomain::sampleCells(std::uint32_t s) const { return mImpl->mesh->sampleCells(s); }
const std::vector<Vec3>& PointDomain::pointNormals() const { return mImpl->normals; }
std::size_t PointDomain::boundaryLoops() const { return mImpl->mesh->boundaryLoops(); }
const PointDomainStats& PointDomain::stats() const { return mImpl->stats; }

} // namespace quadcrust::layout
