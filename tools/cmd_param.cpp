// SPDX-License-Identifier: MPL-2.0
/// @file cmd_param.cpp
/// @brief `quadcrust param INPUT (--center X,Y,Z … | --corners A;B;C;D | --curves FILE) -o OUT`:
/// the center-point, corner-point or boundary-curve parameterisation (thesis 10.4) per input
/// vertex / point, and the options shared with `decal` (tools/center_param.h).
#include "geodesy/crust_distance.h"
#include "geodesy/parameterization.h"
#include "io/errors.h"
#include "io/image.h"
#include "io/read.h"
#include "io/write.h"
#include "tools/center_param.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
#include "tools/polyline_obj.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace quadcrust::tools {

namespace {

using geodesy::Vec3;

/// @brief Decal side in model units for `--size` @p spec (`S`, `S%` or empty = 20%).
/// @throw CLI::ValidationError for anything else or a non-positive size
double decalSize(const std::string& spec, const io::RawGeometry& geom)
{
    const std::string text = spec.empty() ? "20%" : spec;
    const bool percent = text.back() == '%';
    const std::string num = percent ? text.substr(0, text.size() - 1) : text;
    std::size_t used = 0;
    double s = 0;
    try {
        s = std::stod(num, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (num.empty() || used != num.size() || !std::isfinite(s) || !(s > 0))
        throw CLI::ValidationError("--size", "expected a size S > 0 or S% (of the bounding-box "
                                             "diagonal), got '" + text + "'");
    if (!percent) return s;
    Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
            std::numeric_limits<double>::max()};
    Vec3 hi{-lo[0], -lo[1], -lo[2]};
    for (const auto& p : geom.positions)
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
    const double diag = geom.positions.empty() ? 0.0 : geodesy::norm(geodesy::operator-(hi, lo));
    if (!(diag > 0)) throw InputError(geom.sourcePath, "no extent: --size S% needs a bounding box of nonzero size");
    return 0.01 * s * diag;
}

nlohmann::json vecJson(const Vec3& v) { return nlohmann::json::array({v[0], v[1], v[2]}); }

nlohmann::json meanMaxJson(const geodesy::ParamDistortion& d, const geodesy::MeanMax& m)
{
    if (!d.available) return nlohmann::json{{"mean", nullptr}, {"median", nullptr}, {"max", nullptr}};
    return nlohmann::json{{"mean", m.mean}, {"median", m.median}, {"max", m.max}};
}

/// @brief Options of `param`; shared_ptr so the callbacks can own them.
struct ParamArgs {
    std::string input;
    std::string output;
    std::string preview;
    LocalParamArgs local;
};

/// @brief Writes (u, v) per vertex by the extension of @p output (see the command help).
void writeParam(const std::string& output, const io::RawGeometry& geom, const std::vector<std::array<double, 2>>& uv)
{
    const std::string ext = lowerExtensionOf(output);
    if (ext == "obj") {
        io::ObjWriteOptions oo;
        oo.texcoords.resize(uv.size());
        // OBJ readers expect numbers in `vt`: vertices the crust did not reach get (−1, −1),
        // outside the unit square like every other uncovered vertex.
        for (std::size_t i = 0; i < uv.size(); ++i)
            oo.texcoords[i] = std::isfinite(uv[i][0]) ? std::array<float, 2>{float(uv[i][0]), float(uv[i][1])}
                                                      : std::array<float, 2>{-1.f, -1.f};
        io::writeObj(output, geom, oo);
    } else if (ext == "ply") {
        io::PlyWriteOptions po;
        io::VertexProperty u{"u", {}}, v{"v", {}};
        u.values.reserve(uv.size());
        v.values.reserve(uv.size());
        for (const auto& t : uv) u.values.push_back(float(t[0])), v.values.push_back(float(t[1]));
        po.properties.push_back(std::move(u));
        po.properties.push_back(std::move(v));
        io::writePly(output, geom, po);
    } else {
        std::vector<std::vector<double>> cols(5);
        for (auto& c : cols) c.reserve(uv.size());
        for (std::size_t i = 0; i < uv.size(); ++i) {
            for (int c = 0; c < 3; ++c) cols[c].push_back(geom.positions[i][c]);
            cols[3].push_back(uv[i][0]);
            cols[4].push_back(uv[i][1]);
        }
        io::writeCsv(output, {"x", "y", "z", "u", "v"}, cols);
    }
}

} // namespace

std::array<double, 2> viewFacing(const LocalParamResult& r)
{
    const Vec3 n = geodesy::normalized(r.param.normal);
    if (geodesy::norm(n) == 0) return {35, 25};
    const double el = std::asin(std::clamp(n[2], -1.0, 1.0)) * 180 / M_PI;
    // Straight down the z axis the azimuth is free; keep the renderer's frame well defined.
    const double az = std::hypot(n[0], n[1]) > 1e-6 ? std::atan2(n[1], n[0]) * 180 / M_PI : 35.0;
    return {az, std::clamp(el, -89.0, 89.0)};
}

const char* const kCurvesFormatHelp =
    "an OBJ file with `v` lines and exactly four `l` polylines, in the order u0, v0, u1, v1: u0 and u1 "
    "are the sides where u = 0 and u = 1, v0 and v1 where v = 0 and v = 1; each may run in either "
    "direction, consecutive curves (and v1, u0) must meet within 3 voxels (`quadcrust path` writes "
    "such polylines)";

namespace {

/// @brief `X,Y,Z;X,Y,Z;X,Y,Z;X,Y,Z` → four points.
/// @throw CLI::ValidationError for anything else.
std::array<Vec3, 4> parseCorners(const std::string& text)
{
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (true) {
        const std::size_t semi = text.find(';', start);
        parts.push_back(text.substr(start, semi == std::string::npos ? std::string::npos : semi - start));
        if (semi == std::string::npos) break;
        start = semi + 1;
    }
    if (parts.size() != 4)
        throw CLI::ValidationError("--corners", "expected four points X,Y,Z;X,Y,Z;X,Y,Z;X,Y,Z, got " +
                                                    std::to_string(parts.size()) + " in '" + text + "'");
    std::array<Vec3, 4> out;
    for (int k = 0; k < 4; ++k) out[k] = parsePoint(parts[k], "--corners");
    return out;
}

void addDistortionJson(Context& ctx, const io::RawGeometry& geom, const LocalParamResult& r)
{
    const auto& p = r.param;
    ctx.result["mode"] = r.mode;
    ctx.result["covered_vertices"] = p.coveredVertices;
    ctx.result["reached_vertices"] = p.reachedVertices;
    ctx.result["vertices"] = geom.vertexCount();
    ctx.result["angle_distortion"] = meanMaxJson(r.distortion, r.distortion.angle);
    ctx.result["area_distortion"] = meanMaxJson(r.distortion, r.distortion.area);
    ctx.result["distortion_elements"] = r.distortion.elements;
    ctx.result["distortion_from"] = r.distortion.fromPoints ? "points" : "faces";
    ctx.result["center"] = vecJson(p.center);
    ctx.result["normal"] = vecJson(p.normal);
    ctx.result["u_axis"] = vecJson(p.uAxis);
    ctx.result["v_axis"] = vecJson(p.vAxis);
}

/// @brief The quadrilateral modes (--corners, --curves) of runLocalParam().
LocalParamResult runQuadParam(Context& ctx, const io::RawGeometry& geom, const LocalParamArgs& a)
{
    LocalParamResult r;
    r.mode = a.corners.empty() ? "curves" : "corners";
    std::array<Vec3, 4> corners{};
    std::array<std::vector<Vec3>, 4> curves;
    if (!a.corners.empty()) {
        corners = parseCorners(a.corners);
    } else {
        // The file first: a malformed curves file fails before the crust is built.
        const ObjPolylines obj = readObjPolylines(a.curves);
        if (obj.lines.size() != 4)
            throw InputError(a.curves, "expected four `l` polylines (u0, v0, u1, v1), found " +
                                           std::to_string(obj.lines.size()));
        for (int k = 0; k < 4; ++k) curves[k] = obj.lines[k];
    }
    PreparedCrust pc = prepareCrust(ctx, geom, a.crust);
    geodesy::QuadParam q;
    {
        auto t = ctx.phase("param");
        geodesy::CrustDistanceOptions o;
        o.progress = ctx.progress();
        const geodesy::CrustDistanceSolver solver(geom, pc.crust, *pc.nodes, &pc.normals, o);
        if (!a.corners.empty()) {
            try {
                q = geodesy::cornerPointParam(solver, corners, geom, pc.crust);
            } catch (const InputError& e) {
                throw InputError(e.file(), "--corners: " + e.detail());
            }
        } else {
            try {
                q = geodesy::boundaryCurveParam(solver, curves, geom);
            } catch (const InputError& e) {
                // The curves are what is wrong, whichever check found it.
                throw InputError(a.curves, e.detail());
            }
        }
    }
    r.param = std::move(q.param);
    r.curves = q.curves;
    r.corners.assign(q.corners.begin(), q.corners.end());
    {
        auto t = ctx.phase("distortion");
        r.distortion = geodesy::parameterizationDistortion(geom, r.param.uv);
    }
    addDistortionJson(ctx, geom, r);
    nlohmann::json cj = nlohmann::json::array();
    for (const auto& c : q.corners) cj.push_back(vecJson(c));
    ctx.result["corners"] = cj;
    ctx.result["side_lengths"] = q.curveLength;
    ctx.result["bridged"] = q.bridged;
    ctx.result["inside_nodes"] = q.insideNodes;
    if (r.param.coveredVertices == 0)
        ctx.note(geom.sourcePath + ": no vertex lies inside the quadrilateral; distortion not measured");
    else if (!r.distortion.available)
        ctx.note(geom.sourcePath + ": no element lies entirely inside the quadrilateral; distortion not measured");
    return r;
}

} // namespace

void addLocalParamOptions(CLI::App* cmd, LocalParamArgs& a)
{
    auto* center = cmd->add_option("--center", a.center, "Centre of the decal on the surface, X,Y,Z");
    auto* corners = cmd->add_option("--corners", a.corners,
                                    "Corner points X,Y,Z;X,Y,Z;X,Y,Z;X,Y,Z of the image's (0,0), (1,0), (1,1), "
                                    "(0,1) (counter-clockwise seen from the side the decal is viewed from): "
                                    "geodesics between consecutive corners bound the decal")
                        ->excludes(center);
    cmd->add_option("--curves", a.curves, std::string("Boundary curves of the decal: ") + kCurvesFormatHelp)
        ->excludes(center)
        ->excludes(corners);
    auto* up = cmd->add_option("--up", a.up, "--center: the image's up (+v) follows this direction X,Y,Z "
                                             "projected into the tangent plane at the centre");
    cmd->add_option("--tangent", a.tangent, "--center: the image's +u direction X,Y,Z (instead of --up)")->excludes(up);
    cmd->add_option("--normal", a.normal, "--center: side the decal is seen from, X,Y,Z (default: the crust "
                                          "normal at the centre)");
    cmd->add_option("--size", a.size, "--center: side of the decal square: S (model units) or S% of the "
                                      "bounding-box diagonal (default 20%)");
    cmd->add_option("--rotate", a.rotate, "--center: counter-clockwise rotation of the image about the normal, "
                                          "degrees")
        ->capture_default_str();
    addCrustOptions(cmd, a.crust);
}

void checkLocalParamArgs(const LocalParamArgs& a)
{
    const int modes = !a.center.empty() + !a.corners.empty() + !a.curves.empty();
    if (modes != 1) throw CLI::ValidationError("--center", "give one of --center, --corners or --curves");
    if (a.center.empty()) {
        const char* given = !a.up.empty()        ? "--up"
                            : !a.tangent.empty() ? "--tangent"
                            : !a.normal.empty()  ? "--normal"
                            : !a.size.empty()    ? "--size"
                            : a.rotate != 0      ? "--rotate"
                                                 : nullptr;
        if (given)
            throw CLI::ValidationError(given, std::string(given) + " applies to --center only (the corners or "
                                                                   "curves fix the decal's frame and size)");
        if (!a.corners.empty()) parseCorners(a.corners);
        return;
    }
    parsePoint(a.center, "--center");
    if (!a.up.empty()) parsePoint(a.up, "--up");
    if (!a.tangent.empty()) parsePoint(a.tangent, "--tangent");
    if (!a.up.empty() && !a.tangent.empty())
        throw CLI::ValidationError("--up", "give either --up or --tangent, not both");
    for (const auto* d : {&a.up, &a.tangent, &a.normal}) {
        if (d->empty()) continue;
        const Vec3 v = parsePoint(*d, d == &a.up ? "--up" : d == &a.tangent ? "--tangent" : "--normal");
        if (geodesy::norm(v) == 0)
            throw CLI::ValidationError(d == &a.up ? "--up" : d == &a.tangent ? "--tangent" : "--normal",
                                       "the direction must not be zero");
    }
    if (!std::isfinite(a.rotate)) throw CLI::ValidationError("--rotate", "expected a finite angle in degrees");
    if (!a.size.empty()) {
        // The percent form needs the geometry; check the number only.
        io::RawGeometry probe;
        probe.positions = {{0, 0, 0}, {1, 0, 0}};
        decalSize(a.size, probe);
    }
}

LocalParamResult runLocalParam(Context& ctx, const io::RawGeometry& geom, const LocalParamArgs& a)
{
    if (a.center.empty()) return runQuadParam(ctx, geom, a);
    geodesy::CenterParamOptions po;
    const Vec3 center = parsePoint(a.center, "--center");
    if (!a.up.empty()) po.up = parsePoint(a.up, "--up");
    if (!a.tangent.empty()) po.tangent = parsePoint(a.tangent, "--tangent");
    if (!a.normal.empty()) po.normal = parsePoint(a.normal, "--normal");
    po.size = decalSize(a.size, geom);
    po.rotationDeg = a.rotate;

    PreparedCrust pc = prepareCrust(ctx, geom, a.crust);
    LocalParamResult r;
    r.mode = "center";
    r.size = po.size;
    {
        auto t = ctx.phase("param");
        geodesy::CrustDistanceOptions o;
        o.progress = ctx.progress();
        const geodesy::CrustDistanceSolver solver(geom, pc.crust, *pc.nodes, &pc.normals, o);
        try {
            r.param = geodesy::centerPointParam(solver, center, po);
        } catch (const InputError& e) {
            throw InputError(e.file(), "--center: " + e.detail());
        } catch (const std::invalid_argument& e) {
            // Only the orientation can be wrong here (the rest was checked at parse time).
            throw CLI::ValidationError(a.up.empty() ? "--tangent" : "--up", e.what());
        }
    }
    {
        auto t = ctx.phase("distortion");
        r.distortion = geodesy::parameterizationDistortion(geom, r.param.uv);
    }
    addDistortionJson(ctx, geom, r);
    ctx.result["size"] = r.size;
    ctx.result["rotate"] = a.rotate;
    if (r.param.coveredVertices == 0)
        ctx.note(geom.sourcePath + ": no vertex lies inside the decal square (size " + std::to_string(r.size) +
                 "); try a larger --size");
    else if (!r.distortion.available)
        ctx.note(geom.sourcePath + ": no element lies entirely inside the decal; distortion not measured");
    return r;
}

void addParamCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "param",
        "Local parameterisation on the crust (thesis 10.4), one of:\n"
        "  --center: the polar map of the crust distance (d, theta) to (u, v), rotated and scaled\n"
        "    so that the square of side --size centred at --center maps to [0,1]^2;\n"
        "  --corners A;B;C;D: geodesics between consecutive corners bound a quadrilateral; the\n"
        "    distance fields of opposite sides are blended, u = d_u0/(d_u0 + d_u1) and likewise\n"
        "    v, so that A, B, C, D map to (0,0), (1,0), (1,1), (0,1);\n"
        "  --curves FILE: the same blend for four given curves u0, v0, u1, v1 (an OBJ with four\n"
        "    `l` polylines in that order, each in either direction, meeting at their ends).\n"
        "Outside the quadrilateral (where the fields of a pair of opposite sides grow the same\n"
        "way) (u, v) continues beyond [0,1]^2. Works across holes and gaps (with --close-gaps),\n"
        "on soups and point clouds. Reports the angle and area distortion over the covered region.\n\n"
        "Examples:\n"
        "  quadcrust param scan.ply --center 0.1,0.2,0.3 --up 0,0,1 --size 5% -o uv.obj --json\n"
        "  quadcrust param part.obj --corners '0,0,1;1,0,1;1,1,1;0,1,1' -o uv.ply");
    auto a = std::make_shared<ParamArgs>();
    cmd->add_option("INPUT", a->input, "Mesh, soup or point cloud (OBJ, OFF, PLY, STL, PCD, XYZ)")->required();
    cmd->add_option("-o,--output", a->output,
                    "Result: .obj (the input with one vt per vertex; unreached vertices get -1 -1), "
                    ".ply (float u, v properties, nan unreached) or .csv (x,y,z,u,v)")
        ->required();
    cmd->add_option("--preview", a->preview, "Also render a (u, v) checkerboard (8x8, orange square top left) of the decal region to this PNG");
    addLocalParamOptions(cmd, a->local);

    cmd->callback([&ctx, a] {
        checkLocalParamArgs(a->local);
        const std::string ext = lowerExtensionOf(a->output);
        if (ext != "obj" && ext != "ply" && ext != "csv")
            throw CLI::ValidationError("--output", "expected a .obj, .ply or .csv file, got '" + a->output + "'");
        if (!a->preview.empty() && lowerExtensionOf(a->preview) != "png")
            throw CLI::ValidationError("--preview", "expected a .png file, got '" + a->preview + "'");

        ctx.run = [&ctx, a] {
            io::RawGeometry geom = ctx.readGeometry(a->input);
            const LocalParamResult r = runLocalParam(ctx, geom, a->local);
            {
                auto t = ctx.phase("write");
                writeParam(a->output, geom, r.param.uv);
            }
            if (!a->preview.empty()) {
                auto t = ctx.phase("preview");
                RenderOptions ro;
                const auto view = viewFacing(r);
                ro.azimuthDeg = view[0];
                ro.elevationDeg = view[1];
                if (r.mode == "center") ro.dots.push_back({r.param.center, {1.0, 1.0, 1.0}, 5});
                for (const auto& c : r.corners) ro.dots.push_back({c, {1.0, 1.0, 1.0}, 4});
                renderDecalToPng(a->preview, geom, r.param.uv, checkerboardImage(), ro);
                ctx.result["preview"] = a->preview;
            }
            ctx.result["input"] = a->input;
            ctx.result["output"] = a->output;
            std::string line = a->input + ": " + (r.mode == "center" ? "center-point" : r.mode == "corners" ? "corner-point" : "boundary-curve") +
                               " parameterisation: " + std::to_string(r.param.coveredVertices) + " of " +
                               std::to_string(geom.vertexCount()) + " vertices in the decal region";
            if (r.distortion.available)
                line += ", angle distortion mean " + std::to_string(r.distortion.angle.mean) + " median " +
                        std::to_string(r.distortion.angle.median) + " max " +
                        std::to_string(r.distortion.angle.max) + ", area distortion mean " +
                        std::to_string(r.distortion.area.mean);
            ctx.say(line + " -> " + a->output);
        };
    });
}

} // namespace quadcrust::tools
