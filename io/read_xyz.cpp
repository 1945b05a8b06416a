// SPDX-License-Identifier: MPL-2.0
/// @file read_xyz.cpp
/// @brief Reader for plain-text point lists: XYZ, PWN, CSV, TXT and PTS.
///
/// One point per line, values separated by blanks and/or one comma (so "x y z", "x,y,z" and
/// "x, y, z" all work). Lines that are blank or start with '#' or '//' are skipped, and a '#'
/// ends the data of a line. Every data line must carry the same number of values:
///   - 3: x y z;
///   - 6 or more: x y z nx ny nz, further columns ignored (PWN and most XYZ exporters);
///   - anything else (1, 2, 4, 5) is refused: a 4th column is intensity in some files and
///     a normal's first component in broken ones, and guessing would be silent corruption.
/// The first non-comment line may be a header of column names (CSV style, e.g. "x,y,z,nx,ny,nz");
/// when it names x, y and z the columns are taken by name (normals from nx/ny/nz or
/// normal_x/normal_y/normal_z), otherwise by position as above.
/// `.pts` files (Leica style) differ: an optional first line holds the point count, and the
/// columns are x y z [intensity] [r g b], i.e. 3, 4, 6 or 7 values, colours as 0..255.
#include "io/read.h"

#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/progress.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

namespace quadcrust::io {

namespace {

constexpr std::size_t kMaxColumns = 64;

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

bool endsWithPts(const std::string& path)
{
    return path.size() >= 4 &&
           detail::toLower(std::string_view(path).substr(path.size() - 4)) == ".pts";
}

/// @brief Splits the text of one line into numbers; knows nothing about what they mean.
class LineParser {
public:
    explicit LineParser(const std::string& path)
        : mPath(path)
    {
    }

    /// @brief Parses [b, e) (one line without its newline) into @p values (kMaxColumns long)
    /// and returns how many there were; throws InputError "line N: ..." on a non-numeric,
    /// non-finite or missing value.
    std::size_t parse(const char* b, const char* e, std::size_t line, double* values)
    {
        std::size_t n = 0;
        const char* p = b;
        for (;;) {
            while (p < e && isBlank(*p)) ++p;
            if (p >= e || *p == '#') break;
            if (n == kMaxColumns)
                fail(line, "more than " + std::to_string(kMaxColumns) + " values");
            const char* numBegin = (*p == '+') ? p + 1 : p;
            double v = 0;
            const auto res = std::from_chars(numBegin, e, v);
            const char* q = res.ptr;
            if (res.ec == std::errc::result_out_of_range) fail(line, "number out of range");
            if (res.ec != std::errc() || (q < e && !isBlank(*q) && *q != ',' && *q != '#')) {
                const char* t = p;
                while (t < e && !isBlank(*t) && *t != ',') ++t;
                fail(line, "'" + printable(std::string_view(p, static_cast<std::size_t>(t - p))) +
                               "' is not a number (value " + std::to_string(n + 1) + ")");
            }
            if (!std::isfinite(v)) fail(line, "non-finite value " + std::to_string(n + 1));
            values[n++] = v;
            p = q;
            while (p < e && isBlank(*p)) ++p;
            if (p < e && *p == ',') {
                ++p;
                while (p < e && isBlank(*p)) ++p;
                if (p >= e || *p == ',' || *p == '#')
                    fail(line, "empty value after a comma (value " + std::to_string(n + 1) + ")");
            }
        }
        return n;
    }

    [[noreturn]] void fail(std::size_t line, const std::string& msg) const
    {
        throw InputError(mPath, "line " + std::to_string(line) + ": " + msg);
    }

    static std::string printable(std::string_view s)
    {
        std::string out(s.substr(0, 32));
        for (char& c : out)
            if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7E)
                c = '?';
        return out;
    }

private:
    const std::string& mPath;
};

/// @brief Column names of a header line, lower-cased and unquoted; empty if it is not a header
/// (a header has only identifier-like names, e.g. "x", "Y", "normal_x", "\"nz\"").
std::vector<std::string> headerNames(const char* b, const char* e)
{
    std::vector<std::string> names;
    const char* p = b;
    while (p < e) {
        while (p < e && (isBlank(*p) || *p == ',')) ++p;
        if (p >= e) break;
        const char* t = p;
        while (t < e && !isBlank(*t) && *t != ',') ++t;
        std::string_view tok(p, static_cast<std::size_t>(t - p));
        if (tok.size() >= 2 && (tok.front() == '"' || tok.front() == '\'') &&
            tok.back() == tok.front())
            tok = tok.substr(1, tok.size() - 2);
        const auto isAlpha = [](char c) {
            return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
        };
        if (tok.empty() || !isAlpha(tok.front())) return {};
        for (char c : tok)
            if (!isAlpha(c) && !(c >= '0' && c <= '9') && c != '.' && c != '-') return {};
        std::string name = detail::toLower(tok);
        // from_chars reads these as numbers: a line of them is (non-finite) data, not names.
        if (name == "nan" || name == "inf" || name == "infinity") return {};
        names.push_back(std::move(name));
        p = t;
    }
    return names;
}

int findColumn(const std::vector<std::string>& names, std::initializer_list<const char*> aliases)
{
    for (std::size_t i = 0; i < names.size(); ++i)
        for (const char* a : aliases)
            if (names[i] == a) return static_cast<int>(i);
    return -1;
}

/// @brief Which value of a line goes where; -1 = absent.
struct ColumnMap {
    std::size_t width = 0; ///< values per line
    int xyz[3] = {0, 1, 2};
    int normal[3] = {-1, -1, -1};
    int color[3] = {-1, -1, -1};
};

} // namespace

RawGeometry readXyz(const char* data, std::size_t size, const std::string& path,
                    const ReadOptions& opts)
{
    RawGeometry geom;
    geom.sourcePath = path;
    geom.report.format = "xyz";
    const bool pts = endsWithPts(path);

    // === Reserve from the line count (a memchr pass is far cheaper than regrowing)
    std::uint64_t lines = 1;
    for (const char* p = data; (p = static_cast<const char*>(std::memchr(
                                    p, '\n', size - static_cast<std::size_t>(p - data))));
         ++p)
        ++lines;
    // A data line takes at least 6 bytes ("0 0 0\n"); a 10^9-line file of blanks must not
    // make us reserve 24 GB.
    const std::uint64_t maxPoints = std::min<std::uint64_t>(lines, size / 6 + 1);
    detail::checkBudget(path, maxPoints * sizeof(geom.positions[0]), opts.memoryBudget);
    geom.positions.reserve(maxPoints);
    // Normals and colours are reserved too once the first data line shows they exist.
    const auto reserveAttributes = [&](const ColumnMap& c) {
        const std::uint64_t each = sizeof(geom.positions[0]) +
                                   (c.normal[0] >= 0 ? sizeof(geom.normals[0]) : 0) +
                                   (c.color[0] >= 0 ? sizeof(geom.colors[0]) : 0);
        detail::checkBudget(path, maxPoints * each, opts.memoryBudget);
        if (c.normal[0] >= 0) geom.normals.reserve(maxPoints);
        if (c.color[0] >= 0) geom.colors.reserve(maxPoints);
    };

    quadcrust::detail::ProgressPhase phase(opts.progress, "read points", size);
    LineParser parser(path);
    std::array<double, kMaxColumns> v{};
    ColumnMap cols;
    bool sawContent = false; // any non-comment line yet (header and count lines only come first)
    bool haveMap = false;
    std::int64_t ptsCount = -1;
    std::size_t ptsCountLine = 0;

    const char* p = data;
    const char* const end = data + size;
    // Spreadsheet exports often begin with a UTF-8 byte order mark.
    if (size >= 3 && std::memcmp(data, "\xEF\xBB\xBF", 3) == 0) p += 3;
    for (std::size_t line = 1; p < end; ++line) {
        const char* nl =
            static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
        const char* e = nl ? nl : end;
        const char* b = p;
        p = nl ? nl + 1 : end;
        if ((line & 0xFFFF) == 0) phase.update(static_cast<std::uint64_t>(b - data));

        while (b < e && isBlank(*b)) ++b;
        if (b >= e || *b == '#' || (e - b >= 2 && b[0] == '/' && b[1] == '/')) continue;

        if (!sawContent) {
            sawContent = true;
            std::vector<std::string> names = headerNames(b, e);
            if (!names.empty()) {
                const int x = findColumn(names, {"x"}), y = findColumn(names, {"y"}),
                          z = findColumn(names, {"z"});
                if (x >= 0 && y >= 0 && z >= 0) {
                    cols.width = names.size();
                    cols.xyz[0] = x, cols.xyz[1] = y, cols.xyz[2] = z;
                    const int nx = findColumn(names, {"nx", "normal_x", "normalx"});
                    const int ny = findColumn(names, {"ny", "normal_y", "normaly"});
                    const int nz = findColumn(names, {"nz", "normal_z", "normalz"});
                    if (nx >= 0 && ny >= 0 && nz >= 0)
                        cols.normal[0] = nx, cols.normal[1] = ny, cols.normal[2] = nz;
                    haveMap = true;
                    reserveAttributes(cols);
                }
                continue; // a header without x/y/z names: columns by position
            }
            if (pts) {
                // Leica PTS: the first line may be the point count alone.
                const std::size_t n = parser.parse(b, e, line, v.data());
                if (n == 1 && v[0] >= 0 && v[0] == std::floor(v[0]) && v[0] < 9.0e15) {
                    ptsCount = static_cast<std::int64_t>(v[0]);
                    ptsCountLine = line;
                    continue;
                }
            }
        }

        const std::size_t n = parser.parse(b, e, line, v.data());
        if (!haveMap) {
            cols.width = n;
            if (pts) {
                if (n != 3 && n != 4 && n != 6 && n != 7) {
                    parser.fail(line, std::to_string(n) +
                                          " values; a PTS line has 3 (x y z), 4 (x y z intensity),"
                                          " 6 (x y z r g b) or 7 (x y z intensity r g b)");
                }
                if (n >= 6) {
                    const int off = (n == 7) ? 4 : 3;
                    cols.color[0] = off, cols.color[1] = off + 1, cols.color[2] = off + 2;
                }
            } else if (n != 3 && n < 6) {
                parser.fail(line, std::to_string(n) +
                                      " values; expected 3 (x y z) or at least 6 (x y z nx ny nz)");
            } else if (n >= 6) {
                cols.normal[0] = 3, cols.normal[1] = 4, cols.normal[2] = 5;
            }
            haveMap = true;
            reserveAttributes(cols);
        } else if (n != cols.width) {
            parser.fail(line, std::to_string(n) + " values, but earlier lines have " +
                                  std::to_string(cols.width));
        }

        geom.positions.push_back({v[cols.xyz[0]], v[cols.xyz[1]], v[cols.xyz[2]]});
        if (cols.normal[0] >= 0) {
            geom.normals.push_back({static_cast<float>(v[cols.normal[0]]),
                                    static_cast<float>(v[cols.normal[1]]),
                                    static_cast<float>(v[cols.normal[2]])});
        }
        if (cols.color[0] >= 0) {
            std::array<std::uint8_t, 4> rgba{0, 0, 0, 255};
            for (int k = 0; k < 3; ++k) {
                const double c = v[cols.color[k]];
                if (!(c >= 0 && c <= 255))
                    parser.fail(line, "colour value " + std::to_string(c) + " outside [0, 255]");
                rgba[k] = static_cast<std::uint8_t>(std::lround(c));
            }
            geom.colors.push_back(rgba);
        }
    }

    if (ptsCount >= 0 && static_cast<std::uint64_t>(ptsCount) != geom.positions.size()) {
        throw InputError(path, "line " + std::to_string(ptsCountLine) + ": point count " +
                                   std::to_string(ptsCount) + " but the file has " +
                                   std::to_string(geom.positions.size()) + " points");
    }
    return geom;
}

} // namespace quadcrust::io
