// SPDX-License-Identifier: MPL-2.0
/// @file crust_options.cpp
/// @brief Crust options of the CLI and crust preparation for the geodesic commands.
#include "tools/crust_options.h"

#include "io/raw_geometry.h"
#include "tools/cli_context.h"
#include "voxel/crust_io.h"
#include "voxel/voxelize.h"

#include <CLI/CLI.hpp>

#include <cmath>

namespace quadcrust::tools {

void addCrustOptions(CLI::App* cmd, CrustArgs& a)
{
    auto* res = cmd->add_option("--resolution", a.resolution, "Crust voxels along the longest bounding-box side")
                    ->check(CLI::Range(std::int64_t(1), std::int64_t(1) << 19))
                    ->capture_default_str();
    cmd->add_option("--voxel-size", a.voxelSize, "Crust voxel size in model units (instead of --resolution)")
        ->check(CLI::PositiveNumber)
        ->excludes(res);
    cmd->add_option("--close-gaps", a.closeGaps,
                    "Bridge holes and gaps up to this width: W (model units), W% (of the "
                    "bounding-box diagonal) or auto (from the point spacing; the default for "
                    "point clouds)");
    cmd->add_option("--tile-size", a.tileSize, "Close gaps in tiles of T voxels (same result, less memory)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--crust", a.crustFile, "Reuse a crust written by `quadcrust voxelize` for this input");
}

double gapWidth(const std::string& spec, const io::RawGeometry& geom)
{
    const bool points = geom.fileFaces == 0;
    if (spec.empty()) return points ? voxel::autoGapWidth(geom) : 0.0;
    if (spec == "auto") return voxel::autoGapWidth(geom);
    const bool percent = spec.back() == '%';
    const std::string num = percent ? spec.substr(0, spec.size() - 1) : spec;
    std::size_t used = 0;
    double w = 0;
    try {
        w = std::stod(num, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != num.size() || num.empty() || !std::isfinite(w) || w < 0)
        throw CLI::ValidationError("--close-gaps",
                                   "expected a width W >= 0, W% or auto, got '" + spec + "'");
    return percent ? voxel::gapWidthFromPercent(voxel::boundingBox(geom), w) : w;
}

PreparedCrust prepareCrust(Context& ctx, const io::RawGeometry& geom, const CrustArgs& a)
{
    PreparedCrust p;
    {
        auto t = ctx.phase("crust");
        voxel::CrustOptions co;
        co.progress = ctx.progress();
        if (!a.crustFile.empty()) {
            voxel::CrustFile f = voxel::readCrustVdb(a.crustFile, &geom, co);
            p.crust = std::move(f.crust);
            p.resolution = f.info.resolution;
            p.closeGaps = f.info.closeGaps;
            p.gamma = f.info.gamma;
            p.voxelSize = p.crust.grid().voxelSize;
            p.fromFile = true;
        } else {
            voxel::VoxelizeOptions vo;
            vo.resolution = a.resolution;
            vo.voxelSize = a.voxelSize;
            vo.tileSize = a.tileSize;
            vo.closeGaps = gapWidth(a.closeGaps, geom);
            vo.crust = co;
            vo.progress = ctx.progress();
            vo.countNodes = false;
            voxel::VoxelizeResult r = voxel::voxelize(geom, vo);
            p.crust = std::move(r.crust);
            p.resolution = r.resolution;
            p.voxelSize = r.voxelSize;
            p.closeGaps = r.closeGaps;
            p.gamma = r.gamma;
        }
        p.nodes = std::make_unique<voxel::NodeComplex>(p.crust);
        p.normals = voxel::computeNodeNormals(geom, p.crust, *p.nodes);
    }
    ctx.result["resolution"] = p.resolution;
    ctx.result["voxel_size"] = p.voxelSize;
    ctx.result["close_gaps"] = p.closeGaps;
    ctx.result["gamma"] = p.gamma;
    ctx.result["solid_cells"] = p.crust.solidCount();
    ctx.result["bridge_cells"] = p.crust.bridgeCount();
    ctx.result["nodes"] = p.nodes->size();
    if (p.fromFile) ctx.result["crust"] = a.crustFile;
    return p;
}

} // namespace quadcrust::tools
