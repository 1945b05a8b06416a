// SPDX-License-Identifier: MPL-2.0
/// @file read_obj.cpp
/// @brief Wavefront OBJ reader: positions (with the common `v x y z r g b` colour extension),
/// per-vertex normals derived from the per-corner `vn` references, and polygons of any degree
/// in every index form (v, v/vt, v//vn, v/vt/vn, negative = relative).
///
/// One pass over the buffer. OBJ allows a face to name a vertex that is defined further down the
/// file, so positive indices are only checked against the final vertex count at the end (the
/// largest one and its line are remembered for the message); negative indices are relative to the
/// vertices read so far and are resolved on the spot.
///
/// The OBJ line grammar (slash-separated index triplets, `#` ending a data line, backslash line
/// continuation) is not TextScanner's token model, so this file scans lines itself with memchr
/// and std::from_chars on the raw buffer.
#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/progress.h"
#include "io/read.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

namespace quadcrust::io {
namespace {

constexpr std::uint32_t kNoNormal = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint64_t kMaxIndex = std::numeric_limits<std::uint32_t>::max() - 1;

inline bool isBlank(char c)
{
    return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// @brief The token at @p p (up to a blank) as messages show it.
std::string showToken(const char* p, const char* e)
{
    const char* q = p;
    while (q < e && !isBlank(*q)) ++q;
    return detail::showToken(std::string_view(p, std::size_t(q - p)));
}

/// @brief Single-pass OBJ parsing state. Kept in the .cpp: no caller needs it.
class ObjParser {
public:
    ObjParser(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts)
        : mData(data), mSize(size), mPath(path), mOpts(opts)
    {
        mGeom.sourcePath = path;
        mGeom.report.format = "obj";
    }

    RawGeometry run()
    {
        // === Reject binary files up front: a NUL byte never occurs in a text OBJ.
        if (const void* nul = std::memchr(mData, 0, mSize)) {
            const auto at = static_cast<std::size_t>(static_cast<const char*>(nul) - mData);
            throw InputError(mPath, "byte " + std::to_string(at) + ": NUL byte, not a text OBJ file");
        }

        quadcrust::detail::ProgressPhase progress(mOpts.progress, "reading OBJ", mSize);
        const char* cur = mData;
        const char* const end = mData + mSize;
        std::string joined; // a logical line assembled from backslash-continued physical lines
        std::uint32_t batch = 0;

        // === One pass over the lines
        while (cur < end) {
            const char* nl = static_cast<const char*>(std::memchr(cur, '\n', static_cast<std::size_t>(end - cur)));
            const char* lineEnd = nl ? nl : end;
            const char* next = nl ? nl + 1 : end;
            std::size_t physicalLines = 1;

            const char* trimmed = lineEnd;
            while (trimmed > cur && isBlank(trimmed[-1])) --trimmed;
            if (trimmed > cur && trimmed[-1] == '\\') {
                // Rare: join the continued lines (the backslash-newline becomes a blank).
                joined.assign(cur, trimmed - 1);
                while (next < end) {
                    const char* b = next;
                    const char* n2 = static_cast<const char*>(std::memchr(b, '\n', static_cast<std::size_t>(end - b)));
                    const char* e2 = n2 ? n2 : end;
                    next = n2 ? n2 + 1 : end;
                    ++physicalLines;
                    const char* t2 = e2;
                    while (t2 > b && isBlank(t2[-1])) --t2;
                    joined.push_back(' ');
                    if (t2 > b && t2[-1] == '\\') {
                        joined.append(b, t2 - 1);
                        continue;
                    }
                    joined.append(b, e2);
                    break;
                }
                parseLine(joined.data(), joined.data() + joined.size());
            } else {
                parseLine(cur, lineEnd);
            }
            mLine += physicalLines;
            cur = next;

            if (++batch == (1u << 15)) {
                batch = 0;
                progress.update(static_cast<std::uint64_t>(cur - mData));
                detail::checkBudget(mPath, decodedBytes(), mOpts.memoryBudget);
            }
        }
        detail::checkBudget(mPath, decodedBytes(), mOpts.memoryBudget);

        // === Deferred validation of positive (absolute) indices
        const std::uint64_t nv = mGeom.positions.size();
        if (mMaxV > nv) {
            if (nv == 0)
                failAt(mMaxVLine, "face index " + std::to_string(mMaxV) + " refers to a vertex, but the file has no vertices");
            failAt(mMaxVLine, "face index " + std::to_string(mMaxV) + " out of range [1, " + std::to_string(nv) + "]");
        }
        if (mMaxVt > mGeom.report.texcoords)
            failAt(mMaxVtLine, "texture coordinate index " + std::to_string(mMaxVt) + " out of range [1, " +
                                   std::to_string(mGeom.report.texcoords) + "]");
        if (mMaxVn > mNormals.size())
            failAt(mMaxVnLine, "normal index " + std::to_string(mMaxVn) + " out of range [1, " +
                                   std::to_string(mNormals.size()) + "]");

        if (!mGeom.colors.empty()) mGeom.colors.resize(mGeom.positions.size(), kWhite);
        mGeom.fileFaces = mGeom.faceCount();
        resolveNormals();
        progress.update(mSize);
        return std::move(mGeom);
    }

private:
    static constexpr std::array<std::uint8_t, 4> kWhite{255, 255, 255, 255};

    [[noreturn]] void failAt(std::size_t line, const std::string& msg) const
    {
        throw InputError(mPath, "line " + std::to_string(line) + ": " + msg);
    }
    [[noreturn]] void fail(const std::string& msg) const { failAt(mLine, msg); }

    std::uint64_t decodedBytes() const
    {
        return mGeom.positions.capacity() * sizeof(mGeom.positions[0]) +
               mGeom.faceIndices.capacity() * 4 + mGeom.faceOffsets.capacity() * 4 +
               mGeom.colors.capacity() * 4 + mNormals.capacity() * sizeof(mNormals[0]) +
               mCornerNormal.capacity() * 4;
    }

    /// @brief Rejects bytes that never occur in a text file, in lines the parser skips unread
    /// (comments, names, unknown keywords): this is where binary garbage would otherwise pass.
    void requireText(const char* b, const char* e) const
    {
        for (const char* p = b; p < e; ++p) {
            const auto c = static_cast<unsigned char>(*p);
            if ((c < 0x20 && !isBlank(*p)) || c == 0x7f) {
                static const char* hex = "0123456789abcdef";
                fail(std::string("control byte 0x") + hex[c >> 4] + hex[c & 15] + ", not a text OBJ file");
            }
        }
    }

    /// @brief Parses the next number of a data line into @p v; false at the end of the values
    /// (line end or a trailing `#` comment).
    bool nextNumber(const char*& p, const char* e, double& v, const char* what) const
    {
        while (p < e && isBlank(*p)) ++p;
        if (p == e || *p == '#') return false;
        const char* b = (*p == '+' && p + 1 < e && p[1] != '-') ? p + 1 : p; // from_chars rejects '+'
        auto res = std::from_chars(b, e, v);
        const bool delimited = res.ptr == e || isBlank(*res.ptr) || *res.ptr == '#';
        if (res.ec == std::errc::result_out_of_range && delimited) {
            // Overflow is an error, underflow is not: strtod tells them apart.
            const std::string tok(b, res.ptr);
            v = std::strtod(tok.c_str(), nullptr);
            if (!std::isfinite(v)) fail(std::string("number '") + tok + "' out of range for " + what);
        } else if (res.ec != std::errc() || !delimited) {
            fail(std::string("expected a number for ") + what + ", found '" + showToken(p, e) + "'");
        }
        if (!std::isfinite(v)) fail(std::string("non-finite value '") + showToken(p, e) + "' for " + what);
        p = res.ptr;
        return true;
    }

    void parseLine(const char* p, const char* e)
    {
        while (p < e && isBlank(*p)) ++p;
        const char* k = p;
        while (p < e && !isBlank(*p)) ++p;
        const std::size_t klen = static_cast<std::size_t>(p - k);
        if (klen == 0) return;
        if (klen == 1) {
            switch (*k) {
            case 'v': parseVertex(p, e); return;
            case 'f': parseFace(p, e); return;
            case 'l': ++mGeom.report.lineElements; requireText(p, e); return;
            case 'p': ++mGeom.report.pointElements; requireText(p, e); return;
            default: break;
            }
        } else if (klen == 2 && k[0] == 'v') {
            if (k[1] == 'n') return parseNormal(p, e);
            if (k[1] == 't') return parseTexcoord(p, e);
        }
        // Comments, o g s usemtl mtllib, and keywords of curves and surfaces (vp, cstype, ...):
        // other tools ignore them too, and they carry nothing RawGeometry holds.
        requireText(k, e);
    }

    void parseVertex(const char* p, const char* e)
    {
        double val[8];
        int n = 0;
        while (n < 8 && nextNumber(p, e, val[n], "a vertex")) ++n;
        if (n == 8 || (n != 3 && n != 4 && n != 6 && n != 7))
            fail("vertex has " + std::string(n == 8 ? "more than 7" : std::to_string(n)) +
                 " values, expected x y z [w] [r g b]");
        if (mGeom.positions.size() > kMaxIndex) fail("more than 2^32-1 vertices");
        // w (`v x y z w [r g b]`) is a weight for rational curves and surfaces: meshes ignore it.
        mGeom.positions.push_back({val[0], val[1], val[2]});

        if (n >= 6) {
            const double* rgb = val + (n - 3);
            if (mGeom.colors.size() + 1 < mGeom.positions.size())
                mGeom.colors.resize(mGeom.positions.size() - 1, kWhite);
            std::array<std::uint8_t, 4> c{0, 0, 0, 255};
            for (int i = 0; i < 3; ++i) {
                if (rgb[i] < 0.0 || rgb[i] > 1.0)
                    {
                    char buf[32];
                    fail("vertex colour " + std::string(buf, std::to_chars(buf, buf + sizeof(buf), rgb[i]).ptr) +
                         " outside [0, 1]");
                }
                c[i] = static_cast<std::uint8_t>(std::lround(rgb[i] * 255.0));
            }
            mGeom.colors.push_back(c);
        } else if (!mGeom.colors.empty()) {
            mGeom.colors.push_back(kWhite);
        }
    }

    void parseNormal(const char* p, const char* e)
    {
        double val[3];
        int n = 0;
        while (n < 3 && nextNumber(p, e, val[n], "a normal")) ++n;
        double extra;
        if (n != 3 || nextNumber(p, e, extra, "a normal")) fail("normal needs exactly 3 values");
        if (mNormals.size() > kMaxIndex) fail("more than 2^32-1 normals");
        mNormals.push_back({static_cast<float>(val[0]), static_cast<float>(val[1]), static_cast<float>(val[2])});
    }

    void parseTexcoord(const char* p, const char* e)
    {
        // Only counted (RawGeometry has no texture coordinates), but validated like the rest.
        double val;
        int n = 0;
        while (n < 4 && nextNumber(p, e, val, "a texture coordinate")) ++n;
        if (n < 1 || n > 3) fail("texture coordinate needs 1 to 3 values");
        ++mGeom.report.texcoords;
    }

    /// @brief Resolves one OBJ index (1-based or negative = relative to the @p count elements
    /// read so far) to a 0-based one. Positive indices are checked at the end via @p maxSeen.
    std::uint32_t resolve(std::int64_t i, std::uint64_t count, std::uint64_t& maxSeen, std::size_t& maxLine,
                          const char* what) const
    {
        if (i > 0) {
            if (static_cast<std::uint64_t>(i) > kMaxIndex + 1)
                fail(std::string(what) + " index " + std::to_string(i) + " out of range");
            if (static_cast<std::uint64_t>(i) > maxSeen) {
                maxSeen = static_cast<std::uint64_t>(i);
                maxLine = mLine;
            }
            return static_cast<std::uint32_t>(i - 1);
        }
        if (i < 0) {
            const std::uint64_t back = static_cast<std::uint64_t>(-(i + 1)) + 1;
            if (back > count)
                fail(std::string(what) + " index " + std::to_string(i) + " out of range: only " +
                     std::to_string(count) + " defined before this line");
            return static_cast<std::uint32_t>(count - back);
        }
        fail(std::string(what) + " index 0 is invalid (OBJ indices start at 1)");
    }

    std::int64_t parseIndex(const char*& p, const char* e, const char* what) const
    {
        std::int64_t v = 0;
        const char* b = (p < e && *p == '+') ? p + 1 : p;
        auto res = std::from_chars(b, e, v);
        if (res.ec != std::errc() || res.ptr == b)
            fail(std::string("expected a ") + what + " index, found '" + showToken(p, e) + "'");
        p = res.ptr;
        return v;
    }

    void parseFace(const char* p, const char* e)
    {
        std::size_t corners = 0;
        for (;;) {
            while (p < e && isBlank(*p)) ++p;
            if (p == e || *p == '#') break;
            const char* cornerStart = p;
            const std::int64_t vi = parseIndex(p, e, "vertex");
            std::uint32_t vn = kNoNormal;
            if (p < e && *p == '/') {
                ++p;
                if (p < e && *p != '/' && !isBlank(*p)) {
                    const std::int64_t ti = parseIndex(p, e, "texture coordinate");
                    resolve(ti, mGeom.report.texcoords, mMaxVt, mMaxVtLine, "texture coordinate");
                }
                if (p < e && *p == '/') {
                    ++p;
                    const std::int64_t ni = parseIndex(p, e, "normal");
                    vn = resolve(ni, mNormals.size(), mMaxVn, mMaxVnLine, "normal");
                }
            }
            if (p < e && !isBlank(*p) && *p != '#')
                fail("malformed face corner '" + showToken(cornerStart, e) + "'");
            mGeom.faceIndices.push_back(resolve(vi, mGeom.positions.size(), mMaxV, mMaxVLine, "face"));
            if (vn != kNoNormal && !mAnyCornerNormal) {
                mAnyCornerNormal = true;
                mCornerNormal.assign(mGeom.faceIndices.size() - 1, kNoNormal);
            }
            if (mAnyCornerNormal) mCornerNormal.push_back(vn);
            ++corners;
        }
        if (corners == 0) fail("face has no vertices");
        if (mGeom.faceIndices.size() > std::numeric_limits<std::uint32_t>::max())
            fail("more than 2^32-1 face corners");
        mGeom.faceOffsets.push_back(static_cast<std::uint32_t>(mGeom.faceIndices.size()));
    }

    /// @brief Per-vertex normals from OBJ's per-corner ones. The rule:
    /// - no `vn` in the file, or no face corner references one: normals stay empty;
    /// - a vertex whose corners all reference the same `vn` gets that normal as written (the
    ///   common case: exporters that share normals index them like the vertices);
    /// - a vertex whose corners reference different normals, or where only some of its corners
    ///   give one, gets the normalised average of the normals its corners reference;
    /// - a vertex no corner gives a normal for (unreferenced, or only in faces written without
    ///   `vn`), and one whose normals cancel out, gets (0, 0, 0): "no normal".
    void resolveNormals()
    {
        if (!mAnyCornerNormal || mNormals.empty()) return;
        const std::size_t nv = mGeom.positions.size();
        enum : std::uint8_t { None, Same, Mixed };
        std::vector<std::uint32_t> first(nv, kNoNormal);
        std::vector<std::uint8_t> state(nv, None);
        bool anyMixed = false;
        const std::size_t nc = mGeom.faceIndices.size();
        for (std::size_t c = 0; c < nc; ++c) {
            const std::uint32_t v = mGeom.faceIndices[c];
            const std::uint32_t n = mCornerNormal[c];
            if (state[v] == Mixed) continue;
            if (state[v] == None) {
                first[v] = n;
                state[v] = Same;
            } else if (first[v] != n) {
                state[v] = Mixed;
                anyMixed = true;
            }
        }
        mGeom.normals.assign(nv, {0.f, 0.f, 0.f});
        for (std::size_t v = 0; v < nv; ++v)
            if (state[v] == Same && first[v] != kNoNormal) mGeom.normals[v] = mNormals[first[v]];
        if (!anyMixed) return;

        std::vector<std::array<double, 3>> sum(nv, {0.0, 0.0, 0.0});
        for (std::size_t c = 0; c < nc; ++c) {
            const std::uint32_t v = mGeom.faceIndices[c];
            const std::uint32_t n = mCornerNormal[c];
            if (state[v] != Mixed || n == kNoNormal) continue;
            for (int k = 0; k < 3; ++k) sum[v][k] += mNormals[n][k];
        }
        for (std::size_t v = 0; v < nv; ++v) {
            if (state[v] != Mixed) continue;
            const double len = std::sqrt(sum[v][0] * sum[v][0] + sum[v][1] * sum[v][1] + sum[v][2] * sum[v][2]);
            if (len > 0 && std::isfinite(len))
                for (int k = 0; k < 3; ++k) mGeom.normals[v][k] = static_cast<float>(sum[v][k] / len);
        }
    }

    const char* mData;
    std::size_t mSize;
    const std::string& mPath;
    const ReadOptions& mOpts;
    RawGeometry mGeom;
    std::size_t mLine = 1;

    std::vector<std::array<float, 3>> mNormals; ///< the file's `vn` list
    std::vector<std::uint32_t> mCornerNormal;    ///< per face corner: 0-based vn or kNoNormal
    bool mAnyCornerNormal = false;               ///< mCornerNormal is filled only from then on

    // Largest positive index seen (1-based) and the line it first appeared on.
    std::uint64_t mMaxV = 0, mMaxVt = 0, mMaxVn = 0;
    std::size_t mMaxVLine = 0, mMaxVtLine = 0, mMaxVnLine = 0;
};

} // namespace

/// An empty buffer is valid OBJ and gives empty geometry here; read() is the place that
/// rejects an input with nothing in it.
RawGeometry readObj(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts)
{
    return ObjParser(data, size, path, opts).run();
}

} // namespace quadcrust::io
