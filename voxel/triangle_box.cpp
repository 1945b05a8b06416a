// SPDX-License-Identifier: MPL-2.0
/// @file triangle_box.cpp
/// @brief Exact separating-axis triangle/cube test and cell enumeration (see triangle_box.h).
#include "voxel/triangle_box.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace quadcrust::voxel {

namespace {

using i128 = __int128;

// floor(x / 2^20) and ceil(x / 2^20); >> on signed integers is arithmetic in GCC/Clang.
inline i128 floorDiv(i128 x) { return x >> kFixedBits; }
inline i128 ceilDiv(i128 x) { return -((-x) >> kFixedBits); }
inline std::int64_t floorDiv64(std::int64_t x) { return x >> kFixedBits; }
inline std::int64_t ceilDiv64(std::int64_t x) { return -((-x) >> kFixedBits); }

using Vec = std::array<double, 3>;

// Sutherland-Hodgman against one axis-aligned half-space: keeps s·(x_axis - c) >= 0.
// Used only to find candidate cells; decisions are made by the exact test.
int clipHalfSpace(const Vec* in, int n, Vec* out, int axis, double c, double s)
{
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const Vec& cur = in[i];
        const Vec& prev = in[(i + n - 1) % n];
        const double dc = s * (cur[axis] - c);
        const double dp = s * (prev[axis] - c);
        const bool curIn = dc >= 0, prevIn = dp >= 0;
        if (curIn != prevIn) {
            const double t = dp / (dp - dc);
            Vec q;
            for (int k = 0; k < 3; ++k) q[k] = prev[k] + t * (cur[k] - prev[k]);
            q[axis] = c;
            out[m++] = q;
        }
        if (curIn) out[m++] = cur;
    }
    return m;
}

// Each half-space clip at most doubles the vertex count (one kept vertex plus one crossing per
// input vertex; a convex polygon gains at most one), so 3 corners and 4 clips stay below 48.
constexpr int kMaxPoly = 64;

// Clips to the closed slab lo <= x_axis <= hi; returns the vertex count (0 = empty).
int clipSlab(const Vec* in, int n, Vec* out, int axis, double lo, double hi)
{
    Vec tmp[kMaxPoly];
    const int m = clipHalfSpace(in, n, tmp, axis, lo, 1.0);
    if (m == 0) return 0;
    return clipHalfSpace(tmp, m, out, axis, hi, -1.0);
}

// Margin (voxels) by which floating-point slabs are widened: far above the rounding error of
// clipping coordinates < 2^20 (about 1e-10 voxel), far below one cell.
constexpr double kEps = 1e-6;

} // namespace

bool toFixed(const GridSpec& grid, const std::array<double, 3>& p, FixedPoint& out)
{
    for (int a = 0; a < 3; ++a) {
        const double g = (p[a] - grid.origin[a]) / grid.voxelSize;
        if (!std::isfinite(g) || std::fabs(g) > kMaxAbsGridCoordinate) return false;
        out[a] = static_cast<std::int64_t>(std::nearbyint(g * double(kFixedOne)));
    }
    return true;
}

std::array<double, 3> fixedToGrid(const FixedPoint& p)
{
    constexpr double inv = 1.0 / double(kFixedOne);
    return {double(p[0]) * inv, double(p[1]) * inv, double(p[2]) * inv};
}

CellCoord cellContaining(const FixedPoint& p)
{
    return {std::int32_t(floorDiv64(p[0])), std::int32_t(floorDiv64(p[1])),
            std::int32_t(floorDiv64(p[2]))};
}

CellBox closedCellBounds(const FixedPoint* pts, int n)
{
    CellBox box;
    for (int a = 0; a < 3; ++a) {
        std::int64_t lo = pts[0][a], hi = pts[0][a];
        for (int i = 1; i < n; ++i) {
            lo = std::min(lo, pts[i][a]);
            hi = std::max(hi, pts[i][a]);
        }
        // Cell k's closed cube [k, k+1] meets [lo, hi] iff k <= hi and k + 1 >= lo.
        box.lo[a] = std::int32_t(ceilDiv64(lo) - 1);
        box.hi[a] = std::int32_t(floorDiv64(hi));
    }
    return box;
}

namespace detail {

TriangleSat::TriangleSat(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c)
{
    const FixedPoint v[3] = {a, b, c};
    const std::int64_t e[3][3] = {{b[0] - a[0], b[1] - a[1], b[2] - a[2]},
                                  {c[0] - b[0], c[1] - b[1], c[2] - b[2]},
                                  {a[0] - c[0], a[1] - c[1], a[2] - c[2]}};

    // === Edge × box-axis axes: e × x = (0, e_z, -e_y), e × y = (-e_z, 0, e_x), e × z = (e_y, -e_x, 0)
    for (int m = 0; m < 3; ++m) {
        const std::int64_t* d = e[m];
        const std::int64_t axes[3][3] = {{0, d[2], -d[1]}, {-d[2], 0, d[0]}, {d[1], -d[0], 0}};
        for (int u = 0; u < 3; ++u) {
            const std::int64_t* ax = axes[u];
            if (ax[0] == 0 && ax[1] == 0 && ax[2] == 0) continue; // never separates
            i128 lo = 0, hi = 0;
            for (int i = 0; i < 3; ++i) {
                const i128 p = i128(ax[0]) * v[i][0] + i128(ax[1]) * v[i][1] + i128(ax[2]) * v[i][2];
                if (i == 0 || p < lo) lo = p;
                if (i == 0 || p > hi) hi = p;
            }
            EdgeAxis& E = mEdge[mEdgeCount++];
            for (int k = 0; k < 3; ++k) E.a[k] = ax[k];
            E.tLoCeil = std::int64_t(ceilDiv(lo));
            E.tHiFloor = std::int64_t(floorDiv(hi));
            E.offLo = std::min<std::int64_t>(0, ax[0]) + std::min<std::int64_t>(0, ax[1]) +
                      std::min<std::int64_t>(0, ax[2]);
            E.offHi = std::max<std::int64_t>(0, ax[0]) + std::max<std::int64_t>(0, ax[1]) +
                      std::max<std::int64_t>(0, ax[2]);
        }
    }

    // === Triangle normal
    const std::int64_t* e0 = e[0];
    const std::int64_t f[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    mN[0] = i128(e0[1]) * f[2] - i128(e0[2]) * f[1];
    mN[1] = i128(e0[2]) * f[0] - i128(e0[0]) * f[2];
    mN[2] = i128(e0[0]) * f[1] - i128(e0[1]) * f[0];
    mHasNormal = mN[0] != 0 || mN[1] != 0 || mN[2] != 0;
    if (mHasNormal) {
        const i128 d = mN[0] * a[0] + mN[1] * a[1] + mN[2] * a[2];
        mNLoCeil = ceilDiv(d);
        mNHiFloor = floorDiv(d);
        for (int k = 0; k < 3; ++k) {
            if (mN[k] < 0) mNOffLo += mN[k];
            else mNOffHi += mN[k];
        }
    }
}

bool TriangleSat::touches(const CellCoord& cell) const
{
    for (int i = 0; i < mEdgeCount; ++i) {
        const EdgeAxis& E = mEdge[i];
        const std::int64_t s = E.a[0] * cell[0] + E.a[1] * cell[1] + E.a[2] * cell[2];
        if (E.tHiFloor < s + E.offLo || E.tLoCeil > s + E.offHi) return false;
    }
    if (mHasNormal) {
        const i128 s = mN[0] * cell[0] + mN[1] * cell[1] + mN[2] * cell[2];
        if (mNHiFloor < s + mNOffLo || mNLoCeil > s + mNOffHi) return false;
    }
    return true;
}

std::array<double, 3> TriangleSat::normalApprox() const
{
    return {double(mN[0]), double(mN[1]), double(mN[2])};
}

} // namespace detail

bool triangleTouchesCell(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c,
                         const CellCoord& cell)
{
    const FixedPoint pts[3] = {a, b, c};
    if (!closedCellBounds(pts, 3).contains(cell)) return false; // the 3 box axes
    return detail::TriangleSat(a, b, c).touches(cell);
}

void appendTriangleCells(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c,
                         const CellBox& clip, std::vector<CellCoord>& out)
{
    const FixedPoint pts[3] = {a, b, c};
    CellBox bb = closedCellBounds(pts, 3);
    for (int k = 0; k < 3; ++k) {
        bb.lo[k] = std::max(bb.lo[k], clip.lo[k]);
        bb.hi[k] = std::min(bb.hi[k], clip.hi[k]);
    }
    if (bb.empty()) return;
    const detail::TriangleSat sat(a, b, c);

    // === Small boxes (the common case at moderate resolution): test every cell.
    const std::int64_t count = std::int64_t(bb.hi[0] - bb.lo[0] + 1) * (bb.hi[1] - bb.lo[1] + 1) *
                               (bb.hi[2] - bb.lo[2] + 1);
    if (count <= 27) {
        for (std::int32_t x = bb.lo[0]; x <= bb.hi[0]; ++x)
            for (std::int32_t y = bb.lo[1]; y <= bb.hi[1]; ++y)
                for (std::int32_t z = bb.lo[2]; z <= bb.hi[2]; ++z)
                    if (sat.touches({x, y, z})) out.push_back({x, y, z});
        return;
    }

    // === Large elements: slabs along u, columns along v, a short run along w.
    // w is the dominant normal axis, so a column holds only a few candidates; for a segment
    // u is its longest extent, so each slab holds a short piece of it.
    int u, v, w;
    if (sat.hasNormal()) {
        const auto n = sat.normalApprox();
        w = 0;
        for (int k = 1; k < 3; ++k)
            if (std::fabs(n[k]) > std::fabs(n[w])) w = k;
        u = (w + 1) % 3;
        v = (w + 2) % 3;
        if (bb.hi[v] - bb.lo[v] > bb.hi[u] - bb.lo[u]) std::swap(u, v);
    } else {
        u = 0;
        for (int k = 1; k < 3; ++k)
            if (bb.hi[k] - bb.lo[k] > bb.hi[u] - bb.lo[u]) u = k;
        v = (u + 1) % 3;
        w = (u + 2) % 3;
    }
    const Vec poly[3] = {fixedToGrid(a), fixedToGrid(b), fixedToGrid(c)};
    Vec slab[kMaxPoly], column[kMaxPoly];
    CellCoord cell;
    for (std::int32_t i = bb.lo[u]; i <= bb.hi[u]; ++i) {
        const int ns = clipSlab(poly, 3, slab, u, i - kEps, i + 1 + kEps);
        if (ns == 0) continue;
        double vmin = slab[0][v], vmax = slab[0][v];
        for (int q = 1; q < ns; ++q) {
            vmin = std::min(vmin, slab[q][v]);
            vmax = std::max(vmax, slab[q][v]);
        }
        const std::int32_t j0 = std::max(bb.lo[v], std::int32_t(std::ceil(vmin - kEps)) - 1);
        const std::int32_t j1 = std::min(bb.hi[v], std::int32_t(std::floor(vmax + kEps)));
        for (std::int32_t j = j0; j <= j1; ++j) {
            const int nc = clipSlab(slab, ns, column, v, j - kEps, j + 1 + kEps);
            if (nc == 0) continue;
            double wmin = column[0][w], wmax = column[0][w];
            for (int q = 1; q < nc; ++q) {
                wmin = std::min(wmin, column[q][w]);
                wmax = std::max(wmax, column[q][w]);
            }
            const std::int32_t k0 = std::max(bb.lo[w], std::int32_t(std::ceil(wmin - kEps)) - 1);
            const std::int32_t k1 = std::min(bb.hi[w], std::int32_t(std::floor(wmax + kEps)));
            cell[u] = i;
            cell[v] = j;
            for (std::int32_t k = k0; k <= k1; ++k) {
                cell[w] = k;
                if (sat.touches(cell)) out.push_back(cell);
            }
        }
    }
}

} // namespace quadcrust::voxel
