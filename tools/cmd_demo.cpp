// SPDX-License-Identifier: MPL-2.0
/// @file cmd_demo.cpp
/// @brief `quadcrust demo`: makes its own broken example and runs the main job on it.
///
/// The example is a torus damaged the way real inputs are (holes, an unwelded crack, a flipped
/// patch, duplicated faces, a loose patch). The demo writes it in two formats, reads it back
/// through the readers users' files go through, reports its statistics and draws previews.
/// It then builds the crust with gap bridging and computes geodesic distances on it across the
/// defects. Later stages (paths, decals, layout) extend this job as they land.
#include "geodesy/crust_distance.h"
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/mesh_stats.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "io/write.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
#include "tools/render.h"
#include "voxel/crust_io.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

namespace quadcrust::tools {


void addDemoCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "demo", "Generate a broken example model and run the main job on it (no input needed).\n\n"
                "Example:\n  quadcrust demo -o demo-out");
    auto outDir = std::make_shared<std::string>("demo-out");
    cmd->add_option("-o,--output", *outDir, "Folder for results and PNG previews")
        ->capture_default_str();
    cmd->callback([&ctx, outDir] {
        ctx.run = [&ctx, outDir] {
            namespace fs = std::filesystem;
            std::error_code ec;
            fs::create_directories(*outDir, ec);
            if (ec) throw RuntimeError(*outDir, "cannot create output folder: " + ec.message());
            const std::string dir = *outDir + "/";

            // === Generate the example.
            io::RawGeometry torus;
            io::DemoDefects defects;
            {
                auto t = ctx.phase("generate");
                constexpr std::uint32_t nu = 96, nv = 48;
                torus = io::makeTorus(1.0, 0.35, nu, nv);
                defects = io::breakDemoModel(torus, nu, nv);
            }
            ctx.say("generated a broken torus: " + std::to_string(torus.vertexCount()) +
                    " vertices, " + std::to_string(torus.faceCount()) + " triangles, " +
                    std::to_string(defects.holesPunched) + " faces cut out, " +
                    std::to_string(defects.crackVertices) + " crack vertices, " +
                    std::to_string(defects.flippedFaces) + " flipped, " +
                    std::to_string(defects.duplicatedFaces) + " duplicated, " +
                    std::to_string(defects.looseFaces) + " loose");

            // === Write it as users' files come (binary PLY, OBJ) and read it back.
            const std::string ply = dir + "broken_torus.ply", obj = dir + "broken_torus.obj";
            {
                auto t = ctx.phase("write");
                io::writePly(ply, torus);
                io::writeObj(obj, torus);
            }
            io::RawGeometry fromPly, fromObj;
            {
                auto t = ctx.phase("read");
                io::ReadOptions ro;
                ro.progress = ctx.progress();
                fromPly = io::read(ply, ro);
                fromObj = io::read(obj, ro);
            }
            io::MeshStats stats;
            {
                auto t = ctx.phase("statistics");
                stats = io::computeStats(fromPly);
                const io::MeshStats objStats = io::computeStats(fromObj);
                if (objStats.faces != stats.faces || objStats.boundaryLoops != stats.boundaryLoops ||
                    objStats.eulerCharacteristic != stats.eulerCharacteristic)
                    throw RuntimeError(obj, "PLY and OBJ copies of the demo model disagree");
            }
            nlohmann::json info = statsToJson(fromPly, stats);
            info["input"] = ply;
            const std::string infoPath = dir + "info.json";
            {
                io::detail::AtomicFile f(infoPath);
                f.write(info.dump(2) + "\n");
                f.commit();
            }

            // === Pictures.
            const std::string png = dir + "broken_torus.png";
            {
                auto t = ctx.phase("preview");
                RenderOptions ro;
                ro.markDefects = true;
                renderToPng(png, fromPly, ro);
            }

            // === The crust: voxels meeting the model, with the holes and the crack bridged.
            const std::string vdb = dir + "broken_torus_crust.vdb";
            voxel::VoxelizeResult crust;
            {
                voxel::VoxelizeOptions vo;
                vo.resolution = 128;
                vo.closeGaps = voxel::gapWidthFromPercent(voxel::boundingBox(fromPly), 5.0);
                vo.progress = ctx.progress();
                crust = voxel::voxelize(fromPly, vo);
                ctx.addSeconds("rasterise", crust.seconds.rasterise);
                ctx.addSeconds("dilate", crust.seconds.dilate);
                ctx.addSeconds("erode", crust.seconds.erode);
                auto t = ctx.phase("write");
                voxel::CrustFileInfo info;
                info.resolution = crust.resolution;
                info.closeGaps = crust.closeGaps;
                info.gamma = crust.gamma;
                info.source = ply;
                info.inputHash = voxel::inputHash(fromPly);
                voxel::writeCrustVdb(vdb, crust.crust, info);
            }
            ctx.result["crust"] = {{"resolution", crust.resolution}, {"voxel_size", crust.voxelSize},
                                   {"solid_cells", crust.solidCells}, {"bridge_cells", crust.bridgeCells},
                                   {"nodes", crust.nodes}, {"gamma", crust.gamma},
                                   {"close_gaps", crust.closeGaps}};
            ctx.say("crust at resolution 128: " + std::to_string(crust.solidCells) + " solid cells, " +
                    std::to_string(crust.bridgeCells) + " bridge cells closing gaps up to 5% of the diagonal");

            // === Distances across the defects: Fast Marching on that crust from one point.
            const std::string distPly = dir + "broken_torus_distance.ply";
            const std::string distPng = dir + "broken_torus_distance.png";
            std::size_t reached = 0;
            double maxDistance = 0;
            {
                std::vector<double> d;
                const geodesy::Vec3 source = fromPly.positions[0];
                {
                    auto t = ctx.phase("distance");
                    voxel::NodeComplex nodes(crust.crust);
                    const voxel::NodeNormals normals = voxel::computeNodeNormals(fromPly, crust.crust, nodes);
                    geodesy::CrustDistanceSolver solver(fromPly, crust.crust, nodes, &normals);
                    geodesy::CrustSources src;
                    src.points = {source};
                    d = solver.atVertices(solver.solve(src).node);
                }
                for (double v : d)
                    if (std::isfinite(v)) ++reached, maxDistance = std::max(maxDistance, v);
                writeVertexValues(distPly, fromPly, "distance", d);
                auto t = ctx.phase("preview");
                RenderOptions ro;
                ro.scalar = d;
                ro.dots.push_back({source, {1.0, 1.0, 1.0}, 7});
                renderToPng(distPng, fromPly, ro);
            }
            ctx.result["distance"] = {{"reached", reached},
                                      {"unreached", fromPly.vertexCount() - reached},
                                      {"max_distance", maxDistance}};
            ctx.say("geodesic distances from vertex 0 across holes and crack: reached " +
                    std::to_string(reached) + " of " + std::to_string(fromPly.vertexCount()) +
                    " vertices, max distance " + std::to_string(maxDistance));

            ctx.result["outputs"] = {ply, obj, infoPath, png, vdb, distPly, distPng};
            ctx.result["model"] = info;
            ctx.result["ran"] = {"generate", "write", "read", "statistics", "preview", "voxelize", "distance"};
            ctx.say("read back: " + std::string(io::kindName(stats.kind)) + ", " +
                    std::to_string(stats.components) + " components, " +
                    std::to_string(stats.boundaryLoops) + " boundary loops, " +
                    std::to_string(stats.duplicateFaces) + " duplicate faces, " +
                    std::to_string(stats.inconsistentEdges) + " inconsistent edges, " +
                    std::to_string(stats.duplicatePositionVertices) + " unwelded vertices");
            ctx.say("results in " + fs::absolute(*outDir).lexically_normal().string() + "/:");
            ctx.say("  broken_torus.ply, broken_torus.obj  the example model");
            ctx.say("  info.json                           its statistics (quadcrust info --json)");
            ctx.say("  broken_torus.png                    preview: boundary edges red, non-manifold blue");
            ctx.say("  broken_torus_crust.vdb              its crust with bridged gaps (OpenVDB)");
            ctx.say("  broken_torus_distance.ply, .png     geodesic distances on the crust (property `distance`)");
        };
    });
}

} // namespace quadcrust::tools
