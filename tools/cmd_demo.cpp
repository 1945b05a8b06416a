// SPDX-License-Identifier: MPL-2.0
/// @file cmd_demo.cpp
/// @brief `quadcrust demo`: makes its own broken example and runs the main job on it.
///
/// The example is a torus damaged the way real inputs are (holes, an unwelded crack, a flipped
/// patch, duplicated faces, a loose patch). The demo writes it in two formats, reads it back
/// through the readers users' files go through, reports its statistics and draws previews.
/// It then builds the crust with gap bridging and computes geodesic distances on it across the
/// defects, a geodesic path and a decal, and finally the quad layout and quad mesh of the
/// broken model on its point domain.
#include "geodesy/crust_distance.h"
#include "geodesy/crust_path.h"
#include "geodesy/parameterization.h"
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/image.h"
#include "io/mesh_stats.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "io/write.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
#include "tools/layout_job.h"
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

            // === Distances across the defects: Fast Marching on that crust from one point, and
            // the geodesic path from there to the farthest vertex.
            const std::string distPly = dir + "broken_torus_distance.ply";
            const std::string distPng = dir + "broken_torus_distance.png";
            const std::string pathObj = dir + "broken_torus_path.obj";
            std::size_t reached = 0;
            double maxDistance = 0;
            geodesy::CrustPath path;
            {
                std::vector<double> d;
                const geodesy::Vec3 source = fromPly.positions[0];
                voxel::NodeComplex nodes(crust.crust);
                const voxel::NodeNormals normals = voxel::computeNodeNormals(fromPly, crust.crust, nodes);
                geodesy::CrustDistanceSolver solver(fromPly, crust.crust, nodes, &normals);
                geodesy::CrustSources src;
                src.points = {source};
                geodesy::CrustDistanceField field;
                {
                    auto t = ctx.phase("distance");
                    field = solver.solve(src);
                    d = solver.atVertices(field.node);
                }
                // The path goes to the farthest vertex on the top of the torus (z > 0.2), the
                // side the preview looks at.
                std::size_t far = 0;
                double farDistance = -1;
                for (std::size_t v = 0; v < d.size(); ++v)
                    if (std::isfinite(d[v])) {
                        ++reached;
                        maxDistance = std::max(maxDistance, d[v]);
                        if (fromPly.positions[v][2] > 0.2 && d[v] > farDistance) farDistance = d[v], far = v;
                    }
                {
                    auto t = ctx.phase("path");
                    path = geodesy::tracePath(solver, field, source, fromPly.positions[far], fromPly, crust.crust);
                }
                writeVertexValues(distPly, fromPly, "distance", d);
                io::writePolylineObj(pathObj, path.points, "geodesic path, length " + std::to_string(path.length));
                auto t = ctx.phase("preview");
                RenderOptions ro;
                ro.scalar = d;
                for (std::size_t k = 1; k < path.points.size(); ++k)
                    ro.segments.push_back({path.points[k - 1], path.points[k], {1.0, 1.0, 1.0}, 4.0});
                ro.dots.push_back({source, {1.0, 1.0, 1.0}, 7});
                ro.dots.push_back({fromPly.positions[far], {0.9, 0.1, 0.1}, 7});
                renderToPng(distPng, fromPly, ro);
            }
            ctx.result["distance"] = {{"reached", reached},
                                      {"unreached", fromPly.vertexCount() - reached},
                                      {"max_distance", maxDistance}};
            ctx.result["path"] = {{"length", path.length}, {"points", path.points.size()}, {"bridged", path.bridged}};
            ctx.say("geodesic distances from vertex 0 across holes and crack: reached " +
                    std::to_string(reached) + " of " + std::to_string(fromPly.vertexCount()) +
                    " vertices, max distance " + std::to_string(maxDistance) +
                    "; path to the farthest vertex on top: length " + std::to_string(path.length) +
                    (path.bridged ? ", crossing a bridged hole" : ""));

            // === A decal around vertex 0 on the broken model: the center-point parameterisation
            // (polar map of the crust distance, 10.4) with a generated image whose quadrants show
            // its orientation.
            const std::string decalImg = dir + "decal.png", decalObj = dir + "broken_torus_decal.obj";
            const std::string decalPng = dir + "broken_torus_decal.png";
            geodesy::VertexParam decal;
            {
                auto t = ctx.phase("decal");
                io::Image img(128, 128);
                for (int y = 0; y < 128; ++y)
                    for (int x = 0; x < 128; ++x) {
                        std::uint8_t* px = img.pixel(x, y);
                        const bool ring = std::abs(std::hypot(x - 63.5, y - 63.5) - 40) < 6;
                        const bool top = y < 64, left = x < 64;
                        const std::array<std::uint8_t, 3> c = ring ? std::array<std::uint8_t, 3>{250, 250, 250}
                                                              : top && left ? std::array<std::uint8_t, 3>{220, 40, 40}
                                                              : top         ? std::array<std::uint8_t, 3>{240, 200, 30}
                                                              : left        ? std::array<std::uint8_t, 3>{40, 90, 220}
                                                                            : std::array<std::uint8_t, 3>{40, 170, 70};
                        px[0] = c[0], px[1] = c[1], px[2] = c[2], px[3] = 255;
                    }
                io::writePng(decalImg, img);
                voxel::NodeComplex nodes(crust.crust);
                const voxel::NodeNormals normals = voxel::computeNodeNormals(fromPly, crust.crust, nodes);
                geodesy::CrustDistanceSolver solver(fromPly, crust.crust, nodes, &normals);
                geodesy::CenterParamOptions po;
                po.up = {0, 0, 1};
                po.size = 0.9;
                decal = geodesy::centerPointParam(solver, fromPly.positions[0], po);
                io::ObjWriteOptions oo;
                oo.material = "decal";
                oo.textureImage = "decal.png";
                for (const auto& uv : decal.uv)
                    oo.texcoords.push_back(std::isfinite(uv[0]) ? std::array<float, 2>{float(uv[0]), float(uv[1])}
                                                                : std::array<float, 2>{-1.f, -1.f});
                io::writeObj(decalObj, fromPly, oo);
                RenderOptions ro;
                const geodesy::Vec3& n = decal.normal;
                ro.azimuthDeg = std::atan2(n[1], n[0]) * 180 / M_PI;
                ro.elevationDeg = std::asin(std::clamp(n[2], -1.0, 1.0)) * 180 / M_PI;
                renderDecalToPng(decalPng, fromPly, decal.uv, img, ro);
            }
            ctx.result["decal"] = {{"covered_vertices", decal.coveredVertices}, {"size", 0.9}};
            ctx.say("decal of side 0.9 around vertex 0: " +
                    std::to_string(decal.coveredVertices) + " vertices inside it");

            // === Quad layout and quad mesh of the broken model, through the point domain (the
            // mesh is a soup), exactly as `quadcrust layout broken_torus.obj --quads ...` runs it.
            const std::string layoutObj = dir + "broken_torus_layout.obj", quadsObj = dir + "broken_torus_quads.obj",
                              layoutPng = dir + "broken_torus_layout.png";
            {
                ctx.note("quad layout of the broken torus (point domain)");
                LayoutArgs la;
                la.input = obj;
                la.output = layoutObj;
                la.quads = quadsObj;
                la.preview = layoutPng;
                nlohmann::json demoResult = std::move(ctx.result);
                ctx.result = nlohmann::json::object();
                runLayoutJob(ctx, la);
                nlohmann::json layoutResult = std::move(ctx.result);
                ctx.result = std::move(demoResult);
                ctx.result["layout"] = {{"domain", layoutResult["domain"]},     {"valid", layoutResult["valid"]},
                                        {"nodes", layoutResult["nodes"]},       {"patches", layoutResult["patches"]},
                                        {"quads", layoutResult.value("quads", 0)},
                                        {"flipped_quads", layoutResult.value("flipped_quads", 0)}};
            }

            ctx.result["outputs"] = {ply,     obj,      infoPath, png,       vdb,      distPly,  distPng,
                                     pathObj, decalImg, decalObj, decalPng, layoutObj, quadsObj, layoutPng};
            ctx.result["model"] = info;
            ctx.result["ran"] = {"generate", "write", "read", "statistics", "preview", "voxelize", "distance", "path", "decal",
                                 "layout"};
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
            ctx.say("  broken_torus_path.obj               geodesic path to the farthest vertex on top (in the .png)");
            ctx.say("  broken_torus_decal.obj, .png        a decal (decal.png): texture coordinates + picture");
            ctx.say("  broken_torus_layout.obj, .png       quad layout (nodes, arcs, loops) on the point domain");
            ctx.say("  broken_torus_quads.obj              its semi-regular quad mesh (in the layout .png)");
        };
    });
}

} // namespace quadcrust::tools
