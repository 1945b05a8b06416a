// SPDX-License-Identifier: MPL-2.0
/// @file raw_geometry.h
/// @brief RawGeometry: what a reader found in a file, with nothing assumed about connectivity.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace quadcrust::io {

/// @brief Counts a reader reports about what it saw besides positions and faces.
struct ReadReport {
    std::string format;                  ///< "obj", "off", "ply-ascii", "ply-binary-le", ...
    std::uint64_t lineElements = 0;      ///< OBJ `l` lines (kept out of the faces, counted)
    std::uint64_t pointElements = 0;     ///< OBJ `p` lines
    std::uint64_t texcoords = 0;         ///< OBJ `vt` lines
    std::uint64_t stlCorners = 0;        ///< STL triangle corners before welding
    std::uint64_t weldedCorners = 0;     ///< STL corners merged into an earlier equal position
    std::uint64_t skippedNaN = 0;        ///< points with a NaN coordinate that were skipped (PCD)
    std::uint64_t rangeGridTriangles = 0;///< triangles made from a PLY `range_grid` element
    std::vector<std::string> skippedElements; ///< PLY elements not understood, skipped
};

/// @brief Positions, optional per-vertex normals and colours, and polygons of any degree.
///
/// Positions are double: scans and CAD data often come in large coordinates (e.g. UTM metres
/// around 10^6), where float's 24-bit mantissa leaves only ~6 cm resolution. Normals are unit
/// directions and colours bytes, so float and uint8 lose nothing there.
///
/// Polygons are a compact index list (CSR): polygon f has corners
/// `faceIndices[faceOffsets[f] .. faceOffsets[f+1])`, 0-based into `positions`. Nothing is
/// assumed: faces may be degenerate, duplicated, non-manifold or share no vertices (a soup).
/// Readers never drop a face. Faces [0, fileFaces) are the file's own; faces after them are
/// derived by the reader (the triangulation of a PLY range grid) and are not file statistics.
struct RawGeometry {
    std::vector<std::array<double, 3>> positions;
    std::vector<std::array<float, 3>> normals;       ///< empty, or one per position
    std::vector<std::array<std::uint8_t, 4>> colors; ///< empty, or one RGBA per position
    std::vector<std::uint32_t> faceOffsets{0};       ///< size faceCount()+1, starts at 0
    std::vector<std::uint32_t> faceIndices;
    std::size_t fileFaces = 0;
    std::string sourcePath;
    ReadReport report;

    std::size_t vertexCount() const { return positions.size(); }
    std::size_t faceCount() const { return faceOffsets.size() - 1; }
    std::uint32_t faceDegree(std::size_t f) const { return faceOffsets[f + 1] - faceOffsets[f]; }
    const std::uint32_t* faceBegin(std::size_t f) const { return faceIndices.data() + faceOffsets[f]; }
    bool hasNormals() const { return !normals.empty(); }
    bool hasColors() const { return !colors.empty(); }

    /// @brief Appends a polygon; the caller guarantees indices are < vertexCount().
    template <typename It>
    void addFace(It first, It last)
    {
        faceIndices.insert(faceIndices.end(), first, last);
        faceOffsets.push_back(static_cast<std::uint32_t>(faceIndices.size()));
    }
    void addTriangle(std::uint32_t a, std::uint32_t b, std::uint32_t c)
    {
        faceIndices.push_back(a);
        faceIndices.push_back(b);
        faceIndices.push_back(c);
        faceOffsets.push_back(static_cast<std::uint32_t>(faceIndices.size()));
    }
};

/// @brief What the geometry is, as `quadcrust info` reports it.
/// - points: no faces (point clouds, range scans without a file face list);
/// - mesh:   faces that form one or more edge-connected manifold-ish surfaces whose vertices are
///           shared (no vertex sits at the position of another used vertex);
/// - soup:   faces whose vertices are unwelded (duplicate positions) or that have non-manifold
///           edges, or that fall apart into many components.
/// The exact rule is computeStats() in mesh_stats.h.
enum class GeometryKind { Points, Mesh, Soup };

} // namespace quadcrust::io
