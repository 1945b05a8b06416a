// SPDX-License-Identifier: MPL-2.0
/// @file shapes.h
/// @brief Analytic test shapes for the layout suites that io/synthetic.h does not provide:
/// a subdivided cube (8 corners of curvature π/2), an open cylinder (known rulings) and a
/// sphere with a hole; and two ways of breaking any mesh that tests and benchmarks share:
/// keeping only some faces (holes) and soup-ifying it.
#pragma once

#include "io/raw_geometry.h"
#include "io/synthetic.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <tuple>
#include <utility>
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

/// @brief The faces f of @p g with `keep(f)`, and only the vertices they use, numbered in the
/// order of their first use (loose vertices would still be samples of the surface: the point
/// domain would close the holes over them). Normals and colours are not carried over.
template <typename Keep>
io::RawGeometry keepFaces(const io::RawGeometry& g, Keep keep)
{
    io::RawGeometry out;
    std::vector<std::uint32_t> id(g.vertexCount(), UINT32_MAX);
    std::vector<std::uint32_t> corners;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        if (!keep(f)) continue;
        corners.clear();
        for (const std::uint32_t* v = g.faceBegin(f); v != g.faceBegin(f) + g.faceDegree(f); ++v) {
            if (id[*v] == UINT32_MAX) {
                id[*v] = std::uint32_t(out.positions.size());
                out.positions.push_back(g.positions[*v]);
            }
            corners.push_back(id[*v]);
        }
        out.addFace(corners.begin(), corners.end());
    }
    out.fileFaces = out.faceCount();
    return out;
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

/// @brief The vertices of @p g as a point cloud (no faces); with @p normals, each with the
/// area-weighted normal of the faces around it (polygons as fans; outward on a consistently
/// oriented closed mesh; +z where a vertex has no face).
inline io::RawGeometry vertexPoints(const io::RawGeometry& g, bool normals)
{
    io::RawGeometry p;
    p.positions = g.positions;
    if (!normals) return p;
    std::vector<std::array<double, 3>> n(g.vertexCount(), {0, 0, 0});
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* c = g.faceBegin(f);
        const auto& o = g.positions[c[0]];
        for (std::uint32_t k = 1; k + 1 < g.faceDegree(f); ++k) {
            const auto &b = g.positions[c[k]], &e = g.positions[c[k + 1]];
            const double u[3] = {b[0] - o[0], b[1] - o[1], b[2] - o[2]}, v[3] = {e[0] - o[0], e[1] - o[1], e[2] - o[2]};
            const double a[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
            for (std::uint32_t w : {c[0], c[k], c[k + 1]})
                for (int i = 0; i < 3; ++i) n[w][i] += a[i];
        }
    }
    p.normals.resize(n.size());
    for (std::size_t w = 0; w < n.size(); ++w) {
        const double l = std::sqrt(n[w][0] * n[w][0] + n[w][1] * n[w][1] + n[w][2] * n[w][2]);
        for (int i = 0; i < 3; ++i) p.normals[w][i] = l > 0 ? float(n[w][i] / l) : (i == 2 ? 1.0f : 0.0f);
    }
    return p;
}

/// @brief @p g as a polygon soup: every face with its own copies of its corners (no two faces
/// share an index), the faces in a random order fixed by @p seed (0: the input order). The
/// shuffle is a Fisher–Yates on std::mt19937_64's raw output, so the order is the same with
/// every standard library. Orientation is kept.
inline io::RawGeometry makeSoup(const io::RawGeometry& g, std::uint64_t seed = 0)
{
    std::vector<std::size_t> order(g.faceCount());
    for (std::size_t f = 0; f < order.size(); ++f) order[f] = f;
    if (seed != 0) {
        std::mt19937_64 rng(seed);
        for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
    }
    io::RawGeometry s;
    std::vector<std::uint32_t> corners;
    for (std::size_t f : order) {
        corners.clear();
        for (std::uint32_t k = 0; k < g.faceDegree(f); ++k) {
            corners.push_back(std::uint32_t(s.positions.size()));
            s.positions.push_back(g.positions[g.faceBegin(f)[k]]);
        }
        s.addFace(corners.begin(), corners.end());
    }
    s.fileFaces = s.faceCount();
    return s;
}

} // namespace quadcrust::test
