// SPDX-License-Identifier: MPL-2.0
/// @file crust_path.h
/// @brief Defect-tolerant geodesic paths on the crust (thesis 10.3.4): gradient descent from the
/// target on the source's distance field, through the crust cells, projected onto the input
/// where there is one and left in the bridge sheet inside holes.
///
/// Method. The path starts at the target and steps a fraction of a voxel against the gradient
/// of the source's field. The gradient is estimated at each step point x by a weighted
/// least-squares linear fit to the node values around x, at the node positions the propagation
/// used (projected onto the input where there is one): nodes within fitRadiusVoxels, weighted
/// by a smooth kernel, with the directions in which the nodes do not spread (the surface
/// normal) dropped from the fit. Nodes whose value disagrees with the node nearest to x by more
/// than their distance to it allows (a distance field is 1-Lipschitz) belong to another sheet
/// of a thin part and are left out. The trilinear gradient of the containing cell
/// (PathGradient::Trilinear) is kept for comparison: it is discontinuous across cell faces and
/// makes the path zig-zag (jittered plane at 128³, before shortening: total turning 2.5 rad
/// against 0.46 rad for the fit; tests/geodesy/crust_path_test.cpp).
///
/// Each new point is
/// - projected onto the nearest input face recorded in its cell when the offset to it is
///   along the face normal (a true orthogonal projection). Past a hole's rim the offset is
///   tangential: where the hole is bridged (a bridge cell next to the point's cell) the point
///   is left where it is, so paths enter bridged holes instead of clinging to the rim; next to
///   an open hole it goes back onto the rim. For point sets: onto the least-squares plane of
///   the points in the 3³ cells around its cell, where they are planar;
/// - kept in the crust: a point that left the crust is moved into the nearest crust cell.
/// Where a gradient step does not lower the field (on a ridge of the field such as the cut
/// locus behind a hole, where the fit averages two descent directions, or at a hole's rim), the
/// path hops down the node graph for a few nodes instead — to the lowest neighbour in the
/// (value, node id) order the propagation finalised nodes in — which leaves the ridge to one
/// side. Once the field is below CrustPathOptions::stopVoxels the path ends with the straight
/// stretch to the source.
///
/// Path shortening. Where the field is noisy on the scale of a voxel (point clouds, whose nodes
/// sit on planes through one or two points each), the descent wiggles and comes out a few
/// percent long. The path is therefore resampled every λ/2 and relaxed: each inner point moves
/// halfway to the midpoint of its neighbours, then back into the crust and onto the input. A
/// geodesic on the input is a fixed point of that step (its curvature is normal to the surface,
/// and the projection undoes the move); wiggles are not. Measured on a point-sampled unit
/// sphere at 96³: +3.4% raw, +0.9% after 50 sweeps; meshes change by less than 0.1%.
#pragma once

#include "geodesy/vec3.h"

#include <cstdint>
#include <string>
#include <vector>

namespace quadcrust::io {
struct RawGeometry;
}
namespace quadcrust::voxel {
class Crust;
}

namespace quadcrust::geodesy {

class CrustDistanceSolver;
struct CrustDistanceField;

/// @brief How the descent direction is estimated (see file comment).
enum class PathGradient { LeastSquares, Trilinear };

/// @brief Options of tracePath(). Lengths are in voxel units (λ).
struct CrustPathOptions {
    PathGradient gradient = PathGradient::LeastSquares;
    double stepVoxels = 0.25;      ///< step length
    double fitRadiusVoxels = 2.0;  ///< kernel radius of the least-squares fit
    double stopVoxels = 1.0;       ///< finish straight to the source below this field value
    bool project = true;           ///< project points onto the input where there is one
    /// A point farther than this (centre distance) from every crust cell is out of reach, as
    /// CrustDistanceOptions::snapRadiusVoxels for the source.
    double snapRadiusVoxels = 2.0;
    /// Stop (CrustPath::reached = false) when the field has not decreased in this many steps.
    int stallSteps = 200;
    /// Sweeps of path shortening after the descent, on the path resampled every λ/2 (see the
    /// file comment); 0 = the raw descent.
    int relaxIterations = 50;
    /// Drop points within this distance of the chord of their kept neighbours; 0 keeps all.
    double simplifyVoxels = 0.01;
};

/// @brief A path from the source to the target.
struct CrustPath {
    /// Polyline from the source to the target (both as snapped into the crust and projected
    /// onto the input; a point on the input is kept exactly), model units, at least 2 points.
    std::vector<Vec3> points;
    double length = 0;                 ///< polyline length, model units
    bool bridged = false;              ///< some point lies in a bridge cell (the path crosses a hole)
    bool reached = false;              ///< the descent arrived at the source
    double targetDistance = 0;         ///< field value at the target (model units)
    double remaining = 0;              ///< field value where the descent stopped (0 if reached)
    std::uint64_t steps = 0;           ///< descent steps taken
    std::uint64_t fallbackSteps = 0;   ///< of which hops down the node graph
    std::uint64_t projectedPoints = 0; ///< descent points moved onto the input
    std::string message;               ///< why the descent stopped early (empty if reached)
};

/// @brief Traces the geodesic path from @p target to @p source on @p fieldOfSource (solved by
/// @p solver from the point source @p source) and returns it from the source to the target.
/// @p geom and @p crust are the ones @p solver was built on.
/// @throw InputError (file = geom.sourcePath) if @p target is not finite, farther than
/// snapRadiusVoxels from the crust, or not reached by the field (another crust component);
/// if @p source is out of the crust's reach; std::invalid_argument for options out of range.
/// A descent that stalls is not an error: reached is false, message says where it stopped and
/// points run from there to the target.
CrustPath tracePath(const CrustDistanceSolver& solver, const CrustDistanceField& fieldOfSource,
                    const Vec3& source, const Vec3& target, const io::RawGeometry& geom,
                    const voxel::Crust& crust, const CrustPathOptions& opts = {});

/// @brief One call: solves the distance field of @p source with @p solver, then tracePath().
CrustPath crustGeodesicPath(const CrustDistanceSolver& solver, const Vec3& source, const Vec3& target,
                            const io::RawGeometry& geom, const voxel::Crust& crust,
                            const CrustPathOptions& opts = {});

} // namespace quadcrust::geodesy
