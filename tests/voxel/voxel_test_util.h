// SPDX-License-Identifier: MPL-2.0
/// @file voxel_test_util.h
/// @brief Shared helpers of the voxel tests: geometry builders and brute-force topology of cell
/// sets (26-components, Euler characteristic of the union of closed cubes).
#pragma once

#include "io/raw_geometry.h"
#include "voxel/crust.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace quadcrust::voxel::test {

using Vec = std::array<double, 3>;

inline std::uint32_t addVertex(io::RawGeometry& g, const Vec& p)
{
    g.positions.push_back(p);
    return std::uint32_t(g.positions.size() - 1);
}

inline void addTriangle(io::RawGeometry& g, const Vec& a, const Vec& b, const Vec& c)
{
    const auto i = addVertex(g, a), j = addVertex(g, b), k = addVertex(g, c);
    g.addTriangle(i, j, k);
    g.fileFaces = g.faceCount();
}

/// @brief Rectangle [x0, x1] × [y0, y1] at height 0 mapped by @p map, as two triangles.
template <typename Map>
void addRect(io::RawGeometry& g, double x0, double y0, double x1, double y1, const Map& map)
{
    addTriangle(g, map(Vec{x0, y0, 0}), map(Vec{x1, y0, 0}), map(Vec{x1, y1, 0}));
    addTriangle(g, map(Vec{x0, y0, 0}), map(Vec{x1, y1, 0}), map(Vec{x0, y1, 0}));
}

/// @brief Square sheet [-h, h]² minus the centred square hole of side @p hole, mapped by @p map.
template <typename Map>
io::RawGeometry sheetWithHole(double h, double hole, const Map& map)
{
    io::RawGeometry g;
    const double r = hole / 2;
    addRect(g, -h, -h, h, -r, map); // below the hole
    addRect(g, -h, r, h, h, map);   // above
    addRect(g, -h, -r, -r, r, map); // left
    addRect(g, r, -r, h, r, map);   // right
    return g;
}

struct CellHash {
    std::size_t operator()(const CellCoord& c) const
    {
        return std::size_t(std::uint32_t(c[0])) * 73856093u ^ std::size_t(std::uint32_t(c[1])) * 19349663u ^
               std::size_t(std::uint32_t(c[2])) * 83492791u;
    }
};
using CellSet = std::unordered_set<CellCoord, CellHash>;

inline CellSet cellSet(const std::vector<CellCoord>& cells) { return CellSet(cells.begin(), cells.end()); }

/// @brief Number of 26-connected components.
inline int components26(const CellSet& cells)
{
    CellSet seen;
    int count = 0;
    std::vector<CellCoord> stack;
    for (const auto& s : cells) {
        if (seen.count(s)) continue;
        ++count;
        seen.insert(s);
        stack.assign(1, s);
        while (!stack.empty()) {
            const CellCoord c = stack.back();
            stack.pop_back();
            for (int dx = -1; dx <= 1; ++dx)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dz = -1; dz <= 1; ++dz) {
                        const CellCoord n{c[0] + dx, c[1] + dy, c[2] + dz};
                        if (cells.count(n) && seen.insert(n).second) stack.push_back(n);
                    }
        }
    }
    return count;
}

/// @brief Euler characteristic of the union of the closed cubes: V - E + F - C, counting each
/// face of the complex once (doubled lattice: a point with k odd coordinates is a k-cell).
inline long long eulerCharacteristic(const CellSet& cells)
{
    struct H {
        std::size_t operator()(const std::array<std::int64_t, 3>& p) const
        {
            return std::size_t(p[0]) * 73856093u ^ std::size_t(p[1]) * 19349663u ^ std::size_t(p[2]) * 83492791u;
        }
    };
    std::unordered_set<std::array<std::int64_t, 3>, H> faces;
    faces.reserve(cells.size() * 8);
    for (const auto& c : cells)
        for (int i = 0; i <= 2; ++i)
            for (int j = 0; j <= 2; ++j)
                for (int k = 0; k <= 2; ++k)
                    faces.insert({2 * std::int64_t(c[0]) + i, 2 * std::int64_t(c[1]) + j, 2 * std::int64_t(c[2]) + k});
    long long chi = 0;
    for (const auto& p : faces) chi += ((p[0] & 1) + (p[1] & 1) + (p[2] & 1)) % 2 ? -1 : 1;
    return chi;
}

/// @brief The 27-bit neighbourhood word of @p c in @p cells (layout of simple_point.h).
inline std::uint32_t neighbourhood(const CellSet& cells, const CellCoord& c)
{
    std::uint32_t m = 0;
    for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz)
                if (cells.count({c[0] + dx, c[1] + dy, c[2] + dz})) m |= 1u << ((dx + 1) * 9 + (dy + 1) * 3 + (dz + 1));
    return m;
}

/// @brief Reference box test, independent of the separating-axis code: clips the polygon
/// against the six half-spaces of cell @p c grown by @p grow voxels (shrunk when negative);
/// a non-empty result means the polygon meets the box. Run with ±1e-7 to bracket the exact
/// answer (see triangle_box_test.cpp for the tolerance argument).
inline bool clipNonEmpty(std::vector<Vec> poly, const CellCoord& c, double grow)
{
    for (int a = 0; a < 3; ++a) {
        for (int side = 0; side < 2; ++side) {
            const double bound = side == 0 ? c[a] - grow : c[a] + 1 + grow;
            const double s = side == 0 ? 1.0 : -1.0;
            std::vector<Vec> out;
            for (std::size_t i = 0; i < poly.size(); ++i) {
                const Vec& cur = poly[i];
                const Vec& prev = poly[(i + poly.size() - 1) % poly.size()];
                const double dc = s * (cur[a] - bound), dp = s * (prev[a] - bound);
                if ((dc >= 0) != (dp >= 0)) {
                    const double t = dp / (dp - dc);
                    Vec q;
                    for (int k = 0; k < 3; ++k) q[k] = prev[k] + t * (cur[k] - prev[k]);
                    out.push_back(q);
                }
                if (dc >= 0) out.push_back(cur);
            }
            poly.swap(out);
            if (poly.empty()) return false;
        }
    }
    return true;
}

} // namespace quadcrust::voxel::test
