// SPDX-License-Identifier: MPL-2.0
/// @file write.h
/// @brief Writers: PLY (binary/ascii), OBJ (+MTL), CSV and TXT. All write atomically.
#pragma once

#include "io/raw_geometry.h"

#include <array>
#include <string>
#include <vector>

namespace quadcrust::io {

/// @brief A named per-vertex float property (e.g. "distance"), one value per vertex.
struct VertexProperty {
    std::string name;
    std::vector<float> values;
};

/// @brief Options for writePly().
struct PlyWriteOptions {
    bool binary = true;                       ///< binary_little_endian, else ascii
    std::vector<VertexProperty> properties;   ///< extra per-vertex float properties
    bool writeNormals = true;                 ///< when the geometry has normals
    bool writeColors = true;                  ///< when the geometry has colours
};

/// @brief Writes vertices, optional normals/colours/properties and faces as PLY.
/// @throw InputError if a property's size differs from the vertex count;
///        RuntimeError if the file cannot be written.
void writePly(const std::string& path, const RawGeometry& geom, const PlyWriteOptions& opts = {});

/// @brief Options for writeObj().
struct ObjWriteOptions {
    std::vector<std::array<float, 2>> texcoords; ///< empty, or one (u, v) per vertex → `vt`
    bool writeNormals = true;                    ///< `vn` per vertex when the geometry has them
    std::string material;                        ///< if set, writes PATH.mtl with this material
    std::string textureImage;                    ///< map_Kd of the material (file name, relative)
};

/// @brief Writes OBJ with `v`, optional `vt`/`vn` (indexed like the vertices) and faces;
/// with a material, also an MTL file next to it (same stem, `.mtl`).
void writeObj(const std::string& path, const RawGeometry& geom, const ObjWriteOptions& opts = {});

/// @brief Writes a polyline as OBJ: one `v` line per point and one `l` element through all of
/// them (a `#` line with @p comment first, if given). Atomic.
/// @throw RuntimeError if the file cannot be written.
void writePolylineObj(const std::string& path, const std::vector<std::array<double, 3>>& points,
                      const std::string& comment = "");

/// @brief Writes a CSV table with a header line; every column has the same length.
void writeCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& columns);

/// @brief Writes one value per line; infinities as `inf`.
void writeTxt(const std::string& path, const std::vector<double>& values);

} // namespace quadcrust::io
