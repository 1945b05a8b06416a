// SPDX-License-Identifier: MPL-2.0
/// @file test_meshes.h
/// @brief Analytic test meshes and error measures shared by the geodesy tests.
#pragma once

#include "geodesy/surface_mesh.h"
#include "io/raw_geometry.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

namespace quadcrust::test {

/// @brief Triangulated square [0, size]² in the plane z = 0 with n×n quads; diagonals alternate
/// and interior vertices are jittered by up to @p jitter·h (deterministic), so the mesh is
/// irregular but its domain stays convex.
inline io::RawGeometry makePlaneGrid(std::uint32_t n, double size = 1.0, double jitter = 0.25,
                                     std::uint32_t seed = 7)
{
    io::RawGeometry g;
    const double h = size / n;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-jitter * h, jitter * h);
    for (std::uint32_t j = 0; j <= n; ++j)
        for (std::uint32_t i = 0; i <= n; ++i) {
            double x = i * h, y = j * h;
            const double dx = u(rng), dy = u(rng);
            if (i > 0 && i < n) x += dx;
            if (j > 0 && j < n) y += dy;
            g.positions.push_back({x, y, 0.0});
        }
    auto id = [n](std::uint32_t i, std::uint32_t j) { return j * (n + 1) + i; };
    for (std::uint32_t j = 0; j < n; ++j)
        for (std::uint32_t i = 0; i < n; ++i) {
            const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            if ((i + j) % 2 == 0) {
                g.addTriangle(a, b, c);
                g.addTriangle(a, c, d);
            } else {
                g.addTriangle(a, b, d);
                g.addTriangle(b, c, d);
            }
        }
    g.fileFaces = g.faceCount();
    return g;
}

/// @brief Two copies of the unjittered 16×16 unit plane grid, at z = 0 and z = @p gap: vertices
/// [0, n) are the lower plane, [n, 2n) the upper one (n = vertices of one grid).
inline io::RawGeometry makeTwoParallelPlanes(double gap)
{
    io::RawGeometry g = makePlaneGrid(16, 1.0, 0.0);
    const std::size_t n = g.vertexCount();
    for (std::size_t v = 0; v < n; ++v) g.positions.push_back({g.positions[v][0], g.positions[v][1], gap});
    const std::size_t f0 = g.faceCount();
    for (std::size_t f = 0; f < f0; ++f) {
        const std::uint32_t* t = g.faceBegin(f);
        g.addTriangle(t[0] + std::uint32_t(n), t[1] + std::uint32_t(n), t[2] + std::uint32_t(n));
    }
    g.fileFaces = g.faceCount();
    return g;
}

/// @brief Index of the vertex closest to (x, y, z).
inline std::uint32_t nearestVertex(const io::RawGeometry& g, double x, double y, double z = 0)
{
    std::uint32_t best = 0;
    double bd = 1e300;
    for (std::uint32_t v = 0; v < g.vertexCount(); ++v) {
        const auto& p = g.positions[v];
        const double d = std::hypot(p[0] - x, p[1] - y, p[2] - z);
        if (d < bd) {
            bd = d;
            best = v;
        }
    }
    return best;
}

/// @brief Mean and max of |d − exact| / exact over vertices whose exact distance exceeds
/// @p minExact (close to the source relative errors mean little).
struct ErrorStats {
    double mean = 0, max = 0, meanSigned = 0;
    std::size_t count = 0;
};
inline ErrorStats relativeError(const std::vector<double>& d, const std::vector<double>& exact,
                                double minExact)
{
    ErrorStats s;
    for (std::size_t i = 0; i < d.size(); ++i) {
        if (!(exact[i] > minExact)) continue;
        const double e = (d[i] - exact[i]) / exact[i];
        s.mean += std::abs(e);
        s.meanSigned += e;
        s.max = std::max(s.max, std::abs(e));
        ++s.count;
    }
    if (s.count) {
        s.mean /= static_cast<double>(s.count);
        s.meanSigned /= static_cast<double>(s.count);
    }
    return s;
}

} // namespace quadcrust::test
