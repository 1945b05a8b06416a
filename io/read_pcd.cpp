// SPDX-License-Identifier: MPL-2.0
/// @file read_pcd.cpp
/// @brief PCD (Point Cloud Library) reader: our own header validation, PCL for the data.
///
/// PCL decodes all three encodings (ascii, binary, binary_compressed/LZF), but it trusts the
/// header: POINTS is turned into an allocation before any data is looked at, sizes stored in a
/// compressed block are used as given, and a malformed ASCII line quietly becomes a zero point.
/// So the header is parsed and checked here first (counts consistent, sizes bounded by the file),
/// and PCL is handed only a canonical header we wrote from the checked values plus data whose
/// extent we verified; ASCII bodies are also checked line by line. PCL errors then become
/// InputError, and its console output is silenced while it runs.
#include "io/read.h"

#include "io/detail/file_buffer.h"
#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/progress.h"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <istream>
#include <limits>
#include <sstream>
#include <streambuf>
#include <string>
#include <string_view>
#include <vector>

namespace quadcrust::io {

namespace {

constexpr std::size_t kMaxHeaderBytes = 1 << 20;
constexpr std::size_t kMaxFields = 1024;
constexpr std::uint64_t kMaxFieldCount = 1 << 20;
constexpr std::uint64_t kMaxPointStep = 1 << 24;
/// LZF emits at least 3 bytes per back-reference of at most 264 bytes, so no valid block
/// expands more than 88 times; a larger claimed ratio means a corrupt size word.
constexpr std::uint64_t kMaxLzfRatio = 88;

enum class PcdData { Ascii, Binary, BinaryCompressed };

struct PcdField {
    std::string name;
    int size = 4;
    char type = 'F';
    std::uint64_t count = 1;
};

struct PcdHeader {
    std::vector<PcdField> fields;
    std::uint64_t width = 0;
    std::uint64_t height = 0;
    std::uint64_t points = 0;
    PcdData data = PcdData::Ascii;
    std::size_t dataOffset = 0; ///< first byte after the DATA line
    std::size_t dataLine = 0;   ///< line number of the DATA line
    std::uint64_t pointStep = 0;
};

const char* dataName(PcdData d)
{
    switch (d) {
    case PcdData::Ascii: return "ascii";
    case PcdData::Binary: return "binary";
    case PcdData::BinaryCompressed: return "binary_compressed";
    }
    return "ascii";
}

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::vector<std::string_view> splitBlanks(std::string_view s)
{
    std::vector<std::string_view> out;
    std::size_t i = 0;
    while (i < s.size()) {
        while (i < s.size() && isBlank(s[i])) ++i;
        const std::size_t b = i;
        while (i < s.size() && !isBlank(s[i])) ++i;
        if (i > b) out.push_back(s.substr(b, i - b));
    }
    return out;
}

bool parseUnsigned(std::string_view tok, std::uint64_t& v)
{
    const auto res = std::from_chars(tok.data(), tok.data() + tok.size(), v);
    return res.ec == std::errc() && res.ptr == tok.data() + tok.size();
}

bool parseNumber(std::string_view tok, double& v)
{
    const char* b = tok.data();
    const char* e = b + tok.size();
    if (b < e && *b == '+') ++b;
    const auto res = std::from_chars(b, e, v);
    // Out-of-range values (1e999) are numbers too: PCL turns them into inf, which the
    // coordinate check below then reports.
    return (res.ec == std::errc() || res.ec == std::errc::result_out_of_range) && res.ptr == e;
}

std::string printable(std::string_view s)
{
    std::string out(s.substr(0, 40));
    for (char& c : out)
        if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E) c = '?';
    return out;
}

// === Header

/// @brief Parses and checks the text header; throws InputError "line N: ..." on anything off.
PcdHeader parseHeader(const char* data, std::size_t size, const std::string& path,
                      const ReadOptions& opts)
{
    PcdHeader h;
    bool haveFields = false, haveSize = false, haveType = false, haveCount = false;
    bool haveWidth = false, haveHeight = false, havePoints = false, haveData = false;
    bool haveViewpoint = false, haveVersion = false;
    std::size_t line = 0;
    std::size_t pos = 0;
    const auto fail = [&](const std::string& msg) -> void {
        throw InputError(path, "line " + std::to_string(line) + ": " + msg);
    };

    while (!haveData) {
        ++line;
        if (pos >= size) {
            throw InputError(path, "PCD header ends (line " + std::to_string(line - 1) +
                                       ") without a DATA line");
        }
        if (pos >= kMaxHeaderBytes) {
            throw InputError(path, "no DATA line in the first " +
                                       std::to_string(kMaxHeaderBytes >> 10) +
                                       " KiB of the PCD header");
        }
        const char* b = data + pos;
        const char* nl = static_cast<const char*>(std::memchr(b, '\n', size - pos));
        const std::size_t len = nl ? static_cast<std::size_t>(nl - b) : size - pos;
        pos += len + (nl ? 1 : 0);
        const std::string_view text(b, len);
        for (char c : text) {
            const auto u = static_cast<unsigned char>(c);
            if ((u < 0x20 && c != '\t' && c != '\r') || u == 0x7F)
                fail("binary bytes in the PCD header (corrupt file, or not a PCD file)");
        }
        const std::vector<std::string_view> tok = splitBlanks(text);
        if (tok.empty() || tok[0][0] == '#') continue;
        const std::string_view key = tok[0];
        const std::size_t nvals = tok.size() - 1;
        const auto once = [&](bool& seen) {
            if (seen) fail("duplicate " + std::string(key) + " line");
            seen = true;
        };
        const auto needFields = [&]() {
            if (!haveFields) fail(std::string(key) + " before FIELDS");
            if (nvals != h.fields.size()) {
                fail(std::string(key) + " has " + std::to_string(nvals) +
                     " entries but FIELDS has " + std::to_string(h.fields.size()));
            }
        };
        const auto single = [&](std::uint64_t& v) {
            if (nvals != 1 || !parseUnsigned(tok[1], v) ||
                v > std::numeric_limits<std::uint32_t>::max()) {
                std::string found;
                for (std::size_t i = 1; i < tok.size(); ++i)
                    found += (i > 1 ? " " : "") + std::string(tok[i]);
                fail(std::string(key) + " needs one integer in [0, 2^32), found '" +
                     printable(found) + "'");
            }
        };

        if (key == "VERSION") {
            once(haveVersion);
        } else if (key == "FIELDS" || key == "COLUMNS") {
            once(haveFields);
            if (nvals == 0) fail("FIELDS lists no fields");
            if (nvals > kMaxFields) fail("more than " + std::to_string(kMaxFields) + " fields");
            for (std::size_t i = 1; i < tok.size(); ++i) {
                PcdField f;
                f.name = std::string(tok[i]);
                for (const PcdField& g : h.fields)
                    if (g.name == f.name && f.name != "_")
                        fail("field '" + printable(f.name) + "' listed twice");
                h.fields.push_back(f);
            }
        } else if (key == "SIZE") {
            once(haveSize);
            needFields();
            for (std::size_t i = 0; i < nvals; ++i) {
                std::uint64_t s = 0;
                if (!parseUnsigned(tok[i + 1], s) || (s != 1 && s != 2 && s != 4 && s != 8))
                    fail("SIZE of field '" + printable(h.fields[i].name) +
                         "' must be 1, 2, 4 or 8, found '" + printable(tok[i + 1]) + "'");
                h.fields[i].size = static_cast<int>(s);
            }
        } else if (key == "TYPE") {
            once(haveType);
            if (!haveSize) fail("TYPE before SIZE");
            needFields();
            for (std::size_t i = 0; i < nvals; ++i) {
                const std::string_view t = tok[i + 1];
                const char c =
                    (t.size() == 1)
                        ? static_cast<char>(std::toupper(static_cast<unsigned char>(t[0])))
                        : '?';
                const int s = h.fields[i].size;
                const bool ok = (c == 'F' && (s == 4 || s == 8)) || c == 'I' || c == 'U';
                if (!ok) {
                    fail("TYPE '" + printable(t) + "' with SIZE " + std::to_string(s) +
                         " of field '" + printable(h.fields[i].name) +
                         "' (expected F with 4/8, or I/U)");
                }
                h.fields[i].type = c;
            }
        } else if (key == "COUNT") {
            once(haveCount);
            if (!haveType) fail("COUNT before TYPE");
            needFields();
            for (std::size_t i = 0; i < nvals; ++i) {
                std::uint64_t n = 0;
                if (!parseUnsigned(tok[i + 1], n) || n < 1 || n > kMaxFieldCount)
                    fail("COUNT of field '" + printable(h.fields[i].name) + "' must be in [1, " +
                         std::to_string(kMaxFieldCount) + "], found '" + printable(tok[i + 1]) +
                         "'");
                h.fields[i].count = n;
            }
        } else if (key == "WIDTH") {
            once(haveWidth);
            single(h.width);
        } else if (key == "HEIGHT") {
            once(haveHeight);
            single(h.height);
        } else if (key == "VIEWPOINT") {
            once(haveViewpoint);
            double v = 0;
            bool ok = nvals == 7;
            for (std::size_t i = 1; ok && i < tok.size(); ++i)
                ok = parseNumber(tok[i], v) && std::isfinite(v);
            if (!ok) fail("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
        } else if (key == "POINTS") {
            once(havePoints);
            single(h.points);
        } else if (key == "DATA") {
            once(haveData);
            if (nvals != 1) fail("DATA needs one of ascii, binary, binary_compressed");
            if (tok[1] == "ascii")
                h.data = PcdData::Ascii;
            else if (tok[1] == "binary")
                h.data = PcdData::Binary;
            else if (tok[1] == "binary_compressed")
                h.data = PcdData::BinaryCompressed;
            else
                fail("unknown DATA encoding '" + printable(tok[1]) +
                     "' (expected ascii, binary or binary_compressed)");
            h.dataOffset = pos;
            h.dataLine = line;
        } else {
            fail("unknown PCD header keyword '" + printable(key) + "'");
        }
    }

    // === Consistency of the whole header
    const auto missing = [&](bool have, const char* what) {
        if (!have) throw InputError(path, std::string("PCD header has no ") + what + " line");
    };
    missing(haveFields, "FIELDS");
    missing(haveSize, "SIZE");
    missing(haveType, "TYPE");
    missing(haveWidth, "WIDTH");
    missing(haveHeight, "HEIGHT");
    missing(havePoints, "POINTS");
    if (h.width * h.height != h.points) {
        throw InputError(path, "PCD header: POINTS " + std::to_string(h.points) + " != WIDTH " +
                                   std::to_string(h.width) + " x HEIGHT " +
                                   std::to_string(h.height));
    }
    for (const char* axis : {"x", "y", "z"}) {
        bool found = false;
        for (const PcdField& f : h.fields) {
            if (f.name != axis) continue;
            if (f.count != 1)
                throw InputError(path, std::string("PCD field '") + axis + "' has COUNT " +
                                           std::to_string(f.count) + ", expected 1");
            found = true;
        }
        if (!found)
            throw InputError(path, std::string("PCD header has no '") + axis +
                                       "' field (FIELDS must include x y z)");
    }
    for (const PcdField& f : h.fields) {
        h.pointStep += static_cast<std::uint64_t>(f.size) * f.count;
        if (h.pointStep > kMaxPointStep)
            throw InputError(path, "PCD records of more than " + std::to_string(kMaxPointStep) +
                                       " bytes");
        if ((f.name == "rgb" || f.name == "rgba") && (f.size != 4 || f.count != 1))
            throw InputError(path, "PCD field '" + f.name + "' must be one 4-byte value");
        if (f.name == "_" && h.data == PcdData::BinaryCompressed)
            throw InputError(path, "padding field '_' in binary_compressed data is not supported");
    }

    // === The data must be able to hold POINTS records (before anything is allocated)
    const std::uint64_t left = size - h.dataOffset;
    const std::uint64_t bytes = h.points * h.pointStep; // < 2^32 * 2^24: no overflow
    switch (h.data) {
    case PcdData::Ascii: {
        std::uint64_t values = 0;
        for (const PcdField& f : h.fields) values += f.count;
        // Each value takes at least one digit and one separator.
        detail::checkClaimedCount(path, "points", h.points, 2 * values, left + 1);
        break;
    }
    case PcdData::Binary:
        if (bytes > left) {
            throw InputError(path, "PCD header claims " + std::to_string(h.points) + " points of " +
                                       std::to_string(h.pointStep) + " bytes (" +
                                       std::to_string(bytes) + " bytes) but only " +
                                       std::to_string(left) +
                                       " bytes of binary data follow (truncated file?)");
        }
        break;
    case PcdData::BinaryCompressed: {
        if (left < 8) {
            throw InputError(path, "binary_compressed data is truncated: " + std::to_string(left) +
                                       " bytes after the header, need at least 8");
        }
        const auto* p = reinterpret_cast<const unsigned char*>(data + h.dataOffset);
        const auto le32 = [](const unsigned char* q) {
            return static_cast<std::uint64_t>(q[0]) | (static_cast<std::uint64_t>(q[1]) << 8) |
                   (static_cast<std::uint64_t>(q[2]) << 16) |
                   (static_cast<std::uint64_t>(q[3]) << 24);
        };
        const std::uint64_t compressed = le32(p);
        const std::uint64_t uncompressed = le32(p + 4);
        if (compressed > left - 8) {
            throw InputError(path, "binary_compressed block claims " + std::to_string(compressed) +
                                       " compressed bytes but only " + std::to_string(left - 8) +
                                       " follow (truncated file?)");
        }
        if (uncompressed != bytes) {
            throw InputError(path, "binary_compressed block says " + std::to_string(uncompressed) +
                                       " uncompressed bytes but POINTS x record size is " +
                                       std::to_string(bytes));
        }
        if (bytes > kMaxLzfRatio * compressed + 16) {
            throw InputError(path, "binary_compressed block: " + std::to_string(compressed) +
                                       " compressed bytes cannot expand to " +
                                       std::to_string(bytes) + " (corrupt size words)");
        }
        break;
    }
    }
    // PCL holds the decoded records (and, compressed, a second copy while unpacking); we then
    // build positions, normals and colours.
    detail::checkBudget(path, 2 * bytes + h.points * (24 + 12 + 4), opts.memoryBudget);
    return h;
}

/// @brief Checks an ASCII body: exactly POINTS lines of the right number of numeric tokens.
/// PCL would skip a short line but still count it as a point (leaving zeros), and turn a
/// non-numeric token into 0.
void checkAsciiBody(const char* data, std::size_t size, const PcdHeader& h, const std::string& path)
{
    std::size_t values = 0;
    for (const PcdField& f : h.fields) values += static_cast<std::size_t>(f.count);
    std::size_t line = h.dataLine;
    std::uint64_t seen = 0;
    std::size_t pos = h.dataOffset;
    while (pos < size) {
        ++line;
        const char* b = data + pos;
        const char* nl = static_cast<const char*>(std::memchr(b, '\n', size - pos));
        const std::size_t len = nl ? static_cast<std::size_t>(nl - b) : size - pos;
        pos += len + (nl ? 1 : 0);
        if (len == 0) continue; // PCL skips empty lines too
        const std::string_view text(b, len);
        std::size_t n = 0;
        std::size_t i = 0;
        while (i < len) {
            while (i < len && isBlank(text[i])) ++i;
            const std::size_t t = i;
            while (i < len && !isBlank(text[i])) ++i;
            if (i == t) break;
            const std::string_view tok = text.substr(t, i - t);
            double v = 0;
            if (!parseNumber(tok, v)) {
                throw InputError(path, "line " + std::to_string(line) + ": '" + printable(tok) +
                                           "' is not a number");
            }
            ++n;
        }
        if (n == 0 && seen == h.points) continue; // trailing blanks after the last point
        if (seen == h.points) {
            throw InputError(path, "line " + std::to_string(line) +
                                       ": more data lines than POINTS " + std::to_string(h.points));
        }
        if (n != values) {
            throw InputError(path, "line " + std::to_string(line) + ": " + std::to_string(n) +
                                       " values, but the fields need " + std::to_string(values));
        }
        ++seen;
    }
    if (seen != h.points) {
        throw InputError(path, "PCD data has " + std::to_string(seen) + " points but POINTS says " +
                                   std::to_string(h.points) + " (truncated file?)");
    }
}

/// @brief The header PCL gets: only the checked values, in the order PCL needs them.
std::string canonicalHeader(const PcdHeader& h)
{
    std::ostringstream s;
    s << "VERSION 0.7\nFIELDS";
    for (const PcdField& f : h.fields) s << ' ' << f.name;
    s << "\nSIZE";
    for (const PcdField& f : h.fields) s << ' ' << f.size;
    s << "\nTYPE";
    for (const PcdField& f : h.fields) s << ' ' << f.type;
    s << "\nCOUNT";
    for (const PcdField& f : h.fields) s << ' ' << f.count;
    s << "\nWIDTH " << h.width << "\nHEIGHT " << h.height << "\nPOINTS " << h.points << "\nDATA "
      << dataName(h.data) << '\n';
    return s.str();
}

/// @brief Read-only std::streambuf over the mapped file, so PCL's ASCII reader needs no copy.
class MemoryStreamBuf : public std::streambuf {
public:
    MemoryStreamBuf(const char* b, const char* e)
    {
        char* p = const_cast<char*>(b); // never written: the get area is read-only in use
        setg(p, p, const_cast<char*>(e));
    }
};

/// @brief Silences PCL's console while alive and restores the previous level. The level is
/// process-wide: readers running in parallel threads may restore it in either order.
class QuietPcl {
public:
    QuietPcl()
        : mLevel(pcl::console::getVerbosityLevel())
    {
        pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    }
    ~QuietPcl() { pcl::console::setVerbosityLevel(mLevel); }
    QuietPcl(const QuietPcl&) = delete;
    QuietPcl& operator=(const QuietPcl&) = delete;

private:
    pcl::console::VERBOSITY_LEVEL mLevel;
};

double loadValue(const std::uint8_t* p, std::uint8_t datatype)
{
    switch (datatype) {
    case pcl::PCLPointField::INT8: {
        std::int8_t v;
        std::memcpy(&v, p, 1);
        return v;
    }
    case pcl::PCLPointField::UINT8: {
        std::uint8_t v;
        std::memcpy(&v, p, 1);
        return v;
    }
    case pcl::PCLPointField::INT16: {
        std::int16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    case pcl::PCLPointField::UINT16: {
        std::uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
    }
    case pcl::PCLPointField::INT32: {
        std::int32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    case pcl::PCLPointField::UINT32: {
        std::uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
    }
    case pcl::PCLPointField::INT64: {
        std::int64_t v;
        std::memcpy(&v, p, 8);
        return static_cast<double>(v);
    }
    case pcl::PCLPointField::UINT64: {
        std::uint64_t v;
        std::memcpy(&v, p, 8);
        return static_cast<double>(v);
    }
    case pcl::PCLPointField::FLOAT32: {
        float v;
        std::memcpy(&v, p, 4);
        return v;
    }
    case pcl::PCLPointField::FLOAT64: {
        double v;
        std::memcpy(&v, p, 8);
        return v;
    }
    default: return std::numeric_limits<double>::quiet_NaN();
    }
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& cloud, const char* name)
{
    for (const pcl::PCLPointField& f : cloud.fields)
        if (f.name == name) return &f;
    return nullptr;
}

} // namespace

RawGeometry readPcd(const std::string& path, const ReadOptions& opts)
{
    detail::FileBuffer file(path);
    if (file.size() == 0) throw InputError(path, "file is empty");
    const PcdHeader h = parseHeader(file.data(), file.size(), path, opts);
    if (h.data == PcdData::Ascii) checkAsciiBody(file.data(), file.size(), h, path);

    quadcrust::detail::ProgressPhase phase(opts.progress, "read PCD", h.points);

    // === Decode through PCL
    pcl::PCLPointCloud2 cloud;
    {
        QuietPcl quiet;
        pcl::PCDReader reader;
        Eigen::Vector4f origin;
        Eigen::Quaternionf orientation;
        int version = 0;
        int dataType = 0;
        unsigned int dataIdx = 0;
        try {
            std::istringstream header(canonicalHeader(h));
            if (reader.readHeader(header, cloud, origin, orientation, version, dataType, dataIdx) <
                0)
                throw InputError(path, "PCL could not parse the PCD header");
            int rc = 0;
            if (h.data == PcdData::Ascii) {
                MemoryStreamBuf buf(file.data() + h.dataOffset, file.data() + file.size());
                std::istream body(&buf);
                rc = reader.readBodyASCII(body, cloud, version);
            } else {
                rc = reader.readBodyBinary(reinterpret_cast<const unsigned char*>(file.data()),
                                           cloud, version, h.data == PcdData::BinaryCompressed,
                                           static_cast<unsigned int>(h.dataOffset));
            }
            if (rc < 0) {
                throw InputError(path, h.data == PcdData::BinaryCompressed
                                           ? "corrupt binary_compressed (LZF) data"
                                           : std::string("PCL could not decode the ") +
                                                 dataName(h.data) + " data");
            }
        } catch (const InputError&) {
            throw;
        } catch (const std::exception& e) {
            throw InputError(path, std::string("PCL failed to read the PCD data: ") + e.what());
        }
    }
    if (cloud.point_step != h.pointStep || cloud.data.size() != h.points * h.pointStep) {
        throw InputError(path, "PCL decoded " + std::to_string(cloud.data.size()) +
                                   " bytes, expected " + std::to_string(h.points * h.pointStep));
    }

    // === Points, normals, colours
    RawGeometry geom;
    geom.sourcePath = path;
    geom.report.format = std::string("pcd-") + dataName(h.data);
    const pcl::PCLPointField* xyz[3] = {findField(cloud, "x"), findField(cloud, "y"),
                                        findField(cloud, "z")};
    const pcl::PCLPointField* nrm[3] = {findField(cloud, "normal_x"), findField(cloud, "normal_y"),
                                        findField(cloud, "normal_z")};
    const bool hasNormals = nrm[0] && nrm[1] && nrm[2];
    const pcl::PCLPointField* rgba = findField(cloud, "rgba");
    const pcl::PCLPointField* rgb = rgba ? nullptr : findField(cloud, "rgb");
    if (!xyz[0] || !xyz[1] || !xyz[2]) throw InputError(path, "PCL lost the x/y/z fields");

    geom.positions.reserve(h.points);
    if (hasNormals) geom.normals.reserve(h.points);
    if (rgba || rgb) geom.colors.reserve(h.points);
    for (std::uint64_t i = 0; i < h.points; ++i) {
        const std::uint8_t* rec = cloud.data.data() + i * h.pointStep;
        std::array<double, 3> p{};
        bool nan = false;
        for (int k = 0; k < 3; ++k) {
            p[k] = loadValue(rec + xyz[k]->offset, xyz[k]->datatype);
            if (std::isnan(p[k])) nan = true;
        }
        if (nan) {
            // Organised clouds mark pixels without a measurement by NaN; they are no points.
            ++geom.report.skippedNaN;
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            if (!std::isfinite(p[k])) {
                throw InputError(path, "point " + std::to_string(i) + ": infinite coordinate");
            }
        }
        geom.positions.push_back(p);
        if (hasNormals) {
            std::array<float, 3> n{};
            bool ok = true;
            for (int k = 0; k < 3; ++k) {
                n[k] = static_cast<float>(loadValue(rec + nrm[k]->offset, nrm[k]->datatype));
                ok = ok && std::isfinite(n[k]);
            }
            // PCL's normal estimation leaves NaN where it had too few neighbours; a zero
            // vector says "no normal" without poisoning arithmetic downstream.
            geom.normals.push_back(ok ? n : std::array<float, 3>{0.f, 0.f, 0.f});
        }
        if (rgba || rgb) {
            // Packed as 0xAARRGGBB in a float or uint32 field; "rgb" leaves alpha undefined.
            std::uint32_t v = 0;
            std::memcpy(&v, rec + (rgba ? rgba : rgb)->offset, 4);
            const auto a = rgba ? static_cast<std::uint8_t>(v >> 24) : std::uint8_t(255);
            geom.colors.push_back({static_cast<std::uint8_t>(v >> 16),
                                   static_cast<std::uint8_t>(v >> 8), static_cast<std::uint8_t>(v),
                                   a});
        }
        if ((i & 0xFFFF) == 0xFFFF) phase.update(i + 1);
    }
    return geom;
}

} // namespace quadcrust::io
