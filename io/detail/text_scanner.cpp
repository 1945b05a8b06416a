// SPDX-License-Identifier: MPL-2.0
/// @file text_scanner.cpp
/// @brief Shared validation helpers of the readers.
#include "io/detail/text_scanner.h"

#include <cctype>

namespace quadcrust::io::detail {

std::string toLower(std::string_view s)
{
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

std::string showToken(std::string_view tok)
{
    std::string out;
    for (std::size_t i = 0; i < tok.size() && i < 24; ++i) {
        const auto c = static_cast<unsigned char>(tok[i]);
        if (c < 0x20 || c >= 0x7f) {
            static const char* hex = "0123456789abcdef";
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        } else {
            out += static_cast<char>(c);
        }
    }
    if (tok.size() > 24) out += "...";
    return out.empty() ? std::string("end of line") : out;
}

void checkClaimedCount(const std::string& path, const char* what, std::uint64_t count,
                       std::uint64_t minBytesEach, std::uint64_t bytesLeft)
{
    if (minBytesEach == 0) minBytesEach = 1;
    if (count > bytesLeft / minBytesEach) {
        throw InputError(path, "header claims " + std::to_string(count) + " " + what +
                                   " but only " + std::to_string(bytesLeft) +
                                   " bytes of data follow (truncated or corrupt header)");
    }
}

void checkBudget(const std::string& path, std::uint64_t bytes, std::size_t budget)
{
    if (budget != 0 && bytes > budget) {
        throw InputError(path, "decoding needs about " + std::to_string(bytes >> 20) +
                                   " MiB, more than the memory budget of " +
                                   std::to_string(budget >> 20) + " MiB");
    }
}

} // namespace quadcrust::io::detail
