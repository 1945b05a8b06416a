// SPDX-License-Identifier: MPL-2.0
/// @file crust_distance.h
/// @brief Defect-tolerant geodesic distances on the crust (thesis 10.3): Fast Marching over the
/// crust's node graph, built once per crust and queried for many source sets.
///
/// Node positions. The thesis propagates between the voxel corners. The crust is about √3·λ
/// thick, so paths through it cut corners and come out short by a first-order amount (see
/// DESIGN.md, "Accuracy of crust distances"). With NodePlacement::Projected (the default) every
/// node whose 8 incident cells hold input faces is moved to the closest point of those faces;
/// for point sets every node moves onto the least-squares plane of its k nearest input points
/// (PCL kd-tree); the updates below use those positions: the front then runs on the surface
/// wherever there is one, and through the crust (the lattice corners) only where the crust
/// bridges a hole. NodePlacement::Lattice is the thesis as written.
///
/// Updates (10.3.1). A node is updated from its finalised 6-neighbours; per update the smallest
/// valid candidate wins:
/// - Circular (default): a virtual point source s found by lateration from two finalised
///   neighbours (the circle intersection in the plane of the three nodes, on the far side of the
///   two neighbours) or by trilateration from three (the two sphere-intersection points, the one
///   farther from the node), d = |n − s|. A candidate is valid when s exists, the segment from
///   s to n passes between its neighbours (the upwind condition) and d is at least the
///   neighbours' values (causality); 1 neighbour: d_i + |n − n_i|.
/// - FirstOrder: the classic gradient-based Fast Marching update on the lattice (per axis the
///   smaller finalised neighbour, the quadratic Σ (d − d_a)² = λ²; lattice positions only).
/// - Dijkstra: 1-neighbour candidates only (shortest paths in the node graph).
/// - Stvd: 3D Short-Term Vector Dijkstra (9.6.2): Dijkstra on the node graph whose candidate
///   for m via p is the best over the chain of p's last k predecessors a of d(a) + |m − a| —
///   the isotropic sum-vector measure of the chain (the node positions are the unfolded chain).
///   The same STVD core as surface STVD (geodesy/stvd.h) runs it.
/// Propagation is sequential and ordered by (distance, node id), so results do not depend on the
/// thread count. Only the construction (node placement) runs in parallel.
#pragma once

#include "geodesy/vec3.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace quadcrust {
class ProgressSink;
}
namespace quadcrust::io {
struct RawGeometry;
}
namespace quadcrust::voxel {
class Crust;
class NodeComplex;
struct NodeNormals;
} // namespace quadcrust::voxel

namespace quadcrust::geodesy {

/// @brief The Fast Marching update rule (see file comment).
enum class CrustUpdate { Circular, FirstOrder, Dijkstra, Stvd };

/// @brief Where nodes sit during propagation (see file comment).
enum class NodePlacement { Projected, Lattice };

/// @brief Options of CrustDistanceSolver.
struct CrustDistanceOptions {
    CrustUpdate update = CrustUpdate::Circular;
    /// Stvd: memory depth (edges per chain), ≥ 1.
    int k = 8;
    NodePlacement placement = NodePlacement::Projected;
    /// Initial values: distance in the node's tangent plane where it has a normal (10.3);
    /// otherwise Euclidean.
    bool tangentPlaneInit = true;
    /// A point source farther than this many voxels (centre distance) from every crust cell is
    /// an input error; within it, the source snaps to the nearest crust cell.
    double snapRadiusVoxels = 2.0;
    /// Point sets with NodePlacement::Projected: nodes move onto the least-squares plane of
    /// this many nearest input points.
    int pointNeighbours = 12;
    ProgressSink* progress = nullptr;
};

/// @brief A set of sources; any mix of the members. All are in model units / input indices.
struct CrustSources {
    std::vector<Vec3> points;                  ///< point sources (snapped into the crust)
    std::vector<std::uint32_t> vertices;       ///< input vertex / point indices
    std::vector<std::vector<Vec3>> polylines;  ///< each: ≥ 1 points, segments between them
    std::vector<std::uint32_t> faces;          ///< input face indices (polygons)
    bool empty() const { return points.empty() && vertices.empty() && polylines.empty() && faces.empty(); }
};

/// @brief Distances at the nodes from one source set.
struct CrustDistanceField {
    std::vector<double> node;       ///< per node id; +inf where unreached
    std::uint64_t sourceNodes = 0;  ///< nodes initialised from the sources
    std::uint64_t reachedNodes = 0; ///< nodes with a finite value
    std::uint64_t updates = 0;      ///< candidate evaluations (node updates) during propagation
    double maxDistance = 0;         ///< largest finite node value
};

/// @brief The tangent frame of a polar parameterisation at a point source (10.3.2).
struct PolarOptions {
    /// Direction of angle 0, projected into the source's tangent plane; zero (or parallel to
    /// the normal) = automatic: the coordinate axis most orthogonal to the normal.
    Vec3 axis{0, 0, 0};
    /// Normal at the source; zero = the node normal of the source's nearest seeded node.
    Vec3 normal{0, 0, 0};
};

/// @brief Distances and the polar map of one point source (10.3.2).
struct CrustPolarField : CrustDistanceField {
    /// Per node: the inverse exponential map in the source frame, (d cos θ, d sin θ) with the
    /// Fast Marching distance d and the propagated angle θ (formed at the nodes, 10.3.3);
    /// NaN where unreached.
    std::vector<std::array<double, 2>> uv;
    Vec3 source{}, normal{}, axis{}, binormal{}; ///< the frame used: θ = 0 along axis, 90° along binormal
};

/// @brief Fast Marching on a crust's nodes (thesis 10.3); construct once, solve many times.
class CrustDistanceSolver {
public:
    /// @brief Prepares node positions for @p nodes of @p crust (rasterised from @p geom, with
    /// face records for meshes and vertex records for point sets). @p normals may be null; the
    /// referenced objects must outlive the solver.
    /// @throw InputError if the update is CrustUpdate::Stvd and the depth k is below 1
    CrustDistanceSolver(const io::RawGeometry& geom, const voxel::Crust& crust,
                        const voxel::NodeComplex& nodes, const voxel::NodeNormals* normals,
                        const CrustDistanceOptions& opts = {});
    ~CrustDistanceSolver();
    CrustDistanceSolver(CrustDistanceSolver&&) noexcept;
    CrustDistanceSolver& operator=(CrustDistanceSolver&&) = delete;

    /// @brief Distances from @p sources.
    /// @throw InputError (file = geom.sourcePath) for an empty source set, a vertex / face index
    /// out of range, a non-finite point, or a point source out of the crust's reach.
    CrustDistanceField solve(const CrustSources& sources) const;

    /// @brief Distances and polar angles from the point @p source (10.3.2): each node's map
    /// vector is its best finalised neighbour's plus the step between them projected into that
    /// neighbour's tangent plane and hinged into the source's; nodes without a normal inherit
    /// their predecessor's.
    /// @throw InputError as solve(), or if no normal is known near the source.
    CrustPolarField solvePolar(const Vec3& source, const PolarOptions& opts = {}) const;

    /// @brief Trilinear interpolation (10.3.3) of per-node @p values at @p points: the 8 nodes
    /// of the cell containing each point, weights renormalised over the finite ones; +inf for a
    /// point outside the crust or with no finite node value.
    std::vector<double> interpolate(const std::vector<double>& values, const std::vector<Vec3>& points) const;
    /// @brief interpolate() at every input vertex / point, in input order.
    std::vector<double> atVertices(const std::vector<double>& values) const;

    /// @brief Node positions used by the propagation (projected or lattice corners).
    const std::vector<Vec3>& nodePositions() const;
    /// @brief Nodes moved onto the input by NodePlacement::Projected.
    std::uint64_t projectedNodes() const;
    const voxel::NodeComplex& nodes() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

namespace detail {

/// @brief The 2-neighbour circular update: the virtual source at distances @p da, @p db from
/// @p a, @p b, in the plane of a, b, @p n, on the far side of line ab from n; returns |n − s| if
/// the segment s→n crosses segment ab, +inf otherwise (or if no such s exists).
double circularUpdate2(const Vec3& a, double da, const Vec3& b, double db, const Vec3& n);
/// @brief The 3-neighbour update: trilateration from @p a, @p b, @p c, the solution farther
/// from @p n; valid if segment s→n passes through triangle abc, +inf otherwise.
double circularUpdate3(const Vec3& a, double da, const Vec3& b, double db, const Vec3& c,
                       double dc, const Vec3& n);

} // namespace detail
} // namespace quadcrust::geodesy
