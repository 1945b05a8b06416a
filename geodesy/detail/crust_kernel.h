// SPDX-License-Identifier: MPL-2.0
/// @file crust_kernel.h
/// @brief The pieces of crust Fast Marching (thesis 10.3) that the in-memory solver
/// (crust_distance.cpp) and the sweeping solver (crust_sweep.cpp, 10.5.2) share, so that both
/// give the same values: projection of a node onto its incident faces, the update of one node
/// from its finalised neighbours, and the seeding of nodes from a source set. Private to
/// geodesy/.
///
/// The functions are templates over how a solver stores its nodes: the in-memory solver
/// indexes dense arrays, the sweeping one looks nodes up in its live blocks.
#pragma once

#include "geodesy/crust_distance.h"
#include "geodesy/detail/closest_point.h"
#include "io/errors.h"
#include "io/raw_geometry.h"
#include "voxel/grid_spec.h"
#include "voxel/triangle_box.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace quadcrust::geodesy::detail {

inline constexpr double kCrustInf = std::numeric_limits<double>::infinity();

inline std::string pointText(const Vec3& p)
{
    std::ostringstream s;
    s << p[0] << ',' << p[1] << ',' << p[2];
    return s.str();
}

/// @brief Closest point to @p x on input face @p f of @p geom (fan triangles; segments; points).
inline Vec3 closestOnFace(const io::RawGeometry& geom, std::size_t f, const Vec3& x)
{
    const std::uint32_t deg = geom.faceDegree(f);
    const std::uint32_t* v = geom.faceBegin(f);
    const auto& P = geom.positions;
    if (deg == 1) return P[v[0]];
    if (deg == 2) return closestOnSegment(x, P[v[0]], P[v[1]]);
    Vec3 best{};
    double bestD = kCrustInf;
    for (std::uint32_t k = 1; k + 1 < deg; ++k) {
        const Vec3 q = closestOnTriangle(x, P[v[0]], P[v[k]], P[v[k + 1]]);
        const double d = dot(q - x, q - x);
        if (d < bestD) bestD = d, best = q;
    }
    return best;
}

/// @brief NodePlacement::Projected for meshes: the closest point to the lattice corner @p x on
/// the faces @p faces (the faces of the node's 8 incident cells, ascending and distinct; the
/// first of equally close faces wins). Returns false, leaving @p out alone, if there are none.
inline bool projectOntoFaces(const io::RawGeometry& geom, const std::vector<std::uint32_t>& faces, const Vec3& x,
                             Vec3& out)
{
    if (faces.empty()) return false;
    double bestD = kCrustInf;
    for (std::uint32_t f : faces) {
        const Vec3 q = closestOnFace(geom, f, x);
        const double d = dot(q - x, q - x);
        if (d < bestD) bestD = d, out = q;
    }
    return true;
}

/// @brief detail::circularUpdate2(), inline here: the update loop below calls it for every
/// pair of finalised neighbours, and a call per pair costs as much as the arithmetic.
inline double lateration2(const Vec3& a, double da, const Vec3& b, double db, const Vec3& n)
{
    // Local frame in the plane of a, b, n: x along ab, y towards n.
    const Vec3 ab = b - a;
    const double len = norm(ab);
    if (!(len > 0)) return kCrustInf;
    const Vec3 ex = (1.0 / len) * ab;
    const Vec3 an = n - a;
    const double xn = dot(an, ex);
    const Vec3 perp = an - xn * ex;
    const double yn = norm(perp);
    if (!(yn > 1e-12 * len)) return kCrustInf; // n on the line ab: no plane
    // Virtual source: |s - a| = da, |s - b| = db, on the side away from n (y < 0).
    const double xs = (da * da - db * db + len * len) / (2 * len);
    const double ys2 = da * da - xs * xs;
    if (ys2 < 0) return kCrustInf; // |da - db| > |ab|: the two circles do not meet
    const double ys = -std::sqrt(ys2);
    // Upwind: the segment from s to n crosses ab between a and b.
    const double t = -ys / (yn - ys);
    const double xc = xs + t * (xn - xs);
    if (xc < 0 || xc > len) return kCrustInf;
    const double dx = xn - xs, dy = yn - ys;
    const double d = std::sqrt(dx * dx + dy * dy);
    // Causality: a value below those it was computed from is not upwind (nearly coincident
    // projected neighbours make the lateration ill-conditioned and can produce such pits).
    return d >= std::max(da, db) ? d : kCrustInf;
}

/// @brief detail::circularUpdate3(), inline for the same reason.
inline double trilateration3(const Vec3& a, double da, const Vec3& b, double db, const Vec3& c,
                             double dc, const Vec3& n)
{
    // Frame: ex along ab, ey in the plane abc, ez its normal.
    const Vec3 ab = b - a, ac = c - a;
    const double d = norm(ab);
    if (!(d > 0)) return kCrustInf;
    const Vec3 ex = (1.0 / d) * ab;
    const double i = dot(ex, ac);
    const Vec3 eyRaw = ac - i * ex;
    const double j = norm(eyRaw);
    if (!(j > 1e-9 * d)) return kCrustInf; // collinear neighbours
    const Vec3 ey = (1.0 / j) * eyRaw;
    const Vec3 ez = cross(ex, ey);
    const double x = (da * da - db * db + d * d) / (2 * d);
    const double y = (da * da - dc * dc + i * i + j * j - 2 * i * x) / (2 * j);
    const double z2 = da * da - x * x - y * y;
    if (z2 < 0) return kCrustInf; // the three spheres do not meet
    const double z = std::sqrt(z2);
    const Vec3 base = a + x * ex + y * ey;
    const Vec3 s1 = base + z * ez, s2 = base - z * ez;
    const double d1 = norm(n - s1), d2 = norm(n - s2);
    const Vec3& s = d1 >= d2 ? s1 : s2;
    const double dist = std::max(d1, d2);
    // Upwind: segment s→n meets the plane abc inside triangle abc.
    const double hs = dot(s - a, ez), hn = dot(n - a, ez);
    if (!((hs < 0 && hn > 0) || (hs > 0 && hn < 0))) return kCrustInf;
    const double t = hs / (hs - hn);
    const Vec3 q = s + t * (n - s);
    // Barycentric coordinates of q in abc (in the plane frame).
    const double qx = dot(q - a, ex), qy = dot(q - a, ey);
    const double l2 = qy / j;
    const double l1 = (qx - i * l2) / d;
    const double l0 = 1 - l1 - l2;
    const double eps = -1e-12;
    if (l0 < eps || l1 < eps || l2 < eps) return kCrustInf;
    return dist >= std::max({da, db, dc}) ? dist : kCrustInf; // causality, as for two neighbours
}

/// @brief The new tentative value of node m (at @p pm, value @p current) after its neighbour p
/// (at @p pp, final value @p d, in direction @p back from m) has been finalised, for
/// CrustUpdate::Circular, Dijkstra and FirstOrder (see crust_distance.h; Stvd keeps a
/// predecessor tree: the in-memory solver runs it with detail::StvdCore).
/// @param h voxel size (FirstOrder)
/// @param finalNeighbour `bool(int dir, const Vec3*& pos, double& value)`: m's neighbour in
/// direction dir if it exists and is finalised (p included).
template <typename FinalNeighbour>
double relaxNode(CrustUpdate rule, const Vec3& pp, double d, int back, const Vec3& pm, double current, double h,
                 const FinalNeighbour& finalNeighbour)
{
    double best = current;
    if (rule == CrustUpdate::FirstOrder) {
        // Gradient-based first-order update: per axis the smaller finalised neighbour.
        double da[3];
        int k = 0;
        for (int axis = 0; axis < 3; ++axis) {
            double v = kCrustInf;
            for (int s = 0; s < 2; ++s) {
                const Vec3* q;
                double dq;
                if (finalNeighbour(2 * axis + s, q, dq)) v = std::min(v, dq);
            }
            if (v < kCrustInf) da[k++] = v;
        }
        // Ascending (k <= 3: a sorting network; std::sort trips -Warray-bounds here).
        if (k > 1 && da[1] < da[0]) std::swap(da[0], da[1]);
        if (k > 2 && da[2] < da[1]) std::swap(da[1], da[2]);
        if (k > 2 && da[1] < da[0]) std::swap(da[0], da[1]);
        for (; k > 0; --k) {
            double sum = 0, sq = 0;
            for (int i = 0; i < k; ++i) sum += da[i], sq += da[i] * da[i];
            const double disc = sum * sum - k * (sq - h * h);
            if (disc < 0) continue;
            const double u = (sum + std::sqrt(disc)) / k;
            if (u >= da[k - 1]) {
                best = std::min(best, u);
                break;
            }
        }
        return best;
    }
    best = std::min(best, d + norm(pm - pp));
    if (rule != CrustUpdate::Circular) return best;
    // Candidates that include p (the others were tried when their last node was finalised).
    const Vec3* fp[6];
    double fd[6];
    int nf = 0;
    for (int e = 0; e < 6; ++e)
        if (e != back && finalNeighbour(e, fp[nf], fd[nf])) ++nf;
    for (int i = 0; i < nf; ++i) {
        best = std::min(best, lateration2(pp, d, *fp[i], fd[i], pm));
        for (int j = i + 1; j < nf; ++j)
            best = std::min(best, trilateration3(pp, d, *fp[i], fd[i], *fp[j], fd[j], pm));
    }
    return best;
}

/// @brief Initial value of a node at @p p from the closest point @p q of a source element:
/// the distance in the node's tangent plane where it has a (unit) normal @p n, otherwise |p − q|.
inline double seedValue(const Vec3& p, const Vec3& q, const Vec3* n)
{
    Vec3 v = p - q;
    if (n) v = v - dot(v, *n) * *n;
    return norm(v);
}

/// @brief Walks a source set the way both solvers seed it (CrustDistanceSolver::solve): for
/// each source element, the crust cells it touches and its closest-point function.
/// @param contains `bool(const CellCoord&)`: is the cell in the crust
/// @param bounds the crust's cell bounds (cells outside are never in it)
/// @param seed generic `void(const std::vector<CellCoord>& touched, auto closest)`, with
/// `Vec3 closest(const Vec3&)`; called for cells that may include non-crust ones
/// @throw InputError as CrustDistanceSolver::solve()
template <typename Contains, typename Seed>
void forEachSource(const CrustSources& src, const io::RawGeometry& geom, const voxel::GridSpec& grid,
                   const voxel::CellBox& bounds, double snapRadiusVoxels, const Contains& contains,
                   const Seed& seed)
{
    const std::string& file = geom.sourcePath;
    std::vector<voxel::CellCoord> cells;
    auto fixed = [&](const Vec3& p, const std::string& what) {
        voxel::FixedPoint f;
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]) || !voxel::toFixed(grid, p, f))
            throw InputError(file, what + " " + pointText(p) + " is not a finite point inside the grid");
        return f;
    };
    auto touchedCells = [&](const voxel::FixedPoint& a, const voxel::FixedPoint& b, const voxel::FixedPoint& c) {
        cells.clear();
        if (!bounds.empty()) voxel::appendTriangleCells(a, b, c, bounds, cells);
        return std::any_of(cells.begin(), cells.end(), [&](const voxel::CellCoord& q) { return contains(q); });
    };

    // Point sources: the cells whose closed cube contains the point, else the nearest crust
    // cell within the snap radius.
    auto pointSource = [&](const Vec3& p, const std::string& what) {
        const voxel::FixedPoint f = fixed(p, what);
        if (!touchedCells(f, f, f)) {
            const voxel::CellCoord c0 = voxel::cellContaining(f);
            const int r = int(std::ceil(snapRadiusVoxels));
            double best = kCrustInf;
            voxel::CellCoord bestCell{};
            for (int dz = -r; dz <= r; ++dz)
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        const voxel::CellCoord c{c0[0] + dx, c0[1] + dy, c0[2] + dz};
                        if (!contains(c)) continue;
                        const Vec3 m = grid.center(c);
                        const double d = norm(m - p);
                        if (d < best) best = d, bestCell = c; // scan order makes ties deterministic
                    }
            if (!(best <= snapRadiusVoxels * grid.voxelSize))
                throw InputError(file, what + " " + pointText(p) + " is farther than " +
                                           std::to_string(snapRadiusVoxels) + " voxels from the crust");
            cells.assign(1, bestCell);
        }
        seed(cells, [&](const Vec3&) { return p; });
    };

    for (const Vec3& p : src.points) pointSource(p, "source");
    for (std::uint32_t v : src.vertices) {
        if (v >= geom.vertexCount())
            throw InputError(file, "source vertex " + std::to_string(v) + " out of range [0, " +
                                       std::to_string(geom.vertexCount()) + ")");
        pointSource(geom.positions[v], "source vertex " + std::to_string(v) + " at");
    }
    for (const auto& line : src.polylines) {
        if (line.empty()) throw InputError(file, "empty source polyline");
        if (line.size() == 1) {
            pointSource(line[0], "source");
            continue;
        }
        for (std::size_t k = 0; k + 1 < line.size(); ++k) {
            const Vec3 a = line[k], b = line[k + 1];
            const voxel::FixedPoint fa = fixed(a, "source polyline point"), fb = fixed(b, "source polyline point");
            touchedCells(fa, fb, fb);
            seed(cells, [&](const Vec3& p) { return closestOnSegment(p, a, b); });
        }
    }
    for (std::uint32_t f : src.faces) {
        if (f >= geom.faceCount())
            throw InputError(file, "source face " + std::to_string(f) + " out of range [0, " +
                                       std::to_string(geom.faceCount()) + ")");
        const std::uint32_t deg = geom.faceDegree(f);
        const std::uint32_t* v = geom.faceBegin(f);
        for (std::uint32_t k = 0; k == 0 || k + 1 < deg; ++k) {
            const std::uint32_t i0 = v[0], i1 = v[std::min(k + 1, deg - 1)], i2 = v[std::min(k + 2, deg - 1)];
            const voxel::FixedPoint a = fixed(geom.positions[i0], "source face corner"),
                                    b = fixed(geom.positions[i1], "source face corner"),
                                    c = fixed(geom.positions[i2], "source face corner");
            touchedCells(a, b, c);
            seed(cells, [&](const Vec3& p) { return closestOnFace(geom, f, p); });
            if (deg <= 3) break;
        }
    }
}

} // namespace quadcrust::geodesy::detail
