// SPDX-License-Identifier: MPL-2.0
/// @file memory_budget.h
/// @brief `--memory-budget SIZE`: parsing sizes such as `512M`, `4G`, `1.5G` or plain bytes,
/// and formatting byte counts for messages. Shared by every command that builds a crust.
#pragma once

#include <cstdint>
#include <string>

namespace quadcrust::tools {

/// @brief Parses a memory size: a non-negative decimal number (fractions allowed, e.g. `1.5G`)
/// followed by an optional binary unit `K`, `M`, `G` or `T` (1024-based; case-insensitive; an
/// optional trailing `B` or `iB` is accepted, e.g. `512MB`, `4GiB`). Without a unit the number
/// is bytes and must be a whole number.
/// @return the size in bytes, rounded down.
/// @throw std::invalid_argument with a one-line message for anything else: empty, negative,
/// zero, unknown unit, trailing characters, or more than 2^62 bytes.
std::uint64_t parseMemorySize(const std::string& text);

/// @brief A byte count in the unit a user would type back: `1.5G`, `640M`, `12K`, `300`
/// (binary units, at most one decimal, rounded up so that the value suffices).
std::string formatMemorySize(std::uint64_t bytes);

/// @brief Physical memory of the machine (bytes); the budget of commands run without
/// `--memory-budget`, so that they refuse instead of running out of memory.
std::uint64_t physicalMemoryBytes();

/// @brief The memory budget of a run: the `--memory-budget` value if one was given, else the
/// machine's physical memory, so that a run that cannot fit is refused either way instead of
/// exhausting memory.
struct RunBudget {
    std::uint64_t bytes = 0; ///< 0: no option and the machine's size unknown (nothing is checked)
    std::string option;      ///< the text given to --memory-budget; empty: the machine's memory
};

/// @brief The budget for @p option (the text of --memory-budget, empty if not given).
/// @throw CLI::ValidationError (usage error, exit 2) for a malformed size
RunBudget runBudget(const std::string& option);

/// @brief Refuses a run that does not fit @p budget; @p need says what needs how much. With
/// --memory-budget a usage error (exit 2) "--memory-budget: SIZE is too small for FILE: NEED";
/// without it a runtime error (exit 1) "FILE: COMMAND: NEED; this machine has SIZE
/// (--memory-budget overrides)".
[[noreturn]] void refuseOverBudget(const RunBudget& budget, const std::string& file, const std::string& command,
                                   const std::string& need);

/// @brief Resident memory of this process now (bytes; 0 if unknown). Unlike the peak so far it
/// leaves out what an earlier phase held and freed, so a later phase is checked against what
/// the process holds when it starts (memory the allocator kept for reuse is still counted).
std::uint64_t residentMemoryBytes();

} // namespace quadcrust::tools
