// SPDX-License-Identifier: MPL-2.0
/// @file memory_budget.cpp
/// @brief Memory sizes for `--memory-budget` (see memory_budget.h).
#include "tools/memory_budget.h"

#include "io/errors.h"

#include <CLI/CLI.hpp>

#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <unistd.h>

namespace quadcrust::tools {

std::uint64_t parseMemorySize(const std::string& text)
{
    auto fail = [&text](const std::string& why) {
        throw std::invalid_argument("expected a size such as 512M, 4G, 1.5G or a number of bytes, got '" +
                                    text + "' (" + why + ")");
    };
    // === Number: digits with at most one decimal point; no sign, no exponent.
    std::size_t i = 0, digits = 0;
    bool point = false;
    for (; i < text.size(); ++i) {
        const char c = text[i];
        if (std::isdigit(static_cast<unsigned char>(c))) {
            ++digits;
        } else if (c == '.' && !point) {
            point = true;
        } else {
            break;
        }
    }
    if (digits == 0) fail("no number");
    const double value = std::strtod(text.substr(0, i).c_str(), nullptr);

    // === Unit: K, M, G, T (binary), optionally followed by B or iB; or nothing / B = bytes.
    std::string unit = text.substr(i);
    for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
    int shift = -1;
    if (unit.empty() || unit == "B") {
        shift = 0;
    } else {
        const char* units = "KMGT";
        for (int k = 0; k < 4; ++k)
            if (unit[0] == units[k]) shift = 10 * (k + 1);
        const std::string rest = unit.substr(1);
        if (shift < 0 || !(rest.empty() || rest == "B" || rest == "IB")) fail("unknown unit '" + text.substr(i) + "'");
    }
    if (shift == 0 && point) fail("a number of bytes must be whole");
    const double bytes = std::ldexp(value, shift);
    if (!(bytes >= 1)) fail("must be at least 1 byte");
    if (!(bytes <= std::ldexp(1.0, 62))) fail("more than 4 EiB");
    return std::uint64_t(bytes);
}

std::string formatMemorySize(std::uint64_t bytes)
{
    static const char units[] = {'K', 'M', 'G', 'T'};
    int k = -1;
    double v = double(bytes);
    while (k < 3 && v >= 1024) {
        v /= 1024;
        ++k;
    }
    if (k < 0) return std::to_string(bytes);
    // Round up to one decimal (so that the printed size is enough), drop ".0".
    const double up = std::ceil(v * 10 - 1e-9) / 10;
    char buf[32];
    if (up == std::floor(up)) std::snprintf(buf, sizeof buf, "%.0f%c", up, units[k]);
    else std::snprintf(buf, sizeof buf, "%.1f%c", up, units[k]);
    return buf;
}

std::uint64_t physicalMemoryBytes()
{
    const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? std::uint64_t(pages) * std::uint64_t(size) : 0;
}

RunBudget runBudget(const std::string& option)
{
    RunBudget b;
    b.option = option;
    if (option.empty()) {
        b.bytes = physicalMemoryBytes();
        return b;
    }
    try {
        b.bytes = parseMemorySize(option);
    } catch (const std::invalid_argument& e) {
        throw CLI::ValidationError("--memory-budget", e.what());
    }
    return b;
}

void refuseOverBudget(const RunBudget& budget, const std::string& file, const std::string& command,
                      const std::string& need)
{
    if (budget.option.empty())
        throw RuntimeError(file, command + ": " + need + "; this machine has " + formatMemorySize(budget.bytes) +
                                     " (--memory-budget overrides)");
    throw CLI::ValidationError("--memory-budget", budget.option + " is too small for " + file + ": " + need);
}

std::uint64_t residentMemoryBytes()
{
    // /proc/self/statm: total program size, then resident pages.
    std::FILE* f = std::fopen("/proc/self/statm", "r");
    if (!f) return 0;
    unsigned long long total = 0, resident = 0;
    const bool ok = std::fscanf(f, "%llu %llu", &total, &resident) == 2;
    std::fclose(f);
    const long size = sysconf(_SC_PAGE_SIZE);
    return ok && size > 0 ? std::uint64_t(resident) * std::uint64_t(size) : 0;
}

} // namespace quadcrust::tools
