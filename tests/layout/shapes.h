// SPDX-License-Identifier: MPL-2.0
/// @file shapes.h
/// @brief Analytic test shapes for the layout suites that io/synthetic.h does not provide:
/// a subdivided cube (8 corners of curvature π/2), an open cylinder (known rulings) and a
/// sphere with a hole.
#pragma once

#include "io/raw_geometry.h"
#include "io/synthetic.h"

#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

namespace quadcrust::test {

/// @brief Closed cube [−1, 1]³, every side an n×n grid of squares split into two triangles,
/// outward orientation, χ = 2.
inline io::RawGeometry makeCube(int n)
{
    io::RawGeometry g;
    std::map<std::tuple<int, int, int>, std::uint32_t> index;
    auto vertex = [&](int x, int y, int z) {
        const auto key = std::make_tuple(x, y, z);
        auto it = index.find(key);
        if (it != index.end()) return it->second;
        const std::uint32_t i = std::uint32_t(g.positions.size());
        g.positions.push_back({2.0 * x / n - 1, 2.0 * y / n - 1, 2.0 * z / n - 1});
        index.emplace(key, i);
        return i;
    };
    for (int a = 0; a < 3; ++a)
        for (int side : {0, n}) {
            const int u = (a + 1) % 3, v = (a + 2) % 3;
            auto at = [&](int i, int j) {
                int c[3];
                c[a] = side;
                c[u] = i;
                c[v] = j;
                return vertex(c[0], c[1], c[2]);
            };
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    const std::uint32_t p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1),
                                        p01 = at(i, j + 1);
                    // e_u × e_v = e_a: counter-clockwise seen from outside on the positive side.
                    if (side == n) {
                        g.addTriangle(p00, p10, p11);
                        g.addTriangle(p00, p11, p01);
                    } else {
                        g.addTriangle(p00, p11, p10);
                        g.addTriangle(p00, p01, p11);
                    }
                }
        }
    g.fileFaces = g.faceCount();
    return g;
}

/// @brief Open cylinder of radius @p R around the z axis, z ∈ [0, H], @p nu segments around
/// and @p nh along, outward orientation, χ = 0, two boundary loops.
inline io::RawGeometry makeCylinder(double R, double H, std::uint32_t nu, std::uint32_t nh)
{
    io::RawGeometry g;
    for (std::uint32_t j = 0; j <= nh; ++j)
        for (std::uint32_t i = 0; i < nu; ++i) {
            const double a = 2 * M_PI * i / nu;
            g.positions.push_back({R * std::cos(a), R * std::sin(a), H * j / nh});
        }
    auto id = [&](std::uint32_t i, std::uint32_t j) { return j * nu + i % nu; };
    for (std::uint32_t j = 0; j < nh; ++j)
        for (std::uint32_t i = 0; i < nu; ++i) {
            g.addTriangle(id(i, j), id(i + 1, j), id(i + 1, j + 1));
            g.addTriangle(id(i, j), id(i + 1, j + 1), id(i, j + 1));
        }
    g.fileFaces = g.faceCount();
    return g;
}

/// @brief The UV sphere of radius 1 (@p nu × @p nv, io::makeSphere) without the faces whose
/// centroid lies above @p capZ, and without the vertices only those faces used (loose vertices
/// would still be samples of the surface).
inline io::RawGeometry makeHoledSphere(std::uint32_t nu, std::uint32_t nv, double capZ)
{
    const io::RawGeometry full = io::makeSphere(1.0, nu, nv);
    io::RawGeometry g;
    std::vector<std::uint32_t> id(full.vertexCount(), UINT32_MAX);
    auto vertex = [&](std::uint32_t v) {
        if (id[v] == UINT32_MAX) {
            id[v] = std::uint32_t(g.positions.size());
            g.positions.push_back(full.positions[v]);
        }
        return id[v];
    };
    for (std::size_t f = 0; f < full.faceCount(); ++f) {
        const std::uint32_t* v = full.faceBegin(f);
        if (full.positions[v[0]][2] + full.positions[v[1]][2] + full.positions[v[2]][2] <= 3 * capZ)
            g.addTriangle(vertex(v[0]), vertex(v[1]), vertex(v[2]));
    }
    g.fileFaces = g.faceCount();
    return g;
}

} // namespace quadcrust::test
