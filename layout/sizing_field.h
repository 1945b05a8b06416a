// SPDX-License-Identifier: MPL-2.0
/// @file sizing_field.h
/// @brief Curl-reducing sizing of a cross field (thesis 6.4.3, after Ray et al. [RLL*06]).
///
/// A unit cross field (U, V = J·U) is seldom the gradient of a map: where it turns, its curl is
/// not zero and the least-squares map of (6.1) must deviate from it. Scaled by e^s it is
/// curl-free where curl(e^s U) = curl(e^s V) = 0, which in the plane reads ∇s = J·∇θ (θ the
/// field's angle): s is the harmonic conjugate of θ, and e^{s + iθ} is holomorphic. The field's
/// angle changes across links (the smoothness residuals, which include the connection) give ∇θ
/// per face; s is the least-squares fit of J·∇θ over the piecewise linear functions (one P1
/// Poisson solve). Near a cone s has a logarithmic singularity, so the factor is clamped.
#pragma once

#include <cstdint>
#include <vector>

namespace quadcrust::layout {

struct CrossField;
class TriangleMeshDomain;

/// @brief Options of curlReducingSizing().
struct SizingFieldOptions {
    /// The factor is clamped to [1/maxFactor, maxFactor] before it is normalised.
    double maxFactor = 4;
};

/// @brief Per sample the factor e^s by which the field's target gradient length is scaled,
/// normalised so that the area-weighted mean of its square is 1 (the parametric area of the
/// unscaled target is kept).
/// @throw InputError if the field does not belong to the mesh or maxFactor < 1
std::vector<double> curlReducingSizing(const TriangleMeshDomain& domain, const CrossField& field,
                                       const SizingFieldOptions& opts = {});

} // namespace quadcrust::layout
