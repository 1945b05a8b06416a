// SPDX-License-Identifier: MPL-2.0
/// @file write_ply.cpp
/// @brief PLY writer (G. Turk, "The PLY polygon file format", Stanford 1994), binary little
/// endian or ascii: positions, optional normals, colours, named float vertex properties and
/// polygons, written atomically.
///
/// Positions are written as float unless that would lose precision that matters (see
/// needsDoublePositions()), so ordinary meshes stay compact while scans in large coordinates
/// (UTM metres, millimetre CAD far from the origin) keep their resolution.
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/write.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace quadcrust::io {
namespace {

/// Coordinates beyond this magnitude are written as double: float spacing there is at least
/// 2^-7 (about 0.008 model units), too coarse for metre-scale scans in large coordinates.
constexpr double kFloatMagnitudeLimit = 1e5;
/// ... and so are coordinates whose float rounding error exceeds this fraction of the bounding
/// box diagonal (a small object far from the origin).
constexpr double kFloatRelativeError = 1e-6;

/// @brief True when float positions would lose precision that matters. Coordinates that are
/// exactly floats (e.g. read from a float PLY) never need double, whatever their size.
bool needsDoublePositions(const RawGeometry& g)
{
    bool exact = true;
    double maxAbs = 0, maxErr = 0;
    std::array<double, 3> lo{}, hi{};
    if (!g.positions.empty()) lo = hi = g.positions[0];
    for (const auto& p : g.positions) {
        for (int k = 0; k < 3; ++k) {
            const double c = p[static_cast<std::size_t>(k)];
            const double err = std::fabs(static_cast<double>(static_cast<float>(c)) - c);
            exact = exact && err == 0;
            maxErr = std::max(maxErr, err);
            maxAbs = std::max(maxAbs, std::fabs(c));
            lo[static_cast<std::size_t>(k)] = std::min(lo[static_cast<std::size_t>(k)], c);
            hi[static_cast<std::size_t>(k)] = std::max(hi[static_cast<std::size_t>(k)], c);
        }
    }
    if (exact) return false;
    if (maxAbs > kFloatMagnitudeLimit) return true;
    const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    return maxErr > kFloatRelativeError * diag;
}

bool isIdentifier(const std::string& s)
{
    if (s.empty()) return false;
    auto alpha = [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; };
    if (!alpha(s[0])) return false;
    return std::all_of(s.begin(), s.end(), [&](char c) { return alpha(c) || (c >= '0' && c <= '9'); });
}

void validate(const std::string& path, const RawGeometry& g, const PlyWriteOptions& opts, bool normals,
              bool colors)
{
    const std::size_t n = g.vertexCount();
    if (n > static_cast<std::size_t>(std::numeric_limits<std::uint32_t>::max()))
        throw InputError(path, "write_ply: " + std::to_string(n) + " vertices exceed the 32-bit index range");
    for (std::size_t i = 0; i < n; ++i)
        for (double c : g.positions[i])
            if (!std::isfinite(c))
                throw InputError(path, "write_ply: vertex " + std::to_string(i) + " has a non-finite coordinate");
    if (normals && g.normals.size() != n)
        throw InputError(path, "write_ply: " + std::to_string(g.normals.size()) + " normals for " +
                                   std::to_string(n) + " vertices");
    if (colors && g.colors.size() != n)
        throw InputError(path, "write_ply: " + std::to_string(g.colors.size()) + " colours for " +
                                   std::to_string(n) + " vertices");
    std::vector<std::string> names = {"x", "y", "z"};
    if (normals) names.insert(names.end(), {"nx", "ny", "nz"});
    if (colors) names.insert(names.end(), {"red", "green", "blue", "alpha"});
    for (const VertexProperty& p : opts.properties) {
        if (!isIdentifier(p.name))
            throw InputError(path, "write_ply: property name '" + p.name +
                                       "' is not a PLY identifier (letters, digits, '_', not starting with a digit)");
        if (std::find(names.begin(), names.end(), p.name) != names.end())
            throw InputError(path, "write_ply: property name '" + p.name + "' is used twice");
        names.push_back(p.name);
        if (p.values.size() != n)
            throw InputError(path, "write_ply: property '" + p.name + "' has " + std::to_string(p.values.size()) +
                                       " values for " + std::to_string(n) + " vertices");
    }
    if (g.faceOffsets.empty() || g.faceOffsets.front() != 0 || g.faceOffsets.back() != g.faceIndices.size())
        throw InputError(path, "write_ply: inconsistent face offsets");
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        if (g.faceOffsets[f + 1] < g.faceOffsets[f])
            throw InputError(path, "write_ply: inconsistent face offsets at face " + std::to_string(f));
        for (std::uint32_t k = g.faceOffsets[f]; k < g.faceOffsets[f + 1]; ++k)
            if (g.faceIndices[k] >= n)
                throw InputError(path, "write_ply: face " + std::to_string(f) + " has vertex index " +
                                           std::to_string(g.faceIndices[k]) + " out of range [0, " +
                                           std::to_string(n) + ")");
    }
}

/// Output buffer flushed to the file in large blocks, so the hot loops only append bytes.
class Sink {
public:
    explicit Sink(detail::AtomicFile& file) : mFile(file) { mBuf.reserve(kBlock + 256); }
    template <typename T>
    void put(T v)
    {
        // PLY binary_little_endian; every supported target is little endian.
        static_assert(sizeof(T) <= 8, "scalar only");
        char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        mBuf.insert(mBuf.end(), b, b + sizeof(T));
        maybeFlush();
    }
    void text(const char* s, std::size_t n)
    {
        mBuf.insert(mBuf.end(), s, s + n);
        maybeFlush();
    }
    void text(const std::string& s) { text(s.data(), s.size()); }
    void ch(char c)
    {
        mBuf.push_back(c);
        maybeFlush();
    }
    /// Shortest decimal that reads back to exactly the same value.
    template <typename T>
    void number(T v)
    {
        char b[32];
        const auto res = std::to_chars(b, b + sizeof b, v);
        text(b, static_cast<std::size_t>(res.ptr - b));
    }
    void flush()
    {
        mFile.write(mBuf.data(), mBuf.size());
        mBuf.clear();
    }

private:
    static constexpr std::size_t kBlock = 1 << 20;
    void maybeFlush()
    {
        if (mBuf.size() >= kBlock) flush();
    }
    detail::AtomicFile& mFile;
    std::vector<char> mBuf;
};

static_assert(sizeof(float) == 4 && sizeof(double) == 8, "IEEE float and double expected");
// Binary output copies native bytes, which are the file's little-endian bytes only here.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "little-endian host expected");

} // namespace

void writePly(const std::string& path, const RawGeometry& geom, const PlyWriteOptions& opts)
{
    const bool normals = opts.writeNormals && geom.hasNormals();
    const bool colors = opts.writeColors && geom.hasColors();
    validate(path, geom, opts, normals, colors);

    // === Header
    const bool dbl = needsDoublePositions(geom);
    const std::size_t nv = geom.vertexCount(), nf = geom.faceCount();
    std::uint32_t maxDegree = 0;
    for (std::size_t f = 0; f < nf; ++f) maxDegree = std::max(maxDegree, geom.faceDegree(f));
    const bool wideCount = maxDegree > 255;
    const bool uintIndex = nv > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max());

    std::string h = "ply\n";
    h += opts.binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
    h += "comment generated by quadcrust\n";
    h += "element vertex " + std::to_string(nv) + "\n";
    const char* posType = dbl ? "double" : "float";
    for (const char* c : {"x", "y", "z"}) h += std::string("property ") + posType + " " + c + "\n";
    if (normals) h += "property float nx\nproperty float ny\nproperty float nz\n";
    if (colors) h += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
    for (const VertexProperty& p : opts.properties) h += "property float " + p.name + "\n";
    // A point cloud gets no face element at all.
    if (nf > 0) {
        h += "element face " + std::to_string(nf) + "\n";
        h += std::string("property list ") + (wideCount ? "int" : "uchar") + (uintIndex ? " uint" : " int") +
             " vertex_indices\n";
    }
    h += "end_header\n";

    detail::AtomicFile file(path);
    Sink out(file);
    out.text(h);

    // === Vertices
    for (std::size_t i = 0; i < nv; ++i) {
        const auto& p = geom.positions[i];
        if (opts.binary) {
            for (double c : p) {
                if (dbl) out.put(c);
                else out.put(static_cast<float>(c));
            }
            if (normals)
                for (float c : geom.normals[i]) out.put(c);
            if (colors)
                for (std::uint8_t c : geom.colors[i]) out.put(c);
            for (const VertexProperty& prop : opts.properties) out.put(prop.values[i]);
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            if (k) out.ch(' ');
            if (dbl) out.number(p[static_cast<std::size_t>(k)]);
            else out.number(static_cast<float>(p[static_cast<std::size_t>(k)]));
        }
        if (normals)
            for (float c : geom.normals[i]) {
                out.ch(' ');
                out.number(c);
            }
        if (colors)
            for (std::uint8_t c : geom.colors[i]) {
                out.ch(' ');
                out.number(static_cast<unsigned>(c));
            }
        for (const VertexProperty& prop : opts.properties) {
            out.ch(' ');
            out.number(prop.values[i]);
        }
        out.ch('\n');
    }

    // === Faces
    for (std::size_t f = 0; f < nf; ++f) {
        const std::uint32_t n = geom.faceDegree(f);
        const std::uint32_t* idx = geom.faceBegin(f);
        if (opts.binary) {
            if (wideCount) out.put(static_cast<std::int32_t>(n));
            else out.put(static_cast<std::uint8_t>(n));
            for (std::uint32_t k = 0; k < n; ++k) out.put(idx[k]); // same bytes as int for < 2^31
            continue;
        }
        out.number(n);
        for (std::uint32_t k = 0; k < n; ++k) {
            out.ch(' ');
            out.number(idx[k]);
        }
        out.ch('\n');
    }

    out.flush();
    file.commit();
}

} // namespace quadcrust::io
