// SPDX-License-Identifier: MPL-2.0
/// @file write_table.cpp
/// @brief CSV and plain-text number writers (per-vertex distances, parameters, ...), atomic.
///
/// Values use std::to_chars' shortest round-trip form, so parsing the text gives back exactly
/// the written doubles; infinities (unreached vertices) are written `inf` / `-inf` and NaN as
/// `nan`, which std::from_chars, strtod, numpy and pandas all read back.
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/write.h"

#include <charconv>
#include <cmath>
#include <string>

namespace quadcrust::io {
namespace {

constexpr std::size_t kFlush = 1 << 20;

void appendValue(std::string& out, double v)
{
    if (std::isnan(v)) {
        out += "nan"; // to_chars would keep the sign bit ("-nan"), which means nothing here
        return;
    }
    char tmp[32];
    const auto res = std::to_chars(tmp, tmp + sizeof(tmp), v);
    out.append(tmp, res.ptr);
}

/// @brief A header field, quoted (RFC 4180) only when it holds a separator, quote or newline.
void appendField(std::string& out, const std::string& field)
{
    if (field.find_first_of(",\"\r\n") == std::string::npos) {
        out += field;
        return;
    }
    out += '"';
    for (const char c : field) {
        if (c == '"') out += '"';
        out += c;
    }
    out += '"';
}

} // namespace

void writeCsv(const std::string& path, const std::vector<std::string>& header,
              const std::vector<std::vector<double>>& columns)
{
    if (header.size() != columns.size())
        throw InputError(path, "write_csv: " + std::to_string(header.size()) + " header names for " +
                                   std::to_string(columns.size()) + " columns");
    const std::size_t rows = columns.empty() ? 0 : columns.front().size();
    for (std::size_t c = 0; c < columns.size(); ++c)
        if (columns[c].size() != rows)
            throw InputError(path, "write_csv: column '" + header[c] + "' has " + std::to_string(columns[c].size()) +
                                       " values, column '" + header[0] + "' has " + std::to_string(rows));

    detail::AtomicFile file(path);
    std::string out;
    out.reserve(kFlush + 1024);
    for (std::size_t c = 0; c < header.size(); ++c) {
        if (c) out += ',';
        appendField(out, header[c]);
    }
    out += '\n';
    for (std::size_t r = 0; r < rows; ++r) {
        for (std::size_t c = 0; c < columns.size(); ++c) {
            if (c) out += ',';
            appendValue(out, columns[c][r]);
        }
        out += '\n';
        if (out.size() >= kFlush) {
            file.write(out);
            out.clear();
        }
    }
    file.write(out);
    file.commit();
}

void writeTxt(const std::string& path, const std::vector<double>& values)
{
    detail::AtomicFile file(path);
    std::string out;
    out.reserve(kFlush + 64);
    for (const double v : values) {
        appendValue(out, v);
        out += '\n';
        if (out.size() >= kFlush) {
            file.write(out);
            out.clear();
        }
    }
    file.write(out);
    file.commit();
}

} // namespace quadcrust::io
