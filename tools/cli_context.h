// SPDX-License-Identifier: MPL-2.0
/// @file cli_context.h
/// @brief State shared by all subcommands: global options, phase timers, progress, JSON summary.
#pragma once

#include "io/progress.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace CLI {
class App;
}

namespace quadcrust::io {
struct RawGeometry;
struct MeshStats;
} // namespace quadcrust::io

namespace quadcrust::tools {

/// @brief Options every command takes.
struct GlobalOptions {
    int threads = 0;   ///< TBB worker limit; 0 = all cores
    bool quiet = false;
    bool json = false;
};

/// @brief One run of the CLI: what was asked, what was measured, what is reported.
class Context {
public:
    Context();
    ~Context();

    GlobalOptions global;
    /// The command's results; with --json they are printed as one object at the end, together
    /// with `seconds` (per phase) and `peak_rss_mb`.
    nlohmann::json result = nlohmann::json::object();
    /// Set by the chosen subcommand's parse callback; run after parsing succeeded.
    std::function<void()> run;

    /// @brief Progress sink for long steps (null with --quiet).
    ProgressSink* progress();

    /// @brief Human-readable result line on stdout (suppressed by --json; --quiet only silences stderr).
    void say(const std::string& line) const;
    /// @brief Note on stderr (suppressed by --quiet).
    void note(const std::string& line) const;

    /// @brief Times a phase; the seconds are added under `seconds.<name>` when it ends.
    class PhaseTimer {
    public:
        PhaseTimer(Context& ctx, std::string name);
        ~PhaseTimer();
        PhaseTimer(const PhaseTimer&) = delete;
        PhaseTimer& operator=(const PhaseTimer&) = delete;

    private:
        Context& mCtx;
        std::string mName;
        std::chrono::steady_clock::time_point mStart;
    };
    PhaseTimer phase(std::string name) { return PhaseTimer(*this, std::move(name)); }
    /// @brief Adds @p seconds to `seconds.<name>` (phases timed inside a library call).
    void addSeconds(const std::string& name, double seconds);

    /// @brief Reads @p path with io::read, timed as the phase "read", with progress.
    io::RawGeometry readGeometry(const std::string& path);

    /// @brief Prints the JSON summary when --json was given.
    void finish();

private:
    std::vector<std::pair<std::string, double>> mSeconds;
    std::unique_ptr<ProgressSink> mProgress;
};

/// @brief Peak resident set size of this process so far, in MiB.
double peakRssMb();

/// @brief The `info` JSON object (stable keys, see CLI.md) for a geometry and its statistics.
nlohmann::json statsToJson(const io::RawGeometry& geom, const io::MeshStats& s);

/// @brief Lower-case extension of @p path without the dot ("" if none; a dot before the last
/// '/' belongs to a folder).
std::string lowerExtensionOf(const std::string& path);

/// @brief Registers the global options on the top-level app.
void addGlobalOptions(CLI::App& app, Context& ctx);

/// @name Subcommands; each registers itself and sets Context::run when chosen.
/// @{
void addInfoCommand(CLI::App& app, Context& ctx);
void addDemoCommand(CLI::App& app, Context& ctx);
void addFieldCommand(CLI::App& app, Context& ctx);
void addDistanceCommand(CLI::App& app, Context& ctx);
void addPathCommand(CLI::App& app, Context& ctx);
void addParamCommand(CLI::App& app, Context& ctx);
void addDecalCommand(CLI::App& app, Context& ctx);
void addRenderCommand(CLI::App& app, Context& ctx);
void addVoxelizeCommand(CLI::App& app, Context& ctx);
void addLayoutCommand(CLI::App& app, Context& ctx);
/// @}

} // namespace quadcrust::tools
