// SPDX-License-Identifier: MPL-2.0
/// @file read.h
/// @brief Readers for every input kind, dispatched by extension and confirmed by content.
#pragma once

#include "io/raw_geometry.h"

#include <cstddef>
#include <string>
#include <vector>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::io {

/// @brief Input formats quadcrust reads.
enum class Format { Obj, Off, Ply, Stl, Pcd, Xyz, Unknown };

/// @brief Options shared by all readers.
struct ReadOptions {
    ProgressSink* progress = nullptr; ///< optional progress hook (per batch of lines/records)
    /// Refuse inputs whose decoded size would exceed this many bytes (0 = no limit).
    std::size_t memoryBudget = 0;
};

/// @brief Format named by the file extension (case-insensitive); Unknown if none matches.
/// `.xyz`, `.pwn`, `.csv`, `.txt` and `.pts` are all Xyz.
Format formatFromExtension(const std::string& path);

/// @brief Reads any supported file. The extension picks the reader; the content must agree
/// (e.g. a `.ply` must start with "ply"), otherwise the content decides when it is unambiguous.
/// @throw InputError on a missing, unreadable, truncated or malformed file, naming file and place.
RawGeometry read(const std::string& path, const ReadOptions& opts = {});

/// @name Per-format readers on an in-memory buffer.
/// @p path is used for messages and stored as RawGeometry::sourcePath.
/// @throw InputError on malformed content.
/// @{
RawGeometry readObj(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts = {});
RawGeometry readOff(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts = {});
RawGeometry readPly(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts = {});
RawGeometry readStl(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts = {});
RawGeometry readXyz(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts = {});
/// @}

/// @brief A PLY file's geometry and one of its scalar vertex properties (e.g. the `distance`
/// that `quadcrust distance -o F.ply` writes).
struct PlyVertexScalar {
    RawGeometry geom;
    std::string name;           ///< the property read
    std::vector<double> values; ///< one per vertex, in file order (as stored: NaN stays NaN)
};

/// @brief Reads the PLY file @p path as read() does and keeps its scalar vertex property
/// @p name; with an empty @p name, the first vertex property that is not a position, normal or
/// colour.
/// @throw InputError as read(); if the file is not PLY or its vertex element has no such
/// scalar property (the message lists the properties it has).
PlyVertexScalar readPlyVertexScalar(const std::string& path, const std::string& name = "",
                                    const ReadOptions& opts = {});

/// @brief Reads a PCD file (through PCL); needs the file on disk.
RawGeometry readPcd(const std::string& path, const ReadOptions& opts = {});

} // namespace quadcrust::io
