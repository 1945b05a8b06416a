// SPDX-License-Identifier: MPL-2.0
/// @file test_data.h
/// @brief Locating ../shared/data and the built CLI; temporary folders and files for tests.
#pragma once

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

/// @brief Result of running a command.
struct CommandResult {
    int exitCode = -1;
    std::string out; ///< stdout
    std::string err; ///< stderr
};

/// @brief Runs `quadcrust ARGS...` with stdout and stderr captured (no shell involved).
CommandResult runCli(const std::vector<std::string>& args);

} // namespace quadcrust::test
