// SPDX-License-Identifier: MPL-2.0
/// @file synthetic.cpp
/// @brief Built-in example shapes and deliberate defects.
#include "io/synthetic.h"

#include "io/errors.h"

#include <cmath>
#include <vector>

namespace quadcrust::io {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

RawGeometry makeTorus(double R, double r, std::uint32_t nu, std::uint32_t nv)
{
    if (nu < 3 || nv < 3 || !(r > 0) || !(R > r))
        throw InputError("", "makeTorus: need nu, nv >= 3 and 0 < r < R");
    RawGeometry g;
    g.positions.reserve(std::size_t(nu) * nv);
    g.normals.reserve(std::size_t(nu) * nv);
    for (std::uint32_t i = 0; i < nu; ++i) {
        const double u = 2 * kPi * i / nu;
        for (std::uint32_t j = 0; j < nv; ++j) {
            const double v = 2 * kPi * j / nv;
            const double c = R + r * std::cos(v);
            g.positions.push_back({c * std::cos(u), c * std::sin(u), r * std::sin(v)});
            g.normals.push_back({float(std::cos(v) * std::cos(u)), float(std::cos(v) * std::sin(u)),
                                 float(std::sin(v))});
        }
    }
    auto id = [&](std::uint32_t i, std::uint32_t j) { return (i % nu) * nv + (j % nv); };
    g.faceIndices.reserve(std::size_t(nu) * nv * 6);
    g.faceOffsets.reserve(std::size_t(nu) * nv * 2 + 1);
    for (std::uint32_t i = 0; i < nu; ++i)
        for (std::uint32_t j = 0; j < nv; ++j) {
            // (∂/∂u × ∂/∂v) points outward, so (i,j) → (i+1,j) → (i+1,j+1) is counter-clockwise.
            g.addTriangle(id(i, j), id(i + 1, j), id(i + 1, j + 1));
            g.addTriangle(id(i, j), id(i + 1, j + 1), id(i, j + 1));
        }
    g.fileFaces = g.faceCount();
    g.report.format = "generated";
    return g;
}

RawGeometry makeSphere(double radius, std::uint32_t nu, std::uint32_t nv)
{
    if (nu < 3 || nv < 2 || !(radius > 0))
        throw InputError("", "makeSphere: need nu >= 3, nv >= 2 and radius > 0");
    RawGeometry g;
    // Vertex 0 is the south pole, then nv-1 rings of nu vertices, then the north pole.
    g.positions.push_back({0, 0, -radius});
    for (std::uint32_t j = 1; j < nv; ++j) {
        const double theta = -kPi / 2 + kPi * j / nv;
        for (std::uint32_t i = 0; i < nu; ++i) {
            const double phi = 2 * kPi * i / nu;
            g.positions.push_back({radius * std::cos(theta) * std::cos(phi),
                                   radius * std::cos(theta) * std::sin(phi), radius * std::sin(theta)});
        }
    }
    g.positions.push_back({0, 0, radius});
    const std::uint32_t north = static_cast<std::uint32_t>(g.positions.size() - 1);
    auto ring = [&](std::uint32_t j, std::uint32_t i) { return 1 + (j - 1) * nu + (i % nu); };
    for (std::uint32_t i = 0; i < nu; ++i) g.addTriangle(0, ring(1, i + 1), ring(1, i));
    for (std::uint32_t j = 1; j + 1 < nv; ++j)
        for (std::uint32_t i = 0; i < nu; ++i) {
            g.addTriangle(ring(j, i), ring(j, i + 1), ring(j + 1, i + 1));
            g.addTriangle(ring(j, i), ring(j + 1, i + 1), ring(j + 1, i));
        }
    for (std::uint32_t i = 0; i < nu; ++i) g.addTriangle(ring(nv - 1, i), ring(nv - 1, i + 1), north);
    g.normals.reserve(g.positions.size());
    for (const auto& p : g.positions)
        g.normals.push_back({float(p[0] / radius), float(p[1] / radius), float(p[2] / radius)});
    g.fileFaces = g.faceCount();
    g.report.format = "generated";
    return g;
}

DemoDefects breakDemoModel(RawGeometry& g, std::uint32_t nu, std::uint32_t nv)
{
    DemoDefects d;
    const std::size_t F = g.faceCount();
    // Face (i, j, t) of makeTorus has index 2·(i·nv + j) + t.
    auto faceId = [&](std::uint32_t i, std::uint32_t j, std::uint32_t t) {
        return 2 * (std::size_t(i % nu) * nv + (j % nv)) + t;
    };
    std::vector<char> drop(F, 0), flip(F, 0);
    // === Holes: two small rectangular holes on the outside of the tube, one elongated slit.
    auto punch = [&](std::uint32_t i0, std::uint32_t j0, std::uint32_t di, std::uint32_t dj) {
        for (std::uint32_t i = i0; i < i0 + di; ++i)
            for (std::uint32_t j = j0; j < j0 + dj; ++j)
                for (std::uint32_t t = 0; t < 2; ++t) {
                    if (!drop[faceId(i, j, t)]) ++d.holesPunched;
                    drop[faceId(i, j, t)] = 1;
                }
    };
    punch(nu / 8, nv / 8, 2, 2);
    punch(nu / 2, nv / 8, 3, 1);
    punch((5 * nu) / 8, 0, 1, 3);
    // === Flipped patch: a block of faces with reversed winding (inconsistent orientation).
    for (std::uint32_t i = nu / 4; i < nu / 4 + 3; ++i)
        for (std::uint32_t j = nv / 2; j < nv / 2 + 3; ++j)
            for (std::uint32_t t = 0; t < 2; ++t) {
                flip[faceId(i, j, t)] = 1;
                ++d.flippedFaces;
            }

    RawGeometry out;
    out.positions = g.positions;
    out.normals = g.normals;
    std::vector<std::uint32_t> tri(3);
    for (std::size_t f = 0; f < F; ++f) {
        if (drop[f]) continue;
        tri.assign(g.faceBegin(f), g.faceBegin(f) + 3);
        if (flip[f]) std::swap(tri[1], tri[2]);
        out.addFace(tri.begin(), tri.end());
    }
    // === Crack: faces on one side of the seam i = 3nu/4 get their own copies of the seam
    // vertices (same positions, different indices), so the surface is cut open there.
    const std::uint32_t seam = (3 * nu) / 4;
    std::vector<std::uint32_t> copyOf(g.positions.size(), UINT32_MAX);
    for (std::uint32_t j = 0; j < nv / 2; ++j) {
        const std::uint32_t v = seam * nv + j;
        copyOf[v] = static_cast<std::uint32_t>(out.positions.size());
        out.positions.push_back(g.positions[v]);
        out.normals.push_back(g.normals[v]);
        ++d.crackVertices;
    }
    for (std::size_t f = 0; f < out.faceCount(); ++f) {
        std::uint32_t* c = out.faceIndices.data() + out.faceOffsets[f];
        bool after = false; // a face lies after the seam if one of its corners has i = seam + 1
        for (int k = 0; k < 3; ++k) after |= (c[k] / nv) == (seam + 1) % nu;
        if (!after) continue;
        for (int k = 0; k < 3; ++k)
            if (copyOf[c[k]] != UINT32_MAX) c[k] = copyOf[c[k]];
    }
    // === Duplicated faces: the first few faces appear twice, as CAD exports often do.
    for (std::size_t f = 0; f < 8; ++f) {
        tri.assign(out.faceBegin(f), out.faceBegin(f) + 3);
        out.addFace(tri.begin(), tri.end());
        ++d.duplicatedFaces;
    }
    // === Loose patch: a small detached square floating just outside the tube.
    const auto& p0 = g.positions[0];
    const double s = 0.05 * std::sqrt(p0[0] * p0[0] + p0[1] * p0[1]);
    const std::uint32_t b = static_cast<std::uint32_t>(out.positions.size());
    const double x = p0[0] * 1.08;
    out.positions.push_back({x, -s, -s});
    out.positions.push_back({x, s, -s});
    out.positions.push_back({x, s, s});
    out.positions.push_back({x, -s, s});
    for (int k = 0; k < 4; ++k) out.normals.push_back({1, 0, 0});
    out.addTriangle(b, b + 1, b + 2);
    out.addTriangle(b, b + 2, b + 3);
    d.looseFaces = 2;

    out.fileFaces = out.faceCount();
    out.report.format = "generated";
    out.sourcePath = g.sourcePath;
    g = std::move(out);
    return d;
}

} // namespace quadcrust::io
