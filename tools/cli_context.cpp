// SPDX-License-Identifier: MPL-2.0
/// @file cli_context.cpp
/// @brief Global options, phase timing, JSON summary.
#include "tools/cli_context.h"

#include "io/detail/text_scanner.h"
#include "io/read.h"

#include "tools/progress_bar.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <sys/resource.h>

namespace quadcrust::tools {

Context::Context() = default;
Context::~Context() = default;

ProgressSink* Context::progress()
{
    if (global.quiet) return nullptr;
    if (!mProgress) mProgress = makeStderrProgress();
    return mProgress.get();
}

void Context::say(const std::string& line) const
{
    if (global.json) return;
    std::cout << line << '\n';
}

void Context::note(const std::string& line) const
{
    if (global.quiet) return;
    std::cerr << "quadcrust: " << line << '\n';
}

Context::PhaseTimer::PhaseTimer(Context& ctx, std::string name)
    : mCtx(ctx), mName(std::move(name)), mStart(std::chrono::steady_clock::now())
{}

Context::PhaseTimer::~PhaseTimer()
{
    mCtx.addSeconds(mName, std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count());
}

void Context::addSeconds(const std::string& phaseName, double s)
{
    for (auto& [name, total] : mSeconds)
        if (name == phaseName) {
            total += s;
            return;
        }
    mSeconds.emplace_back(phaseName, s);
}

void Context::finish()
{
    if (!global.json) return;
    nlohmann::json out = result;
    nlohmann::json secs = nlohmann::json::object();
    for (const auto& [name, s] : mSeconds) secs[name] = s;
    out["seconds"] = secs;
    out["peak_rss_mb"] = peakRssMb();
    std::cout << out.dump(2) << std::endl;
}

double peakRssMb()
{
    struct rusage usage {};
    ::getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0; // Linux reports kilobytes
}

void addGlobalOptions(CLI::App& app, Context& ctx)
{
    app.add_option("--threads", ctx.global.threads, "Worker threads (default: all cores)")
        ->check(CLI::PositiveNumber);
    app.add_flag("--quiet,-q", ctx.global.quiet, "No progress or messages on stderr");
    app.add_flag("--json", ctx.global.json,
                 "Print one JSON object with the results, seconds per phase and peak_rss_mb");
}

io::RawGeometry Context::readGeometry(const std::string& path)
{
    auto t = phase("read");
    io::ReadOptions ro;
    ro.progress = progress();
    return io::read(path, ro);
}

std::string lowerExtensionOf(const std::string& path)
{
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    return io::detail::toLower(path.substr(dot + 1));
}

} // namespace quadcrust::tools
