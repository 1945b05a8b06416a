// SPDX-License-Identifier: MPL-2.0
/// @file cmd_path.cpp
/// @brief `quadcrust path INPUT --from X,Y,Z --to X,Y,Z -o PATH.obj|.csv`: a defect-tolerant
/// geodesic path by gradient descent on the crust distance field (thesis 10.3.4).
#include "geodesy/crust_distance.h"
#include "geodesy/crust_path.h"
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/write.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace quadcrust::tools {

namespace {

using geodesy::Vec3;
using geodesy::operator+;
using geodesy::operator-;
using geodesy::operator*;

/// @brief Options of `path`; shared_ptr so the callbacks can own them.
struct PathArgs {
    std::string input;
    std::string from, to;
    std::string output;
    std::string preview;
    CrustArgs crust;
};

void appendNumber(std::string& out, double v)
{
    char tmp[32];
    const auto res = std::to_chars(tmp, tmp + sizeof(tmp), v);
    out.append(tmp, res.ptr);
}

/// @brief The polyline as OBJ (io::writePolylineObj) with its length in the comment line.
void writePathObj(const std::string& path, const geodesy::CrustPath& p)
{
    std::string comment = "quadcrust path: " + std::to_string(p.points.size()) + " points, length ";
    appendNumber(comment, p.length);
    if (p.bridged) comment += ", crosses bridge cells";
    io::writePolylineObj(path, p.points, comment);
}

void writePathCsv(const std::string& path, const geodesy::CrustPath& p)
{
    std::vector<std::vector<double>> cols(3);
    for (const Vec3& q : p.points)
        for (int c = 0; c < 3; ++c) cols[c].push_back(q[c]);
    io::writeCsv(path, {"x", "y", "z"}, cols);
}

/// @brief The input coloured by the source's distances with the path drawn over it in white,
/// 4 pixels wide; the ends as white (from) and red (to) dots.
void writePreview(const std::string& png, const io::RawGeometry& geom, const std::vector<double>& scalar,
                  const geodesy::CrustPath& p, const Vec3& from, const Vec3& to)
{
    RenderOptions ro;
    ro.scalar = scalar;
    for (std::size_t k = 1; k < p.points.size(); ++k)
        ro.segments.push_back({p.points[k - 1], p.points[k], {1.0, 1.0, 1.0}, 4.0});
    ro.dots.push_back({from, {1.0, 1.0, 1.0}, 7});
    ro.dots.push_back({to, {0.9, 0.1, 0.1}, 7});
    renderToPng(png, geom, ro);
}

void runPath(Context& ctx, const PathArgs& a)
{
    const Vec3 from = parsePoint(a.from, "--from"), to = parsePoint(a.to, "--to");
    io::RawGeometry geom = ctx.readGeometry(a.input);
    PreparedCrust pc = prepareCrust(ctx, geom, a.crust);
    geodesy::CrustDistanceOptions o;
    o.progress = ctx.progress();
    std::unique_ptr<geodesy::CrustDistanceSolver> solver;
    geodesy::CrustDistanceField field;
    {
        auto t = ctx.phase("solve");
        solver = std::make_unique<geodesy::CrustDistanceSolver>(geom, pc.crust, *pc.nodes, &pc.normals, o);
        geodesy::CrustSources src;
        src.points = {from};
        field = solver->solve(src);
    }
    geodesy::CrustPath path;
    {
        auto t = ctx.phase("path");
        path = geodesy::tracePath(*solver, field, from, to, geom, pc.crust);
    }
    if (!path.reached) throw RuntimeError(a.input, "path: " + path.message);
    {
        auto t = ctx.phase("write");
        if (lowerExtensionOf(a.output) == "csv") writePathCsv(a.output, path);
        else writePathObj(a.output, path);
    }
    if (!a.preview.empty()) {
        auto t = ctx.phase("preview");
        writePreview(a.preview, geom, solver->atVertices(field.node), path, from, to);
        ctx.result["preview"] = a.preview;
    }
    ctx.result["input"] = a.input;
    ctx.result["output"] = a.output;
    ctx.result["from"] = from;
    ctx.result["to"] = to;
    ctx.result["length"] = path.length;
    ctx.result["points"] = path.points.size();
    ctx.result["bridged"] = path.bridged;
    ctx.result["distance"] = path.targetDistance;
    ctx.result["steps"] = path.steps;
    ctx.result["fallback_steps"] = path.fallbackSteps;
    ctx.say(a.input + ": path length " + std::to_string(path.length) + " (" + std::to_string(path.points.size()) +
            " points" + (path.bridged ? ", crosses bridged holes" : "") + ") -> " + a.output);
}

} // namespace

void addPathCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "path",
        "Defect-tolerant geodesic path between two surface points: gradient descent on the crust\n"
        "distance field of --from, starting at --to (thesis 10.3.4). The path lies on the input\n"
        "where there is one and crosses holes bridged by --close-gaps in the bridge sheet.\n\n"
        "Examples:\n"
        "  quadcrust path scan.ply --from 0.1,0.2,0.3 --to 0.5,0.1,0.2 --close-gaps 2% -o path.obj\n"
        "  quadcrust path soup.obj --from 0,0,1 --to 1,0,0 -o path.csv --json --preview path.png");
    auto a = std::make_shared<PathArgs>();
    cmd->add_option("INPUT", a->input, "Mesh, soup or point cloud (OBJ, OFF, PLY, STL, PCD, XYZ)")->required();
    cmd->add_option("--from", a->from, "Start point X,Y,Z (the distance source)")->required();
    cmd->add_option("--to", a->to, "End point X,Y,Z")->required();
    cmd->add_option("-o,--output", a->output, "Polyline: .obj (v lines and one l element) or .csv (x,y,z)")
        ->required();
    cmd->add_option("--preview", a->preview, "Also render the distance field and the path to this PNG");
    addCrustOptions(cmd, a->crust);

    cmd->callback([&ctx, a] {
        // === Usage checks at parse time (exit code 2)
        parsePoint(a->from, "--from");
        parsePoint(a->to, "--to");
        const std::string ext = lowerExtensionOf(a->output);
        if (ext != "obj" && ext != "csv")
            throw CLI::ValidationError("--output", "expected a .obj or .csv file, got '" + a->output + "'");
        if (!a->preview.empty() && lowerExtensionOf(a->preview) != "png")
            throw CLI::ValidationError("--preview", "expected a .png file, got '" + a->preview + "'");
        ctx.run = [&ctx, a] { runPath(ctx, *a); };
    });
}

} // namespace quadcrust::tools
