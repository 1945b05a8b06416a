// SPDX-License-Identifier: MPL-2.0
/// @file cmd_info.cpp
/// @brief `quadcrust info INPUT`: what the input is and its connectivity statistics.
#include "io/mesh_stats.h"
#include "io/read.h"
#include "tools/cli_context.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>

namespace quadcrust::tools {

namespace {

std::string fmt(const char* f, double v)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

} // namespace

nlohmann::json statsToJson(const io::RawGeometry& geom, const io::MeshStats& s)
{
    nlohmann::json j;
    j["kind"] = io::kindName(s.kind);
    j["format"] = geom.report.format;
    j["vertices"] = s.vertices;
    j["faces"] = s.faces;
    nlohmann::json deg = nlohmann::json::object();
    for (const auto& [d, n] : s.facesByDegree) deg[std::to_string(d)] = n;
    j["faces_by_degree"] = deg;
    j["unreferenced_vertices"] = s.unreferencedVertices;
    j["duplicate_position_vertices"] = s.duplicatePositionVertices;
    j["components"] = s.components;
    j["edges"] = s.edges;
    j["boundary_edges"] = s.boundaryEdges;
    j["boundary_loops"] = s.boundaryLoops;
    j["nonmanifold_edges"] = s.nonmanifoldEdges;
    j["nonmanifold_vertices"] = s.nonmanifoldVertices;
    j["duplicate_faces"] = s.duplicateFaces;
    j["degenerate_faces"] = s.degenerateFaces;
    j["inconsistent_edges"] = s.inconsistentEdges;
    j["euler_characteristic"] = s.eulerCharacteristic;
    j["bbox"] = {{"min", s.bboxMin}, {"max", s.bboxMax}};
    j["diagonal"] = s.diagonal;
    j["points"] = s.kind == io::GeometryKind::Points ? s.vertices : 0;
    j["has_normals"] = geom.hasNormals();
    j["has_colors"] = geom.hasColors();
    j["skipped_nan"] = geom.report.skippedNaN;
    const auto& r = geom.report;
    if (r.stlCorners) {
        j["stl_corners"] = r.stlCorners;
        j["welded_corners"] = r.weldedCorners;
    }
    if (r.lineElements) j["line_elements"] = r.lineElements;
    if (r.pointElements) j["point_elements"] = r.pointElements;
    if (r.texcoords) j["texcoords"] = r.texcoords;
    if (r.rangeGridTriangles) j["range_grid_triangles"] = r.rangeGridTriangles;
    if (!r.skippedElements.empty()) j["skipped_elements"] = r.skippedElements;
    return j;
}

void addInfoCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "info", "Tell what the input is (mesh, soup or points) and count its defects.\n\n"
                "Example:\n  quadcrust info scan.ply\n  quadcrust info soup.stl --json");
    auto input = std::make_shared<std::string>();
    auto preview = std::make_shared<std::string>();
    cmd->add_option("INPUT", *input, "OBJ, OFF, PLY, STL, PCD or XYZ/PWN/CSV file")->required();
    cmd->add_option("--preview", *preview,
                    "Also write a PNG picture (boundary edges red, non-manifold edges blue)");
    cmd->callback([&ctx, input, preview] {
        ctx.run = [&ctx, input, preview] {
            io::RawGeometry geom = ctx.readGeometry(*input);
            io::MeshStats s;
            {
                auto t = ctx.phase("statistics");
                s = io::computeStats(geom);
            }
            ctx.result = statsToJson(geom, s);
            ctx.result["input"] = *input;
            if (!preview->empty()) {
                auto t = ctx.phase("preview");
                RenderOptions ro;
                ro.markDefects = true;
                renderToPng(*preview, geom, ro);
                ctx.result["preview"] = *preview;
            }

            ctx.say(*input + ": " + io::kindName(s.kind) + " (" + geom.report.format + ")");
            if (s.kind == io::GeometryKind::Points) {
                ctx.say("  points                      " + std::to_string(s.vertices) +
                        (geom.hasNormals() ? " with normals" : " without normals"));
                if (geom.report.skippedNaN)
                    ctx.say("  skipped NaN points          " + std::to_string(geom.report.skippedNaN));
                if (geom.report.rangeGridTriangles)
                    ctx.say("  range-grid triangles        " +
                            std::to_string(geom.report.rangeGridTriangles));
            } else {
                std::string deg;
                for (const auto& [d, n] : s.facesByDegree)
                    deg += (deg.empty() ? "" : ", ") + std::to_string(n) + "×" + std::to_string(d);
                auto line = [&](const char* name, auto v) {
                    std::string label = std::string("  ") + name;
                    label.resize(30, ' ');
                    ctx.say(label + std::to_string(v));
                };
                line("vertices", s.vertices);
                ctx.say("  faces                       " + std::to_string(s.faces) + " (" + deg + ")");
                line("unreferenced vertices", s.unreferencedVertices);
                line("duplicate-position vertices", s.duplicatePositionVertices);
                line("components", s.components);
                line("boundary edges", s.boundaryEdges);
                line("boundary loops", s.boundaryLoops);
                line("non-manifold edges", s.nonmanifoldEdges);
                line("non-manifold vertices", s.nonmanifoldVertices);
                line("duplicate faces", s.duplicateFaces);
                line("degenerate faces", s.degenerateFaces);
                line("inconsistent edges", s.inconsistentEdges);
                line("Euler characteristic", s.eulerCharacteristic);
                if (geom.report.stlCorners)
                    line("welded STL corners", geom.report.weldedCorners);
            }
            ctx.say("  bounding box                [" + fmt("%g", s.bboxMin[0]) + ", " +
                    fmt("%g", s.bboxMin[1]) + ", " + fmt("%g", s.bboxMin[2]) + "] - [" +
                    fmt("%g", s.bboxMax[0]) + ", " + fmt("%g", s.bboxMax[1]) + ", " +
                    fmt("%g", s.bboxMax[2]) + "], diagonal " + fmt("%g", s.diagonal));
        };
    });
}

} // namespace quadcrust::tools
