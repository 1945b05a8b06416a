// SPDX-License-Identifier: MPL-2.0
/// @file point_domain.h
/// @brief SurfaceDomain of a point cloud, scan or polygon soup: oriented normals (PCA +
/// minimum-spanning-tree propagation, Hoppe et al. 1992), local tangent-plane Delaunay rings
/// merged into a consistent triangle complex (lower-dimensional localized Delaunay
/// triangulation [GKS00]: Gopi, Krishnan & Silva 2000), made manifold and handed to the
/// triangle-mesh operators ([CDS10] connection), so that stage 1 (curvature, cross field,
/// singularities) runs unchanged on such inputs, and stages 2–3 through triangleDomain().
///
/// Roles, mirroring TriangleMeshDomain: a *cell* is an input point (the scalar unknowns and the
/// singularities live on points; a point's cell is its ring in the consistent complex, which
/// is its local Delaunay ring wherever the neighbours agree); a *sample* is a triangle of the
/// complex (fields live there, frames from the triangle); a *link* is the dual edge between two
/// triangles, its transport the [CDS10] unfolding angle. Angle defects are then exact
/// (2π − Σ ring angles; π − Σ on the boundary), so Σ defects = 2π·χ up to rounding, and every
/// interior cell satisfies angleDefect + Σ transport ≡ 0 (mod 2π) as surface_domain.h asks.
/// The same complex is available as a TriangleMeshDomain for the stages that need triangles.
///
/// Robustness measures beyond [GKS00]: near-cocircular neighbourhoods propose both
/// triangulations (grids and range images would otherwise fall apart), rings are built from
/// points moved onto their least-squares planes and neighbours unfolded at their full distance
/// (noise up to about half the spacing, creases), and small holes are filled.
#pragma once

#include "io/raw_geometry.h"
#include "layout/surface_domain.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace quadcrust::voxel {
class Crust;
}

namespace quadcrust::layout {

class TriangleMeshDomain;

/// @brief Options for PointDomain.
struct PointDomainOptions {
    /// Neighbours (k) of the PCA normal fit and of the orientation graph.
    int normalNeighbours = 12;
    /// Neighbours (k) projected onto a point's tangent plane to build its Delaunay ring.
    int ringNeighbours = 32;
    /// A ring triangle is kept only if its circumradius is at most this many times the point's
    /// local spacing (mean distance to its 6 nearest ring neighbours; dimensionless). Larger
    /// circumcircles are where the sampling ends: the ring stays open and the point is a
    /// boundary point.
    double maxCircumradius = 4.0;
    /// Near-cocircular neighbourhoods (the quads of grids and scans) are where the rings of
    /// different points choose different diagonals. A neighbour whose bisector passes within
    /// this fraction of the local spacing of a Voronoi vertex counts as a Delaunay neighbour,
    /// so that such quads get both triangulations proposed and one is chosen consistently.
    double cocircularTolerance = 0.05;
    /// Holes of the complex bounded by at most this many edges are filled (ear clipping in
    /// the plane of the loop's mean normal; where no ear is convex there, ears turned up to
    /// 120° from that normal, and any proper triangle for a three-edge hole; where that still
    /// fails, as on a loop across a crease, the loop's minimum-area triangulation). Most come from neighbourhoods whose rings chose
    /// different triangulations, or from irregular and creased samplings; holes of the data
    /// this small are closed too, like the crust's bridges close gaps. 0 = no filling.
    int maxHoleEdges = 16;
    /// Points closer than this (model units) are merged into the lowest-index one, so that
    /// unwelded soup vertices become one sample. 0 = 1e-9 × bounding-box diagonal.
    double weldDistance = 0;
    /// Build the rings from the points moved onto their local least-squares planes (robust to
    /// noise of a fraction of the spacing); the complex keeps the input positions.
    bool projectToPlanes = true;
    /// Place each neighbour in the tangent plane at its full distance along the direction of
    /// its tangential part (a first-order log map) rather than at its orthogonal projection:
    /// near creases and on strongly curved parts the projection squeezes the far side together.
    bool unfold = true;
    /// Neighbours whose normals are more than this far apart (degrees) do not enter each
    /// other's rings (opposite sides of thin sheets). Large enough to keep the two sides of a
    /// right-angled crease together.
    double maxNormalAngleDeg = 120;
    /// Neighbours seen more steeply than this above or below a point's tangent plane (degrees)
    /// do not enter its ring (another layer rather than this sheet).
    double maxElevationDeg = 75;
    /// Open components of the complex with fewer triangles than this fraction of the largest
    /// component are dropped (flaps at creases where rings disagree); closed components stay.
    double minOpenComponentFraction = 0.01;
};

/// @brief What PointDomain built, for reports and tests.
struct PointDomainStats {
    std::size_t points = 0;          ///< input positions
    std::size_t welded = 0;          ///< positions merged into an earlier one
    bool givenNormals = false;       ///< input normals orient the PCA fits (else propagation)
    std::size_t flippedNormals = 0;  ///< PCA normals flipped by the orientation propagation
    std::size_t openRings = 0;       ///< points whose Delaunay ring is not closed
    std::size_t crustRejected = 0;   ///< candidate neighbour pairs the crust does not connect
    std::size_t ringTriangles = 0;   ///< distinct oriented triangles over all rings
    std::size_t consistent = 0;      ///< triangles in the rings of all three of their points
    std::size_t twoVotes = 0;        ///< triangles in two rings, added where they fit
    std::size_t filled = 0;          ///< triangles added by filling small holes
    std::size_t filledHoles = 0;     ///< holes filled
    std::size_t droppedFans = 0;     ///< triangles dropped to make every point one fan
    std::size_t droppedFlaps = 0;    ///< triangles of small open components dropped
    std::size_t triangles = 0;       ///< triangles of the final complex (= samples)
    std::size_t unusedPoints = 0;    ///< representative points no triangle uses (no cell)
};

/// @brief Point-based domain over a RawGeometry's positions (faces, if any, are ignored: the
/// vertices are the samples of the surface).
///
/// Normals: PCA over normalNeighbours nearest points; where the input has normals they orient
/// each fit (their direction is not used: vertex normals of a mesh turn abruptly at creases,
/// and rings built in such planes disagree between neighbours), else the fits are oriented by
/// propagation over a minimum spanning tree
/// of the symmetric neighbour graph on 1 − |nᵢ·nⱼ|, each tree rooted at its highest (largest z)
/// point with n_z > 0, which orients closed surfaces outward.
///
/// Crust: where one is given, two points are neighbours only if the crust connects their
/// cells (6-connected path of solid or bridge cells inside the box the two cells span, grown by
/// one cell), so that sheets the crust keeps apart are not stitched together and bridged gaps
/// are. The crust must contain the points (rasterised from the same input).
///
/// The complex: every point's ring triangles (CCW about its normal) vote; triangles with three
/// votes are kept, then two-vote triangles that fit (no directed edge used twice), then holes
/// of up to maxHoleEdges edges are filled, then at every point all fans but the largest are
/// dropped (fill and drop run twice, then once more allowing folded ears). A point whose ring
/// is open (its Voronoi cell among its projected neighbours is unbounded or reaches beyond
/// maxCircumradius) proposes no triangle there; it is a boundary cell when no neighbour's ring
/// closes it either. Thread-count
/// independent (parallel per point, merged in point order).
class PointDomain final : public SurfaceDomain {
public:
    /// @param geom  positions (model units), optional normals (one per position)
    /// @param opts  see PointDomainOptions
    /// @param crust optional crust restricting neighbourhoods (must outlive the constructor only)
    /// @throw InputError on fewer than 4 points, a non-finite position, invalid options, or when
    /// no triangle survives (no surface could be recognised).
    explicit PointDomain(const io::RawGeometry& geom, const PointDomainOptions& opts = {},
                         const voxel::Crust* crust = nullptr);
    ~PointDomain() override;
    PointDomain(const PointDomain&) = delete;
    PointDomain& operator=(const PointDomain&) = delete;

    std::size_t sampleCount() const override;
    const TangentFrame& frame(std::uint32_t s) const override;
    double sampleArea(std::uint32_t s) const override;
    bool boundaryTangent(std::uint32_t s, Vec3& tangent) const override;

    std::size_t linkCount() const override;
    const DomainLink& link(std::uint32_t l) const override;
    std::vector<std::uint32_t> sampleLinks(std::uint32_t s) const override;

    std::size_t cellCount() const override;
    const DomainCell& cell(std::uint32_t c) const override;
    long eulerCharacteristic() const override;

    Vec2 gradient(std::uint32_t s, const std::vector<double>& cellValues) const override;

    /// @brief The same domain as a TriangleMeshDomain (identical sample, link and cell ids), for
    /// the stages that need triangle connectivity (dual loops, embedding).
    const TriangleMeshDomain& triangleDomain() const;
    /// @brief The complex: all input positions, and the triangles (= samples, in sample order).
    const io::RawGeometry& complex() const;
    /// @brief Input position index of cell @p c.
    std::uint32_t cellPoint(std::uint32_t c) const;
    /// @brief The three cells (corners) of sample @p s, counter-clockwise about its normal.
    std::array<std::uint32_t, 3> sampleCells(std::uint32_t s) const;
    /// @brief Oriented unit normal per input position (merged positions share their
    /// representative's).
    const std::vector<Vec3>& pointNormals() const;
    /// @brief Number of boundary loops of the complex.
    std::size_t boundaryLoops() const;
    const PointDomainStats& stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace quadcrust::layout
