// SPDX-License-Identifier: MPL-2.0
/// @file cmd_voxelize.cpp
/// @brief `quadcrust voxelize INPUT -o CRUST.vdb`: the sparse crust with gap bridging
/// (thesis 10.2, 10.5), written as an OpenVDB file that later commands reuse.
#include "io/errors.h"
#include "io/mesh_stats.h"
#include "io/read.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
#include "tools/memory_budget.h"
#include "tools/render.h"
#include "voxel/crust_io.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace quadcrust::tools {

namespace {

struct VoxelizeArgs {
    std::string input, output, closeGaps;
    std::int64_t resolution = 256;
    double voxelSize = 0;
    std::int64_t tileSize = 0;
    std::string memoryBudget, preview;
    bool noNormals = false;
};

} // namespace

void addVoxelizeCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "voxelize",
        "Build the defect-tolerant crust: the voxels meeting the input, plus bridge voxels that "
        "close holes and gaps up to --close-gaps without thickening the surface.\n\n"
        "Example:\n  quadcrust voxelize scan.ply --resolution 512 --close-gaps 1% -o scan.vdb --json\n"
        "  quadcrust voxelize soup.stl --resolution 1024 --close-gaps 0.5% --memory-budget 2G "
        "--preview soup_crust.png -o soup.vdb");
    auto a = std::make_shared<VoxelizeArgs>();
    cmd->add_option("INPUT", a->input, "OBJ, OFF, PLY, STL, PCD or XYZ/PWN/CSV file")->required();
    cmd->add_option("-o,--output", a->output, "Crust file (.vdb)")->required();
    auto* res = cmd->add_option("--resolution", a->resolution,
                                "Voxels along the longest bounding-box side")
                    ->check(CLI::Range(std::int64_t(1), std::int64_t(1) << 19))
                    ->capture_default_str();
    cmd->add_option("--voxel-size", a->voxelSize, "Voxel size in model units (instead of --resolution)")
        ->check(CLI::PositiveNumber)
        ->excludes(res);
    cmd->add_option("--close-gaps", a->closeGaps,
                    "Close holes and gaps up to this width: W (model units), W% (of the bounding-box "
                    "diagonal) or auto (from the point spacing; the default for point clouds)");
    cmd->add_option("--tile-size", a->tileSize,
                    "Process gap closing in tiles of T voxels (same result, less memory)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--memory-budget", a->memoryBudget,
                    "Peak memory of the whole run, e.g. 512M, 4G, 1.5G or bytes (K/M/G/T are "
                    "1024-based). Chooses --tile-size so that the estimated peak fits; refuses at "
                    "once (exit 2, saying the minimum) if it cannot, or if a given --tile-size "
                    "does not fit. Rasterisation and node normals are not tiled, so they set the "
                    "floor. Without it the machine's physical memory is the budget (a build that "
                    "cannot fit ends with exit 1)");
    cmd->add_option("--preview", a->preview,
                    "Also draw the crust as a PNG: solid cells grey, bridge cells orange (also "
                    "where hidden behind other cells)");
    cmd->add_flag("--no-normals", a->noNormals, "Do not store node normals in the .vdb");
    cmd->callback([&ctx, a] {
        ctx.run = [&ctx, a] {
            // Without --memory-budget the machine's memory is the budget: a build that cannot
            // fit is tiled or refused instead of exhausting memory.
            const RunBudget limit = runBudget(a->memoryBudget);
            const std::uint64_t budget = limit.bytes;
            io::RawGeometry geom = ctx.readGeometry(a->input);
            voxel::VoxelizeOptions vo;
            vo.memoryBudget = budget;
            vo.memoryInUse = std::uint64_t(peakRssMb() * 1048576.0);
            vo.planNodeNormals = !a->noNormals;
            vo.planPreview = !a->preview.empty();
            vo.resolution = a->resolution;
            vo.voxelSize = a->voxelSize;
            vo.tileSize = a->tileSize;
            vo.closeGaps = gapWidth(a->closeGaps, geom);
            vo.progress = ctx.progress();
            vo.crust.recordFaces = !a->noNormals;
            vo.crust.recordVertices = !a->noNormals;
            auto refuse = [&](const std::string& why) { refuseOverBudget(limit, a->input, "voxelize", why); };
            voxel::VoxelizeResult r;
            try {
                r = voxel::voxelize(geom, vo);
            } catch (const voxel::MemoryBudgetError& e) {
                if (e.lowerBound())
                    refuse("the crust build needs more than " + formatMemorySize(e.needed()) +
                           " (estimated from the input before building)");
                refuse("the crust build needs at least " + formatMemorySize(e.needed()) +
                       (e.tileSize() > 0 ? " (with --tile-size " + std::to_string(e.tileSize()) + ")"
                                         : std::string(" (untiled)")));
            }
            std::uint64_t estimate = r.memoryEstimate.peak;
            if (budget > 0 && !a->noNormals) {
                // Bridge cells add nodes: check again with the exact counts before normals.
                const voxel::MemoryEstimate after =
                    voxel::checkNormalsMemory(r.crust, r.nodes, r.memoryCounts);
                estimate = std::max(estimate, after.peak);
                if (after.peak > budget)
                    refuse("with its " + std::to_string(r.nodes) + " nodes the crust needs about " +
                           formatMemorySize(after.peak) + " to build and write node normals (try --no-normals)");
            }
            ctx.addSeconds("rasterise", r.seconds.rasterise);
            ctx.addSeconds("dilate", r.seconds.dilate);
            ctx.addSeconds("erode", r.seconds.erode);

            voxel::CrustFileInfo info;
            info.resolution = r.resolution;
            info.closeGaps = r.closeGaps;
            info.gamma = r.gamma;
            info.source = a->input;
            info.inputHash = voxel::inputHash(geom);
            std::uint64_t storedNormals = 0;
            if (a->noNormals) {
                auto t = ctx.phase("write");
                voxel::writeCrustVdb(a->output, r.crust, info);
            } else {
                std::optional<voxel::NodeComplex> nodes;
                voxel::NodeNormals normals;
                {
                    auto t = ctx.phase("normals");
                    nodes.emplace(r.crust);
                    normals = voxel::computeNodeNormals(geom, r.crust, *nodes);
                    storedNormals = normals.stored;
                }
                auto t = ctx.phase("write");
                voxel::writeCrustVdb(a->output, r.crust, info, &*nodes, &normals);
            }
            if (!a->preview.empty()) {
                auto t = ctx.phase("preview");
                CellPicture pic;
                pic.grid = r.crust.grid();
                pic.cells = r.crust.solidCells();
                const std::vector<voxel::CellCoord> bridges = r.crust.bridgeCells();
                pic.cells.insert(pic.cells.end(), bridges.begin(), bridges.end());
                pic.bridge.assign(pic.cells.size(), 0);
                std::fill(pic.bridge.end() - std::ptrdiff_t(bridges.size()), pic.bridge.end(), std::uint8_t(1));
                renderCellsToPng(a->preview, pic);
            }
            ctx.result = {{"input", a->input},           {"output", a->output},
                          {"resolution", r.resolution},  {"voxel_size", r.voxelSize},
                          {"solid_cells", r.solidCells}, {"bridge_cells", r.bridgeCells},
                          {"nodes", r.nodes},            {"gamma", r.gamma},
                          {"close_gaps", r.closeGaps},   {"tiles", r.tiles},
                          {"normals", storedNormals}};
            if (r.tiles > 1) ctx.result["tile_retries"] = r.gaps.tileRetries;
            if (!limit.option.empty()) {
                ctx.result["memory_budget_mb"] = double(budget) / 1048576.0;
                ctx.result["memory_estimate_mb"] = double(estimate) / 1048576.0;
            }
            ctx.say(a->output + ": crust of " + std::to_string(r.solidCells) + " solid + " +
                    std::to_string(r.bridgeCells) + " bridge cells, " + std::to_string(r.nodes) +
                    " nodes, resolution " + std::to_string(r.resolution) + ", voxel size " +
                    std::to_string(r.voxelSize) + ", gaps closed up to " +
                    std::to_string(r.closeGaps) + " (gamma " + std::to_string(r.gamma) + ", " +
                    std::to_string(r.tiles) + " tile" + (r.tiles == 1 ? "" : "s") + ")");
        };
    });
}

} // namespace quadcrust::tools
