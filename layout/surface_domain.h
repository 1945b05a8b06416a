// SPDX-License-Identifier: MPL-2.0
/// @file surface_domain.h
/// @brief SurfaceDomain: what the layout stages need from a surface, independent of whether it
/// is a triangle mesh or a cloud of samples (thesis ch. 4, connections after [CDS10]).
///
/// Vocabulary (the same for every implementation):
/// - a *sample* carries field values: it has a position and an orthonormal tangent frame
///   (triangle mesh: one sample per face; point domain: one per triangle of the complex of
///   local tangent-plane Delaunay triangles, see point_domain.h);
/// - a *link* joins two samples and carries the discrete Levi-Civita connection: the angle a
///   tangent direction gains when carried from the frame of sample a into the frame of sample b
///   (triangle mesh: the dual edge across an interior mesh edge);
/// - a *cell* is a small disk of the surface whose boundary is a closed cycle of links; the
///   singularity index of a field is summed around it (triangle mesh: the ring of faces around a
///   vertex; point domain: the same ring round an input point). Cells also carry the scalar
///   unknowns of later stages (gradient operator).
/// The stages (curvature, cross field, singularities) only use this interface, so a point-based
/// domain plugs in by implementing it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace quadcrust::layout {

using Vec3 = std::array<double, 3>;
using Vec2 = std::array<double, 2>;

/// @brief Marks "no element" in index fields.
inline constexpr std::uint32_t kNoIndex = std::numeric_limits<std::uint32_t>::max();

/// @brief Orthonormal, right-handed tangent frame of a sample: e1 × e2 = normal.
struct TangentFrame {
    Vec3 origin{};  ///< sample position (model units)
    Vec3 e1{};      ///< first tangent axis; angles are measured from it towards e2
    Vec3 e2{};
    Vec3 normal{};
};

/// @brief A link between two samples with its parallel-transport angle.
///
/// A direction at angle θ in the frame of @c a, carried to @c b by the domain's Levi-Civita
/// connection, has angle θ + transport in the frame of @c b. Traversed from b to a the angle
/// is −transport.
struct DomainLink {
    std::uint32_t a = kNoIndex;
    std::uint32_t b = kNoIndex;
    double transport = 0;  ///< radians, in (−π, π]
    double weight = 1;     ///< smoothness weight of this link (dimensionless)
    double length = 0;     ///< distance between the two samples (model units)
    /// Length of the interface the link crosses (triangle mesh: the shared edge; model units).
    double width = 0;
    /// The cells whose cycles contain this link: cells[0] traverses it a→b, cells[1] b→a
    /// (kNoIndex where the link touches the boundary and no closed cell runs through it).
    std::array<std::uint32_t, 2> cells{kNoIndex, kNoIndex};
};

/// @brief One step of a cell's cycle: a link and the direction it is traversed in.
struct CellStep {
    std::uint32_t link = kNoIndex;
    bool forward = true; ///< true: a→b
};

/// @brief A cell around which singularity indices are summed.
///
/// For interior cells the cycle is closed and oriented so that
/// angleDefect + Σ ±transport ≡ 0 (mod 2π): transporting around the cycle undoes the curvature
/// the cell encloses. Boundary cells have an open chain and no index.
struct DomainCell {
    Vec3 position{};           ///< where a singularity in this cell is placed (model units)
    double angleDefect = 0;    ///< integrated Gaussian curvature of the cell (radians)
    double area = 0;           ///< area the cell stands for (model units²)
    bool boundary = false;     ///< the cell touches the boundary; its cycle is not closed
    std::vector<CellStep> cycle;
};

/// @brief Abstract surface for the layout stages. Implementations are immutable after
/// construction and safe to query from several threads.
class SurfaceDomain {
public:
    virtual ~SurfaceDomain() = default;

    /// @name Samples (field carriers)
    /// @{
    virtual std::size_t sampleCount() const = 0;
    virtual const TangentFrame& frame(std::uint32_t s) const = 0;
    /// @brief Area the sample stands for (area operator / mass, model units²).
    virtual double sampleArea(std::uint32_t s) const = 0;
    /// @brief Tangent of the boundary at a sample that touches it (unit, world coordinates).
    /// @return false if the sample does not touch the boundary.
    virtual bool boundaryTangent(std::uint32_t s, Vec3& tangent) const = 0;
    /// @}

    /// @name Links (adjacency + discrete connection)
    /// @{
    virtual std::size_t linkCount() const = 0;
    virtual const DomainLink& link(std::uint32_t l) const = 0;
    /// @brief Links incident to sample @p s (CSR view: ids into link()).
    virtual std::vector<std::uint32_t> sampleLinks(std::uint32_t s) const = 0;
    /// @brief Dihedral angle across a link: angle between the two sample normals (radians).
    double dihedralAngle(std::uint32_t l) const;
    /// @brief Direction of the crease a link crosses (unit, world coordinates): n_a × n_b, or
    /// the zero vector when the normals are parallel.
    Vec3 creaseDirection(std::uint32_t l) const;
    /// @}

    /// @name Cells (index sums, scalar unknowns)
    /// @{
    virtual std::size_t cellCount() const = 0;
    virtual const DomainCell& cell(std::uint32_t c) const = 0;
    /// @brief Euler characteristic of the surface the domain represents.
    virtual long eulerCharacteristic() const = 0;
    /// @}

    /// @name Operators
    /// @{
    /// @brief Gradient of a scalar given per cell, at sample @p s, in the sample's frame
    /// (coordinates along e1, e2; units of the scalar per model unit).
    virtual Vec2 gradient(std::uint32_t s, const std::vector<double>& cellValues) const = 0;
    /// @}

    /// @name Geodesic queries
    /// @{
    /// @brief Distances (model units) from a set of source cells to every cell; +inf where
    /// unreachable. The base version runs Dijkstra over cell adjacency through links, a hook
    /// that domains with better geodesics (Fast Marching from geodesy/) override.
    virtual std::vector<double> cellDistances(const std::vector<std::uint32_t>& sources) const;
    /// @brief Shortest chain of cells from @p from to @p to, as the links crossed between
    /// consecutive cells; `forward` is true when the step goes from cells[0] to cells[1] of the
    /// link. Empty if @p from == @p to or @p to is unreachable. With @p allowLink, only links
    /// it accepts are crossed (e.g. those inside one layout region).
    std::vector<CellStep> cellPath(std::uint32_t from, std::uint32_t to,
                                   const std::function<bool(std::uint32_t link)>& allowLink = {}) const;
    /// @}
};

/// @brief Angle of a world-space tangent vector in a frame (radians in (−π, π]).
double angleInFrame(const TangentFrame& f, const Vec3& v);

/// @brief World-space unit direction at angle @p theta in a frame.
Vec3 directionInFrame(const TangentFrame& f, double theta);

/// @brief Wraps an angle to (−π, π].
double wrapAngle(double a);

} // namespace quadcrust::layout
