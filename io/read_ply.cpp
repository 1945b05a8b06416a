// SPDX-License-Identifier: MPL-2.0
/// @file read_ply.cpp
/// @brief PLY reader (G. Turk's Stanford polygon file format): ascii, binary little and big
/// endian; any element/property order and scalar type; Stanford `range_grid` scans, whose
/// adjacent samples are triangulated.
///
/// The reader works on the mapped buffer in one pass per element. Each element gets a small
/// decoding plan (what every property is for). Binary elements without list properties have a
/// fixed record size, so they are bounds-checked once and decoded with precomputed offsets;
/// the usual `property list uchar int vertex_indices` face layout has its own loop. Everything
/// else goes through a generic loop that checks every read against the end of the buffer.
#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/progress.h"
#include "io/read.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace quadcrust::io {
namespace {

using detail::TextScanner;

// === Header model

enum class Type : std::uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::size_t typeSize(Type t)
{
    switch (t) {
    case Type::Int8:
    case Type::UInt8: return 1;
    case Type::Int16:
    case Type::UInt16: return 2;
    case Type::Int32:
    case Type::UInt32:
    case Type::Float32: return 4;
    case Type::Float64: return 8;
    }
    return 1;
}

bool isFloatType(Type t) { return t == Type::Float32 || t == Type::Float64; }

bool parseType(std::string_view s, Type& t)
{
    struct Entry {
        const char* name;
        Type type;
    };
    static constexpr Entry kTypes[] = {
        {"char", Type::Int8},      {"int8", Type::Int8},      {"uchar", Type::UInt8},
        {"uint8", Type::UInt8},    {"short", Type::Int16},    {"int16", Type::Int16},
        {"ushort", Type::UInt16},  {"uint16", Type::UInt16},  {"int", Type::Int32},
        {"int32", Type::Int32},    {"uint", Type::UInt32},    {"uint32", Type::UInt32},
        {"float", Type::Float32},  {"float32", Type::Float32}, {"double", Type::Float64},
        {"float64", Type::Float64},
    };
    for (const Entry& e : kTypes) {
        if (s == e.name) {
            t = e.type;
            return true;
        }
    }
    return false;
}

/// What a property is used for. Everything that is not understood is None and skipped.
enum class Role : std::uint8_t { None, X, Y, Z, NX, NY, NZ, Red, Green, Blue, Alpha, Indices, Count };
constexpr std::size_t kRoles = static_cast<std::size_t>(Role::Count);

struct Property {
    std::string name;
    Type type = Type::Float32;      ///< scalar type, or the item type of a list
    Type countType = Type::UInt8;   ///< list count type
    bool isList = false;
    Role role = Role::None;
};

enum class Kind : std::uint8_t { Vertex, Face, RangeGrid, Other };

struct Element {
    std::string name;
    std::uint64_t count = 0;
    std::vector<Property> props;
    Kind kind = Kind::Other;
    std::size_t line = 0;
    bool fixedSize = true;          ///< no list properties: every record has the same size
    std::uint64_t minRecordBytes = 0; ///< binary lower bound (lists counted as empty)
    std::size_t numbersPerRecord = 0; ///< ascii: scalars + list counts
};

enum class Encoding { Ascii, BinaryLE, BinaryBE };

struct Header {
    Encoding encoding = Encoding::Ascii;
    std::vector<Element> elements;
    std::int64_t numCols = -1;
    std::int64_t numRows = -1;
    std::size_t numColsLine = 0;
    const char* dataBegin = nullptr;
    int vertexElement = -1;
    bool hasNormals = false;
    bool hasColors = false;
};

/// A header token made safe to quote in a one-line message (binary garbage stays readable).
std::string quoted(std::string_view s)
{
    std::string out = "'";
    const std::size_t n = std::min<std::size_t>(s.size(), 40);
    for (std::size_t i = 0; i < n; ++i) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
    }
    if (s.size() > n) out += "...";
    return out + "'";
}

std::vector<std::string_view> splitTokens(std::string_view line)
{
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < line.size()) {
        while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
        const std::size_t b = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
        if (i > b) out.push_back(line.substr(b, i - b));
    }
    return out;
}

bool parseUInt(std::string_view s, std::uint64_t& v)
{
    if (s.empty()) return false;
    auto res = std::from_chars(s.data(), s.data() + s.size(), v);
    return res.ec == std::errc() && res.ptr == s.data() + s.size();
}

/// Gives every property of the known elements its role and checks that what the reader needs
/// is there and usable.
void assignRoles(Header& h, const TextScanner& sc)
{
    const std::string& path = sc.path();
    auto lineFail = [&](const Element& e, const std::string& msg) {
        throw InputError(path, "line " + std::to_string(e.line) + ": " + msg);
    };
    int faceElement = -1, gridElement = -1;
    for (std::size_t ei = 0; ei < h.elements.size(); ++ei) {
        Element& e = h.elements[ei];
        if (e.name == "vertex") {
            if (h.vertexElement >= 0) lineFail(e, "second 'element vertex'");
            h.vertexElement = static_cast<int>(ei);
            e.kind = Kind::Vertex;
        } else if (e.name == "face") {
            if (faceElement >= 0) lineFail(e, "second 'element face'");
            faceElement = static_cast<int>(ei);
            e.kind = Kind::Face;
        } else if (e.name == "range_grid") {
            if (gridElement >= 0) lineFail(e, "second 'element range_grid'");
            gridElement = static_cast<int>(ei);
            e.kind = Kind::RangeGrid;
        }
    }
    if (h.vertexElement < 0) throw InputError(path, "header has no 'element vertex'");

    // Vertex: positions are required, normals and colours only when complete.
    Element& v = h.elements[static_cast<std::size_t>(h.vertexElement)];
    auto find = [](Element& e, const char* name) -> Property* {
        for (Property& p : e.props)
            if (p.name == name) return &p;
        return nullptr;
    };
    const char* xyz[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
        Property* p = find(v, xyz[k]);
        if (!p) lineFail(v, std::string("element vertex has no property '") + xyz[k] + "'");
        if (p->isList) lineFail(v, std::string("vertex property '") + xyz[k] + "' is a list");
        p->role = static_cast<Role>(static_cast<int>(Role::X) + k);
    }
    auto assignAll = [&](const char* const* names, int n, Role first) {
        Property* ps[4] = {};
        for (int k = 0; k < n; ++k) {
            ps[k] = find(v, names[k]);
            if (!ps[k] || ps[k]->isList) return false;
        }
        for (int k = 0; k < n; ++k) ps[k]->role = static_cast<Role>(static_cast<int>(first) + k);
        return true;
    };
    const char* normals[3] = {"nx", "ny", "nz"};
    h.hasNormals = assignAll(normals, 3, Role::NX);
    const char* rgb[3] = {"red", "green", "blue"};
    const char* diffuse[3] = {"diffuse_red", "diffuse_green", "diffuse_blue"};
    h.hasColors = assignAll(rgb, 3, Role::Red) || assignAll(diffuse, 3, Role::Red);
    if (h.hasColors) {
        Property* a = find(v, "alpha");
        if (a && !a->isList) a->role = Role::Alpha;
    }

    // Faces and range grids: the index list.
    for (int ei : {faceElement, gridElement}) {
        if (ei < 0) continue;
        Element& e = h.elements[static_cast<std::size_t>(ei)];
        Property* p = find(e, "vertex_indices");
        if (!p) p = find(e, "vertex_index");
        if (!p) lineFail(e, "element " + e.name + " has no 'vertex_indices' list");
        if (!p->isList) lineFail(e, "property '" + p->name + "' of element " + e.name + " is not a list");
        p->role = Role::Indices;
    }

    if (gridElement >= 0) {
        const Element& g = h.elements[static_cast<std::size_t>(gridElement)];
        if (h.numCols < 0 || h.numRows < 0)
            lineFail(g, "element range_grid needs 'obj_info num_cols' and 'obj_info num_rows'");
        const auto cells = static_cast<std::uint64_t>(h.numCols) * static_cast<std::uint64_t>(h.numRows);
        if (cells != g.count)
            lineFail(g, "range_grid has " + std::to_string(g.count) + " cells but num_cols*num_rows = " +
                            std::to_string(h.numCols) + "*" + std::to_string(h.numRows) + " = " +
                            std::to_string(cells));
    }
}

Header parseHeader(TextScanner& sc)
{
    const std::string& path = sc.path();
    if (sc.atEnd()) throw InputError(path, "empty file");
    if (sc.restOfLine() != "ply") sc.fail("not a PLY file (the first line must be 'ply')");

    Header h;
    bool haveFormat = false;
    while (true) {
        sc.nextLine();
        if (sc.atEnd()) throw InputError(path, "header has no 'end_header' line (truncated or not PLY)");
        const std::string_view line = sc.restOfLine();
        const std::vector<std::string_view> tok = splitTokens(line);
        if (tok.empty()) continue; // tolerate blank header lines
        const std::string_view key = tok[0];
        if (key == "comment") continue;
        if (key == "obj_info") {
            // Free-form; only the range grid size matters here.
            if (tok.size() >= 3 && (tok[1] == "num_cols" || tok[1] == "num_rows")) {
                std::uint64_t n = 0;
                if (!parseUInt(tok[2], n) || n > (1ull << 31))
                    sc.fail("obj_info " + std::string(tok[1]) + " must be a non-negative integer");
                (tok[1] == "num_cols" ? h.numCols : h.numRows) = static_cast<std::int64_t>(n);
            }
            continue;
        }
        if (key == "format") {
            if (haveFormat) sc.fail("second 'format' line");
            if (tok.size() != 3) sc.fail("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
            if (tok[1] == "ascii") h.encoding = Encoding::Ascii;
            else if (tok[1] == "binary_little_endian") h.encoding = Encoding::BinaryLE;
            else if (tok[1] == "binary_big_endian") h.encoding = Encoding::BinaryBE;
            else sc.fail("unknown PLY format " + quoted(tok[1]));
            if (tok[2] != "1.0" && tok[2] != "1") sc.fail("unsupported PLY version " + quoted(tok[2]));
            haveFormat = true;
            continue;
        }
        if (key == "element") {
            if (tok.size() != 3) sc.fail("expected 'element <name> <count>'");
            Element e;
            e.name = std::string(tok[1]);
            e.line = sc.line();
            if (!parseUInt(tok[2], e.count))
                sc.fail("element " + quoted(tok[1]) + " count " + quoted(tok[2]) + " is not a non-negative integer");
            for (const Element& other : h.elements)
                if (other.name == e.name && (e.name == "vertex" || e.name == "face" || e.name == "range_grid"))
                    sc.fail("second 'element " + e.name + "'");
            h.elements.push_back(std::move(e));
            continue;
        }
        if (key == "property") {
            if (h.elements.empty()) sc.fail("'property' before any 'element'");
            Element& e = h.elements.back();
            Property p;
            if (tok.size() >= 2 && tok[1] == "list") {
                if (tok.size() != 5) sc.fail("expected 'property list <count type> <item type> <name>'");
                if (!parseType(tok[2], p.countType)) sc.fail("unknown PLY type " + quoted(tok[2]));
                if (!parseType(tok[3], p.type)) sc.fail("unknown PLY type " + quoted(tok[3]));
                if (isFloatType(p.countType)) sc.fail("list count type " + quoted(tok[2]) + " is not an integer type");
                p.isList = true;
                p.name = std::string(tok[4]);
            } else {
                if (tok.size() != 3) sc.fail("expected 'property <type> <name>'");
                if (!parseType(tok[1], p.type)) sc.fail("unknown PLY type " + quoted(tok[1]));
                p.name = std::string(tok[2]);
            }
            for (const Property& q : e.props)
                if (q.name == p.name) sc.fail("duplicate property '" + p.name + "' in element " + e.name);
            if (p.isList) {
                e.fixedSize = false;
                e.minRecordBytes += typeSize(p.countType);
            } else {
                e.minRecordBytes += typeSize(p.type);
            }
            ++e.numbersPerRecord;
            e.props.push_back(std::move(p));
            continue;
        }
        if (key == "end_header") {
            if (!haveFormat) sc.fail("'end_header' before any 'format' line");
            sc.nextLine();
            h.dataBegin = sc.cursor();
            break;
        }
        sc.fail("unknown header keyword " + quoted(key));
    }
    assignRoles(h, sc);
    return h;
}

// === Binary loads (unaligned via memcpy; byte swap for the other endianness)

template <typename T, bool Swap>
inline T loadRaw(const unsigned char* p)
{
    if constexpr (sizeof(T) == 1) {
        T v;
        std::memcpy(&v, p, 1);
        return v;
    } else {
        using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                     std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
        U u;
        std::memcpy(&u, p, sizeof(U));
        if constexpr (Swap) {
            if constexpr (sizeof(U) == 2) u = __builtin_bswap16(u);
            else if constexpr (sizeof(U) == 4) u = __builtin_bswap32(u);
            else u = __builtin_bswap64(u);
        }
        T v;
        std::memcpy(&v, &u, sizeof(T));
        return v;
    }
}

template <bool Swap>
inline double loadDouble(const unsigned char* p, Type t)
{
    switch (t) {
    case Type::Int8: return loadRaw<std::int8_t, Swap>(p);
    case Type::UInt8: return loadRaw<std::uint8_t, Swap>(p);
    case Type::Int16: return loadRaw<std::int16_t, Swap>(p);
    case Type::UInt16: return loadRaw<std::uint16_t, Swap>(p);
    case Type::Int32: return loadRaw<std::int32_t, Swap>(p);
    case Type::UInt32: return loadRaw<std::uint32_t, Swap>(p);
    case Type::Float32: return loadRaw<float, Swap>(p);
    case Type::Float64: return loadRaw<double, Swap>(p);
    }
    return 0;
}

/// Integer value of a count or index; false for a float that is not a whole number.
template <bool Swap>
inline bool loadInt(const unsigned char* p, Type t, std::int64_t& out)
{
    switch (t) {
    case Type::Int8: out = loadRaw<std::int8_t, Swap>(p); return true;
    case Type::UInt8: out = loadRaw<std::uint8_t, Swap>(p); return true;
    case Type::Int16: out = loadRaw<std::int16_t, Swap>(p); return true;
    case Type::UInt16: out = loadRaw<std::uint16_t, Swap>(p); return true;
    case Type::Int32: out = loadRaw<std::int32_t, Swap>(p); return true;
    case Type::UInt32: out = loadRaw<std::uint32_t, Swap>(p); return true;
    case Type::Float32:
    case Type::Float64: {
        const double d = loadDouble<Swap>(p, t);
        if (!(std::fabs(d) < 9.0e15) || d != std::floor(d)) return false;
        out = static_cast<std::int64_t>(d);
        return true;
    }
    }
    return false;
}

// === Decoding state shared by the ascii and binary paths

constexpr std::uint32_t kNoSample = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint64_t kProgressBatch = 1u << 16;

std::uint8_t colorByte(double v, Type t)
{
    // Float colours are fractions in [0, 1]; integer colours are already 0..255.
    if (isFloatType(t)) v *= 255.0;
    if (!(v > 0)) return 0; // also NaN
    if (v >= 255) return 255;
    return static_cast<std::uint8_t>(v + 0.5);
}

class PlyDecoder {
public:
    PlyDecoder(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts)
        : mScanner(data, size, path), mData(data), mSize(size), mPath(path), mOpts(opts)
    {}

    RawGeometry run()
    {
        mHeader = parseHeader(mScanner);
        const Header& h = mHeader;
        mVertexCount = h.elements[static_cast<std::size_t>(h.vertexElement)].count;
        if (mVertexCount > std::numeric_limits<std::uint32_t>::max())
            throw InputError(mPath, "element vertex count " + std::to_string(mVertexCount) +
                                        " exceeds the 32-bit index range");
        mGeom.sourcePath = mPath;
        mGeom.report.format = h.encoding == Encoding::Ascii      ? "ply-ascii"
                              : h.encoding == Encoding::BinaryLE ? "ply-binary-le"
                                                                 : "ply-binary-be";
        mPos = reinterpret_cast<const unsigned char*>(h.dataBegin);
        mEnd = reinterpret_cast<const unsigned char*>(mData + mSize);

        for (const Element& e : h.elements) {
            checkCount(e);
            quadcrust::detail::ProgressPhase phase(mOpts.progress, "reading " + e.name, e.count);
            prepare(e);
            switch (h.encoding) {
            case Encoding::Ascii: decodeAscii(e, phase); break;
            case Encoding::BinaryLE: decodeBinary<false>(e, phase); break;
            case Encoding::BinaryBE: decodeBinary<true>(e, phase); break;
            }
            if (e.kind == Kind::Other) mGeom.report.skippedElements.push_back(e.name);
        }
        checkTrailing();
        triangulateRangeGrid();
        return std::move(mGeom);
    }

private:
    // === Per element setup

    std::uint64_t bytesLeft() const
    {
        if (mHeader.encoding == Encoding::Ascii)
            return static_cast<std::uint64_t>(mScanner.end() - mScanner.cursor());
        return static_cast<std::uint64_t>(mEnd - mPos);
    }

    void checkCount(const Element& e)
    {
        // A record needs at least its fixed bytes (binary) or one digit and a separator per
        // number (ascii); anything more than the rest of the file can hold is a corrupt count.
        const std::uint64_t minBytes =
            mHeader.encoding == Encoding::Ascii ? 2 * e.numbersPerRecord : e.minRecordBytes;
        const std::string what = "records of element " + e.name;
        detail::checkClaimedCount(mPath, what.c_str(), e.count, minBytes, bytesLeft());
    }

    void prepare(const Element& e)
    {
        if (e.kind == Kind::Vertex) {
            const std::uint64_t perVertex = sizeof(std::array<double, 3>) +
                                            (mHeader.hasNormals ? sizeof(std::array<float, 3>) : 0) +
                                            (mHeader.hasColors ? 4 : 0);
            detail::checkBudget(mPath, e.count * perVertex, mOpts.memoryBudget);
            mGeom.positions.resize(e.count);
            if (mHeader.hasNormals) mGeom.normals.resize(e.count);
            if (mHeader.hasColors) mGeom.colors.assign(e.count, {0, 0, 0, 255});
        } else if (e.kind == Kind::Face) {
            detail::checkBudget(mPath, e.count * 16, mOpts.memoryBudget);
            mGeom.faceOffsets.reserve(mGeom.faceOffsets.size() + e.count);
            mGeom.faceIndices.reserve(mGeom.faceIndices.size() +
                                      std::min<std::uint64_t>(3 * e.count, bytesLeft() / 4));
        } else if (e.kind == Kind::RangeGrid) {
            detail::checkBudget(mPath, e.count * 28, mOpts.memoryBudget);
            mGrid.assign(e.count, kNoSample);
        }
        for (std::size_t i = 0; i < e.props.size(); ++i) {
            const Property& p = e.props[i];
            if (p.role != Role::None && p.role != Role::Indices)
                mTypeOf[static_cast<std::size_t>(p.role)] = p.type;
        }
    }

    // === Storing one decoded record

    void storeVertex(std::uint64_t rec, const double* vals)
    {
        const double x = vals[static_cast<int>(Role::X)], y = vals[static_cast<int>(Role::Y)],
                     z = vals[static_cast<int>(Role::Z)];
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
            failRecord("vertex", rec, "non-finite coordinate (NaN or inf)");
        mGeom.positions[rec] = {x, y, z};
        if (mHeader.hasNormals)
            mGeom.normals[rec] = {static_cast<float>(vals[static_cast<int>(Role::NX)]),
                                  static_cast<float>(vals[static_cast<int>(Role::NY)]),
                                  static_cast<float>(vals[static_cast<int>(Role::NZ)])};
        if (mHeader.hasColors) storeColor(rec, vals);
    }

    void storeColor(std::uint64_t rec, const double* vals)
    {
        auto& c = mGeom.colors[rec];
        for (int k = 0; k < 3; ++k) {
            const auto role = static_cast<std::size_t>(Role::Red) + static_cast<std::size_t>(k);
            c[static_cast<std::size_t>(k)] = colorByte(vals[role], mTypeOf[role]);
        }
        if (mAlphaPresent) {
            const auto role = static_cast<std::size_t>(Role::Alpha);
            c[3] = colorByte(vals[role], mTypeOf[role]);
        }
    }

    /// Checks one index of face/cell @p rec; returns it as a vertex index.
    std::uint32_t checkIndex(Kind kind, std::uint64_t rec, std::int64_t v)
    {
        if (v < 0 || static_cast<std::uint64_t>(v) >= mVertexCount)
            failRecord(kind == Kind::Face ? "face" : "range_grid cell", rec,
                       "vertex index " + std::to_string(v) + " out of range [0, " +
                           std::to_string(mVertexCount) + ")");
        return static_cast<std::uint32_t>(v);
    }

    void beginList(Kind kind, std::uint64_t rec, std::int64_t n)
    {
        if (kind == Kind::Face) {
            if (mGeom.faceIndices.size() + static_cast<std::uint64_t>(n) > std::numeric_limits<std::uint32_t>::max())
                failRecord("face", rec, "more than 2^32 face corners in total");
        } else if (n > 1) {
            failRecord("range_grid cell", rec, "has " + std::to_string(n) + " indices (expected 0 or 1)");
        }
    }

    void pushIndex(Kind kind, std::uint64_t rec, std::int64_t v)
    {
        const std::uint32_t i = checkIndex(kind, rec, v);
        if (kind == Kind::Face) mGeom.faceIndices.push_back(i);
        else mGrid[rec] = i;
    }

    void endRecord(Kind kind)
    {
        if (kind == Kind::Face)
            mGeom.faceOffsets.push_back(static_cast<std::uint32_t>(mGeom.faceIndices.size()));
    }

    // === Errors

    std::string recordPrefix() const
    {
        if (mHeader.encoding == Encoding::Ascii) return "line " + std::to_string(mScanner.line()) + ": ";
        return "byte " + std::to_string(mRecordStart - reinterpret_cast<const unsigned char*>(mData)) + ": ";
    }

    [[noreturn]] void failRecord(const char* what, std::uint64_t rec, const std::string& msg) const
    {
        throw InputError(mPath, recordPrefix() + what + " " + std::to_string(rec) + ": " + msg);
    }

    [[noreturn]] void failTruncated(const Element& e, std::uint64_t rec) const
    {
        throw InputError(mPath, "byte " + std::to_string(mSize) + ": binary data ends inside " + e.name +
                                    " record " + std::to_string(rec) + " of " + std::to_string(e.count) +
                                    " (truncated file or wrong counts in the header)");
    }

    void checkTrailing()
    {
        // Data beyond the last record means the header's counts disagree with the file.
        if (mHeader.encoding == Encoding::Ascii) {
            mScanner.skipWhitespace();
            if (!mScanner.atEnd())
                mScanner.fail("data after the last element (the header's element counts are too small?)");
        } else if (mPos != mEnd) {
            throw InputError(mPath, "byte " + std::to_string(mPos - reinterpret_cast<const unsigned char*>(mData)) +
                                        ": " + std::to_string(mEnd - mPos) +
                                        " bytes after the last element (the header's element counts are too small?)");
        }
    }

    // === Binary decoding

    template <bool Swap>
    void decodeBinary(const Element& e, quadcrust::detail::ProgressPhase& phase)
    {
        mAlphaPresent = false;
        for (const Property& p : e.props)
            if (p.role == Role::Alpha) mAlphaPresent = true;
        if (e.fixedSize) {
            decodeBinaryFixed<Swap>(e, phase);
            return;
        }
        if (!Swap && e.kind == Kind::Face && e.props.size() == 1 && e.props[0].countType == Type::UInt8 &&
            (e.props[0].type == Type::UInt32 ||
             (e.props[0].type == Type::Int32 && mVertexCount <= std::numeric_limits<std::int32_t>::max()))) {
            decodeFacesUcharInt(e, phase);
            return;
        }
        decodeBinaryGeneric<Swap>(e, phase);
    }

    /// Records without lists: one bounds check, then fixed offsets.
    template <bool Swap>
    void decodeBinaryFixed(const Element& e, quadcrust::detail::ProgressPhase& phase)
    {
        const std::uint64_t stride = e.minRecordBytes;
        const std::uint64_t avail = static_cast<std::uint64_t>(mEnd - mPos);
        if (e.count * stride > avail) {
            mRecordStart = mPos + (avail / stride) * stride;
            failTruncated(e, avail / stride);
        }
        const unsigned char* base = mPos;
        mPos += e.count * stride;
        if (e.kind != Kind::Vertex) {
            // Faces and grids always hold a list, so only unknown elements get here.
            phase.update(e.count);
            return;
        }
        struct Field {
            std::size_t offset;
            Type type;
            int role;
        };
        std::vector<Field> fields;
        std::size_t off = 0;
        std::size_t offX = 0, offY = 0, offZ = 0;
        bool xyzFloat = true;
        for (const Property& p : e.props) {
            if (p.role != Role::None) fields.push_back({off, p.type, static_cast<int>(p.role)});
            if (p.role == Role::X) offX = off;
            if (p.role == Role::Y) offY = off;
            if (p.role == Role::Z) offZ = off;
            if ((p.role == Role::X || p.role == Role::Y || p.role == Role::Z) && p.type != Type::Float32)
                xyzFloat = false;
            off += typeSize(p.type);
        }
        // The most common layout by far: float x, y, z next to each other.
        const bool packedFloat = !Swap && xyzFloat && offY == offX + 4 && offZ == offX + 8;
        const bool onlyXyz = fields.size() == 3;
        double vals[kRoles] = {};
        for (std::uint64_t rec = 0; rec < e.count; ++rec) {
            const unsigned char* r = base + rec * stride;
            if (packedFloat && onlyXyz) {
                float f[3];
                std::memcpy(f, r + offX, sizeof f);
                if (!std::isfinite(f[0]) || !std::isfinite(f[1]) || !std::isfinite(f[2])) {
                    mRecordStart = r;
                    failRecord("vertex", rec, "non-finite coordinate (NaN or inf)");
                }
                mGeom.positions[rec] = {f[0], f[1], f[2]};
            } else {
                for (const Field& f : fields) vals[f.role] = loadDouble<Swap>(r + f.offset, f.type);
                mRecordStart = r;
                storeVertex(rec, vals);
            }
            if ((rec & (kProgressBatch - 1)) == 0) phase.update(rec);
        }
    }

    /// `property list uchar int vertex_indices` alone, little endian: the layout nearly every
    /// binary mesh PLY uses.
    void decodeFacesUcharInt(const Element& e, quadcrust::detail::ProgressPhase& phase)
    {
        auto& idx = mGeom.faceIndices;
        auto& offs = mGeom.faceOffsets;
        const bool isSigned = e.props[0].type == Type::Int32;
        const unsigned char* p = mPos;
        for (std::uint64_t rec = 0; rec < e.count; ++rec) {
            mRecordStart = p;
            if (p >= mEnd) failTruncated(e, rec);
            const std::size_t n = *p++;
            if (static_cast<std::size_t>(mEnd - p) < 4 * n) failTruncated(e, rec);
            const std::size_t old = idx.size();
            if (old + n > std::numeric_limits<std::uint32_t>::max())
                failRecord("face", rec, "more than 2^32 face corners in total");
            idx.resize(old + n);
            std::uint32_t* out = idx.data() + old;
            std::memcpy(out, p, 4 * n);
            p += 4 * n;
            for (std::size_t k = 0; k < n; ++k) {
                // A negative int32 reinterpreted as uint32 is >= 2^31 > any allowed count here.
                if (out[k] >= mVertexCount) {
                    const std::int64_t v = isSigned ? static_cast<std::int64_t>(static_cast<std::int32_t>(out[k]))
                                                    : static_cast<std::int64_t>(out[k]);
                    checkIndex(Kind::Face, rec, v);
                }
            }
            offs.push_back(static_cast<std::uint32_t>(old + n));
            if ((rec & (kProgressBatch - 1)) == 0) phase.update(rec);
        }
        mPos = p;
    }

    /// Any layout: every read is checked against the end of the buffer.
    template <bool Swap>
    void decodeBinaryGeneric(const Element& e, quadcrust::detail::ProgressPhase& phase)
    {
        double vals[kRoles] = {};
        const unsigned char* p = mPos;
        for (std::uint64_t rec = 0; rec < e.count; ++rec) {
            mRecordStart = p;
            for (const Property& prop : e.props) {
                if (!prop.isList) {
                    const std::size_t sz = typeSize(prop.type);
                    if (static_cast<std::size_t>(mEnd - p) < sz) failTruncated(e, rec);
                    if (prop.role != Role::None) vals[static_cast<int>(prop.role)] = loadDouble<Swap>(p, prop.type);
                    p += sz;
                    continue;
                }
                const std::size_t csz = typeSize(prop.countType);
                if (static_cast<std::size_t>(mEnd - p) < csz) failTruncated(e, rec);
                std::int64_t n = 0;
                loadInt<Swap>(p, prop.countType, n);
                p += csz;
                const std::size_t isz = typeSize(prop.type);
                const std::uint64_t left = static_cast<std::uint64_t>(mEnd - p);
                if (n < 0 || static_cast<std::uint64_t>(n) > left / isz)
                    failRecord(e.name.c_str(), rec,
                               "list '" + prop.name + "' claims " + std::to_string(n) + " items but only " +
                                   std::to_string(left) + " bytes remain (corrupt or truncated)");
                if (prop.role == Role::Indices) {
                    beginList(e.kind, rec, n);
                    for (std::int64_t k = 0; k < n; ++k, p += isz) {
                        std::int64_t v = 0;
                        if (!loadInt<Swap>(p, prop.type, v))
                            failRecord(e.name.c_str(), rec, "vertex index is not a whole number");
                        pushIndex(e.kind, rec, v);
                    }
                } else {
                    p += static_cast<std::size_t>(n) * isz;
                }
            }
            if (e.kind == Kind::Vertex) storeVertex(rec, vals);
            else endRecord(e.kind);
            if ((rec & (kProgressBatch - 1)) == 0) phase.update(rec);
        }
        mPos = p;
    }

    // === Ascii decoding: one record per line

    void decodeAscii(const Element& e, quadcrust::detail::ProgressPhase& phase)
    {
        TextScanner& sc = mScanner;
        mAlphaPresent = false;
        for (const Property& p : e.props)
            if (p.role == Role::Alpha) mAlphaPresent = true;
        if (e.props.empty()) return; // records without properties take no text
        double vals[kRoles] = {};
        for (std::uint64_t rec = 0; rec < e.count; ++rec) {
            sc.skipWhitespace();
            if (sc.atEnd())
                sc.fail("file ends at " + e.name + " " + std::to_string(rec) + " (the header declares " +
                        std::to_string(e.count) + ")");
            for (const Property& prop : e.props) {
                if (!prop.isList) {
                    double v = 0;
                    if (!sc.tryDouble(v)) badAsciiValue(e, rec, prop);
                    if (prop.role != Role::None) vals[static_cast<int>(prop.role)] = v;
                    continue;
                }
                std::int64_t n = 0;
                if (!sc.tryInt(n)) badAsciiValue(e, rec, prop);
                const std::uint64_t left = bytesLeft();
                if (n < 0 || static_cast<std::uint64_t>(n) > left / 2)
                    failRecord(e.name.c_str(), rec,
                               "list '" + prop.name + "' claims " + std::to_string(n) + " items but only " +
                                   std::to_string(left) + " bytes remain");
                if (prop.role == Role::Indices) beginList(e.kind, rec, n);
                for (std::int64_t k = 0; k < n; ++k) {
                    if (prop.role == Role::Indices) {
                        std::int64_t v = 0;
                        if (!sc.tryInt(v)) badAsciiValue(e, rec, prop);
                        pushIndex(e.kind, rec, v);
                    } else {
                        double v = 0;
                        if (!sc.tryDouble(v)) badAsciiValue(e, rec, prop);
                    }
                }
            }
            if (!sc.atLineEnd())
                sc.fail(e.name + " " + std::to_string(rec) + " has more values than its " +
                        std::to_string(e.props.size()) + " properties (found " + quoted(sc.token()) + ")");
            if (e.kind == Kind::Vertex) storeVertex(rec, vals);
            else endRecord(e.kind);
            sc.nextLine();
            if ((rec & (kProgressBatch - 1)) == 0) phase.update(rec);
        }
    }

    [[noreturn]] void badAsciiValue(const Element& e, std::uint64_t rec, const Property& prop)
    {
        TextScanner& sc = mScanner;
        const std::string where = e.name + " " + std::to_string(rec);
        if (sc.atLineEnd()) sc.fail(where + " has too few values (property '" + prop.name + "' missing)");
        const bool wantInt = prop.isList && prop.role == Role::Indices;
        sc.fail(std::string("expected ") + (wantInt ? "an integer" : "a number") + " for property '" +
                prop.name + "' of " + where + ", found " + quoted(sc.token()));
    }

    // === Range grid triangulation

    /// Each 2x2 block of grid cells with corners a=(r,c), b=(r,c+1), d=(r+1,c), e=(r+1,c+1) in a
    /// row-major grid (row r, column c) gives up to two triangles. The cyclic corner order a, d,
    /// e, b is counter-clockwise when the image is viewed with rows running downwards, i.e. as the
    /// scanner saw it; for the Stanford scans this makes the triangles face the scanner (+z).
    /// Four valid samples split along the b-d diagonal into (a, d, b) and (d, e, b); three valid
    /// samples give the one triangle that keeps the same cyclic order.
    void triangulateRangeGrid()
    {
        if (mGrid.empty()) return;
        const auto cols = static_cast<std::uint64_t>(mHeader.numCols);
        const auto rows = static_cast<std::uint64_t>(mHeader.numRows);
        std::uint64_t added = 0;
        auto& g = mGeom;
        const std::uint64_t maxTriangles = 2 * (rows ? rows - 1 : 0) * (cols ? cols - 1 : 0);
        if (g.faceIndices.size() + 3 * maxTriangles > std::numeric_limits<std::uint32_t>::max())
            throw InputError(mPath, "range grid triangulation would exceed 2^32 face corners");
        for (std::uint64_t r = 0; r + 1 < rows; ++r) {
            const std::uint32_t* top = mGrid.data() + r * cols;
            const std::uint32_t* bot = top + cols;
            for (std::uint64_t c = 0; c + 1 < cols; ++c) {
                // Cyclic order around the block.
                const std::uint32_t ring[4] = {top[c], bot[c], bot[c + 1], top[c + 1]};
                const int valid = (ring[0] != kNoSample) + (ring[1] != kNoSample) + (ring[2] != kNoSample) +
                                  (ring[3] != kNoSample);
                if (valid == 4) {
                    g.addTriangle(ring[0], ring[1], ring[3]);
                    g.addTriangle(ring[1], ring[2], ring[3]);
                    added += 2;
                } else if (valid == 3) {
                    std::uint32_t t[3];
                    int n = 0;
                    for (std::uint32_t v : ring)
                        if (v != kNoSample) t[n++] = v;
                    g.addTriangle(t[0], t[1], t[2]);
                    ++added;
                }
            }
        }
        g.report.rangeGridTriangles = added;
    }

    TextScanner mScanner;
    const char* mData;
    std::size_t mSize;
    const std::string& mPath;
    const ReadOptions& mOpts;
    Header mHeader;
    RawGeometry mGeom;
    std::uint64_t mVertexCount = 0;
    bool mAlphaPresent = false;
    Type mTypeOf[kRoles] = {};
    const unsigned char* mPos = nullptr;
    const unsigned char* mEnd = nullptr;
    const unsigned char* mRecordStart = nullptr;
    std::vector<std::uint32_t> mGrid;
};

} // namespace

RawGeometry readPly(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts)
{
    PlyDecoder decoder(data, size, path, opts);
    RawGeometry g = decoder.run();
    g.fileFaces = g.faceCount() - g.report.rangeGridTriangles;
    return g;
}

} // namespace quadcrust::io
