// SPDX-License-Identifier: MPL-2.0
/// @file cmd_field.cpp
/// @brief `quadcrust field INPUT -o FIELD.ply|.obj`: principal-direction cross field and its
/// singularities (layout stage 1, thesis ch. 4), with an optional PNG preview.
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/write.h"
#include "layout/cross_field.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tools/cli_context.h"
#include "tools/field_options.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

namespace quadcrust::tools {

namespace {

/// Half length of a drawn cross arm: a third of the mean link length keeps neighbouring
/// crosses apart.
double armLength(const layout::SurfaceDomain& d)
{
    double sum = 0;
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) sum += d.link(l).length;
    return d.linkCount() ? sum / double(d.linkCount()) / 3 : 1.0;
}

/// Colour of a node by valence, as in thesis Fig. 4.2 (3 red, 5 blue, 6 cyan).
std::array<double, 3> valenceColor(int valence)
{
    switch (valence) {
    case 3: return {0.90, 0.15, 0.12};
    case 5: return {0.15, 0.30, 0.95};
    case 6: return {0.10, 0.85, 0.90};
    case 2: return {1.00, 0.60, 0.00};
    default: return {0.85, 0.20, 0.85};
    }
}

/// OBJ: two line segments per sample (the cross), then one point per singularity.
void writeFieldObj(const std::string& path, const layout::SurfaceDomain& d, const layout::CrossField& f,
                   const layout::SingularityReport& r)
{
    io::detail::AtomicFile out(path);
    std::string buf;
    buf.reserve(1 << 20);
    char line[256];
    auto flush = [&](bool force) {
        if (force || buf.size() > (1u << 20) - 512) {
            out.write(buf);
            buf.clear();
        }
    };
    buf += "# quadcrust field: per face a cross (two segments), then singularities as points\n";
    std::snprintf(line, sizeof line, "# faces %zu singularities %zu euler_characteristic %ld\n",
                  d.sampleCount(), r.nodes.size(), r.eulerCharacteristic);
    buf += line;
    const double h = armLength(d);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto& fr = d.frame(s);
        for (int k = 0; k < 2; ++k) {
            const layout::Vec3 u = layout::directionInFrame(fr, f.theta[s] + k * M_PI / 2);
            for (double sg : {-1.0, 1.0}) {
                std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", fr.origin[0] + sg * h * u[0],
                              fr.origin[1] + sg * h * u[1], fr.origin[2] + sg * h * u[2]);
                buf += line;
            }
        }
        flush(false);
    }
    for (const auto& n : r.nodes) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", n.position[0], n.position[1], n.position[2]);
        buf += line;
    }
    for (std::size_t s = 0; s < d.sampleCount(); ++s) {
        const std::size_t b = 4 * s + 1;
        std::snprintf(line, sizeof line, "l %zu %zu\nl %zu %zu\n", b, b + 1, b + 2, b + 3);
        buf += line;
        flush(false);
    }
    for (std::size_t i = 0; i < r.nodes.size(); ++i) {
        std::snprintf(line, sizeof line, "# singularity valence %d index %g\np %zu\n", r.nodes[i].valence,
                      r.nodes[i].indexQuarters / 4.0, 4 * d.sampleCount() + i + 1);
        buf += line;
    }
    flush(true);
    out.commit();
}

/// PLY: one vertex per face centre (normal = face normal) and one per singularity, with the
/// cross direction and the singularity index/valence as vertex properties.
void writeFieldPly(const std::string& path, const layout::SurfaceDomain& d, const layout::CrossField& f,
                   const layout::SingularityReport& r)
{
    io::RawGeometry g;
    const std::size_t n = d.sampleCount() + r.nodes.size();
    g.positions.reserve(n);
    g.normals.reserve(n);
    io::VertexProperty cx{"cross_x", {}}, cy{"cross_y", {}}, cz{"cross_z", {}}, idx{"singularity_index", {}},
        val{"valence", {}};
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto& fr = d.frame(s);
        const layout::Vec3 u = layout::directionInFrame(fr, f.theta[s]);
        g.positions.push_back(fr.origin);
        g.normals.push_back({float(fr.normal[0]), float(fr.normal[1]), float(fr.normal[2])});
        cx.values.push_back(float(u[0]));
        cy.values.push_back(float(u[1]));
        cz.values.push_back(float(u[2]));
        idx.values.push_back(0);
        val.values.push_back(0);
    }
    for (const auto& s : r.nodes) {
        g.positions.push_back(s.position);
        g.normals.push_back({0, 0, 0});
        cx.values.push_back(0);
        cy.values.push_back(0);
        cz.values.push_back(0);
        idx.values.push_back(float(s.indexQuarters / 4.0));
        val.values.push_back(float(s.valence));
    }
    io::PlyWriteOptions o;
    o.properties = {cx, cy, cz, idx, val};
    io::writePly(path, g, o);
}

} // namespace

void addFieldCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "field", "Principal-direction cross field and its singularities (the irregular nodes of a\n"
                 "quad layout, valence 4(1 - index)).\n\n"
                 "Output: OBJ = per face a cross as two line segments, singularities as points;\n"
                 "PLY = one vertex per face centre with cross_x/y/z, plus one vertex per singularity\n"
                 "with singularity_index and valence.\n\n"
                 "Example:\n  quadcrust field fandisk.off --align-features 40 -o field.obj --preview field.png");
    struct Args {
        std::string input, output, preview;
        FieldArgs field;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("INPUT", a->input, "Closed or open manifold mesh (OBJ, OFF, PLY, STL)")->required();
    cmd->add_option("-o,--output", a->output, "Field file: .obj (crosses as segments) or .ply (vertex properties)")
        ->required();
    addFieldOptions(cmd, a->field);
    cmd->add_option("--preview", a->preview, "Also write a PNG: crosses, singularities coloured by valence");
    cmd->callback([&ctx, a] {
        const std::string ext = lowerExtensionOf(a->output);
        if (ext != "obj" && ext != "ply")
            throw CLI::ValidationError("--output", "must end in .obj or .ply, got '" + a->output + "'");
        ctx.run = [&ctx, a, ext] {
            io::RawGeometry geom = ctx.readGeometry(a->input);
            Stage1 stage1 = runStage1(ctx, geom, a->field);
            const layout::TriangleMeshDomain* domain = stage1.domain.get();
            const layout::CrossField& field = stage1.field;
            const layout::SingularityReport& sing = stage1.singularities;
            {
                auto t = ctx.phase("write");
                if (ext == "obj") writeFieldObj(a->output, *domain, field, sing);
                else writeFieldPly(a->output, *domain, field, sing);
            }

            // === Summary.
            std::map<int, long> byValence;
            for (const auto& n : sing.nodes) ++byValence[n.valence];
            nlohmann::json valences = nlohmann::json::object();
            for (const auto& [v, n] : byValence) valences[std::to_string(v)] = n;
            std::size_t counts[4] = {0, 0, 0, 0};
            for (auto c : field.constraint) ++counts[int(c)];
            ctx.result["input"] = a->input;
            ctx.result["output"] = a->output;
            ctx.result["faces"] = domain->sampleCount();
            ctx.result["singularities"] = sing.nodes.size();
            ctx.result["valences"] = valences;
            // Poincaré–Hopf: interior plus boundary indices (the latter 0 on closed surfaces).
            ctx.result["index_sum"] = double(sing.indexSumQuarters + sing.boundaryIndexSumQuarters) / 4.0;
            ctx.result["interior_index_sum"] = double(sing.indexSumQuarters) / 4.0;
            ctx.result["boundary_index_sum"] = double(sing.boundaryIndexSumQuarters) / 4.0;
            ctx.result["boundary_singularities"] = sing.boundaryNodes.size();
            ctx.result["boundary_rounding_error"] = sing.boundaryRoundingError;
            ctx.result["euler_characteristic"] = sing.eulerCharacteristic;
            ctx.result["closed"] = sing.closed;
            ctx.result["principal_faces"] = counts[int(layout::CrossConstraint::Principal)];
            ctx.result["feature_faces"] = counts[int(layout::CrossConstraint::Feature)];
            ctx.result["boundary_faces"] = counts[int(layout::CrossConstraint::Boundary)];
            ctx.result["integer_variables"] = field.integerVariables;
            ctx.result["solves"] = field.solves;
            ctx.result["smoothness_energy"] = field.smoothnessEnergy;
            ctx.result["split_nodes"] = sing.splitNodes;
            ctx.result["merged_genus1_pair"] = sing.mergedGenus1Pair;

            if (!a->preview.empty()) {
                auto t = ctx.phase("preview");
                RenderOptions ro;
                ro.markDefects = true;
                // Thin the crosses out on big meshes so that the picture stays readable, and
                // lengthen them to the spacing of the ones kept.
                const std::size_t stride = std::max<std::size_t>(1, domain->sampleCount() / 4000);
                const double h = armLength(*domain) * std::sqrt(double(stride)) * 1.2;
                for (std::uint32_t s = 0; s < domain->sampleCount(); s += std::uint32_t(stride)) {
                    const auto& fr = domain->frame(s);
                    for (int k = 0; k < 2; ++k) {
                        const layout::Vec3 u = layout::directionInFrame(fr, field.theta[s] + k * M_PI / 2);
                        RenderOptions::Segment sg;
                        for (int q = 0; q < 3; ++q) {
                            sg.a[q] = fr.origin[q] - h * u[q];
                            sg.b[q] = fr.origin[q] + h * u[q];
                        }
                        sg.rgb = field.constraint[s] == layout::CrossConstraint::Free
                                     ? std::array<double, 3>{0.35, 0.35, 0.38}
                                     : std::array<double, 3>{0.10, 0.45, 0.20};
                        ro.segments.push_back(sg);
                    }
                }
                for (const auto& n : sing.nodes) ro.dots.push_back({n.position, valenceColor(n.valence), 6});
                // Boundary corners: smaller dots, coloured like the interior valence they mimic.
                for (const auto& n : sing.boundaryNodes)
                    ro.dots.push_back({n.position, valenceColor(4 - n.indexQuarters), 4});
                renderToPng(a->preview, geom, ro);
                ctx.result["preview"] = a->preview;
            }

            std::string vs;
            for (const auto& [v, n] : byValence)
                vs += (vs.empty() ? "" : ", ") + std::to_string(n) + "×valence " + std::to_string(v);
            ctx.say(a->input + ": " + std::to_string(domain->sampleCount()) + " faces, " +
                    std::to_string(sing.nodes.size()) + " singularities" + (vs.empty() ? "" : " (" + vs + ")"));
            char line[200];
            std::snprintf(line, sizeof line, "  index sum %g (interior %g + boundary %g), Euler characteristic %ld",
                          double(sing.indexSumQuarters + sing.boundaryIndexSumQuarters) / 4.0,
                          double(sing.indexSumQuarters) / 4.0, double(sing.boundaryIndexSumQuarters) / 4.0,
                          sing.eulerCharacteristic);
            ctx.say(line);
            ctx.say("  field written to " + a->output);
        };
    });
}

} // namespace quadcrust::tools
