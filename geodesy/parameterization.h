// SPDX-License-Identifier: MPL-2.0
/// @file parameterization.h
/// @brief Local parameterisations on the crust (thesis 10.4) and their distortion.
///
/// Center point (10.4, built on the polar map of 10.3.2): the Fast Marching distance d and the
/// propagated polar angle θ from a point c give the inverse exponential map
/// (d cos θ, d sin θ) in c's tangent frame; rotated by the user's angle and scaled so that a
/// square of side S centred at c maps to [0,1]², it is a decal parameterisation that works
/// across holes, gaps and loose components wherever the crust bridges them.
///
/// Distortion: for every triangle (faces fan-triangulated) whose corners all lie in [0,1]², the
/// singular values σ1 ≥ σ2 of the linear map from the triangle (in its own plane) to its uv
/// triangle; angle distortion σ1/σ2, area distortion r = σ1σ2 / median(σ1σ2) counted as
/// max(r, 1/r). For point sets the same map is estimated per covered point by least squares
/// from its k nearest neighbours in its tangent plane (PCL kd-tree).
#pragma once

#include "geodesy/vec3.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::geodesy {

class CrustDistanceSolver;

/// @brief Orientation and scale of a center-point parameterisation.
struct CenterParamOptions {
    /// The image's up (the +v direction) follows this vector projected into the tangent plane
    /// at the centre; zero = not given.
    Vec3 up{0, 0, 0};
    /// The +u direction (projected into the tangent plane); zero = not given. At most one of
    /// up and tangent may be given; with neither, u follows the coordinate axis most orthogonal
    /// to the normal.
    Vec3 tangent{0, 0, 0};
    /// The side the decal is seen from (u × v = normal); zero = the crust normal at the centre.
    Vec3 normal{0, 0, 0};
    /// Side of the decal square, model units (> 0).
    double size = 1.0;
    /// Counter-clockwise rotation of the image about the normal, degrees.
    double rotationDeg = 0;
    /// up / tangent within this angle (degrees) of the normal are rejected (no direction).
    double minAngleToNormalDeg = 5;
};

/// @brief A parameterisation sampled at the input vertices / points.
struct VertexParam {
    /// Per input vertex / point, in input order: (u, v); NaN where the crust did not reach.
    std::vector<std::array<double, 2>> uv;
    std::uint64_t reachedVertices = 0; ///< vertices with finite (u, v)
    std::uint64_t coveredVertices = 0; ///< vertices with (u, v) in [0,1]²
    Vec3 center{}, normal{}; ///< the centre and the normal used
    Vec3 uAxis{}, vAxis{};   ///< unit tangent directions of +u and +v at the centre (after rotation)
};

/// @brief The center-point parameterisation around @p center (10.4): the polar map of
/// @p solver, rotated and scaled so that the square of side opts.size centred at @p center
/// maps to [0,1]², (0.5, 0.5) at the centre.
/// @throw InputError as CrustDistanceSolver::solvePolar() (e.g. a centre out of the crust's
/// reach); std::invalid_argument if both up and tangent are given, size is not positive, or the
/// given direction is (nearly) parallel to the normal.
VertexParam centerPointParam(const CrustDistanceSolver& solver, const Vec3& center,
                             const CenterParamOptions& opts = {});

/// @brief Mean, median and maximum of a per-element measure.
struct MeanMax {
    double mean = 0;
    double median = 0; ///< robust to the few folded elements that dominate mean and max
    double max = 0;
};

/// @brief Distortion of a parameterisation over the covered region (see file comment).
struct ParamDistortion {
    bool available = false;     ///< false when no element was covered
    bool fromPoints = false;    ///< estimated from point neighbourhoods (no faces)
    std::uint64_t elements = 0; ///< triangles (or points) measured
    MeanMax angle;              ///< σ1/σ2
    MeanMax area;               ///< max(r, 1/r), r = σ1σ2 / median
};

/// @brief Options of parameterizationDistortion().
struct DistortionOptions {
    int pointNeighbours = 12; ///< k for point sets
};

/// @brief Distortion of the per-vertex @p uv of @p geom restricted to [0,1]²: per triangle for
/// inputs with faces, per point from k-neighbourhoods otherwise.
/// @throw std::invalid_argument if @p uv does not have one entry per vertex.
ParamDistortion parameterizationDistortion(const io::RawGeometry& geom,
                                           const std::vector<std::array<double, 2>>& uv,
                                           const DistortionOptions& opts = {});

namespace detail {

/// @brief Singular values (σ1 ≥ σ2) of the 2×2 matrix [[a, b], [c, d]] (row-major).
std::array<double, 2> singularValues2(double a, double b, double c, double d);

} // namespace detail
} // namespace quadcrust::geodesy
