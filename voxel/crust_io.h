// SPDX-License-Identifier: MPL-2.0
/// @file crust_io.h
/// @brief Crusts in .vdb files: the state grid (and optionally node normals) with the metadata
/// that `quadcrust voxelize -o CRUST.vdb` writes and `--crust CRUST.vdb` reads back.
///
/// File contents (standard OpenVDB, readable by openvdb::io::File and vdb_print):
/// - grid "state", BoolGrid, class unknown: active = crust cell, value true = solid,
///   false = bridge; index (i,j,k) = cell (i,j,k), transform to the cell centre.
/// - optional grid "normals", Vec3SGrid: unit node normals at the voxel corners; index (i,j,k)
///   = the corner origin + λ·(i,j,k) (a node's corner is its cell + 1).
/// - file metadata: quadcrust_origin (vec3d), quadcrust_voxel_size (double), quadcrust_dims
///   (vec3i), quadcrust_resolution (int64), quadcrust_close_gaps (double), quadcrust_gamma
///   (int32), quadcrust_source (string), quadcrust_input_hash (string).
/// - after the OpenVDB stream, a 24-byte trailer ("QCRUST01", payload length, FNV-1a 64 of the
///   payload; little-endian) that readCrustVdb checks before OpenVDB parses anything, so that a
///   truncated or damaged file is an InputError rather than a crash or a huge allocation.
///   It then walks the stream itself and accepts only the layout writeCrustVdb produces (OpenVDB
///   file format 224, the grids above, mask compression, no active tiles, every length and
///   count consistent with the bytes there), so that a crafted file with a recomputed trailer is
///   an InputError too.
#pragma once

#include "voxel/crust.h"

#include <cstdint>
#include <string>

namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::voxel {

class NodeComplex;
struct NodeNormals;

/// @brief Metadata stored with a crust.
struct CrustFileInfo {
    std::int64_t resolution = 0; ///< cells along the longest bbox side
    double closeGaps = 0;        ///< gap width W, model units
    int gamma = 0;               ///< dilation steps
    std::string source;          ///< input file
    std::string inputHash;       ///< inputHash() of the input
};

/// @brief A crust read from a file.
struct CrustFile {
    Crust crust;
    CrustFileInfo info;
};

/// @brief FNV-1a 64-bit hash (16 hex digits) of positions and faces: identifies the input a
/// crust was built from.
std::string inputHash(const io::RawGeometry& geom);

/// @brief Writes @p crust (and @p normals at the nodes of @p nodes, if both are given) to
/// @p path, atomically (temporary file, then rename).
/// @throw RuntimeError if the file cannot be written.
void writeCrustVdb(const std::string& path, const Crust& crust, const CrustFileInfo& info,
                   const NodeComplex* nodes = nullptr, const NodeNormals* normals = nullptr);

/// @brief Reads a crust written by writeCrustVdb(). Without @p geom the crust has no records.
/// With @p geom, the input is rasterised again on the stored grid (records per @p opts) and the
/// bridge cells of the file are added; the solid cells must then match the file's.
/// @throw InputError if the file is missing, damaged, not laid out as writeCrustVdb() lays it
/// out, or does not match @p geom.
CrustFile readCrustVdb(const std::string& path, const io::RawGeometry* geom = nullptr,
                       const CrustOptions& opts = {});

} // namespace quadcrust::voxel
