// SPDX-License-Identifier: MPL-2.0
/// @file test_data.h
/// @brief Locating ../shared/data and the built CLI; temporary folders and files for tests;
/// face lists; looking up stats.jsonl; catching the InputError a malformed input must give.
#pragma once

#include "io/raw_geometry.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace quadcrust::test {

/// @brief The shared third-party models folder (QUADCRUST_DATA overrides the configured path).
/// Fails the current test with a message saying the folder is missing when it is.
/// @return empty string if missing (the caller should return after calling this).
std::string sharedDataDir();

/// @brief Path of the built `quadcrust` executable.
std::string cliPath();

/// @brief A fresh empty folder under the system temp dir, removed at process exit.
std::string tempDir();

/// @brief Writes @p content to a new file named @p name in tempDir(); returns its path.
std::string writeTempFile(const std::string& name, const std::string& content);

/// @brief Reads a whole file (binary); empty string if it does not exist.
std::string readFile(const std::string& path);

/// @brief The corner lists of @p g's faces, in order (easy to compare with EXPECT_EQ).
std::vector<std::vector<std::uint32_t>> facesOf(const io::RawGeometry& g);

/// @brief Every row of sharedDataDir()/stats.jsonl (empty if the folder is missing).
std::vector<nlohmann::json> sharedStats();

/// @brief The stats.jsonl row whose "file" is @p relPath (relative to sharedDataDir()); fails
/// the current test and returns null if there is none.
nlohmann::json statsFor(const std::string& relPath);

/// @brief Runs @p f and returns the detail of the InputError it throws; fails the current test
/// (and returns an empty string) if it throws nothing or another exception.
std::string inputErrorDetail(const std::function<void()>& f);

/// @brief As inputErrorDetail(f), and also expects the error to name @p expectedFile and its
/// detail to be one line.
std::string inputErrorDetail(const std::function<void()>& f, const std::string& expectedFile);

/// @brief Expects @p f to throw an InputError naming @p expectedFile whose one-line detail
/// contains every one of @p parts.
void expectInputError(const std::function<void()>& f, const std::string& expectedFile,
                      const std::vector<std::string>& parts);

/// @brief Result of running a command.
struct CommandResult {
    int exitCode = -1;
    std::string out; ///< stdout
    std::string err; ///< stderr
};

/// @brief Runs `quadcrust ARGS...` with stdout and stderr captured (no shell involved).
CommandResult runCli(const std::vector<std::string>& args);

} // namespace quadcrust::test
