// SPDX-License-Identifier: MPL-2.0
/// @file cmd_param.cpp
/// @brief `quadcrust param INPUT --center X,Y,Z … -o OUT`: the center-point parameterisation
/// (thesis 10.4) per input vertex / point, and the center-point options shared with `decal`
/// (tools/center_param.h).
#include "geodesy/crust_distance.h"
#include "geodesy/parameterization.h"
#include "io/errors.h"
#include "io/image.h"
#include "io/read.h"
#include "io/write.h"
#include "tools/center_param.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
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
    CenterArgs center;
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

/// @brief The preview texture: an 8×8 checkerboard over [0,1]², white and teal, with the
/// top-left square orange so the orientation shows (up = +v, right = +u).
io::Image checkerImage()
{
    constexpr int kSide = 256, kSquare = kSide / 8;
    io::Image img(kSide, kSide);
    for (int y = 0; y < kSide; ++y)
        for (int x = 0; x < kSide; ++x) {
            const int a = x / kSquare, b = y / kSquare;
            std::uint32_t c = (a + b) % 2 ? 0x2a9d8fffu : 0xf4f4f4ffu;
            if (a == 0 && b == 0) c = 0xf4a261ffu;
            std::uint8_t* p = img.pixel(x, y);
            for (int q = 0; q < 4; ++q) p[q] = std::uint8_t(c >> (24 - 8 * q));
        }
    return img;
}

} // namespace

std::string lowerExtensionOf(const std::string& path)
{
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    std::string e = path.substr(dot + 1);
    for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
    return e;
}

std::array<double, 2> viewFacing(const CenterResult& r)
{
    const Vec3 n = geodesy::normalized(r.param.normal);
    if (geodesy::norm(n) == 0) return {35, 25};
    const double el = std::asin(std::clamp(n[2], -1.0, 1.0)) * 180 / M_PI;
    // Straight down the z axis the azimuth is free; keep the renderer's frame well defined.
    const double az = std::hypot(n[0], n[1]) > 1e-6 ? std::atan2(n[1], n[0]) * 180 / M_PI : 35.0;
    return {az, std::clamp(el, -89.0, 89.0)};
}

void addCenterOptions(CLI::App* cmd, CenterArgs& a)
{
    cmd->add_option("--center", a.center, "Centre of the decal on the surface, X,Y,Z")->required();
    auto* up = cmd->add_option("--up", a.up, "The image's up (+v) follows this direction X,Y,Z projected into "
                                             "the tangent plane at the centre");
    cmd->add_option("--tangent", a.tangent, "The image's +u direction X,Y,Z (instead of --up)")->excludes(up);
    cmd->add_option("--normal", a.normal, "Side the decal is seen from, X,Y,Z (default: the crust normal "
                                          "at the centre)");
    cmd->add_option("--size", a.size, "Side of the decal square: S (model units) or S% of the "
                                      "bounding-box diagonal (default 20%)");
    cmd->add_option("--rotate", a.rotate, "Counter-clockwise rotation of the image about the normal, degrees")
        ->capture_default_str();
    addCrustOptions(cmd, a.crust);
}

void checkCenterArgs(const CenterArgs& a)
{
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

CenterResult runCenterParam(Context& ctx, const io::RawGeometry& geom, const CenterArgs& a)
{
    geodesy::CenterParamOptions po;
    const Vec3 center = parsePoint(a.center, "--center");
    if (!a.up.empty()) po.up = parsePoint(a.up, "--up");
    if (!a.tangent.empty()) po.tangent = parsePoint(a.tangent, "--tangent");
    if (!a.normal.empty()) po.normal = parsePoint(a.normal, "--normal");
    po.size = decalSize(a.size, geom);
    po.rotationDeg = a.rotate;

    PreparedCrust pc = prepareCrust(ctx, geom, a.crust);
    CenterResult r;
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
    const auto& p = r.param;
    ctx.result["covered_vertices"] = p.coveredVertices;
    ctx.result["reached_vertices"] = p.reachedVertices;
    ctx.result["vertices"] = geom.vertexCount();
    ctx.result["angle_distortion"] = meanMaxJson(r.distortion, r.distortion.angle);
    ctx.result["area_distortion"] = meanMaxJson(r.distortion, r.distortion.area);
    ctx.result["distortion_elements"] = r.distortion.elements;
    ctx.result["distortion_from"] = r.distortion.fromPoints ? "points" : "faces";
    ctx.result["size"] = r.size;
    ctx.result["rotate"] = a.rotate;
    ctx.result["center"] = vecJson(p.center);
    ctx.result["normal"] = vecJson(p.normal);
    ctx.result["u_axis"] = vecJson(p.uAxis);
    ctx.result["v_axis"] = vecJson(p.vAxis);
    if (p.coveredVertices == 0)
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
        "Local parameterisation around a centre point (thesis 10.4): the polar map of the\n"
        "crust distance (d, theta) to (u, v), rotated and scaled so that the square of side\n"
        "--size centred at --center maps to [0,1]^2 ((0.5, 0.5) at the centre). Works across\n"
        "holes and gaps (with --close-gaps), on soups and point clouds. Reports the angle and\n"
        "area distortion over the covered region.\n\n"
        "Example:\n"
        "  quadcrust param scan.ply --center 0.1,0.2,0.3 --up 0,0,1 --size 5% -o uv.obj --json");
    auto a = std::make_shared<ParamArgs>();
    cmd->add_option("INPUT", a->input, "Mesh, soup or point cloud (OBJ, OFF, PLY, STL, PCD, XYZ)")->required();
    cmd->add_option("-o,--output", a->output,
                    "Result: .obj (the input with one vt per vertex; unreached vertices get -1 -1), "
                    ".ply (float u, v properties, nan unreached) or .csv (x,y,z,u,v)")
        ->required();
    cmd->add_option("--preview", a->preview, "Also render a (u, v) checkerboard (8x8, orange square top left) of the decal square to this PNG");
    addCenterOptions(cmd, a->center);

    cmd->callback([&ctx, a] {
        checkCenterArgs(a->center);
        const std::string ext = lowerExtensionOf(a->output);
        if (ext != "obj" && ext != "ply" && ext != "csv")
            throw CLI::ValidationError("--output", "expected a .obj, .ply or .csv file, got '" + a->output + "'");
        if (!a->preview.empty() && lowerExtensionOf(a->preview) != "png")
            throw CLI::ValidationError("--preview", "expected a .png file, got '" + a->preview + "'");

        ctx.run = [&ctx, a] {
            io::RawGeometry geom;
            {
                auto t = ctx.phase("read");
                io::ReadOptions ro;
                ro.progress = ctx.progress();
                geom = io::read(a->input, ro);
            }
            const CenterResult r = runCenterParam(ctx, geom, a->center);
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
                ro.dots.push_back({r.param.center, {1.0, 1.0, 1.0}, 5});
                renderDecalToPng(a->preview, geom, r.param.uv, checkerImage(), ro);
                ctx.result["preview"] = a->preview;
            }
            ctx.result["input"] = a->input;
            ctx.result["output"] = a->output;
            std::string line = a->input + ": center-point parameterisation: " +
                               std::to_string(r.param.coveredVertices) + " of " +
                               std::to_string(geom.vertexCount()) + " vertices in the decal square";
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
