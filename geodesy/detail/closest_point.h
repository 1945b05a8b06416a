// SPDX-License-Identifier: MPL-2.0
/// @file closest_point.h
/// @brief Closest points on segments and triangles (private to geodesy/), for projecting crust
/// nodes onto the input and for distances to face and polyline sources.
#pragma once

#include "geodesy/vec3.h"

#include <algorithm>

namespace quadcrust::geodesy::detail {

/// @brief The point of segment [a, b] closest to @p p (a if the segment is degenerate).
inline Vec3 closestOnSegment(const Vec3& p, const Vec3& a, const Vec3& b)
{
    const Vec3 ab = b - a;
    const double len2 = dot(ab, ab);
    if (!(len2 > 0)) return a;
    const double t = std::clamp(dot(p - a, ab) / len2, 0.0, 1.0);
    return a + t * ab;
}

/// @brief The point of the closed triangle abc closest to @p p, by the Voronoi region of p
/// (vertex, edge or face region). Degenerate triangles fall back to their edges.
inline Vec3 closestOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c)
{
    const Vec3 ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3 bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0 && d1 - d3 > 0) return a + (d1 / (d1 - d3)) * ab;
    const Vec3 cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0 && d2 - d6 > 0) return a + (d2 / (d2 - d6)) * ac;
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0 && (d4 - d3) + (d5 - d6) > 0)
        return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
    const double sum = va + vb + vc;
    if (!(sum > 0)) {
        // Degenerate (collinear) triangle: the nearest of its three edges.
        Vec3 best = closestOnSegment(p, a, b);
        double bestD = dot(p - best, p - best);
        for (const Vec3& q : {closestOnSegment(p, b, c), closestOnSegment(p, a, c)}) {
            const double d = dot(p - q, p - q);
            if (d < bestD) bestD = d, best = q;
        }
        return best;
    }
    const double v = vb / sum, w = vc / sum;
    return a + v * ab + w * ac;
}

} // namespace quadcrust::geodesy::detail
