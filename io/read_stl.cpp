// SPDX-License-Identifier: MPL-2.0
/// @file read_stl.cpp
/// @brief STL reader (binary and ASCII) that welds triangle corners into shared vertices.
///
/// STL stores every triangle with its own three corners, so a reader that keeps them as they are
/// returns a soup in which no two faces share a vertex. Corners are therefore welded by exactly
/// equal position (bit-equal coordinates, with -0.0 taken as 0.0), which is the only merge that
/// never joins two points the file keeps apart. Nothing is merged by tolerance: that would be
/// repair, not reading.
///
/// Binary or ASCII is decided by size and content, not by the word "solid": many binary files
/// start their free-form 80-byte header with "solid". A file is binary iff it is at least 84 bytes
/// long and 84 + 50 * (uint32 at byte 80) equals its size; otherwise it must parse as ASCII.
#include "io/read.h"

#include "io/detail/large_buffer.h"
#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/progress.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <new>
#include <string>
#include <string_view>
#include <utility>
#include <vector>


namespace quadcrust::io {

namespace {

constexpr std::uint64_t kBinaryHeaderBytes = 84;
constexpr std::uint64_t kBinaryRecordBytes = 50;

std::uint32_t loadLE32(const unsigned char* p)
{
    return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
           (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

/// @brief Welds positions given as bit patterns (uint32 for float, uint64 for double).
///
/// Open addressing with linear probing; each slot holds the key next to its vertex id, so a
/// lookup costs one cache miss, and slotOf() lets the caller start that miss a few corners
/// ahead. This runs once per corner and decides the reader's speed, hence no node allocation
/// per vertex (as in std::unordered_map) and no second, dependent miss for the key.
template <typename Word>
class CornerWelder {
public:
    using Key = std::array<Word, 3>;

    explicit CornerWelder(std::uint64_t expectedCorners)
    {
        // Welded meshes have about a sixth as many vertices as corners; start there and grow
        // for soups rather than spreading a sparse table over memory.
        std::uint64_t cap = 1024;
        while (cap < expectedCorners / 3) cap <<= 1;
        rehash(cap);
    }

    /// @brief Vertex id of @p key; a new id (== previous size()) if it was not seen before.
    std::uint32_t insert(const Key& key)
    {
        std::uint64_t slot = hash(key) >> mShift;
        for (;;) {
            Slot& s = mSlots[slot];
            if (s.idPlus1 == 0) {
                s.key = key;
                s.idPlus1 = ++mSize;
                if (std::uint64_t(mSize) * 2 > mSlots.size()) rehash(mSlots.size() * 2);
                return mSize - 1;
            }
            if (s.key[0] == key[0] && s.key[1] == key[1] && s.key[2] == key[2])
                return s.idPlus1 - 1;
            slot = (slot + 1) & mMask;
        }
    }

    /// @brief Address of the slot @p key hashes to, for the caller to prefetch.
    const void* slotOf(const Key& key) const { return mSlots.data() + (hash(key) >> mShift); }

    std::uint32_t size() const { return mSize; }

    /// @brief Bytes held by the table (for the memory budget).
    std::uint64_t bytes() const { return mSlots.size() * sizeof(Slot); }

    /// @brief Calls @p f(id, key) for every vertex, in table order.
    template <typename F>
    void forEach(F&& f) const
    {
        for (std::size_t i = 0; i < mSlots.size(); ++i)
            if (mSlots[i].idPlus1 != 0) f(mSlots[i].idPlus1 - 1, mSlots[i].key);
    }

private:
    struct Slot {
        Key key;
        std::uint32_t idPlus1; ///< 0 = empty, so a zero-filled table is an empty one
    };

    static std::uint64_t hash(const Key& k)
    {
        // Multiply-xor mixing of the three words, then the high bits pick the slot
        // (Fibonacci hashing), so nearby coordinates spread across the table.
        std::uint64_t h = static_cast<std::uint64_t>(k[0]) * 0x9E3779B97F4A7C15ull;
        h ^= static_cast<std::uint64_t>(k[1]) * 0xC2B2AE3D27D4EB4Full + (h >> 29);
        h ^= static_cast<std::uint64_t>(k[2]) * 0x165667B19E3779F9ull + (h >> 31);
        h ^= h >> 32;
        return h * 0x9E3779B97F4A7C15ull;
    }

    void rehash(std::uint64_t cap)
    {
        detail::LargeArray<Slot> old(cap);
        old.swap(mSlots);
        mMask = cap - 1;
        int bits = 0;
        while ((std::uint64_t(1) << bits) < cap) ++bits;
        mShift = 64 - bits;
        for (std::size_t i = 0; i < old.size(); ++i) {
            if (old[i].idPlus1 == 0) continue;
            std::uint64_t slot = hash(old[i].key) >> mShift;
            while (mSlots[slot].idPlus1 != 0) slot = (slot + 1) & mMask;
            mSlots[slot] = old[i];
        }
    }

    detail::LargeArray<Slot> mSlots;
    std::uint32_t mSize = 0;
    std::uint64_t mMask = 0;
    int mShift = 64;
};

/// @brief Memory in use or committed: the budget is checked against what welding actually
/// takes as it goes, since the vertex count (1/2 to 3 per triangle) is known only at the end.
template <typename Word>
std::uint64_t decodedBytes(std::uint64_t indexBytes, std::uint64_t positionCount,
                           const CornerWelder<Word>& welder)
{
    return indexBytes + positionCount * sizeof(std::array<double, 3>) + welder.bytes();
}

/// @brief Fails if @p triangles corners cannot be indexed with the 32-bit CSR arrays.
void checkTriangleCount(const std::string& path, std::uint64_t triangles)
{
    if (triangles * 3 > std::numeric_limits<std::uint32_t>::max() - 1) {
        throw InputError(path, std::to_string(triangles) +
                                   " triangles are more than 32-bit face indices can address");
    }
}

/// @brief Fills the face offsets of an all-triangle geometry and the STL report fields.
void finishTriangles(RawGeometry& geom, std::uint64_t triangles, std::size_t vertices,
                     const char* format)
{
    detail::resizeForFill(geom.faceOffsets, triangles + 1);
    for (std::uint64_t t = 0; t <= triangles; ++t)
        geom.faceOffsets[t] = static_cast<std::uint32_t>(3 * t);
    geom.fileFaces = triangles;
    geom.report.format = format;
    geom.report.stlCorners = 3 * triangles;
    geom.report.weldedCorners = 3 * triangles - vertices;
}

// === Binary STL

RawGeometry readBinary(const unsigned char* data, std::uint64_t triangles, const std::string& path,
                       const ReadOptions& opts)
{
    checkTriangleCount(path, triangles);
    // Indices and offsets are known exactly; positions and table are checked as they grow.
    const std::uint64_t indexBytes = triangles * 16;
    detail::checkBudget(path, indexBytes, opts.memoryBudget);

    RawGeometry geom;
    geom.sourcePath = path;
    detail::resizeForFill(geom.faceIndices, 3 * triangles);
    CornerWelder<std::uint32_t> welder(3 * triangles);

    quadcrust::detail::ProgressPhase phase(opts.progress, "read STL", triangles);
    const unsigned char* rec = data + kBinaryHeaderBytes;
    std::uint32_t* out = geom.faceIndices.data();
    using Key = CornerWelder<std::uint32_t>::Key;
    // A record is normal[3], corner[3][3] (float32 LE) and a 16-bit attribute word; the normal
    // and the attribute (a colour in some dialects) carry nothing we keep.
    const auto cornerKey = [](const unsigned char* c) {
        Key key{loadLE32(c), loadLE32(c + 4), loadLE32(c + 8)};
        for (std::uint32_t& w : key)
            if (w == 0x80000000u) w = 0; // -0.0 welds with 0.0
        return key;
    };
    constexpr std::uint64_t kAhead = 4; // triangles between prefetch and use
    for (std::uint64_t t = 0; t < triangles; ++t, rec += kBinaryRecordBytes) {
        if (t + kAhead < triangles) {
            const unsigned char* next = rec + kAhead * kBinaryRecordBytes + 12;
            // Issued here, not in a welder member: g++ 12 at -O1 and above dropped the
            // prefetch there (checked in the generated code).
            for (int k = 0; k < 3; ++k) __builtin_prefetch(welder.slotOf(cornerKey(next + 12 * k)));
        }
        const unsigned char* c = rec + 12;
        for (int k = 0; k < 3; ++k, c += 12) {
            const Key key = cornerKey(c);
            for (std::uint32_t w : key) {
                if ((w & 0x7F800000u) == 0x7F800000u) {
                    throw InputError(path, "triangle " + std::to_string(t) + " (byte " +
                                               std::to_string(rec - data) +
                                               "): non-finite vertex coordinate");
                }
            }
            *out++ = welder.insert(key);
        }
        if ((t & 0xFFFF) == 0xFFFF) {
            phase.update(t + 1);
            detail::checkBudget(path, decodedBytes(indexBytes, welder.size(), welder),
                                opts.memoryBudget);
        }
    }
    detail::checkBudget(path, decodedBytes(indexBytes, welder.size(), welder), opts.memoryBudget);
    // Positions are filled from the table once the count is known: growing the array in the
    // loop would copy it (and fault in its pages) a second time.
    detail::resizeForFill(geom.positions, welder.size());
    welder.forEach([&](std::uint32_t id, const Key& key) {
        float xyz[3];
        std::memcpy(xyz, key.data(), sizeof xyz);
        geom.positions[id] = {double(xyz[0]), double(xyz[1]), double(xyz[2])};
    });
    finishTriangles(geom, triangles, geom.positions.size(), "stl-binary");
    return geom;
}

// === ASCII STL

bool keywordIs(std::string_view tok, std::string_view lowerWord)
{
    if (tok.size() != lowerWord.size()) return false;
    for (std::size_t i = 0; i < tok.size(); ++i) {
        const char c = tok[i];
        const char lc = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
        if (lc != lowerWord[i]) return false;
    }
    return true;
}

/// @brief Parses "solid ... endsolid" blocks (one or more); throws InputError "line N: ...".
class AsciiStlParser {
public:
    AsciiStlParser(const char* data, std::size_t size, const std::string& path,
                   const ReadOptions& opts)
        : mScan(data, size, path)
        , mPath(path)
        , mOpts(opts)
        , mWelder(size / 80 + 16)
    {
    }

    RawGeometry parse()
    {
        mGeom.sourcePath = mPath;
        quadcrust::detail::ProgressPhase phase(
            mOpts.progress, "read STL", static_cast<std::uint64_t>(mScan.end() - mScan.cursor()));
        const char* begin = mScan.cursor();

        std::uint64_t triangles = 0;
        bool anySolid = false;
        for (;;) {
            mScan.skipWhitespace();
            if (mScan.atEnd()) break;
            const std::string_view w = mScan.token();
            if (!keywordIs(w, "solid")) {
                mScan.fail(anySolid ? "expected 'solid' or end of file, found '" + clip(w) + "'"
                                    : "expected 'solid', found '" + clip(w) + "'");
            }
            anySolid = true;
            mScan.nextLine(); // the rest of the line is the solid's name
            for (;;) {
                const std::string_view kw = word("'facet' or 'endsolid'");
                if (keywordIs(kw, "endsolid")) {
                    mScan.nextLine();
                    break;
                }
                if (!keywordIs(kw, "facet"))
                    mScan.fail("expected 'facet' or 'endsolid', found '" + clip(kw) + "'");
                mSawFacet = true;
                parseFacet(triangles);
                ++triangles;
                if ((triangles & 0x3FFF) == 0) {
                    phase.update(static_cast<std::uint64_t>(mScan.cursor() - begin));
                    checkBudget();
                }
            }
        }
        if (!anySolid) mScan.fail("expected 'solid'");
        checkBudget();
        finishTriangles(mGeom, triangles, mGeom.positions.size(), "stl-ascii");
        return std::move(mGeom);
    }

    void checkBudget() const
    {
        detail::checkBudget(
            mPath,
            decodedBytes(mGeom.faceIndices.capacity() * 4 + mGeom.faceOffsets.capacity() * 4,
                         mGeom.positions.capacity(), mWelder),
            mOpts.memoryBudget);
    }

    /// @brief True once a 'facet' keyword was seen, i.e. the text really is ASCII STL.
    bool sawFacet() const { return mSawFacet; }

private:
    static std::string clip(std::string_view s)
    {
        std::string out(s.substr(0, 32));
        for (char& c : out)
            if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E)
                c = '?';
        return out;
    }

    /// @brief Next token, possibly on a later line; fails at end of file.
    std::string_view word(std::string_view expected)
    {
        mScan.skipWhitespace();
        if (mScan.atEnd()) mScan.fail("unexpected end of file, expected " + std::string(expected));
        return mScan.token();
    }

    void expect(std::string_view lowerWord)
    {
        mScan.skipWhitespace();
        if (mScan.atEnd())
            mScan.fail("unexpected end of file, expected '" + std::string(lowerWord) + "'");
        const std::string_view w = mScan.token();
        if (!keywordIs(w, lowerWord)) {
            mScan.fail("expected '" + std::string(lowerWord) + "', found '" + clip(w) + "'");
        }
    }

    double number(std::uint64_t triangle, const char* what, bool mustBeFinite)
    {
        mScan.skipWhitespace();
        double v = 0;
        if (!mScan.tryDouble(v)) {
            mScan.fail("triangle " + std::to_string(triangle) + ": expected a number for " + what +
                       ", found '" + clip(mScan.token()) + "'");
        }
        if (mustBeFinite && !std::isfinite(v)) {
            mScan.fail("triangle " + std::to_string(triangle) + ": non-finite " + what);
        }
        return v;
    }

    void parseFacet(std::uint64_t t)
    {
        expect("normal");
        // Facet normals are parsed for syntax only (they may even be NaN in some exporters'
        // output); see readStl() for why they are not kept.
        for (int k = 0; k < 3; ++k) number(t, "facet normal", false);
        expect("outer");
        expect("loop");
        for (int c = 0; c < 3; ++c) {
            expect("vertex");
            CornerWelder<std::uint64_t>::Key key{};
            std::array<double, 3> p{};
            for (int k = 0; k < 3; ++k) {
                p[k] = number(t, "vertex coordinate", true);
                if (p[k] == 0.0) p[k] = 0.0; // -0.0 welds with 0.0
                std::memcpy(&key[k], &p[k], sizeof(double));
            }
            const std::uint32_t before = mWelder.size();
            const std::uint32_t id = mWelder.insert(key);
            if (id == before) mGeom.positions.push_back(p);
            mGeom.faceIndices.push_back(id);
        }
        expect("endloop");
        expect("endfacet");
        if (mGeom.faceIndices.size() > std::numeric_limits<std::uint32_t>::max() - 3) {
            checkTriangleCount(mPath, t + 1);
        }
    }

    detail::TextScanner mScan;
    const std::string& mPath;
    const ReadOptions& mOpts;
    CornerWelder<std::uint64_t> mWelder;
    RawGeometry mGeom;
    bool mSawFacet = false;
};

bool startsWithSolid(const char* data, std::size_t size)
{
    std::size_t i = 0;
    while (i < size && (data[i] == ' ' || data[i] == '\t' || data[i] == '\r' || data[i] == '\n'))
        ++i;
    return size - i >= 5 && keywordIs(std::string_view(data + i, 5), "solid");
}

} // namespace

// Facet normals are not turned into per-vertex normals: a welded vertex is shared by facets
// with different normals, so any per-vertex value would be an estimate (and STL normals are
// often zero or inconsistent with the winding anyway). Consumers that need normals compute them
// from the geometry, which is what the file's normals were derived from in the first place.
RawGeometry readStl(const char* data, std::size_t size, const std::string& path,
                    const ReadOptions& opts)
{
    const auto* bytes = reinterpret_cast<const unsigned char*>(data);
    std::uint64_t claimed = 0;
    if (size >= kBinaryHeaderBytes) {
        claimed = loadLE32(bytes + 80);
        if (kBinaryHeaderBytes + kBinaryRecordBytes * claimed == size)
            return readBinary(bytes, claimed, path, opts);
    }

    // Not a well-formed binary file: it must be ASCII. When it does not even start with "solid"
    // the user most likely has a truncated or padded binary file, so say that.
    if (!startsWithSolid(data, size)) {
        if (size < kBinaryHeaderBytes) {
            throw InputError(path, "not an STL file: " + std::to_string(size) +
                                       " bytes is too short for a binary STL (84-byte header) "
                                       "and the text does not start with 'solid'");
        }
        throw InputError(path,
                         "binary STL header says " + std::to_string(claimed) + " triangles (" +
                             std::to_string(kBinaryHeaderBytes + kBinaryRecordBytes * claimed) +
                             " bytes) but file has " + std::to_string(size) + " bytes");
    }
    AsciiStlParser parser(data, size, path, opts);
    try {
        return parser.parse();
    } catch (const InputError& e) {
        if (size < kBinaryHeaderBytes || parser.sawFacet()) throw;
        // Binary files may begin with "solid" too; if the text makes no sense, the size rule
        // is the other half of the story.
        throw InputError(
            path, "not a valid ASCII STL (" + e.detail() + ") nor a binary STL (header says " +
                      std::to_string(claimed) + " triangles, " +
                      std::to_string(kBinaryHeaderBytes + kBinaryRecordBytes * claimed) +
                      " bytes, but file has " + std::to_string(size) + " bytes)");
    }
}

} // namespace quadcrust::io
