// SPDX-License-Identifier: MPL-2.0
/// @file test_data.cpp
/// @brief Test fixtures: shared data location, temp files, running the CLI, face lists,
/// stats.jsonl rows, expected InputErrors.
#include "tests/support/test_data.h"

#include "io/errors.h"

#include <gtest/gtest.h>

#include <optional>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>
#include <fcntl.h>

namespace fs = std::filesystem;

namespace quadcrust::test {

std::string sharedDataDir()
{
    const char* env = std::getenv("QUADCRUST_DATA");
    const std::string dir = env && *env ? env : QUADCRUST_SHARED_DATA;
    if (!fs::is_directory(dir) || !fs::exists(fs::path(dir) / "stats.jsonl")) {
        ADD_FAILURE() << "shared test data not found at '" << dir
                      << "': check out ../shared beside the project (or set QUADCRUST_DATA)";
        return {};
    }
    return fs::canonical(dir).string();
}

std::string cliPath() { return QUADCRUST_CLI; }

namespace {
struct TempRoot {
    std::string path;
    TempRoot()
    {
        std::string tmpl = (fs::temp_directory_path() / "quadcrust-test-XXXXXX").string();
        if (!::mkdtemp(tmpl.data())) std::abort();
        path = tmpl;
    }
    ~TempRoot()
    {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};
} // namespace

std::string tempDir()
{
    static TempRoot root;
    return root.path;
}

std::string writeTempFile(const std::string& name, const std::string& content)
{
    const std::string path = tempDir() + "/" + name;
    std::ofstream f(path, std::ios::binary);
    f.write(content.data(), static_cast<std::streamsize>(content.size()));
    return path;
}

std::string readFile(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f) return {};
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::vector<std::vector<std::uint32_t>> facesOf(const io::RawGeometry& g)
{
    std::vector<std::vector<std::uint32_t>> out;
    for (std::size_t f = 0; f < g.faceCount(); ++f) out.emplace_back(g.faceBegin(f), g.faceBegin(f) + g.faceDegree(f));
    return out;
}

std::vector<nlohmann::json> sharedStats()
{
    const std::string dir = sharedDataDir();
    if (dir.empty()) return {};
    std::ifstream in(dir + "/stats.jsonl");
    std::vector<nlohmann::json> rows;
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) rows.push_back(nlohmann::json::parse(line));
    return rows;
}

nlohmann::json statsFor(const std::string& relPath)
{
    for (auto& row : sharedStats())
        if (row.value("file", "") == relPath) return std::move(row);
    ADD_FAILURE() << relPath << " not in stats.jsonl";
    return {};
}

namespace {

/// The InputError @p f throws; nullopt (and a test failure) for anything else.
std::optional<InputError> caughtInputError(const std::function<void()>& f)
{
    try {
        f();
    } catch (const InputError& e) {
        return e;
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected InputError, got " << e.what();
        return std::nullopt;
    }
    ADD_FAILURE() << "expected InputError, nothing thrown";
    return std::nullopt;
}

} // namespace

std::string inputErrorDetail(const std::function<void()>& f)
{
    const auto e = caughtInputError(f);
    return e ? e->detail() : std::string();
}

std::string inputErrorDetail(const std::function<void()>& f, const std::string& expectedFile)
{
    const auto e = caughtInputError(f);
    if (!e) return {};
    EXPECT_EQ(e->file(), expectedFile);
    EXPECT_EQ(e->detail().find('\n'), std::string::npos) << e->detail();
    return e->detail();
}

void expectInputError(const std::function<void()>& f, const std::string& expectedFile,
                      const std::vector<std::string>& parts)
{
    const auto e = caughtInputError(f);
    if (!e) return;
    EXPECT_EQ(e->file(), expectedFile);
    EXPECT_EQ(e->detail().find('\n'), std::string::npos) << e->detail();
    for (const auto& p : parts)
        EXPECT_NE(e->detail().find(p), std::string::npos) << "'" << p << "' not in: " << e->detail();
}

CommandResult runCli(const std::vector<std::string>& args)
{
    CommandResult r;
    const std::string outPath = tempDir() + "/.cli_out." + std::to_string(::getpid());
    const std::string errPath = tempDir() + "/.cli_err." + std::to_string(::getpid());
    const pid_t pid = ::fork();
    if (pid == 0) {
        const int o = ::open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int e = ::open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(o, 1);
        ::dup2(e, 2);
        std::vector<char*> argv;
        std::string exe = cliPath();
        argv.push_back(exe.data());
        std::vector<std::string> copy = args;
        for (auto& a : copy) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv(exe.c_str(), argv.data());
        ::_exit(127);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = readFile(outPath);
    r.err = readFile(errPath);
    return r;
}

} // namespace quadcrust::test
