// SPDX-License-Identifier: MPL-2.0
/// @file cmd_render.cpp
/// @brief `quadcrust render INPUT [--field F.ply[:P]] [--uv F.obj] [--polyline F.obj] [--view
/// AZ,EL] [--size W,H] -o OUT.png`: pictures of an input with a scalar field (colour map and
/// isolines), a (u, v) parameterisation (checkerboard or a decal image) and polylines, through
/// the software renderer of tools/render.h.
#include "io/errors.h"
#include "io/image.h"
#include "io/read.h"
#include "io/read_png.h"
#include "tools/center_param.h"
#include "tools/cli_context.h"
#include "tools/polyline_obj.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace quadcrust::tools {

namespace {

/// Colour of --polyline overlays: magenta, rare on models and absent from the colour map.
constexpr std::array<double, 3> kPolylineRgb{0.85, 0.10, 0.75};

/// @brief Options of `render`; shared_ptr so the callbacks can own them.
struct RenderArgs {
    std::string input;
    std::string output;
    std::string field;                  ///< FILE.ply or FILE.ply:PROPERTY
    std::string uv;                     ///< FILE.obj (vt per vertex) or FILE.ply (u, v properties)
    std::string image;                  ///< decal image for --uv instead of the checkerboard
    std::vector<std::string> polylines; ///< OBJ files with `l` elements
    std::string view = "35,25";
    std::string size = "800,800";
    std::string up = "z";
    int isolines = 10;
    bool defects = false;
};

/// @brief Two numbers `A,B` given to @p option.
/// @throw CLI::ValidationError if it is not two finite numbers.
std::array<double, 2> parsePair(const std::string& text, const std::string& option, const std::string& what)
{
    const auto comma = text.find(',');
    std::array<double, 2> out{};
    bool ok = comma != std::string::npos && text.find(',', comma + 1) == std::string::npos;
    for (int k = 0; ok && k < 2; ++k) {
        const std::string part = k == 0 ? text.substr(0, comma) : text.substr(comma + 1);
        std::size_t used = 0;
        try {
            out[k] = std::stod(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        ok = !part.empty() && used == part.size() && std::isfinite(out[k]);
    }
    if (!ok) throw CLI::ValidationError(option, "expected " + what + ", got '" + text + "'");
    return out;
}

/// @brief `FILE.ply:PROPERTY` → {FILE.ply, PROPERTY}; a colon that does not follow `.ply` is
/// part of the file name.
std::array<std::string, 2> splitField(const std::string& spec)
{
    const auto colon = spec.find_last_of(':');
    if (colon != std::string::npos && colon >= 4 && lowerExtensionOf(spec.substr(0, colon)) == "ply" &&
        spec.find('/', colon) == std::string::npos)
        return {spec.substr(0, colon), spec.substr(colon + 1)};
    return {spec, ""};
}

void checkVertexCount(const std::string& file, std::size_t count, const io::RawGeometry& geom, const char* what)
{
    if (count != geom.vertexCount())
        throw InputError(file, std::string("has ") + std::to_string(count) + " " + what + " but " + geom.sourcePath +
                                   " has " + std::to_string(geom.vertexCount()) + " vertices (one per vertex needed)");
}

/// @brief (u, v) per vertex of @p geom from --uv @p path (see the option's help).
std::vector<std::array<double, 2>> readUv(const std::string& path, const io::RawGeometry& geom)
{
    std::vector<std::array<double, 2>> uv;
    if (lowerExtensionOf(path) == "ply") {
        const auto u = io::readPlyVertexScalar(path, "u"), v = io::readPlyVertexScalar(path, "v");
        checkVertexCount(path, u.values.size(), geom, "vertices");
        uv.resize(u.values.size());
        for (std::size_t i = 0; i < uv.size(); ++i) uv[i] = {u.values[i], v.values[i]};
    } else {
        ObjPolylines obj = readObjPolylines(path);
        checkVertexCount(path, obj.texcoords.size(), geom, "texture coordinates (vt)");
        uv = std::move(obj.texcoords);
    }
    return uv;
}

} // namespace

void addRenderCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "render",
        "Picture of an input (orthographic, z-buffered, Lambert shaded; faces, or point splats\n"
        "for point clouds) with, optionally, a scalar field as a colour map with isolines\n"
        "(--field), a (u, v) map as a checkerboard or a decal image (--uv, --image), and\n"
        "polylines drawn over it in magenta (--polyline). Grey where a field is inf or NaN or\n"
        "(u, v) lies outside [0,1]^2. No display or GPU needed.\n\n"
        "Examples:\n"
        "  quadcrust distance part.obj --source-vertex 0 -o d.ply && quadcrust render part.obj --field d.ply:distance -o d.png\n"
        "  quadcrust param part.obj --corners '0,0,1;1,0,1;1,1,1;0,1,1' -o uv.obj && quadcrust render part.obj --uv uv.obj --view -90,90 -o uv.png\n"
        "  quadcrust path part.obj --from 0,0,1 --to 1,1,1 -o p.obj && quadcrust render part.obj --polyline p.obj -o p.png");
    auto a = std::make_shared<RenderArgs>();
    cmd->add_option("INPUT", a->input, "Mesh, soup or point cloud (OBJ, OFF, PLY, STL, PCD, XYZ)")->required();
    cmd->add_option("-o,--output", a->output, "The picture (.png)")->required();
    auto* field = cmd->add_option("--field", a->field,
                                  "Scalar per vertex from a PLY with the input's vertices: FILE.ply:PROPERTY, or "
                                  "FILE.ply for its first property that is not a position, normal or colour "
                                  "(e.g. the output of `distance -o F.ply`)");
    auto* uv = cmd->add_option("--uv", a->uv,
                               "(u, v) per vertex: an OBJ with one vt per vertex in vertex order (as `param -o "
                               "UV.obj` writes) or a PLY with float properties u and v")
                   ->excludes(field);
    cmd->add_option("--image", a->image, "With --uv: map this PNG over [0,1]^2 instead of the 8x8 checkerboard")
        ->needs(uv);
    cmd->add_option("--polyline", a->polylines, "Draw the `l` polylines of this OBJ file (repeatable)");
    cmd->add_option("--view", a->view, "View direction AZ,EL in degrees: azimuth around the up axis, elevation "
                                       "above the plane normal to it, -90..90 (azimuth 0 looks from +x; -90,90 looks down -z with +x right "
                                       "and +y up)")
        ->capture_default_str();
    cmd->add_option("--up", a->up, "Model axis that points up in the picture: x, y or z")
        ->check(CLI::IsMember({"x", "y", "z"}))
        ->capture_default_str();
    cmd->add_option("--size", a->size, "Picture size W,H in pixels (16..8192 each)")->capture_default_str();
    cmd->add_option("--isolines", a->isolines, "With --field: number of isolines over the field's range (0 = none)")
        ->check(CLI::Range(0, 1000))
        ->capture_default_str();
    cmd->add_flag("--defects", a->defects, "Draw boundary edges red and non-manifold edges blue");

    cmd->callback([&ctx, a] {
        // === Usage checks at parse time
        if (lowerExtensionOf(a->output) != "png")
            throw CLI::ValidationError("--output", "expected a .png file, got '" + a->output + "'");
        const auto view = parsePair(a->view, "--view", "AZ,EL in degrees");
        if (view[1] < -90 || view[1] > 90)
            throw CLI::ValidationError("--view", "elevation must lie in [-90, 90] degrees, got '" + a->view + "'");
        const auto size = parsePair(a->size, "--size", "W,H in pixels");
        for (double s : size)
            if (s < 16 || s > 8192 || s != std::floor(s))
                throw CLI::ValidationError("--size", "width and height must be whole numbers in [16, 8192], got '" +
                                                         a->size + "'");
        if (!a->field.empty() && lowerExtensionOf(splitField(a->field)[0]) != "ply")
            throw CLI::ValidationError("--field", "expected FILE.ply or FILE.ply:PROPERTY, got '" + a->field + "'");

        ctx.run = [&ctx, a, view, size] {
            io::RawGeometry geom;
            RenderOptions ro;
            ro.azimuthDeg = view[0];
            ro.elevationDeg = view[1];
            ro.width = int(size[0]);
            ro.height = int(size[1]);
            ro.upAxis = a->up == "x" ? std::array<double, 3>{1, 0, 0}
                        : a->up == "y" ? std::array<double, 3>{0, 1, 0}
                                       : std::array<double, 3>{0, 0, 1};
            ro.markDefects = a->defects;
            std::vector<std::array<double, 2>> uv;
            io::Image image;
            std::size_t segments = 0;
            {
                auto t = ctx.phase("read");
                io::ReadOptions rdo;
                rdo.progress = ctx.progress();
                geom = io::read(a->input, rdo);
                if (!a->field.empty()) {
                    const auto spec = splitField(a->field);
                    io::PlyVertexScalar f = io::readPlyVertexScalar(spec[0], spec[1]);
                    checkVertexCount(spec[0], f.values.size(), geom, "vertices");
                    ro.scalar = std::move(f.values);
                    ro.isolines = a->isolines;
                    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
                    std::size_t finite = 0;
                    for (double s : ro.scalar)
                        if (std::isfinite(s)) lo = std::min(lo, s), hi = std::max(hi, s), ++finite;
                    ctx.result["field"] = f.name;
                    ctx.result["field_finite"] = finite;
                    if (finite) ctx.result["field_range"] = nlohmann::json::array({lo, hi});
                }
                if (!a->uv.empty()) {
                    uv = readUv(a->uv, geom);
                    image = a->image.empty() ? checkerboardImage() : io::readPng(a->image);
                }
                for (const auto& p : a->polylines) {
                    const ObjPolylines obj = readObjPolylines(p);
                    if (obj.lines.empty()) throw InputError(p, "has no `l` polylines to draw");
                    for (const auto& line : obj.lines)
                        for (std::size_t i = 1; i < line.size(); ++i) {
                            ro.segments.push_back({line[i - 1], line[i], kPolylineRgb, 2.0});
                            ++segments;
                        }
                }
            }
            {
                auto t = ctx.phase("render");
                if (!uv.empty()) {
                    renderDecalToPng(a->output, geom, uv, image, ro);
                } else {
                    renderToPng(a->output, geom, ro);
                }
            }
            ctx.result["input"] = a->input;
            ctx.result["output"] = a->output;
            ctx.result["view"] = nlohmann::json::array({view[0], view[1]});
            ctx.result["size"] = nlohmann::json::array({int(size[0]), int(size[1])});
            ctx.result["up"] = a->up;
            ctx.result["segments"] = segments;
            ctx.say(a->input + ": " + std::to_string(int(size[0])) + "x" + std::to_string(int(size[1])) +
                    " picture" + (ro.scalar.empty() ? "" : " of " + ctx.result["field"].get<std::string>()) +
                    (uv.empty() ? "" : " with (u, v) from " + a->uv) +
                    (segments ? ", " + std::to_string(segments) + " polyline segments" : "") + " -> " + a->output);
        };
    });
}

} // namespace quadcrust::tools
