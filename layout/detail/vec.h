// SPDX-License-Identifier: MPL-2.0
/// @file vec.h
/// @brief The layout sources' names for the one set of 3-vector helpers (geodesy/vec3.h):
/// header-only and Eigen-free, so public headers stay light.
#pragma once

#include "geodesy/vec3.h"

namespace quadcrust::layout::detail {

using V3 = geodesy::Vec3;
using geodesy::cross;
using geodesy::dot;
using geodesy::norm;
using geodesy::normalized;

inline V3 sub(const V3& a, const V3& b) { return geodesy::operator-(a, b); }
inline V3 add(const V3& a, const V3& b) { return geodesy::operator+(a, b); }
inline V3 scale(const V3& a, double s) { return geodesy::operator*(s, a); }

} // namespace quadcrust::layout::detail
