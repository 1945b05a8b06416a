// SPDX-License-Identifier: MPL-2.0
/// @file crust_samples.h
/// @brief Surface samples of a crust for the point domain (issue [P], thesis 10.2, 10.5.1):
/// where the input's own vertices do not describe a closed surface — scans with holes, CAD
/// soups of long thin patches, sparse point clouds with gaps — the crust does. Each crust cell
/// gives one candidate sample: a solid cell the point of its input elements nearest to its
/// centre (points: their mean), a bridge cell (gap closing) a point of the membrane the bridges
/// span between the solid cells around them. Candidates closer than the minimum distance to an
/// accepted one are dropped, so that the sampling is about one point per cell of the surface.
#pragma once

#include "io/raw_geometry.h"

#include <cstddef>

namespace quadcrust::voxel {
class Crust;
}

namespace quadcrust::layout {

/// @brief Options for sampleCrust().
struct CrustSampleOptions {
    /// Candidates closer than this to an accepted sample are dropped (model units);
    /// 0 = half the crust's voxel size.
    double minDistance = 0;
    /// Point input (no faces): keep every input point as a sample and add samples only from
    /// bridge cells (so that results attach to the input points). Polygon input always
    /// resamples from the cells.
    bool keepInputPoints = true;
    /// Membrane relaxation: Gauss–Seidel sweeps over the bridge cells at most, and the largest
    /// move (fraction of the voxel size) below which it stops.
    int maxMembraneSweeps = 4000;
    double membraneTolerance = 1e-3;
    /// crustHull(): smoothing steps on the input after the projection (0 = none).
    int hullSmoothingSteps = 10;
};

/// @brief What sampleCrust() produced.
struct CrustSampleStats {
    std::size_t inputPoints = 0;     ///< samples that are input points (point input)
    std::size_t cellSamples = 0;     ///< samples from solid cells (nearest point of their elements)
    std::size_t bridgeSamples = 0;   ///< samples from bridge cells (membrane)
    std::size_t droppedOutside = 0;  ///< bridge candidates whose membrane point left the crust
    int membraneSweeps = 0;          ///< relaxation sweeps run
};

/// @brief Samples and counts.
struct CrustSamples {
    io::RawGeometry points; ///< positions (normals where every sample has one), no faces
    CrustSampleStats stats;
};

/// @brief Samples of the surface @p crust represents, the crust having been rasterised from
/// @p geom with records (CrustOptions::recordFaces and recordVertices).
///
/// Solid cells with faces: the point of those faces (fan-triangulated; segments and points for
/// degree 2 and 1) nearest to the cell centre. Solid cells with only points: their mean.
/// Bridge cells: relaxed (Gauss–Seidel, in tree order) to the mean of their 26 neighbouring
/// crust cells with the solid cells held, a discrete membrane across the closed gap; across a
/// bridge layer several cells thick it gives nearly one position per column, so the minimum
/// distance leaves one layer of samples. Acceptance runs over input points (point input with
/// keepInputPoints), then solid cells, then bridge cells, each in tree order; a bridge
/// candidate whose point is not in a crust cell is dropped. Deterministic (sequential).
/// Normals: point input with normals gives each sample a normal (input points their own, cells
/// the normalised mean of their points' normals, bridges relaxed with the positions);
/// otherwise none.
/// @throw InputError (file = geom.sourcePath) if the crust has no records or no cells.
CrustSamples sampleCrust(const io::RawGeometry& geom, const voxel::Crust& crust,
                         const CrustSampleOptions& opts = {});

/// @brief What crustHull() built.
struct CrustHullStats {
    std::size_t cavityCells = 0;   ///< empty cells enclosed by the crust (taken as inside)
    std::size_t addedCells = 0;    ///< cells made inside to remove critical configurations
    std::size_t quads = 0;         ///< boundary faces between inside and outside cells
    std::size_t projected = 0;     ///< vertices moved onto the input (or the membrane)
    std::size_t heldBack = 0;      ///< vertices held part-way where full projection folds a face
};

/// @brief The closed surface and counts.
struct CrustHull {
    io::RawGeometry mesh; ///< closed, oriented (outward), manifold triangle mesh
    CrustHullStats stats;
};

/// @brief The outer boundary of the crust as a closed triangle mesh on the input: the faces
/// between the cells reachable from outside (6-connected empty cells) and the rest (the crust
/// and the cavities it encloses), made well-composed first (no two cells meeting at only an
/// edge or a corner across two of the other kind, so that the boundary is a 2-manifold), each
/// face split into two triangles, each lattice vertex moved to the nearest point of the input
/// elements of its solid cells (bridge cells only: the mean of their membrane points), and held
/// part-way back where the move would turn a face over. Always closed, whatever the input: a
/// crust that closes a scan's holes gives its outer surface; where the crust leaves a hole, the
/// boundary wraps both sides of the sheet.
/// @throw InputError (file = geom.sourcePath) if the crust has no records, no cells, or a box
/// of more than 2^28 cells.
CrustHull crustHull(const io::RawGeometry& geom, const voxel::Crust& crust, const CrustSampleOptions& opts = {});

} // namespace quadcrust::layout
