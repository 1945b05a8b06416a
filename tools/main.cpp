// SPDX-License-Identifier: MPL-2.0
/// @file main.cpp
/// @brief The quadcrust command line: parses, dispatches, maps failures to exit codes.
///
/// Exit codes: 0 success, 1 runtime failure, 2 usage error, 3 input error. Every failure is one
/// line on stderr: `quadcrust: error: <file>: <what is wrong, where>`.
#include "io/errors.h"
#include "tools/cli_context.h"

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <new>

namespace {

enum ExitCode { kOk = 0, kRuntime = 1, kUsage = 2, kInput = 3 };

void printError(const std::string& msg)
{
    std::cerr << "quadcrust: error: " << msg << std::endl;
}

} // namespace

int main(int argc, char** argv)
{
    using namespace quadcrust;
    tools::Context ctx;

    CLI::App app{"quadcrust " QUADCRUST_VERSION
                 " - defect-tolerant geodesics, decals and quad layouts for scans, point clouds, "
                 "polygon soups and meshes.\n\nExample:\n  quadcrust info scan.ply --json",
                 "quadcrust"};
    app.set_version_flag("--version", std::string(QUADCRUST_VERSION));
    app.require_subcommand(1, 1);
    app.fallthrough();
    tools::addGlobalOptions(app, ctx);
    tools::addInfoCommand(app, ctx);
    tools::addVoxelizeCommand(app, ctx);
    tools::addDemoCommand(app, ctx);
    tools::addFieldCommand(app, ctx);
    tools::addDistanceCommand(app, ctx);
    tools::addPathCommand(app, ctx);
    tools::addParamCommand(app, ctx);
    tools::addDecalCommand(app, ctx);
    tools::addRenderCommand(app, ctx);
    tools::addLayoutCommand(app, ctx);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        printError(std::string(e.what()) + " (run 'quadcrust --help')");
        return kUsage;
    }

    std::unique_ptr<tbb::global_control> threads;
    if (ctx.global.threads > 0)
        threads = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, std::size_t(ctx.global.threads));

    try {
        if (ctx.run) ctx.run();
        ctx.finish();
        return kOk;
    } catch (const InputError& e) {
        printError(e.what());
        return kInput;
    } catch (const CLI::ParseError& e) {
        printError(e.what());
        return kUsage;
    } catch (const std::bad_alloc&) {
        printError("out of memory (try a smaller --resolution or set --memory-budget)");
        return kRuntime;
    } catch (const std::exception& e) {
        printError(e.what());
        return kRuntime;
    }
}
