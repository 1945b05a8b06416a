// SPDX-License-Identifier: MPL-2.0
/// @file text_scanner.h
/// @brief Line and token scanner shared by the ASCII readers (OBJ, OFF, PLY ascii, STL ascii,
/// XYZ). Parses numbers with std::from_chars on the raw buffer: no locale, no copies.
#pragma once

#include "io/errors.h"

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace quadcrust::io::detail {

/// @brief Cursor over a text buffer that knows the current line number for messages.
class TextScanner {
public:
    TextScanner(const char* data, std::size_t size, const std::string& path)
        : mCur(data), mEnd(data + size), mPath(path)
    {}

    bool atEnd() const { return mCur >= mEnd; }
    std::size_t line() const { return mLine; }
    const char* cursor() const { return mCur; }
    const char* end() const { return mEnd; }
    const std::string& path() const { return mPath; }
    void seek(const char* p) { mCur = p; }

    /// @brief Skips spaces, tabs and carriage returns (and @p extra, e.g. ',') but not newlines.
    void skipBlanks(char extra = ' ')
    {
        while (mCur < mEnd && (*mCur == ' ' || *mCur == '\t' || *mCur == '\r' || *mCur == extra))
            ++mCur;
    }
    /// @brief True at a newline, end of buffer, or (after blanks) nothing else on the line.
    bool atLineEnd(char extra = ' ')
    {
        skipBlanks(extra);
        return mCur >= mEnd || *mCur == '\n';
    }
    /// @brief Moves past the next newline.
    void nextLine()
    {
        while (mCur < mEnd && *mCur != '\n') ++mCur;
        if (mCur < mEnd) {
            ++mCur;
            ++mLine;
        }
    }
    /// @brief The rest of the current line (without the newline and trailing '\r'), not consumed.
    std::string_view restOfLine() const
    {
        const char* e = mCur;
        while (e < mEnd && *e != '\n') ++e;
        const char* b = mCur;
        while (e > b && (e[-1] == '\r' || e[-1] == ' ' || e[-1] == '\t')) --e;
        return std::string_view(b, static_cast<std::size_t>(e - b));
    }
    /// @brief Skips whitespace including newlines (counting them).
    void skipWhitespace()
    {
        while (mCur < mEnd) {
            const char c = *mCur;
            if (c == '\n') ++mLine;
            else if (c != ' ' && c != '\t' && c != '\r' && c != '\f' && c != '\v') break;
            ++mCur;
        }
    }
    /// @brief Next whitespace-delimited token on the current line (empty at line end).
    std::string_view token(char extra = ' ')
    {
        skipBlanks(extra);
        const char* b = mCur;
        while (mCur < mEnd && *mCur != ' ' && *mCur != '\t' && *mCur != '\r' && *mCur != '\n' &&
               *mCur != extra)
            ++mCur;
        return std::string_view(b, static_cast<std::size_t>(mCur - b));
    }

    /// @brief Parses a finite double on the current line; throws naming @p what on failure.
    double readDouble(const char* what, char extra = ' ')
    {
        double v = 0;
        if (!tryDouble(v, extra)) fail(std::string("expected a number for ") + what);
        if (!std::isfinite(v)) fail(std::string("non-finite value for ") + what);
        return v;
    }
    /// @brief Parses a double (possibly inf/nan) at the cursor; false if there is no number.
    bool tryDouble(double& v, char extra = ' ')
    {
        skipBlanks(extra);
        if (mCur >= mEnd) return false;
        const char* b = mCur;
        if (*b == '+') ++b; // from_chars rejects a leading '+'
        auto res = std::from_chars(b, mEnd, v);
        if (res.ec == std::errc::result_out_of_range) {
            fail("number out of range");
        }
        if (res.ec != std::errc() || !isDelimiter(res.ptr, extra)) return false;
        mCur = res.ptr;
        return true;
    }
    /// @brief Parses a signed 64-bit integer; false if there is none.
    bool tryInt(std::int64_t& v, char extra = ' ')
    {
        skipBlanks(extra);
        if (mCur >= mEnd) return false;
        const char* b = mCur;
        if (*b == '+') ++b;
        auto res = std::from_chars(b, mEnd, v);
        if (res.ec != std::errc() || !isDelimiter(res.ptr, extra)) return false;
        mCur = res.ptr;
        return true;
    }
    /// @brief Parses a non-negative integer; throws naming @p what on failure.
    std::uint64_t readCount(const char* what)
    {
        std::int64_t v = 0;
        if (!tryInt(v) || v < 0) fail(std::string("expected a non-negative integer for ") + what);
        return static_cast<std::uint64_t>(v);
    }

    /// @brief Throws InputError "line N: msg".
    [[noreturn]] void fail(const std::string& msg) const
    {
        throw InputError(mPath, "line " + std::to_string(mLine) + ": " + msg);
    }

    /// @brief True if @p p ends a token (whitespace, end, '/', @p extra).
    bool isDelimiter(const char* p, char extra = ' ') const
    {
        return p >= mEnd || *p == ' ' || *p == '\t' || *p == '\r' || *p == '\n' || *p == extra;
    }

private:
    const char* mCur;
    const char* mEnd;
    const std::string& mPath;
    std::size_t mLine = 1;
};

/// @brief A token as error messages show it: at most 24 bytes (then "..."), control and
/// non-ASCII bytes escaped as \xNN, "end of line" when empty.
std::string showToken(std::string_view tok);

/// @brief Lower-cased copy of an ASCII string.
std::string toLower(std::string_view s);

/// @brief Throws if a header claims more elements than the remaining bytes could hold, so that
/// a corrupt count (say 10^12 vertices) fails fast instead of trying to allocate it.
/// @param count          the claimed element count
/// @param minBytesEach   the fewest bytes one element can take in this encoding
/// @param bytesLeft      bytes remaining in the file after the header
void checkClaimedCount(const std::string& path, const char* what, std::uint64_t count,
                       std::uint64_t minBytesEach, std::uint64_t bytesLeft);

/// @brief Throws if @p bytes exceeds a non-zero memory budget.
void checkBudget(const std::string& path, std::uint64_t bytes, std::size_t budget);

} // namespace quadcrust::io::detail
