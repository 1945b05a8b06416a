// SPDX-License-Identifier: MPL-2.0
/// @file triangle_mesh_domain.h
/// @brief SurfaceDomain of a manifold triangle mesh: samples are faces, links are dual edges
/// across interior edges, cells are vertex rings (discrete connection after [CDS10]).
#pragma once

#include "io/raw_geometry.h"
#include "layout/surface_domain.h"

#include <memory>

namespace quadcrust::layout {

/// @brief Triangle-mesh domain built from a RawGeometry (OpenMesh half-edge connectivity,
/// kept out of this header).
///
/// Polygons of degree > 3 are fan-triangulated; every triangle becomes a sample. Cells are the
/// vertices that faces use, numbered in input order; cellVertex() maps back to input indices.
/// Frames: normal from the triangle, e1 along its first edge.
class TriangleMeshDomain final : public SurfaceDomain {
public:
    /// @throw InputError (naming the first offending face) when the faces do not form a
    /// manifold mesh (an edge with more than two faces, a vertex whose faces form several fans,
    /// inconsistent orientation), a face repeats a vertex, indices are out of range, a position
    /// is not finite, or there are no faces. Such inputs belong to the point-based domain.
    explicit TriangleMeshDomain(const io::RawGeometry& geom);
    ~TriangleMeshDomain() override;
    TriangleMeshDomain(const TriangleMeshDomain&) = delete;
    TriangleMeshDomain& operator=(const TriangleMeshDomain&) = delete;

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

    /// @brief Input vertex index of cell @p c.
    std::uint32_t cellVertex(std::uint32_t c) const;
    /// @brief Input face index sample @p s was cut from.
    std::uint32_t sampleFace(std::uint32_t s) const;
    /// @brief The three cells (corners) of sample @p s, counter-clockwise.
    std::array<std::uint32_t, 3> sampleCells(std::uint32_t s) const;
    /// @brief Whether cell @p c is a corner of sample @p s.
    bool sampleHasCell(std::uint32_t s, std::uint32_t c) const;
    /// @brief The link between two samples that share an edge; kNoIndex if they do not (they
    /// may still share a vertex).
    std::uint32_t linkBetween(std::uint32_t a, std::uint32_t b) const;
    /// @brief Number of boundary loops of the mesh.
    std::size_t boundaryLoops() const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace quadcrust::layout
