// SPDX-License-Identifier: MPL-2.0
/// @file errors.h
/// @brief Exception types shared by every quadcrust layer.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace quadcrust {

/// @brief Bad input: a file that cannot be read or parsed, or a value outside its domain.
/// The CLI turns it into `quadcrust: error: <file>: <detail>` and exit code 3.
class InputError : public std::runtime_error {
public:
    /// @param file   the offending file (may be empty when no file is involved)
    /// @param detail what is wrong and where, e.g. "line 12: face index 40 out of range [1, 8]"
    InputError(std::string file, std::string detail)
        : std::runtime_error(file.empty() ? detail : file + ": " + detail)
        , mFile(std::move(file))
        , mDetail(std::move(detail))
    {}
    const std::string& file() const { return mFile; }
    const std::string& detail() const { return mDetail; }

private:
    std::string mFile;
    std::string mDetail;
};

/// @brief A failure while computing or writing results (exit code 1 in the CLI).
class RuntimeError : public std::runtime_error {
public:
    RuntimeError(std::string file, std::string detail)
        : std::runtime_error(file.empty() ? detail : file + ": " + detail)
        , mFile(std::move(file))
        , mDetail(std::move(detail))
    {}
    const std::string& file() const { return mFile; }
    const std::string& detail() const { return mDetail; }

private:
    std::string mFile;
    std::string mDetail;
};

/// @brief A memory budget (`--memory-budget`) that a computation cannot meet, thrown from an
/// estimate before its large allocations. The CLI turns it into a usage error naming the option.
class MemoryBudgetError : public std::runtime_error {
public:
    MemoryBudgetError(const std::string& what, std::uint64_t needed) : std::runtime_error(what), mNeeded(needed) {}
    /// @brief The estimated peak (bytes): the budget the computation needs.
    std::uint64_t needed() const { return mNeeded; }

private:
    std::uint64_t mNeeded;
};

} // namespace quadcrust
