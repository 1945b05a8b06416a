// SPDX-License-Identifier: MPL-2.0
/// @file cmd_decal.cpp
/// @brief `quadcrust decal INPUT --image DECAL.png (--center X,Y,Z … | --corners A;B;C;D |
/// --curves FILE) -o OUT.obj|.ply`: decal texturing with the center-point, corner-point or
/// boundary-curve parameterisation (thesis 10.4), across holes, gaps and loose components
/// wherever the crust bridges them.
///
/// OBJ output: the input with one texture coordinate per vertex, an MTL and a texture
/// `<stem>_decal.png` beside the OBJ. The texture is the decal image with a one-texel border
/// of alpha 0 in the base colour; (u, v) outside [0,1]² (and unreached vertices) are clamped
/// onto that border, so the decal appears once, whatever wrap mode a viewer uses, and the rest
/// of the model shows the base colour (`-clamp on` is also set in the MTL for viewers that
/// implement it). PLY output: the decal baked into vertex colours, bilinearly sampled and alpha
/// blended over the input's colours or a light grey — the only choice for point clouds.
#include "geodesy/parameterization.h"
#include "io/errors.h"
#include "io/image.h"
#include "io/read.h"
#include "io/read_png.h"
#include "io/write.h"
#include "tools/center_param.h"
#include "tools/cli_context.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace quadcrust::tools {

namespace {

/// Base colour where there is no decal (and under its transparent parts): light grey.
constexpr std::array<std::uint8_t, 3> kBase{204, 204, 204};

/// @brief Options of `decal`; shared_ptr so the callbacks can own them.
struct DecalArgs {
    std::string input;
    std::string image;
    std::string output;
    std::string preview;
    LocalParamArgs local;
};

/// @brief `dir/model.obj` → `dir/model_decal.png`.
std::string texturePathFor(const std::string& objPath)
{
    const auto slash = objPath.find_last_of('/');
    const auto dot = objPath.find_last_of('.');
    const bool hasExt = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
    return (hasExt ? objPath.substr(0, dot) : objPath) + "_decal.png";
}

std::string fileName(const std::string& p)
{
    const auto slash = p.find_last_of('/');
    return slash == std::string::npos ? p : p.substr(slash + 1);
}

/// @brief The decal with a one-texel border of alpha 0 in the base colour (see file comment).
io::Image paddedTexture(const io::Image& decal)
{
    io::Image t(decal.width + 2, decal.height + 2,
                (std::uint32_t(kBase[0]) << 24) | (std::uint32_t(kBase[1]) << 16) | (std::uint32_t(kBase[2]) << 8));
    for (int y = 0; y < decal.height; ++y)
        std::copy_n(decal.rgba.data() + std::size_t(y) * decal.width * 4, std::size_t(decal.width) * 4,
                    t.pixel(1, y + 1));
    return t;
}

void writeDecalObj(const std::string& output, const io::RawGeometry& geom, const std::vector<std::array<double, 2>>& uv,
                   const io::Image& decal)
{
    const io::Image tex = paddedTexture(decal);
    const std::string texPath = texturePathFor(output);
    // [0,1]² of the decal → the interior of the padded texture; anything else → the border
    // texel centres.
    const double w = decal.width, h = decal.height;
    const double lowS = 0.5 / (w + 2), lowT = 0.5 / (h + 2);
    io::ObjWriteOptions oo;
    oo.texcoords.resize(uv.size());
    for (std::size_t i = 0; i < uv.size(); ++i) {
        const double u = std::isfinite(uv[i][0]) ? uv[i][0] : -1.0;
        const double v = std::isfinite(uv[i][1]) ? uv[i][1] : -1.0;
        double s = (1 + u * w) / (w + 2), t = (1 + v * h) / (h + 2);
        s = std::clamp(s, lowS, 1 - lowS);
        t = std::clamp(t, lowT, 1 - lowT);
        oo.texcoords[i] = {float(s), float(t)};
    }
    oo.material = "decal";
    oo.textureImage = "-clamp on " + fileName(texPath);
    // The texture first: an OBJ whose map_Kd is missing is worse than a stray texture.
    io::writePng(texPath, tex);
    io::writeObj(output, geom, oo);
}

/// @brief The decal baked into vertex colours (see file comment).
void bakeColors(io::RawGeometry& geom, const std::vector<std::array<double, 2>>& uv, const io::Image& decal)
{
    const bool hadColors = geom.hasColors();
    if (!hadColors) geom.colors.assign(geom.vertexCount(), {kBase[0], kBase[1], kBase[2], 255});
    for (std::size_t i = 0; i < uv.size(); ++i) {
        const double u = uv[i][0], v = uv[i][1];
        if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1)) continue;
        const auto s = sampleImageBilinear(decal, u, v);
        auto& c = geom.colors[i];
        for (int q = 0; q < 3; ++q)
            c[q] = std::uint8_t(std::clamp(255.0 * s[q] + (1 - s[3]) * c[q], 0.0, 255.0) + 0.5);
    }
}

} // namespace

void addDecalCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "decal",
        "Decal texturing (thesis 10.4): the image's square of side --size is centred at\n"
        "--center, up along --up (or +u along --tangent), rotated by --rotate degrees; or its\n"
        "corners (bottom left, bottom right, top right, top left) are pinned to --corners A;B;C;D\n"
        "and its sides follow the geodesics between them; or its sides follow --curves FILE\n"
        "(see `quadcrust param --help`). Works across holes and gaps (with --close-gaps), on\n"
        "soups and point clouds.\n"
        "  .obj: the input with one vt per vertex + an MTL + OUT_decal.png (the image with a\n"
        "        transparent one-texel border; uv outside the square are clamped onto it).\n"
        "  .ply: the decal baked into vertex colours over light grey (or the input's colours).\n\n"
        "Examples:\n"
        "  quadcrust decal part.obj --image logo.png --center 0,0.1,0.5 --up 0,0,1 --size 3% -o part_logo.obj\n"
        "  quadcrust decal scan.xyz --image logo.png --center 1,2,3 --size 0.2 -o scan_logo.ply --preview p.png\n"
        "  quadcrust decal part.obj --image logo.png --corners '0,0,1;1,0,1;1,1,1;0,1,1' -o part_logo.ply");
    auto a = std::make_shared<DecalArgs>();
    cmd->add_option("INPUT", a->input, "Mesh, soup or point cloud (OBJ, OFF, PLY, STL, PCD, XYZ)")->required();
    cmd->add_option("--image", a->image, "The decal image (PNG; alpha is honoured)")->required();
    cmd->add_option("-o,--output", a->output, "Result: .obj (+ .mtl + _decal.png) or .ply (vertex colours)")
        ->required();
    cmd->add_option("--preview", a->preview, "Also render the decalled model to this PNG");
    addLocalParamOptions(cmd, a->local);

    cmd->callback([&ctx, a] {
        checkLocalParamArgs(a->local);
        const std::string ext = lowerExtensionOf(a->output);
        if (ext != "obj" && ext != "ply")
            throw CLI::ValidationError("--output", "expected a .obj or .ply file, got '" + a->output + "'");
        if (!a->preview.empty() && lowerExtensionOf(a->preview) != "png")
            throw CLI::ValidationError("--preview", "expected a .png file, got '" + a->preview + "'");
        if (ext == "obj" && !a->preview.empty() && a->preview == texturePathFor(a->output))
            throw CLI::ValidationError("--preview", "'" + a->preview + "' is the texture the OBJ output writes");

        ctx.run = [&ctx, a, ext] {
            // === Inputs (the image first: a bad image fails before the crust is built)
            io::Image decal;
            {
                auto t = ctx.phase("read_image");
                decal = io::readPng(a->image);
            }
            io::RawGeometry geom = ctx.readGeometry(a->input);
            const LocalParamResult r = runLocalParam(ctx, geom, a->local);
            {
                auto t = ctx.phase("write");
                if (ext == "obj") {
                    writeDecalObj(a->output, geom, r.param.uv, decal);
                    ctx.result["texture"] = texturePathFor(a->output);
                } else {
                    bakeColors(geom, r.param.uv, decal);
                    io::writePly(a->output, geom);
                }
            }
            if (!a->preview.empty()) {
                auto t = ctx.phase("preview");
                // Looking at the decal along the normal at its centre.
                RenderOptions ro;
                const auto view = viewFacing(r);
                ro.azimuthDeg = view[0];
                ro.elevationDeg = view[1];
                for (const auto& c : r.corners) ro.dots.push_back({c, {1.0, 1.0, 1.0}, 4});
                renderDecalToPng(a->preview, geom, r.param.uv, decal, ro,
                                 {kBase[0] / 255.0, kBase[1] / 255.0, kBase[2] / 255.0});
                ctx.result["preview"] = a->preview;
            }
            ctx.result["input"] = a->input;
            ctx.result["image"] = a->image;
            ctx.result["image_size"] = nlohmann::json::array({decal.width, decal.height});
            ctx.result["output"] = a->output;
            std::string line = a->input + ": decal " + a->image + " (" + std::to_string(decal.width) + "x" +
                               std::to_string(decal.height) +
                               (r.mode == "center" ? ", side " + std::to_string(r.size) : ", " + r.mode) + ") on " +
                               std::to_string(r.param.coveredVertices) + " of " +
                               std::to_string(geom.vertexCount()) + " vertices";
            if (r.distortion.available)
                line += ", angle distortion mean " + std::to_string(r.distortion.angle.mean) + " max " +
                        std::to_string(r.distortion.angle.max);
            ctx.say(line + " -> " + a->output);
        };
    });
}

} // namespace quadcrust::tools
