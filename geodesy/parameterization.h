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
/// Boundary curves (10.4): four curves u0, v0, u1, v1 forming a quadrilateral (u0 opposite u1,
/// v0 opposite v1, consecutive curves meeting at the corners) give four crust distance fields,
/// blended into u = d_u0 / (d_u0 + d_u1), v = d_v0 / (d_v0 + d_v1). The quadrilateral maps to
/// [0,1]², u0 to u = 0 and v0 to v = 0. The blend lies in [0,1] everywhere, so it cannot tell
/// the inside from the outside by itself: beyond u1 it folds back (at distance a beyond u1 of a
/// rectangle of width W, u = (W + a)/(W + 2a) ≈ 1 − a/W). Coverage rule: a node lies between
/// two opposite curves when their fields grow in opposite directions there (least-squares
/// gradients with ∇d_u0 · ∇d_u1 < 0), or when it is within a kink zone of 2 voxels of either
/// curve (where a field has no gradient: there the side of the nearer curve decides, by the
/// step from its nearest point along the other field's gradient); it is inside the
/// quadrilateral when it lies between both pairs and is connected to the curves through such
/// nodes (closed surfaces have a mirrored "between" region behind the cut loci); outside nodes
/// enclosed by inside ones (not connected through outside nodes to nodes farther from all four
/// curves than the longest curve) are holes — a bump or thin feature that spoils the gradients —
/// and count as inside. Outside, the fold is undone by reflecting at the curve nearer to the node
/// (u → −u beyond u0, 2 − u beyond u1; likewise v), so (u, v) continues past the boundary to
/// first order and every node outside the quadrilateral gets (u, v) outside [0,1]².
///
/// Corner points (10.4): four corners → geodesic paths between consecutive corners (10.3.4) →
/// the boundary-curve parameterisation of that geodesic quadrilateral; corner k maps to the
/// k-th unit-square corner (0,0), (1,0), (1,1), (0,1). Corners in counter-clockwise order seen
/// from the side the decal is looked at give u × v along that side's normal; clockwise mirrors.
///
/// Distortion: for every triangle (faces fan-triangulated) whose corners all lie in [0,1]², the
/// singular values σ1 ≥ σ2 of the linear map from the triangle (in its own plane) to its uv
/// triangle; angle distortion σ1/σ2, area distortion r = σ1σ2 / median(σ1σ2) counted as
/// max(r, 1/r). For point sets the same map is estimated per covered point by least squares
/// from its k nearest neighbours in its tangent plane (PCL kd-tree).
#pragma once

#include "geodesy/crust_path.h"
#include "geodesy/vec3.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadcrust::io {
struct RawGeometry;
}
namespace quadcrust::voxel {
class Crust;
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

/// @brief Options of boundaryCurveParam() and cornerPointParam(). Lengths in voxel units (λ).
struct QuadParamOptions {
    /// Consecutive curves must meet: an end of each within this distance of an end of the next.
    double cornerGapVoxels = 3.0;
    /// Corners (or the two ends of a curve) closer than this coincide.
    double minSideVoxels = 3.0;
    /// A corner whose geodesic detour d(a,b) + d(b,c) − d(a,c) from its neighbours a, c is below
    /// 2λ plus this fraction of d(a,b) + d(b,c) lies on the geodesic between them (an interior
    /// angle above about 150°): the corners span no quadrilateral.
    double minCornerDetour = 0.03;
    /// Kink zone around each curve where a node counts as between the curves (file comment).
    double kinkVoxels = 2.0;
    /// The geodesic paths between corners (cornerPointParam()).
    CrustPathOptions path;
};

/// @brief A boundary-curve or corner-point parameterisation and the quadrilateral it came from.
struct QuadParam {
    /// (u, v) per vertex (see the file comment for vertices outside the quadrilateral);
    /// center = the mean of the corners, normal = the direction of the quadrilateral's vector
    /// area (P2 − P0) × (P3 − P1), uAxis / vAxis = the mean directions of the v0, v1 and of the
    /// u0, u1 sides (unit).
    VertexParam param;
    /// The curves in the order u0, v0, u1, v1, each oriented along the loop P3 → P0 → P1 → P2 → P3.
    std::array<std::vector<Vec3>, 4> curves;
    std::array<Vec3, 4> corners{};      ///< P0..P3, mapped to (0,0), (1,0), (1,1), (0,1)
    std::array<double, 4> curveLength{}; ///< lengths of u0, v0, u1, v1, model units
    bool bridged = false;               ///< a corner path crosses bridge cells (cornerPointParam())
    std::uint64_t insideNodes = 0;      ///< crust nodes inside the quadrilateral (file comment)
    std::uint64_t reachedNodes = 0;     ///< crust nodes reached by all four fields
};

/// @brief The boundary-curve parameterisation (10.4, see the file comment) of the quadrilateral
/// bounded by @p curves (polylines in model units, in the order u0, v0, u1, v1, each in either
/// direction) on the crust of @p solver; @p geom is the input the solver was built on (named in
/// errors). One solver, four solve() calls.
/// @throw InputError (file = geom.sourcePath) if a curve has fewer than 2 points or a
/// non-finite one, is out of the crust's reach, consecutive curves do not meet within
/// cornerGapVoxels, a curve meets both neighbours with the same end, opposite curves touch, or
/// a field does not reach the opposite curve (another crust component).
QuadParam boundaryCurveParam(const CrustDistanceSolver& solver, const std::array<std::vector<Vec3>, 4>& curves,
                             const io::RawGeometry& geom, const QuadParamOptions& opts = {});

/// @brief The corner-point parameterisation (10.4): geodesic paths P0 → P1 → P2 → P3 → P0 on
/// the crust (tracePath()), then boundaryCurveParam() with u0 = P3P0, v0 = P0P1, u1 = P1P2,
/// v1 = P2P3. @p geom and @p crust are the ones @p solver was built on.
/// @throw InputError (file = geom.sourcePath) if a corner is not finite or out of the crust's
/// reach, two corners coincide (geodesic distance below minSideVoxels) or lie on different
/// crust components, a corner lies on the geodesic between its neighbours (minCornerDetour),
/// a path between corners does not arrive, or boundaryCurveParam() rejects the paths.
QuadParam cornerPointParam(const CrustDistanceSolver& solver, const std::array<Vec3, 4>& corners,
                           const io::RawGeometry& geom, const voxel::Crust& crust, const QuadParamOptions& opts = {});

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
