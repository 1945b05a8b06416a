// SPDX-License-Identifier: MPL-2.0
/// @file read_ply.cpp
/// @brief PLY reader (G. Turk, "The PLY polygon file format", Stanford 1994): ascii, binary
/// little and big endian; any element/property order and scalar type; Stanford `range_grid`
/// scans (Turk & Levoy, "Zippered polygon meshes from range images", SIGGRAPH 1994), whose
/// adjacent samples are triangulated.
///
/// The reader works on the mapped buffer in one pass per element. Each element gets a small
/// decoding plan (what every property is for). Binary elements without list properties have a
/// fixed record size, so they are bounds-checked once and decoded with precomputed offsets;
/// the usual `property list uchar int vertex_indices` face layout has its own loop. Everything
/// else goes through a generic loop that checks every read against the end of the buffer.
///
/// Written by hand rather than through the PLY readers of PCL or OpenMesh (both dependencies):
/// they parse through iostreams, report problems by printing instead of naming the record, do
/// not bound header counts before allocating, and do not triangulate range grids.
#include "io/detail/file_buffer.h"
#include "io/detail/large_buffer.h"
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

#if defined(__linux__)
#endif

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
enum class Role : std::uint8_t { None, X, Y, Z, NX, NY, NZ, Red, Green, Blue, Alpha, Indices, Scalar, Count };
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

    // Limits that no real header comes near; they keep binary garbage behind a "ply" line from
    // building huge token lists or millions of declarations.
    constexpr std::size_t kMaxHeaderLine = 1 << 16;
    constexpr std::size_t kMaxDeclarations = 1 << 16;
    std::size_t declarations = 0;

    Header h;
    bool haveFormat = false;
    while (true) {
        sc.nextLine();
        if (sc.atEnd()) throw InputError(path, "header has no 'end_header' line (truncated or not PLY)");
        const std::string_view line = sc.restOfLine();
        if (line.size() > kMaxHeaderLine) sc.fail("header line longer than 64 KiB (not a PLY header?)");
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
        if ((key == "element" || key == "property") && ++declarations > kMaxDeclarations)
            sc.fail("more than 65536 element/property declarations in the header");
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
        const bool looksLikeData = (key[0] >= '0' && key[0] <= '9') || key[0] == '-' || key[0] == '.';
        sc.fail("unknown header keyword " + quoted(key) + (looksLikeData ? " (missing 'end_header'?)" : ""));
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

// The little-endian paths read native bytes (Swap = false).
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "little-endian host expected");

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

    /// @brief Also keep the scalar vertex property @p name (empty: the first one that is not a
    /// position, normal or colour); see readPlyVertexScalar().
    void keepScalar(const std::string& name)
    {
        mWantScalar = true;
        mScalarName = name;
    }
    std::vector<double>& scalar() { return mScalar; }
    const std::string& scalarName() const { return mScalarName; }

    RawGeometry run()
    {
        mHeader = parseHeader(mScanner);
        if (mWantScalar) selectScalar();
        const Header& h = mHeader;
        mPos = reinterpret_cast<const unsigned char*>(h.dataBegin);
        mEnd = reinterpret_cast<const unsigned char*>(mData + mSize);
        const Element& vertices = h.elements[static_cast<std::size_t>(h.vertexElement)];
        mVertexCount = vertices.count;
        if (mVertexCount > std::numeric_limits<std::uint32_t>::max()) {
            checkCount(vertices); // a corrupt count is the likelier story; say so if the data agrees
            throw InputError(mPath, "element vertex count " + std::to_string(mVertexCount) +
                                        " exceeds the 32-bit index range");
        }
        mGeom.sourcePath = mPath;
        mGeom.report.format = h.encoding == Encoding::Ascii      ? "ply-ascii"
                              : h.encoding == Encoding::BinaryLE ? "ply-binary-le"
                                                                 : "ply-binary-be";
        checkMemoryBudget();

        for (const Element& e : h.elements) {
            if (h.encoding != Encoding::Ascii && e.fixedSize) checkFixedSize(e);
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

    void selectScalar()
    {
        Element& v = mHeader.elements[static_cast<std::size_t>(mHeader.vertexElement)];
        Property* found = nullptr;
        std::string names;
        for (Property& p : v.props) {
            names += (names.empty() ? "" : ", ") + p.name;
            if (found) continue;
            if (mScalarName.empty() ? (p.role == Role::None && !p.isList) : p.name == mScalarName) found = &p;
        }
        if (!found && mScalarName.empty())
            throw InputError(mPath, "element vertex has no property besides positions, normals and colours (it has " +
                                        names + ")");
        if (!found) throw InputError(mPath, "element vertex has no property " + quoted(mScalarName) + " (it has " + names + ")");
        if (found->isList) throw InputError(mPath, "vertex property " + quoted(found->name) + " is a list, not a scalar");
        if (found->role == Role::None) found->role = Role::Scalar;
        mScalarRole = static_cast<int>(found->role);
        mScalarName = found->name;
    }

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

    /// Binary records without lists have one size, so a short file names the record it ends in.
    void checkFixedSize(const Element& e)
    {
        const std::uint64_t stride = e.minRecordBytes;
        const std::uint64_t avail = static_cast<std::uint64_t>(mEnd - mPos);
        if (stride == 0 || e.count <= avail / stride) return;
        mRecordStart = mPos + (avail / stride) * stride;
        failTruncated(e, avail / stride);
    }

    /// Estimate of the decoded size from the header counts (faces as triangles), checked before
    /// anything is allocated. Counts are capped by the file size so the sum cannot overflow.
    void checkMemoryBudget() const
    {
        if (mOpts.memoryBudget == 0) return;
        const std::uint64_t cap = mSize + 1;
        std::uint64_t bytes = 0;
        for (const Element& e : mHeader.elements) {
            const std::uint64_t n = std::min<std::uint64_t>(e.count, cap);
            if (e.kind == Kind::Vertex)
                bytes += n * (sizeof(std::array<double, 3>) + (mHeader.hasNormals ? sizeof(std::array<float, 3>) : 0) +
                              (mHeader.hasColors ? 4 : 0));
            else if (e.kind == Kind::Face)
                bytes += n * 16; // offset + three corners
            else if (e.kind == Kind::RangeGrid)
                bytes += n * 4 + 2 * n * 16; // cell table + up to two triangles per cell
        }
        detail::checkBudget(mPath, bytes, mOpts.memoryBudget);
    }

    void prepare(const Element& e)
    {
        if (e.kind == Kind::Vertex) {
            // Records arrive in order, so reserve + push_back: resize() would zero-fill first
            // and touch every output byte twice.
            detail::reserveLarge(mGeom.positions, e.count);
            if (mHeader.hasNormals) detail::reserveLarge(mGeom.normals, e.count);
            if (mHeader.hasColors) detail::reserveLarge(mGeom.colors, e.count);
        } else if (e.kind == Kind::Face) {
            detail::reserveLarge(mGeom.faceOffsets, mGeom.faceOffsets.size() + e.count);
            detail::reserveLarge(mGeom.faceIndices, mGeom.faceIndices.size() +
                                      std::min<std::uint64_t>(3 * e.count, bytesLeft() / 4));
        } else if (e.kind == Kind::RangeGrid) {
            mGrid.assign(e.count, kNoSample);
        }
        for (const Property& p : e.props)
            if (p.role != Role::None && p.role != Role::Indices) mTypeOf[static_cast<std::size_t>(p.role)] = p.type;
    }

    // === Storing one decoded record

    void storeVertex(std::uint64_t rec, const double* vals)
    {
        const double x = vals[static_cast<int>(Role::X)], y = vals[static_cast<int>(Role::Y)],
                     z = vals[static_cast<int>(Role::Z)];
        if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
            failRecord("vertex", rec, "non-finite coordinate (NaN or inf)");
        mGeom.positions.push_back({x, y, z});
        if (mHeader.hasNormals)
            mGeom.normals.push_back({static_cast<float>(vals[static_cast<int>(Role::NX)]),
                                     static_cast<float>(vals[static_cast<int>(Role::NY)]),
                                     static_cast<float>(vals[static_cast<int>(Role::NZ)])});
        if (mHeader.hasColors) storeColor(vals);
        if (mScalarRole >= 0) mScalar.push_back(vals[mScalarRole]);
    }

    void storeColor(const double* vals)
    {
        std::array<std::uint8_t, 4> c{0, 0, 0, 255};
        for (int k = 0; k < 3; ++k) {
            const auto role = static_cast<std::size_t>(Role::Red) + static_cast<std::size_t>(k);
            c[static_cast<std::size_t>(k)] = colorByte(vals[role], mTypeOf[role]);
        }
        if (mAlphaPresent) {
            const auto role = static_cast<std::size_t>(Role::Alpha);
            c[3] = colorByte(vals[role], mTypeOf[role]);
        }
        mGeom.colors.push_back(c);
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
        failRecord(e.name.c_str(), rec,
                   "binary data ends at byte " + std::to_string(mSize) + ", inside this record (record " +
                       std::to_string(rec) + " of " + std::to_string(e.count) +
                       "; truncated file or wrong counts in the header)");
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
        const unsigned char* base = mPos; // checkFixedSize() made sure all records are there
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
        const bool onlyXyz = fields.size() == 3 && mScalarRole < 0;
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
                mGeom.positions.push_back({f[0], f[1], f[2]});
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

        // Hop over the counts first: finds truncation before anything is stored and gives the
        // exact corner total, so the index array is allocated once and never regrown.
        std::uint64_t corners = 0;
        const unsigned char* p = mPos;
        for (std::uint64_t rec = 0; rec < e.count; ++rec) {
            mRecordStart = p;
            if (p >= mEnd) failTruncated(e, rec);
            const std::size_t n = *p++;
            if (static_cast<std::size_t>(mEnd - p) < 4 * n) failTruncated(e, rec);
            p += 4 * n;
            corners += n;
        }
        if (idx.size() + corners > std::numeric_limits<std::uint32_t>::max())
            throw InputError(mPath, "element face has more than 2^32 corners in total");
        detail::checkBudget(mPath, (idx.size() + corners) * 4 + (offs.size() + e.count) * 4, mOpts.memoryBudget);
        detail::reserveLarge(idx, idx.size() + corners);

        p = mPos;
        std::uint32_t item[255];
        for (std::uint64_t rec = 0; rec < e.count; ++rec) {
            const std::size_t n = *p;
            std::memcpy(item, p + 1, 4 * n);
            for (std::size_t k = 0; k < n; ++k) {
                // A negative int32 read as uint32 is >= 2^31, beyond any vertex count allowed here.
                if (item[k] >= mVertexCount) {
                    mRecordStart = p;
                    const std::int64_t v = isSigned ? static_cast<std::int64_t>(static_cast<std::int32_t>(item[k]))
                                                    : static_cast<std::int64_t>(item[k]);
                    checkIndex(Kind::Face, rec, v);
                }
                idx.push_back(item[k]);
            }
            p += 1 + 4 * n;
            offs.push_back(static_cast<std::uint32_t>(idx.size()));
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
                                   std::to_string(left) + " bytes remain (truncated file or corrupt count)");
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
                    if (!(prop.type == Type::Float32 ? tryFloat(v) : sc.tryDouble(v))) badAsciiValue(e, rec, prop);
                    if (prop.role != Role::None) vals[static_cast<int>(prop.role)] = v;
                    continue;
                }
                // An absurd count needs no bound here: every item is a token on this line, so
                // the loop stops at the line end, and indices are stored one by one.
                std::int64_t n = 0;
                if (!sc.tryInt(n)) badAsciiValue(e, rec, prop);
                if (n < 0) sc.fail(e.name + " " + std::to_string(rec) + ": negative list count " + std::to_string(n));
                if (prop.role == Role::Indices) beginList(e.kind, rec, n);
                for (std::int64_t k = 0; k < n; ++k) {
                    bool ok = false;
                    if (prop.role == Role::Indices) {
                        std::int64_t v = 0;
                        ok = sc.tryInt(v);
                        if (ok) pushIndex(e.kind, rec, v);
                    } else {
                        double v = 0;
                        ok = sc.tryDouble(v);
                    }
                    if (!ok && sc.atLineEnd())
                        sc.fail(e.name + " " + std::to_string(rec) + " has too few values (list '" + prop.name +
                                "' declares " + std::to_string(n) + " items, found " + std::to_string(k) + ")");
                    if (!ok) badAsciiValue(e, rec, prop);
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

    /// Like TextScanner::tryDouble, but rounds the decimal once, straight to float: a `float`
    /// property holds the float nearest to its text, which decimal -> double -> float can miss.
    bool tryFloat(double& out)
    {
        TextScanner& sc = mScanner;
        sc.skipBlanks();
        if (sc.atEnd()) return false;
        const char* b = sc.cursor();
        if (*b == '+') ++b;
        float v = 0;
        const auto res = std::from_chars(b, sc.end(), v);
        if (res.ec == std::errc::result_out_of_range) sc.fail("number out of range for a float property");
        if (res.ec != std::errc() || !sc.isDelimiter(res.ptr)) return false;
        sc.seek(res.ptr);
        out = v;
        return true;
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
    /// row-major grid (row r, column c) gives up to two triangles.
    /// Orientation: the cyclic corner order a, b, e, d is counter-clockwise in the (column, row)
    /// plane with rows counted upwards. In the Stanford scans the column follows +x and the row
    /// +y and the scanner looks down -z, so the triangles face the scanner: their normals point
    /// out of the scanned surface (checked against the merged bunny's outward normals).
    /// Four valid samples always split along the b-d diagonal, into (a, b, d) and (b, e, d);
    /// three valid samples give the one triangle that keeps the same cyclic order.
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
            const std::uint32_t* row0 = mGrid.data() + r * cols;
            const std::uint32_t* row1 = row0 + cols;
            for (std::uint64_t c = 0; c + 1 < cols; ++c) {
                // Cyclic order around the block.
                const std::uint32_t ring[4] = {row0[c], row0[c + 1], row1[c + 1], row1[c]}; // a b e d
                const int valid = (ring[0] != kNoSample) + (ring[1] != kNoSample) + (ring[2] != kNoSample) +
                                  (ring[3] != kNoSample);
                if (valid == 4) {
                    g.addTriangle(ring[0], ring[1], ring[3]); // a b d
                    g.addTriangle(ring[1], ring[2], ring[3]); // b e d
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
    bool mWantScalar = false;
    std::string mScalarName;
    int mScalarRole = -1;
    std::vector<double> mScalar;
};

} // namespace

RawGeometry readPly(const char* data, std::size_t size, const std::string& path, const ReadOptions& opts)
{
    PlyDecoder decoder(data, size, path, opts);
    RawGeometry g = decoder.run();
    g.fileFaces = g.faceCount() - g.report.rangeGridTriangles;
    return g;
}

PlyVertexScalar readPlyVertexScalar(const std::string& path, const std::string& name, const ReadOptions& opts)
{
    detail::FileBuffer file(path);
    if (file.size() == 0) throw InputError(path, "file is empty");
    if (file.size() < 4 || std::memcmp(file.data(), "ply", 3) != 0)
        throw InputError(path, "not a PLY file (vertex properties are read from PLY only)");
    PlyDecoder decoder(file.data(), file.size(), path, opts);
    decoder.keepScalar(name);
    PlyVertexScalar out;
    out.geom = decoder.run();
    out.geom.fileFaces = out.geom.faceCount() - out.geom.report.rangeGridTriangles;
    if (out.geom.positions.empty()) throw InputError(path, "no vertices");
    out.geom.sourcePath = path;
    out.name = decoder.scalarName();
    out.values = std::move(decoder.scalar());
    return out;
}

} // namespace quadcrust::io
