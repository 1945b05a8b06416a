// SPDX-License-Identifier: MPL-2.0
/// @file cli_runner.h
/// @brief Running the `quadcrust` CLI as a child process with a time limit, or in the background
/// to be signalled: what the robustness tests (bad input, determinism, atomic outputs) need and
/// test_data.h's runCli() does not offer (a hang would block it forever, and it cannot tell a
/// signal from an exit code above 128).
#pragma once

#include "tests/support/test_data.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace quadcrust::test {

/// @brief How a child process ended.
struct ChildStatus {
    bool exited = false;   ///< normal exit (see exitCode)
    int exitCode = -1;     ///< valid when exited
    int signal = 0;        ///< the terminating signal, when !exited and !timedOut
    bool timedOut = false; ///< still running at the deadline (it was then killed)
};

/// @brief Result of runCliTimed().
struct TimedResult {
    ChildStatus status;
    std::string out; ///< stdout
    std::string err; ///< stderr
};

/// @brief A `quadcrust` child started by spawnCli(); stdout/stderr go to files in @p captureDir.
struct CliChild {
    pid_t pid = -1;
    std::string outPath, errPath;
};

/// @brief Starts `quadcrust ARGS...` in the background (no shell), stdout and stderr redirected
/// to files in @p captureDir (which should not be the folder a test inspects for outputs).
inline CliChild spawnCli(const std::vector<std::string>& args, const std::string& captureDir)
{
    static int counter = 0;
    CliChild c;
    const std::string stem = captureDir + "/.capture." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    c.outPath = stem + ".out";
    c.errPath = stem + ".err";
    std::vector<std::string> copy = args;
    std::string exe = cliPath();
    std::vector<char*> argv;
    argv.push_back(exe.data());
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    c.pid = ::fork();
    if (c.pid == 0) {
        const int o = ::open(c.outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int e = ::open(c.errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(o, 1);
        ::dup2(e, 2);
        // Default dispositions whatever the test runner set, so SIGINT/SIGTERM behave as in a shell.
        for (int sig : {SIGINT, SIGTERM, SIGHUP}) std::signal(sig, SIG_DFL);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    return c;
}

/// @brief Waits for @p c up to @p timeoutSeconds; kills it (SIGKILL) when the time is up.
inline ChildStatus waitCli(const CliChild& c, double timeoutSeconds)
{
    ChildStatus s;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeoutSeconds);
    int status = 0;
    for (auto pause = std::chrono::microseconds(200);; pause = std::min(pause * 2, std::chrono::microseconds(20000))) {
        const pid_t r = ::waitpid(c.pid, &status, WNOHANG);
        if (r == c.pid) break;
        if (std::chrono::steady_clock::now() > deadline) {
            ::kill(c.pid, SIGKILL);
            ::waitpid(c.pid, &status, 0);
            s.timedOut = true;
            return s;
        }
        std::this_thread::sleep_for(pause);
    }
    if (WIFEXITED(status)) {
        s.exited = true;
        s.exitCode = WEXITSTATUS(status);
    } else if (WIFSIGNALED(status)) {
        s.signal = WTERMSIG(status);
    }
    return s;
}

/// @brief Runs `quadcrust ARGS...`, killing it after @p timeoutSeconds; captures live in
/// @p captureDir and are removed afterwards.
inline TimedResult runCliTimed(const std::vector<std::string>& args, double timeoutSeconds,
                               const std::string& captureDir)
{
    TimedResult r;
    const CliChild c = spawnCli(args, captureDir);
    r.status = waitCli(c, timeoutSeconds);
    r.out = readFile(c.outPath);
    r.err = readFile(c.errPath);
    std::error_code ec;
    std::filesystem::remove(c.outPath, ec);
    std::filesystem::remove(c.errPath, ec);
    return r;
}

/// @brief Names of the entries of @p dir (files and folders), sorted.
inline std::vector<std::string> listDir(const std::string& dir)
{
    std::vector<std::string> names;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
}

/// @brief A human-readable description of @p s for failure messages.
inline std::string describe(const ChildStatus& s)
{
    if (s.timedOut) return "timed out";
    if (!s.exited) return "killed by signal " + std::to_string(s.signal);
    return "exit " + std::to_string(s.exitCode);
}

} // namespace quadcrust::test
