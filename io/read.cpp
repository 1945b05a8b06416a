// SPDX-License-Identifier: MPL-2.0
/// @file read.cpp
/// @brief read(): picks the reader from the extension, confirms it by content, falls back to
/// the content when the extension is unknown or wrong.
///
/// Policy (also stated in read.h): the extension proposes, the content decides.
///   1. If the content agrees with the extension's format, that reader runs.
///   2. Otherwise, if the content carries an unambiguous signature (PLY magic, OFF keyword,
///      PCD header, binary STL size rule, "solid" + "facet"/"endsolid" ASCII STL), that wins:
///      a `.ply` holding OFF text is read as OFF, a `.dat` holding PLY as PLY.
///   3. Otherwise a known extension's reader runs anyway, so the user gets its precise message
///      (e.g. "binary STL header says 1000 triangles (50084 bytes) but file has 4000 bytes")
///      instead of a vague one; an unknown extension gives "unrecognised format".
/// OBJ and XYZ have no signature: they "agree" with any content that shows no other format's
/// signature, and content alone never selects them.
#include "io/read.h"

#include "io/detail/file_buffer.h"
#include "io/detail/text_scanner.h"
#include "io/errors.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace quadcrust::io {

namespace {

/// Signatures sit at the start of a file; never scan further than this for them (a huge
/// comment block must not make sniffing read the whole file).
constexpr std::size_t kSniffBytes = 64 * 1024;

std::string extensionOf(const std::string& path)
{
    const std::size_t slash = path.find_last_of('/');
    const std::size_t dot = path.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
    return detail::toLower(std::string_view(path).substr(dot));
}

bool isSpace(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v';
}

/// @brief First token that is not inside a '#' comment line, within the sniff window.
std::string_view firstToken(const char* data, std::size_t size)
{
    const std::size_t n = std::min(size, kSniffBytes);
    std::size_t i = 0;
    while (i < n) {
        while (i < n && isSpace(data[i])) ++i;
        if (i < n && data[i] == '#') {
            while (i < n && data[i] != '\n') ++i;
            continue;
        }
        const std::size_t b = i;
        while (i < n && !isSpace(data[i])) ++i;
        return std::string_view(data + b, i - b);
    }
    return {};
}

bool plyMagic(const char* data, std::size_t size)
{
    return (size >= 4 && std::memcmp(data, "ply\n", 4) == 0) ||
           (size >= 5 && std::memcmp(data, "ply\r\n", 5) == 0);
}

/// @brief The OFF keyword and its variants ([ST][C][N][4][n]OFF) all end in "OFF"; requiring
/// the end (not just "contains") keeps a CSV header such as "OFFSET_X,..." from passing.
bool offKeyword(const char* data, std::size_t size)
{
    const std::string_view t = firstToken(data, size);
    return t.size() >= 3 && t.size() <= 9 && t.substr(t.size() - 3) == "OFF";
}

/// @brief PCD files start (after '#' comments) with VERSION or FIELDS at the start of a line.
bool pcdHeader(const char* data, std::size_t size)
{
    const std::string_view t = firstToken(data, size);
    return t == "VERSION" || t == "FIELDS";
}

bool stlBinarySize(const char* data, std::size_t size)
{
    if (size < 84) return false;
    const auto* b = reinterpret_cast<const unsigned char*>(data) + 80;
    const std::uint64_t count =
        static_cast<std::uint64_t>(b[0]) | (static_cast<std::uint64_t>(b[1]) << 8) |
        (static_cast<std::uint64_t>(b[2]) << 16) | (static_cast<std::uint64_t>(b[3]) << 24);
    return 84 + 50 * count == size;
}

/// @brief "solid NAME" followed on the next line by "facet" or "endsolid".
bool stlAscii(const char* data, std::size_t size)
{
    const std::string_view t = firstToken(data, size);
    if (detail::toLower(t) != "solid") return false;
    const std::size_t n = std::min(size, kSniffBytes);
    std::size_t i = static_cast<std::size_t>(t.data() - data);
    while (i < n && data[i] != '\n') ++i; // skip the name
    const std::string_view next = firstToken(data + i, n - i);
    const std::string lower = detail::toLower(next);
    return lower == "facet" || lower == "endsolid";
}

/// @brief A binary STL's size rule, but only where bytes 80..83 are not plain text, so that a
/// (gigabyte-sized) text file can never pass for binary STL by coincidence.
bool stlBinaryNotText(const char* data, std::size_t size)
{
    if (!stlBinarySize(data, size)) return false;
    for (int i = 80; i < 84; ++i) {
        const auto c = static_cast<unsigned char>(data[i]);
        if ((c < 0x20 && !isSpace(data[i])) || c >= 0x7F) return true;
    }
    return false;
}

/// @brief The format the content alone shows unambiguously, or Unknown.
Format sniff(const char* data, std::size_t size)
{
    if (plyMagic(data, size)) return Format::Ply;
    if (pcdHeader(data, size)) return Format::Pcd;
    if (offKeyword(data, size)) return Format::Off;
    if (stlBinaryNotText(data, size) || stlAscii(data, size)) return Format::Stl;
    return Format::Unknown;
}

/// @brief Whether the content fits the format the extension names.
bool agrees(Format f, const char* data, std::size_t size)
{
    switch (f) {
    case Format::Ply: return plyMagic(data, size);
    case Format::Off: return offKeyword(data, size);
    case Format::Pcd: return pcdHeader(data, size);
    case Format::Stl:
        return stlBinarySize(data, size) || detail::toLower(firstToken(data, size)) == "solid";
    case Format::Obj:
    case Format::Xyz: return sniff(data, size) == Format::Unknown;
    case Format::Unknown: return false;
    }
    return false;
}

} // namespace

Format formatFromExtension(const std::string& path)
{
    const std::string ext = extensionOf(path);
    if (ext == ".obj") return Format::Obj;
    if (ext == ".off") return Format::Off;
    if (ext == ".ply") return Format::Ply;
    if (ext == ".stl") return Format::Stl;
    if (ext == ".pcd") return Format::Pcd;
    if (ext == ".xyz" || ext == ".pwn" || ext == ".csv" || ext == ".txt" || ext == ".pts")
        return Format::Xyz;
    return Format::Unknown;
}

RawGeometry read(const std::string& path, const ReadOptions& opts)
{
    const Format byExtension = formatFromExtension(path);
    detail::FileBuffer file(path);
    const char* data = file.data();
    const std::size_t size = file.size();
    if (size == 0) throw InputError(path, "file is empty");

    Format format = byExtension;
    if (!agrees(byExtension, data, size)) {
        const Format byContent = sniff(data, size);
        if (byContent != Format::Unknown) {
            format = byContent;
        } else if (byExtension == Format::Unknown) {
            const std::string ext = extensionOf(path);
            throw InputError(
                path, "unrecognised format (" +
                          (ext.empty() ? std::string("no extension") : "extension '" + ext + "'") +
                          "); expected one of obj, off, ply, stl, pcd, xyz/pwn/csv");
        }
    }

    RawGeometry geom;
    switch (format) {
    case Format::Obj: geom = readObj(data, size, path, opts); break;
    case Format::Off: geom = readOff(data, size, path, opts); break;
    case Format::Ply: geom = readPly(data, size, path, opts); break;
    case Format::Stl: geom = readStl(data, size, path, opts); break;
    case Format::Xyz: geom = readXyz(data, size, path, opts); break;
    case Format::Pcd: geom = readPcd(path, opts); break;
    case Format::Unknown: break; // excluded above
    }
    if (geom.positions.empty()) throw InputError(path, "no vertices");
    geom.sourcePath = path;
    return geom;
}

} // namespace quadcrust::io
