// SPDX-License-Identifier: MPL-2.0
/// @file synthetic.h
/// @brief Built-in example shapes generated as RawGeometry, so that the demo, the tests and the
/// benchmarks need no external files; plus the defects users' files have, made on purpose.
#pragma once

#include "io/raw_geometry.h"

#include <cstdint>

namespace quadcrust::io {

/// @brief Closed torus, axis z, centred at the origin: @p nu segments around the axis and
/// @p nv around the tube, 2·nu·nv consistently oriented (outward) triangles, χ = 0.
/// @param R centre-line radius, @param r tube radius (model units, 0 < r < R)
RawGeometry makeTorus(double R, double r, std::uint32_t nu, std::uint32_t nv);

/// @brief Closed UV sphere of radius @p radius: @p nu longitudes, @p nv latitude bands,
/// triangles only, outward orientation, χ = 2.
RawGeometry makeSphere(double radius, std::uint32_t nu, std::uint32_t nv);

/// @brief What breakDemoModel() did, so the demo can tell the user what to expect.
struct DemoDefects {
    std::uint32_t holesPunched = 0;     ///< faces removed to make holes
    std::uint32_t crackVertices = 0;    ///< vertices duplicated along a crack (unwelded seam)
    std::uint32_t flippedFaces = 0;     ///< faces with reversed orientation
    std::uint32_t duplicatedFaces = 0;  ///< faces repeated
    std::uint32_t looseFaces = 0;       ///< faces of a detached patch floating near the surface
};

/// @brief Damages a clean torus the way scans and soups are damaged: punches holes, opens a crack
/// by unwelding a seam, flips a patch, duplicates faces and adds a loose patch. Deterministic.
/// @param geom a mesh from makeTorus() (modified in place)
DemoDefects breakDemoModel(RawGeometry& geom, std::uint32_t nu, std::uint32_t nv);

} // namespace quadcrust::io
