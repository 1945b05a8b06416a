// SPDX-License-Identifier: MPL-2.0
/// @file vec3.h
/// @brief Minimal 3-vector arithmetic on std::array<double, 3> for the geodesy headers.
///
/// Public geodesy headers avoid Eigen so that callers do not pay its compile time; the few
/// operations the mesh and metric code need in headers are these.
#pragma once

#include <array>
#include <cmath>

namespace quadcrust::geodesy {

/// @brief A point or vector in model units.
using Vec3 = std::array<double, 3>;

inline Vec3 operator+(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 operator-(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 operator*(double s, const Vec3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }
/// @brief a / |a|, or the zero vector when |a| is zero (degenerate input stays finite).
inline Vec3 normalized(const Vec3& a)
{
    const double n = norm(a);
    return n > 0 ? (1.0 / n) * a : Vec3{0, 0, 0};
}

} // namespace quadcrust::geodesy
