// SPDX-License-Identifier: MPL-2.0
/// @file cmd_layout.cpp
/// @brief `quadcrust layout INPUT --stage connectivity -o LAYOUT.obj`: quad layout stages 1
/// and 2 (Campen, "Quad Layouts", thesis ch. 4 and 5; Campen, Bommes, Kobbelt, "Dual Loops
/// Meshing", SIGGRAPH 2012): cross field and singularities, a dual loop arrangement that
/// separates them, and its primalisation into a layout graph. Stage 3 (embedding, quads)
/// does not exist yet.
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/mesh_stats.h"
#include "io/read.h"
#include "layout/cross_field.h"
#include "layout/dual_loop_layout.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tools/cli_context.h"
#include "tools/field_options.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace quadcrust::tools {

namespace {

/// Only clean closed manifold triangle meshes have a stage 2 so far: everything else is
/// rejected here with one line naming the problem (the point domain comes later).
void requireCleanClosedMesh(const io::RawGeometry& geom)
{
    const io::MeshStats s = io::computeStats(geom);
    const std::string& file = geom.sourcePath;
    const std::string later = "; layout supports clean closed manifold triangle meshes only (the point domain comes later)";
    if (s.kind == io::GeometryKind::Points)
        throw InputError(file, "layout: a point set (" + std::to_string(s.vertices) + " points, no faces)" + later);
    if (s.kind == io::GeometryKind::Soup)
        throw InputError(file, "layout: a polygon soup (" + std::to_string(s.duplicatePositionVertices) +
                                   " vertices at duplicate positions, " + std::to_string(s.nonmanifoldEdges) +
                                   " non-manifold edges, " + std::to_string(s.components) + " components)" + later);
    if (s.nonmanifoldVertices > 0)
        throw InputError(file, "layout: " + std::to_string(s.nonmanifoldVertices) + " non-manifold vertices" + later);
    if (s.boundaryEdges > 0)
        throw InputError(file, "layout: the mesh is open (" + std::to_string(s.boundaryLoops) + " boundary loops, " +
                                   std::to_string(s.boundaryEdges) + " boundary edges)" + later);
}

/// The polyline of an arc: its first node, the centres of the faces of its chain, its second node.
std::vector<layout::Vec3> arcPolyline(const layout::TriangleMeshDomain& d, const layout::QuadLayoutGraph& g,
                                      const layout::LayoutArc& a)
{
    std::vector<layout::Vec3> pts;
    pts.push_back(g.nodes[a.nodes[0]].position);
    for (std::uint32_t s : a.faceChain) pts.push_back(d.frame(s).origin);
    pts.push_back(g.nodes[a.nodes[1]].position);
    return pts;
}

/// OBJ: object `nodes` (one point per node, grouped by valence), object `arcs` (one polyline
/// per arc along its face chain), object `loops` (one closed polyline per loop). Comments carry
/// what each element is; every number is printed with a fixed format, so equal layouts give
/// equal bytes.
void writeLayoutObj(const std::string& path, const std::string& input, const layout::TriangleMeshDomain& d,
                    const layout::DualLoopLayout& L)
{
    const layout::QuadLayoutGraph& g = L.graph;
    io::detail::AtomicFile out(path);
    std::string buf;
    char line[256];
    auto vertex = [&](const layout::Vec3& p) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
        buf += line;
    };
    auto flush = [&](bool force) {
        if (force || buf.size() > (1u << 20)) {
            out.write(buf);
            buf.clear();
        }
    };
    buf += "# quadcrust layout, stage 2 (connectivity) of " + input + "\n";
    std::snprintf(line, sizeof line, "# nodes %zu arcs %zu patches %zu loops %zu valid %d\n", g.nodes.size(),
                  g.arcs.size(), g.patches.size(), L.loops.size(), int(g.validity.valid));
    buf += line;
    buf += "# object nodes: one point per layout node (group valence_V); object arcs: one polyline per\n"
           "# arc along its chain of face centres; object loops: one closed polyline per dual loop\n";
    std::size_t next = 1; // OBJ indices are 1-based and global

    // === Nodes, grouped by valence.
    buf += "o nodes\n";
    int lastValence = -1;
    std::vector<std::uint32_t> order(g.nodes.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return g.nodes[a].valence < g.nodes[b].valence; });
    for (std::uint32_t i : order) {
        const layout::LayoutNode& n = g.nodes[i];
        if (n.valence != lastValence) {
            lastValence = n.valence;
            buf += "g valence_" + std::to_string(n.valence) + "\n";
        }
        std::snprintf(line, sizeof line, "# node %u valence %d singularities %zu\n", i, n.valence,
                      n.singularities.size());
        buf += line;
        vertex(n.position);
        std::snprintf(line, sizeof line, "p %zu\n", next++);
        buf += line;
        flush(false);
    }

    // === Arcs.
    buf += "o arcs\n";
    for (std::size_t i = 0; i < g.arcs.size(); ++i) {
        const layout::LayoutArc& a = g.arcs[i];
        const std::vector<layout::Vec3> pts = arcPolyline(d, g, a);
        std::snprintf(line, sizeof line, "g arc_%zu\n# arc %zu nodes %u %u loop %u\n", i, i, a.nodes[0], a.nodes[1],
                      a.loop);
        buf += line;
        for (const auto& p : pts) vertex(p);
        buf += "l";
        for (std::size_t k = 0; k < pts.size(); ++k) {
            std::snprintf(line, sizeof line, " %zu", next++);
            buf += line;
        }
        buf += "\n";
        flush(false);
    }

    // === Loops, closed by repeating the first vertex.
    buf += "o loops\n";
    for (std::size_t i = 0; i < L.loops.size(); ++i) {
        const auto& vs = L.loops[i].vertices;
        std::snprintf(line, sizeof line, "g loop_%zu\n", i);
        buf += line;
        for (const auto& v : vs) vertex(v.position);
        buf += "l";
        const std::size_t first = next;
        for (std::size_t k = 0; k < vs.size(); ++k) {
            std::snprintf(line, sizeof line, " %zu", next++);
            buf += line;
        }
        std::snprintf(line, sizeof line, " %zu\n", first);
        buf += line;
        flush(false);
    }
    flush(true);
    out.commit();
}

/// Node colours by valence, as in `field` (3 red, 5 blue, 6 cyan, regular grey).
std::array<double, 3> valenceColor(int valence)
{
    switch (valence) {
    case 3: return {0.90, 0.15, 0.12};
    case 5: return {0.15, 0.30, 0.95};
    case 6: return {0.10, 0.85, 0.90};
    case 4: return {0.25, 0.25, 0.25};
    default: return {0.85, 0.20, 0.85};
    }
}

} // namespace

void addLayoutCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "layout", "Quad layout of a closed manifold triangle mesh. Stage 1: principal-direction cross\n"
                  "field and singularities (as `quadcrust field`); stage 2 (--stage connectivity): dual\n"
                  "loops that separate the singularities, primalised into layout nodes, arcs and patches.\n\n"
                  "Output: OBJ with object `nodes` (points, groups valence_V), `arcs` (polylines along\n"
                  "their face chains, groups arc_I) and `loops` (closed polylines, groups loop_I).\n\n"
                  "Example:\n  quadcrust layout fertility.off --stage connectivity -o layout.obj --json");
    struct Args {
        std::string input, output, preview, stage;
        FieldArgs field;
        double alpha = layout::DualLoopOptions{}.alpha;
        int refinements = layout::DualLoopLayoutOptions{}.maxRefinements;
    };
    auto a = std::make_shared<Args>();
    cmd->add_option("INPUT", a->input, "Closed manifold triangle mesh (OBJ, OFF, PLY, STL)")->required();
    cmd->add_option("-o,--output", a->output, "Layout file (.obj): nodes, arcs and loops")->required();
    cmd->add_option("--stage", a->stage, "Last stage to run; only 'connectivity' (stage 2) exists so far");
    addFieldOptions(cmd, a->field);
    cmd->add_option("--alpha", a->alpha,
                    "Anisotropy of the loop measure (1 = geodesics, large = pure field tracing)")
        ->capture_default_str()
        ->check(CLI::Range(1.0, 1e6));
    cmd->add_option("--max-refinements", a->refinements,
                    "1-to-4 refinements of a mesh too coarse for a valid layout (0 = none)")
        ->capture_default_str()
        ->check(CLI::Range(0, 4));
    cmd->add_option("--preview", a->preview, "Also write a PNG: the mesh with the layout arcs and nodes");
    cmd->callback([&ctx, a] {
        if (a->stage.empty())
            throw CLI::ValidationError("--stage", "stage 3 does not exist yet; only '--stage connectivity' is available");
        if (a->stage != "connectivity")
            throw CLI::ValidationError("--stage", "unknown stage '" + a->stage +
                                                      "'; only '--stage connectivity' is available");
        if (lowerExtensionOf(a->output) != "obj")
            throw CLI::ValidationError("--output", "must end in .obj, got '" + a->output + "'");
        ctx.run = [&ctx, a] {
            // === Stage 1, as `quadcrust field` runs it.
            io::RawGeometry geom = ctx.readGeometry(a->input);
            if (geom.sourcePath.empty()) geom.sourcePath = a->input;
            Stage1 stage1 = runStage1(ctx, geom, a->field, [&geom] { requireCleanClosedMesh(geom); });
            const layout::TriangleMeshDomain* domain = stage1.domain.get();
            const layout::CrossField& field = stage1.field;
            const layout::SingularityReport& sing = stage1.singularities;
            ctx.note(a->input + ": " + std::to_string(domain->sampleCount()) + " faces, " +
                     std::to_string(sing.nodes.size()) + " singularities; building dual loops");

            // === Stage 2.
            layout::DualLoopLayoutOptions lo;
            lo.loops.alpha = a->alpha;
            lo.maxRefinements = a->refinements;
            lo.progress = ctx.progress();
            const layout::DualLoopLayout L = layout::buildDualLoopLayout(*domain, field, sing.nodes, lo);
            const layout::DualLoopLayoutStats& st = L.stats;
            ctx.addSeconds("coverings", st.secondsCoverings);
            ctx.addSeconds("indicators", st.secondsIndicators);
            ctx.addSeconds("loops", st.secondsLoops);
            ctx.addSeconds("primalise", st.secondsPrimalise);
            const layout::TriangleMeshDomain& ld = L.domain(*domain);
            const layout::QuadLayoutGraph& g = L.graph;
            {
                auto t = ctx.phase("write");
                writeLayoutObj(a->output, a->input, ld, L);
            }

            // === Summary.
            nlohmann::json irregular = nlohmann::json::object();
            irregular["3"] = g.valenceHistogram[3];
            irregular["5"] = g.valenceHistogram[5];
            for (int v = 0; v < 8; ++v)
                if (v != 3 && v != 4 && v != 5 && g.valenceHistogram[std::size_t(v)] > 0)
                    irregular[v == 7 ? "7+" : std::to_string(v)] = g.valenceHistogram[std::size_t(v)];
            int irregularCount = 0;
            for (int v = 0; v < 8; ++v) irregularCount += v == 4 ? 0 : g.valenceHistogram[std::size_t(v)];
            ctx.result["input"] = a->input;
            ctx.result["output"] = a->output;
            ctx.result["stage"] = "connectivity";
            ctx.result["domain"] = "mesh";
            ctx.result["faces"] = domain->sampleCount();
            ctx.result["singularities"] = sing.nodes.size();
            ctx.result["loops"] = L.loops.size();
            ctx.result["nodes"] = g.nodes.size();
            ctx.result["irregular_nodes"] = irregular;
            ctx.result["arcs"] = g.arcs.size();
            ctx.result["patches"] = g.patches.size();
            ctx.result["merged_singularities"] = g.mergedSingularities;
            ctx.result["valid"] = g.validity.valid;
            if (!g.validity.valid) ctx.result["invalid_reason"] = g.validity.failure;
            ctx.result["separated"] = L.separated;
            ctx.result["euler_characteristic"] = g.validity.expectedEuler;
            ctx.result["refinements"] = st.refinements;
            ctx.result["removed_loops"] = st.removedLoops;
            ctx.result["layout_faces"] = ld.sampleCount();

            if (!a->preview.empty()) {
                auto t = ctx.phase("preview");
                RenderOptions ro;
                for (const layout::LayoutArc& arc : g.arcs) {
                    const std::vector<layout::Vec3> pts = arcPolyline(ld, g, arc);
                    for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
                        RenderOptions::Segment sg;
                        for (int q = 0; q < 3; ++q) sg.a[q] = pts[k][q], sg.b[q] = pts[k + 1][q];
                        sg.rgb = {0.95, 0.55, 0.05};
                        sg.widthPx = 2;
                        ro.segments.push_back(sg);
                    }
                }
                for (const layout::LayoutNode& n : g.nodes)
                    ro.dots.push_back({n.position, valenceColor(n.valence), n.valence == 4 ? 3.0 : 5.0});
                renderToPng(a->preview, geom, ro);
                ctx.result["preview"] = a->preview;
            }

            char line[256];
            std::snprintf(line, sizeof line,
                          "%s: %zu loops, %zu nodes (%d irregular), %zu arcs, %zu patches, %d merged singularities",
                          a->input.c_str(), L.loops.size(), g.nodes.size(), irregularCount, g.arcs.size(),
                          g.patches.size(), g.mergedSingularities);
            ctx.say(line);
            ctx.say(g.validity.valid ? std::string("  valid quad layout (D1-D4, all patches quads)")
                                     : "  not a valid layout: " + g.validity.failure);
            if (st.refinements > 0)
                ctx.say("  built on the mesh refined " + std::to_string(st.refinements) + "x (1-to-4 splits)");
            ctx.say("  layout written to " + a->output);
        };
    });
}

} // namespace quadcrust::tools
