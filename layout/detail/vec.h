// SPDX-License-Identifier: MPL-2.0
/// @file vec.h
/// @brief Tiny 3-vector helpers on std::array shared by the layout sources (no Eigen in
/// public headers, so these stay header-only and inline).
#pragma once

#include <array>
#include <cmath>

namespace quadcrust::layout::detail {

using V3 = std::array<double, 3>;

inline V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline V3 add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline V3 scale(const V3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 cross(const V3& a, const V3& b)
{
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const V3& a) { return std::sqrt(dot(a, a)); }
inline V3 normalized(const V3& a)
{
    const double n = norm(a);
    return n > 0 ? scale(a, 1 / n) : V3{0, 0, 0};
}

} // namespace quadcrust::layout::detail
