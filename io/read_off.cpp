// SPDX-License-Identifier: MPL-2.0
/// @file read_off.cpp
/// @brief Geomview OFF reader (ASCII): OFF, COFF, NOFF and NCOFF, polygons of any degree.
///
/// Layout: a keyword line (`OFF`, optionally followed by the counts on the same line), the counts
/// `nv nf [ne]`, nv vertex lines `x y z [nx ny nz] [r g b [a]]`, then nf face lines
/// `n i1 .. in [colour]` with 0-based indices. `#` starts a comment anywhere; blank lines are
/// allowed anywhere. The counts are checked against the bytes that follow before anything is
/// allocated, and against the data as it is read: a file with fewer or more elements than its
/// header claims is rejected, because either the header or the data is wrong.
#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/progress.h"
#include "io/read.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace quadcrust::io {
namespace {

using detail::showToken;
using detail::TextScanner;


/// @brief Shortest text of a number, for messages.
std::string showNumber(double v)
{
    char buf[32];
    return std::string(buf, std::to_chars(buf, buf + sizeof(buf), v).ptr);
}

/// @brief True at the end of a line's values: newline, end of buffer or a trailing comment.
bool atValuesEnd(TextScanner& s)
{
    s.skipBlanks();
    return s.atEnd() || *s.cursor() == '\n' || *s.cursor() == '#';
}

/// @brief Moves to the start of the next line that holds data (skips blanks and comments).
/// @return false at the end of the buffer.
bool nextDataLine(TextScanner& s)
{
    for (;;) {
        s.skipWhitespace();
        if (s.atEnd()) return false;
        if (*s.cursor() != '#') return true;
        s.nextLine();
    }
}

/// @brief Parses one number of a data line; throws on a non-numeric or non-finite token.
double readValue(TextScanner& s, const char* what)
{
    const char* b = s.cursor();
    double v = 0;
    if (!s.tryDouble(v)) {
        s.seek(b);
        s.fail(std::string("expected a number for ") + what + ", found '" + showToken(s.token()) + "'");
    }
    if (!std::isfinite(v)) s.fail(std::string("non-finite value for ") + what);
    return v;
}

/// @brief True if the line at the cursor reads like an OFF polygon (`n` >= 3, n integers, maybe a
/// colour), used only to word the message when a file has fewer vertex lines than claimed.
bool looksLikeFace(TextScanner s)
{
    std::int64_t n = 0, idx = 0;
    if (!s.tryInt(n) || n < 3) return false;
    for (std::int64_t k = 0; k < n; ++k)
        if (!s.tryInt(idx)) return false;
    int colour = 0;
    double c = 0;
    while (!atValuesEnd(s) && s.tryDouble(c)) ++colour;
    return atValuesEnd(s) && (colour == 0 || colour == 3 || colour == 4);
}

} // namespace

RawGeometry readOff(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts)
{
    RawGeometry geom;
    geom.sourcePath = path;
    geom.report.format = "off";
    TextScanner s(data, size, path);

    // === Header keyword
    if (!nextDataLine(s)) throw InputError(path, size == 0 ? "empty file" : "no OFF header (only comments)");
    const std::string_view keyword = s.token();
    const std::string kw = detail::toLower(keyword);
    const bool hasNormals = kw == "noff" || kw == "ncoff";
    const bool hasColors = kw == "coff" || kw == "ncoff";
    if (kw != "off" && !hasNormals && !hasColors) {
        if (kw.size() > 3 && kw.compare(kw.size() - 3, 3, "off") == 0)
            s.fail("unsupported OFF variant '" + showToken(keyword) + "' (supported: OFF, COFF, NOFF, NCOFF)");
        s.fail("not an OFF file: expected an OFF, COFF, NOFF or NCOFF header, found '" + showToken(keyword) + "'");
    }

    // === Counts, on the keyword line or on the next data line
    if (!atValuesEnd(s)) {
        const char* b = s.cursor();
        const std::string word = detail::toLower(s.token());
        if (word == "binary") s.fail("binary OFF is not supported");
        s.seek(b);
    } else {
        s.nextLine();
        if (!nextDataLine(s)) s.fail("missing vertex and face counts after the OFF header");
    }
    const std::size_t countsLine = s.line();
    auto readCountValue = [&](const char* what) {
        const char* b = s.cursor();
        std::int64_t v = 0;
        if (!s.tryInt(v) || v < 0) {
            s.seek(b);
            s.fail(std::string("expected a non-negative integer for the ") + what + ", found '" +
                   showToken(s.token()) + "'");
        }
        return static_cast<std::uint64_t>(v);
    };
    const std::uint64_t nv = readCountValue("vertex count");
    if (atValuesEnd(s)) s.fail("missing face count after the vertex count");
    const std::uint64_t nf = readCountValue("face count");
    if (!atValuesEnd(s)) readCountValue("edge count"); // unused by every OFF tool, but must be a count
    if (!atValuesEnd(s)) s.fail("unexpected '" + showToken(s.token()) + "' after the counts");
    s.nextLine();

    // === Fail fast on counts the remaining bytes cannot hold, before allocating
    // Fewest bytes: a vertex "0 0 0\n" is 6, a face "1 0\n" 4; the last line may lack its newline.
    const std::uint64_t bytesLeft = static_cast<std::uint64_t>(s.end() - s.cursor()) + 1;
    constexpr std::uint64_t kMinVertexBytes = 6, kMinFaceBytes = 4;
    detail::checkClaimedCount(path, "vertices", nv, kMinVertexBytes, bytesLeft);
    detail::checkClaimedCount(path, "faces", nf, kMinFaceBytes, bytesLeft - nv * kMinVertexBytes);
    if (nv > std::numeric_limits<std::uint32_t>::max())
        throw InputError(path, "line " + std::to_string(countsLine) + ": more than 2^32-1 vertices");
    const std::uint64_t vertexBytes = 24 + (hasNormals ? 12 : 0) + (hasColors ? 4 : 0);
    detail::checkBudget(path, nv * vertexBytes + nf * (4 + 3 * 4), opts.memoryBudget);
    geom.positions.reserve(nv);
    if (hasNormals) geom.normals.reserve(nv);
    if (hasColors) geom.colors.reserve(nv);
    geom.faceOffsets.reserve(nf + 1);
    geom.faceIndices.reserve(nf * 3);

    quadcrust::detail::ProgressPhase progress(opts.progress, "reading OFF", nv + nf);
    const std::string expectedValues = std::string("x y z") + (hasNormals ? " nx ny nz" : "") +
                                       (hasColors ? " r g b [a]" : "");

    // === Vertices
    for (std::uint64_t i = 0; i < nv; ++i) {
        if (!nextDataLine(s))
            s.fail("expected " + std::to_string(nv) + " vertices, found " + std::to_string(i));
        const char* lineStart = s.cursor();
        std::array<double, 11> val{}; // one more than the longest valid line (NCOFF with alpha)
        bool colourIsFloat = false;
        std::size_t n = 0;
        while (!atValuesEnd(s)) {
            if (n == val.size()) break;
            const char* b = s.cursor();
            val[n] = readValue(s, n < 3 ? "a coordinate" : "a vertex value");
            if (hasColors && n >= (hasNormals ? 6u : 3u))
                for (const char* p = b; p < s.cursor(); ++p)
                    if (*p == '.' || *p == 'e' || *p == 'E') colourIsFloat = true;
            ++n;
        }
        const std::size_t base = hasNormals ? 6 : 3;
        const bool countOk = hasColors ? (n == base + 3 || n == base + 4) : n == base;
        if (!countOk) {
            s.seek(lineStart);
            if (looksLikeFace(s))
                s.fail("expected " + std::to_string(nv) + " vertices, found " + std::to_string(i) +
                       " (this line looks like a face)");
            s.fail("vertex " + std::to_string(i) + " has " + (n == val.size() ? "too many" : std::to_string(n)) +
                   " values, expected " + expectedValues);
        }
        geom.positions.push_back({val[0], val[1], val[2]});
        if (hasNormals)
            geom.normals.push_back({static_cast<float>(val[3]), static_cast<float>(val[4]), static_cast<float>(val[5])});
        if (hasColors) {
            // Geomview's rule: integers are 0..255, any value written as a float means 0..1.
            std::array<std::uint8_t, 4> c{0, 0, 0, 255};
            for (std::size_t k = 0; k < n - base; ++k) {
                const double x = val[base + k];
                const double hi = colourIsFloat ? 1.0 : 255.0;
                if (x < 0.0 || x > hi)
                    s.fail("vertex " + std::to_string(i) + " colour value " + showNumber(x) + " outside [0, " +
                           (colourIsFloat ? "1]" : "255]"));
                c[k] = static_cast<std::uint8_t>(std::lround(colourIsFloat ? x * 255.0 : x));
            }
            geom.colors.push_back(c);
        }
        s.nextLine();
        if ((i & 0xffff) == 0xffff) progress.update(i + 1);
    }

    // === Faces
    for (std::uint64_t f = 0; f < nf; ++f) {
        if (!nextDataLine(s)) s.fail("expected " + std::to_string(nf) + " faces, found " + std::to_string(f));
        const char* b = s.cursor();
        std::int64_t degree = 0;
        if (!s.tryInt(degree)) {
            s.seek(b);
            s.fail("expected the vertex count of face " + std::to_string(f) + ", found '" + showToken(s.token()) + "'");
        }
        if (degree < 1) s.fail("face " + std::to_string(f) + " has " + std::to_string(degree) + " vertices");
        for (std::int64_t k = 0; k < degree; ++k) {
            std::int64_t idx = 0;
            const char* ib = s.cursor();
            if (!s.tryInt(idx)) {
                if (atValuesEnd(s))
                    s.fail("face " + std::to_string(f) + " claims " + std::to_string(degree) + " vertices but lists " +
                           std::to_string(k));
                s.seek(ib);
                s.fail("expected a vertex index, found '" + showToken(s.token()) + "'");
            }
            if (idx < 0 || static_cast<std::uint64_t>(idx) >= nv) {
                if (nv == 0)
                    s.fail("face index " + std::to_string(idx) + " refers to a vertex, but the file has no vertices");
                s.fail("face index " + std::to_string(idx) + " out of range [0, " + std::to_string(nv - 1) + "]");
            }
            geom.faceIndices.push_back(static_cast<std::uint32_t>(idx));
        }
        if (geom.faceIndices.size() > std::numeric_limits<std::uint32_t>::max())
            s.fail("more than 2^32-1 face corners");
        geom.faceOffsets.push_back(static_cast<std::uint32_t>(geom.faceIndices.size()));
        // Whatever follows the indices is a face colour, which RawGeometry does not keep.
        s.nextLine();
        if ((f & 0xffff) == 0xffff) progress.update(nv + f + 1);
    }

    if (nextDataLine(s))
        s.fail("data after the " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
               " faces the header announced");
    geom.fileFaces = geom.faceCount();
    progress.update(nv + nf);
    return geom;
}

} // namespace quadcrust::io
