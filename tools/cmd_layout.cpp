// SPDX-License-Identifier: MPL-2.0
/// @file cmd_layout.cpp
/// @brief `quadcrust layout INPUT -o LAYOUT.obj`: the quad layout pipeline (Campen, "Quad
/// Layouts", thesis ch. 4–6; Campen, Bommes, Kobbelt, "Dual Loops Meshing", SIGGRAPH 2012):
/// cross field and singularities, a dual loop arrangement that separates them, its
/// primalisation into a layout graph (`--stage connectivity` stops here), then the guiding
/// field and the layout-constrained aligned parameterisation (`--stage embedding`, the
/// default, with node optimisation and the fold-free last solve), and the semi-regular quad
/// mesh (--quads). The traced embedding (arcs as iso-lines of the map) is not built yet.
/// `--fix-nodes FILE` holds the stage-2 nodes nearest to the file's points (thesis 6.5.2).
#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/write.h"
#include "layout/base_complex.h"
#include "layout/cross_field.h"
#include "layout/dual_loop_layout.h"
#include "layout/layout_embedding.h"
#include "layout/quad_extraction.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tools/cli_context.h"
#include "tools/field_options.h"
#include "tools/layout_domain.h"
#include "tools/memory_budget.h"
#include "tools/layout_job.h"
#include "tools/render.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace quadcrust::tools {

namespace {

/// Where a node is: at the vertex stage 3 moved it to (@p moved, null before stage 3), else
/// where stage 2 put it.
layout::Vec3 nodePosition(const layout::TriangleMeshDomain& d, const layout::QuadLayoutGraph& g, std::uint32_t n,
                          const layout::LayoutEmbedding* moved)
{
    if (moved && moved->nodeCell[n] != layout::kNoIndex) return d.cell(moved->nodeCell[n]).position;
    return g.nodes[n].position;
}

/// The iso-line the base complex traced for an inner arc (6.4.2), or null.
const std::vector<layout::Vec3>* tracedCurve(const layout::BaseComplex* traced, const layout::QuadLayoutGraph& g,
                                             std::size_t arc)
{
    if (!traced || arc >= traced->arcCurves.size() || traced->arcCurves[arc].empty() || g.arcs[arc].boundary)
        return nullptr;
    return &traced->arcCurves[arc];
}

/// The polyline of an arc: its iso-line where the base complex traced it, else along its face
/// chain (after stage 3 the embedding's); a boundary arc along the mesh boundary.
std::vector<layout::Vec3> arcPolyline(const layout::TriangleMeshDomain& d, const layout::QuadLayoutGraph& g,
                                      std::size_t arc, const layout::LayoutEmbedding* moved,
                                      const std::vector<layout::DualLoop>& loops, const layout::BaseComplex* traced)
{
    if (const std::vector<layout::Vec3>* curve = tracedCurve(traced, g, arc)) return *curve;
    static const std::vector<std::uint32_t> noCells;
    static const std::vector<std::vector<std::uint32_t>> noChains;
    return layout::arcPolyline(d, g, arc, moved ? moved->nodeCell : noCells, moved ? moved->arcChain : noChains, &loops);
}

/// The mesh the layout was built on with, per vertex, its patch (`patch`) and (u, v) ∈ [0, 1]²
/// in it (`u`, `v`; −1 where the patch's grid did not come from its chart).
/// For every point of @p pts, the cell of @p d nearest to it (a hash grid of about one cell per
/// bin; rings of bins grow until the nearest cell is certain).
std::vector<std::uint32_t> nearestCells(const layout::TriangleMeshDomain& d, const std::vector<layout::Vec3>& pts)
{
    const std::uint32_t n = std::uint32_t(d.cellCount());
    layout::Vec3 lo = d.cell(0).position, hi = lo;
    for (std::uint32_t c = 0; c < n; ++c)
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], d.cell(c).position[a]);
            hi[a] = std::max(hi[a], d.cell(c).position[a]);
        }
    const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                  (hi[2] - lo[2]) * (hi[2] - lo[2]));
    const double h = std::max(diag / std::sqrt(double(n)), 1e-300);
    auto bin = [&](const layout::Vec3& p, int a) {
        return std::int64_t(std::floor(std::clamp((p[a] - lo[a]) / h, -1e6, 1e6)));
    };
    auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
        return (std::uint64_t(x + (1 << 20)) << 42) | (std::uint64_t(y + (1 << 20)) << 21) | std::uint64_t(z + (1 << 20));
    };
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> bins;
    for (std::uint32_t c = 0; c < n; ++c) {
        const auto& p = d.cell(c).position;
        bins[key(bin(p, 0), bin(p, 1), bin(p, 2))].push_back(c);
    }
    std::vector<std::uint32_t> out(pts.size(), 0);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const auto& p = pts[i];
        const std::int64_t bx = bin(p, 0), by = bin(p, 1), bz = bin(p, 2);
        double best = INFINITY;
        for (std::int64_t r = 0; r < (1 << 20); ++r) {
            // Every cell not yet seen is at least (r - 1)·h away.
            if (r > 0 && best <= double(r - 1) * h * double(r - 1) * h) break;
            for (std::int64_t x = bx - r; x <= bx + r; ++x)
                for (std::int64_t y = by - r; y <= by + r; ++y)
                    for (std::int64_t z = bz - r; z <= bz + r; ++z) {
                        if (std::max({std::abs(x - bx), std::abs(y - by), std::abs(z - bz)}) != r) continue;
                        const auto it = bins.find(key(x, y, z));
                        if (it == bins.end()) continue;
                        for (std::uint32_t c : it->second) {
                            const auto& q = d.cell(c).position;
                            const double dd = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                              (p[2] - q[2]) * (p[2] - q[2]);
                            if (dd < best || (dd == best && c < out[i])) best = dd, out[i] = c;
                        }
                    }
            if (r > 4 * std::int64_t(std::sqrt(double(n))) + 8) break; // beyond the whole box
        }
    }
    return out;
}

/// The parameterisation as PLY: per vertex its patch and (u, v) in it (−1 where unknown). The
/// vertices are those of the mesh the layout was built on, or, with @p input (a layout over the
/// crust's hull), the input's own, each taking the values of the hull vertex nearest to it.
void writeParamPly(const std::string& path, const layout::TriangleMeshDomain& d, const layout::LayoutQuadMesh& q,
                   const io::RawGeometry* input = nullptr)
{
    io::RawGeometry m;
    std::vector<std::uint32_t> cellOf;
    if (input) {
        m.positions = input->positions;
        m.faceOffsets = input->faceOffsets;
        m.faceIndices = input->faceIndices;
        cellOf = nearestCells(d, input->positions);
    } else {
        for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
            m.positions.push_back(d.cell(c).position);
            cellOf.push_back(c);
        }
        for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
            const auto t = d.sampleCells(s);
            m.addTriangle(t[0], t[1], t[2]);
        }
    }
    io::PlyWriteOptions o;
    o.properties = {{"patch", {}}, {"u", {}}, {"v", {}}};
    for (const std::uint32_t c : cellOf) {
        const bool known = c < q.vertexPatch.size() && q.vertexPatch[c] != layout::kNoIndex;
        o.properties[0].values.push_back(known ? float(q.vertexPatch[c]) : -1.0f);
        o.properties[1].values.push_back(c < q.vertexUV.size() ? float(q.vertexUV[c][0]) : -1.0f);
        o.properties[2].values.push_back(c < q.vertexUV.size() ? float(q.vertexUV[c][1]) : -1.0f);
    }
    io::writePly(path, m, o);
}

/// The quad mesh as OBJ: one group per patch (patch_P), faces counter-clockwise from outside.
void writeQuadObj(const std::string& path, const std::string& input, const layout::QuadMesh& q)
{
    io::detail::AtomicFile out(path);
    std::string buf = "# quadcrust layout: semi-regular quad mesh of " + input + "\n# " +
                      std::to_string(q.positions.size()) + " vertices, " + std::to_string(q.quads.size()) +
                      " quads; group patch_P holds the quads of layout patch P\n";
    char line[160];
    const auto flush = [&](bool force) {
        if (force || buf.size() > (1u << 20)) {
            out.write(buf);
            buf.clear();
        }
    };
    for (const auto& p : q.positions) {
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
        buf += line;
        flush(false);
    }
    for (std::size_t i = 0; i < q.quads.size(); ++i) {
        if (i == 0 || q.quadPatch[i] != q.quadPatch[i - 1]) buf += "g patch_" + std::to_string(q.quadPatch[i]) + "\n";
        const auto& f = q.quads[i];
        std::snprintf(line, sizeof line, "f %u %u %u %u\n", f[0] + 1, f[1] + 1, f[2] + 1, f[3] + 1);
        buf += line;
        flush(false);
    }
    flush(true);
    out.commit();
}

/// OBJ: object `nodes` (one point per node, grouped by valence), object `arcs` (one polyline
/// per arc along its face chain), object `loops` (one closed polyline per loop). Comments carry
/// what each element is; every number is printed with a fixed format, so equal layouts give
/// equal bytes.
void writeLayoutObj(const std::string& path, const std::string& input, const layout::TriangleMeshDomain& d,
                    const layout::DualLoopLayout& L, const layout::LayoutEmbedding* moved,
                    const layout::BaseComplex* traced)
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
           "# arc, its iso-line where traced in the parameterisation, else along its chain of face\n"
           "# centres; object loops: one closed polyline per dual loop\n";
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
        vertex(nodePosition(d, g, i, moved));
        std::snprintf(line, sizeof line, "p %zu\n", next++);
        buf += line;
        flush(false);
    }

    // === Arcs.
    buf += "o arcs\n";
    for (std::size_t i = 0; i < g.arcs.size(); ++i) {
        const layout::LayoutArc& a = g.arcs[i];
        const std::vector<layout::Vec3> pts = arcPolyline(d, g, i, moved, L.loops, traced);
        const bool isoLine = tracedCurve(traced, g, i) != nullptr;
        std::snprintf(line, sizeof line, "g arc_%zu\n# arc %zu nodes %u %u loop %u%s\n", i, i, a.nodes[0], a.nodes[1],
                      a.loop, isoLine ? " iso-line" : "");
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

    // === Loops, closed by repeating the first vertex (curves on open surfaces stay open).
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
        if (L.loops[i].open) std::snprintf(line, sizeof line, "\n"); // a boundary-to-boundary curve
        else std::snprintf(line, sizeof line, " %zu\n", first);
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

/// Iso-parameter lines u = k·h and v = k·h of a per-corner parameterisation, as segments
/// (u lines blue, v lines red): the preview of an embedding.
void addIsoSegments(const layout::TriangleMeshDomain& d, const layout::AlignedParam& p, double h,
                    std::vector<RenderOptions::Segment>& out)
{
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto cells = d.sampleCells(s);
        for (int comp = 0; comp < 2; ++comp) {
            double f[3];
            for (int i = 0; i < 3; ++i) f[i] = p.cornerUV[s][std::size_t(i)][std::size_t(comp)] / h;
            const double lo = std::min({f[0], f[1], f[2]}), hi = std::max({f[0], f[1], f[2]});
            for (double k = std::ceil(lo); k <= hi && k - lo < 1e4; k += 1) {
                std::array<double, 3> pts[2];
                int n = 0;
                for (int i = 0; i < 3 && n < 2; ++i) {
                    const double a = f[i], b = f[(i + 1) % 3];
                    if ((a - k) * (b - k) > 0 || a == b) continue;
                    const double t = (k - a) / (b - a);
                    const auto& pa = d.cell(cells[std::size_t(i)]).position;
                    const auto& pb = d.cell(cells[std::size_t((i + 1) % 3)]).position;
                    for (int q = 0; q < 3; ++q) pts[n][std::size_t(q)] = pa[std::size_t(q)] + t * (pb[std::size_t(q)] - pa[std::size_t(q)]);
                    ++n;
                }
                if (n < 2) continue;
                RenderOptions::Segment sg;
                sg.a = pts[0];
                sg.b = pts[1];
                sg.rgb = comp == 0 ? std::array<double, 3>{0.15, 0.35, 0.95} : std::array<double, 3>{0.90, 0.20, 0.15};
                sg.widthPx = 1;
                out.push_back(sg);
            }
        }
    }
}

/// The mesh the layout was built on with the parameterisation as texture coordinates: one
/// `vt` per sample corner (charts differ across the cut), faces `f v/vt`.
void writeParamObj(const std::string& path, const std::string& input, const layout::TriangleMeshDomain& d,
                   const layout::AlignedParam& p)
{
    io::detail::AtomicFile out(path);
    std::string buf = "# quadcrust layout: layout-constrained aligned parameterisation of " + input +
                      "\n# one vt per face corner; parametric units = model units\n";
    char line[160];
    const auto flush = [&](bool force) {
        if (force || buf.size() > (1u << 20)) {
            out.write(buf);
            buf.clear();
        }
    };
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) {
        const auto& q = d.cell(c).position;
        std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", q[0], q[1], q[2]);
        buf += line;
        flush(false);
    }
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s)
        for (const auto& uv : p.cornerUV[s]) {
            std::snprintf(line, sizeof line, "vt %.9g %.9g\n", uv[0], uv[1]);
            buf += line;
            flush(false);
        }
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        std::snprintf(line, sizeof line, "f %u/%u %u/%u %u/%u\n", c[0] + 1, 3 * s + 1, c[1] + 1, 3 * s + 2, c[2] + 1,
                      3 * s + 3);
        buf += line;
        flush(false);
    }
    flush(true);
    out.commit();
}

/// A point of a --fix-nodes file and the line it came from (for the error messages).
struct FixPoint {
    layout::Vec3 position;
    std::size_t line = 0;
};

/// The points of a --fix-nodes file: one `x y z` per line (model units); blank lines and lines
/// whose first non-blank character is '#' are skipped. Checked before stage 1 runs, so a bad
/// file costs nothing.
/// @throw InputError naming @p path (and the line) if it cannot be read, a line is not three
/// finite numbers, or it holds no point
std::vector<FixPoint> readFixNodes(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path, std::string("cannot open: ") + std::strerror(errno));
    std::vector<FixPoint> out;
    std::string line;
    std::size_t lineNo = 0;
    const auto fail = [&](const std::string& what) {
        throw InputError(path, "line " + std::to_string(lineNo) + ": " + what + " (expected `x y z`)");
    };
    while (std::getline(in, line)) {
        ++lineNo;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        std::istringstream s(line);
        std::string tok;
        if (!(s >> tok) || tok[0] == '#') continue;
        FixPoint p;
        p.line = lineNo;
        int n = 0;
        do {
            if (n == 3) fail("more than three numbers");
            char* end = nullptr;
            const double x = std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end != '\0') fail("'" + tok.substr(0, 40) + "' is not a number");
            if (!std::isfinite(x)) fail("'" + tok.substr(0, 40) + "' is not a finite number");
            p.position[std::size_t(n++)] = x;
        } while (s >> tok);
        if (n < 3) fail(std::to_string(n) + (n == 1 ? " number" : " numbers"));
        out.push_back(p);
    }
    if (in.bad()) throw InputError(path, std::string("read failed: ") + std::strerror(errno));
    if (out.empty()) throw InputError(path, "no points to fix nodes at (one `x y z` per line)");
    return out;
}

/// Per point, the stage-2 node of @p g nearest to it (lowest id on a tie).
/// @throw InputError naming @p path if two points pick the same node
std::vector<std::uint32_t> pickFixedNodes(const layout::QuadLayoutGraph& g, const std::vector<FixPoint>& pts,
                                          const std::string& path)
{
    if (g.nodes.empty()) throw InputError(path, "the layout has no nodes to fix");
    std::vector<std::uint32_t> ids;
    std::vector<std::size_t> pickedBy(g.nodes.size(), 0); // line that picked the node (0: none)
    for (const FixPoint& p : pts) {
        std::uint32_t best = 0;
        double bestD2 = INFINITY;
        for (std::uint32_t i = 0; i < g.nodes.size(); ++i) {
            double d2 = 0;
            for (std::size_t k = 0; k < 3; ++k) {
                const double dk = g.nodes[i].position[k] - p.position[k];
                d2 += dk * dk;
            }
            if (d2 < bestD2) bestD2 = d2, best = i;
        }
        if (pickedBy[best] != 0)
            throw InputError(path, "lines " + std::to_string(pickedBy[best]) + " and " + std::to_string(p.line) +
                                       " pick the same layout node " + std::to_string(best) +
                                       " (each point fixes the node nearest to it)");
        pickedBy[best] = p.line;
        ids.push_back(best);
    }
    return ids;
}

void runLayout(Context& ctx, const LayoutArgs& a, const std::string& fixNodesFile)
{
    // A bad --fix-nodes file is refused before any work.
    const std::vector<FixPoint> fixPoints = fixNodesFile.empty() ? std::vector<FixPoint>{} : readFixNodes(fixNodesFile);

    // === Stage 1, as `quadcrust field` runs it.
    io::RawGeometry geom = ctx.readGeometry(a.input);
    if (geom.sourcePath.empty()) geom.sourcePath = a.input;
    LayoutDomainArgs da = a.domain;
    da.budget = runBudget(a.memoryBudget);
    Stage1 stage1 = runLayoutStage1(ctx, geom, a.field, da);
    const layout::TriangleMeshDomain* domain = &stage1.mesh();
    const layout::CrossField& field = stage1.field;
    const layout::SingularityReport& sing = stage1.singularities;
    ctx.note(a.input + ": " + std::to_string(domain->sampleCount()) + " faces, " +
             std::to_string(sing.nodes.size()) + " singularities; building dual loops");

    // === Stage 2.
    layout::DualLoopLayoutOptions lo;
    lo.loops.alpha = a.alpha;
    lo.loops.featureAngleDeg = a.field.featureDeg; // the features the field aligns to stay in corridors
    lo.maxRefinements = a.refinements;
    lo.indicators.homotopyBasis = a.homotopyIndicators;
    lo.separateFromBoundary = a.separateFromBoundary;
    lo.maxExtraLoops = a.extraLoops;
    lo.progress = ctx.progress();
    // The budget counts what the process holds already (its peak so far); without
    // --memory-budget the machine's memory is the budget, so a run that cannot fit is refused.
    const RunBudget& runLimit = da.budget;
    const std::uint64_t budget = runLimit.bytes;
    const std::uint64_t inUse = std::uint64_t(peakRssMb() * 1048576.0);
    lo.memoryBudget = budget == 0 ? 0 : budget > inUse ? budget - inUse : 1; // 0: the machine's size is unknown
    const auto buildLayout = [&](const layout::DualLoopLayoutOptions& o) {
        layout::DualLoopLayout built = layout::buildDualLoopLayout(*domain, field, sing.nodes, o);
        ctx.addSeconds("coverings", built.stats.secondsCoverings);
        ctx.addSeconds("indicators", built.stats.secondsIndicators);
        ctx.addSeconds("loops", built.stats.secondsLoops);
        ctx.addSeconds("primalise", built.stats.secondsPrimalise);
        return built;
    };
    layout::DualLoopLayout L = [&] {
        try {
            return buildLayout(lo);
        } catch (const MemoryBudgetError& e) {
            refuseOverBudget(runLimit, a.input, "layout", "stage 2 needs at least " + formatMemorySize(inUse + e.needed()) + " (" + e.what() + ")");
        }
    }();
    // Points pick nodes where stage 2 put them (as `--stage connectivity` writes them), the
    // positions a user sees before stage 3 moves any.
    const std::vector<std::uint32_t> fixedNodes =
        fixPoints.empty() ? std::vector<std::uint32_t>{} : pickFixedNodes(L.graph, fixPoints, fixNodesFile);

    // === Stage 3: guiding field and the constrained parameterisation.
    const bool embed = a.stage == "embedding" && L.graph.validity.valid;
    // Stage 3 against the same budget, from what the process holds now: stage 2's coverings and
    // loop search are freed by then, its layout and the stage-1 field are not. 0: it fits.
    const auto stage3Need = [&](const layout::DualLoopLayout& layoutToEmbed) -> std::uint64_t {
        if (budget == 0) return 0;
        const std::uint64_t need =
            residentMemoryBytes() + layout::estimateEmbeddingBytes(layoutToEmbed.domain(*domain).sampleCount());
        return need > budget ? need : 0;
    };
    const auto embedOne = [&](const layout::DualLoopLayout& layoutToEmbed, std::size_t foldFreeAtMost) {
        const layout::TriangleMeshDomain& on = layoutToEmbed.domain(*domain);
        if (const std::uint64_t need = stage3Need(layoutToEmbed))
            refuseOverBudget(runLimit, a.input, "layout", "stage 3 needs at least " + formatMemorySize(need) +
                                            " (the parameterisation on " + std::to_string(on.sampleCount()) +
                                            " faces needs about " +
                                            std::to_string(layout::estimateEmbeddingBytes(on.sampleCount()) >> 20) + " MiB)");
        ctx.note("parameterising the layout");
        layout::LayoutEmbeddingOptions eo;
        eo.maxNodeSteps = a.nodeSteps;
        eo.param.anisotropy = a.normRatio;
        eo.param.curlSizing = a.sizing;
        if (a.integerSizes) eo.integerSize = a.quadSize > 0 ? a.quadSize : layout::defaultQuadSize(on);
        eo.fixedNodes = fixedNodes;
        eo.foldFreeAtMost = foldFreeAtMost;
        layout::LayoutEmbedding e = layout::embedLayout(*domain, field, sing.nodes, layoutToEmbed, eo);
        ctx.addSeconds("guiding_field", e.secondsField);
        ctx.addSeconds("embedding", e.secondsParam);
        ctx.addSeconds("node_optimisation", e.secondsNodes);
        ctx.addSeconds("fold_free", e.secondsFoldFree);
        return e;
    };
    layout::LayoutEmbedding emb;
    int layoutsEmbedded = 0;
    double keptAlongFactor = lo.loops.alongLoopCostFactor;
    if (embed) {
        emb = embedOne(L, std::numeric_limits<std::size_t>::max());
        ++layoutsEmbedded;
    }
    if (embed && emb.quality.folds > 0 && a.layouts > 1 && fixedNodes.empty()) {
        // Which faces fold follows the layout more than any option of stage 3 (see --layouts):
        // a second arrangement, its loops kept off each other's mesh edges, on the same mesh
        // (no refinement beyond the first's), is embedded too and the one folding less is kept.
        ctx.note("the map folds " + std::to_string(emb.quality.folds) +
                 " faces; trying a second layout with loops kept apart");
        layout::DualLoopLayoutOptions apart = lo;
        apart.loops.alongLoopCostFactor = 2;
        apart.maxRefinements = L.stats.refinements;
        // Within the budget, from what the first layout and its map hold now; a second layout
        // that would not fit is not built (the first one stands) rather than refused.
        const std::uint64_t held = residentMemoryBytes();
        apart.memoryBudget = budget == 0 ? 0 : budget > held ? budget - held : 1;
        std::optional<layout::DualLoopLayout> second;
        try {
            second = buildLayout(apart);
        } catch (const MemoryBudgetError&) {
            // over the budget: the first layout stands
        }
        if (second && second->graph.validity.valid && !second->stats.plainRetry &&
            second->stats.refinements == L.stats.refinements && stage3Need(*second) == 0) {
            // Its fold-free solve (the costly part) runs only if it starts with fewer folds:
            // spot 111 against 266 (then 0 against 13), while fandisk (189 / 178) and rocker-arm
            // (856 / 239) ended with more folds (2 / 1, 36 / 8) after 1.0x and 2.6x the time.
            layout::LayoutEmbedding other = embedOne(*second, std::max<std::size_t>(emb.foldsWithoutConstraints, 1) - 1);
            ++layoutsEmbedded;
            if (other.quality.folds < emb.quality.folds) {
                L = std::move(*second);
                emb = std::move(other);
                keptAlongFactor = apart.loops.alongLoopCostFactor;
            }
        }
    }
    const layout::DualLoopLayoutStats& st = L.stats;
    const layout::TriangleMeshDomain& ld = L.domain(*domain);
    const layout::QuadLayoutGraph& g = L.graph;
    layout::BaseComplex traced;
    if (embed) {
        auto t = ctx.phase("base_complex");
        traced = layout::traceBaseComplex(ld, g, emb.param, emb.nodeCell);
    }
    layout::LayoutQuadMesh quads;
    const bool paramPly = embed && !a.param.empty() && lowerExtensionOf(a.param) == "ply";
    if ((!a.quads.empty() || paramPly) && g.validity.valid) {
        ctx.note("building the quad mesh");
        auto t = ctx.phase("extraction");
        layout::QuadMeshOptions qo;
        qo.quadSize = a.quadSize;
        if (embed && a.integerSizes) qo.parametricUnit = emb.integerSize; // the map's unit (scale 1)
        static const std::vector<std::uint32_t> noCells;
        static const std::vector<std::vector<std::uint32_t>> noChains;
        quads = layout::extractQuadMesh(ld, g, L.loops, embed ? emb.nodeCell : noCells,
                                        embed ? emb.arcChain : noChains, embed ? &emb.param : nullptr, qo);
    }
    {
        auto t = ctx.phase("write");
        if (!a.quads.empty() && !quads.mesh.quads.empty()) writeQuadObj(a.quads, a.input, quads.mesh);
        writeLayoutObj(a.output, a.input, ld, L, embed ? &emb : nullptr, embed ? &traced : nullptr);
        if (paramPly) writeParamPly(a.param, ld, quads, stage1.overCrust && stage1.domain ? &geom : nullptr);
        else if (embed && !a.param.empty()) writeParamObj(a.param, a.input, ld, emb.param);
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
    nlohmann::json boundaryValences = nlohmann::json::object(); // open surfaces: 3 is regular
    for (int v = 0; v < 8; ++v)
        if (g.boundaryValenceHistogram[std::size_t(v)] > 0) {
            boundaryValences[v == 7 ? "7+" : std::to_string(v)] = g.boundaryValenceHistogram[std::size_t(v)];
            irregularCount += v == 3 ? 0 : g.boundaryValenceHistogram[std::size_t(v)];
        }
    ctx.result["input"] = a.input;
    ctx.result["output"] = a.output;
    ctx.result["stage"] = a.stage;
    ctx.result["domain"] = stage1.overCrust ? "crust" : stage1.points ? "points" : "mesh";
    ctx.result["samples"] = domain->cellCount();
    if (!ctx.result.contains("bridge_cells")) ctx.result["bridge_cells"] = 0; // no crust built
    ctx.result["faces"] = domain->sampleCount();
    ctx.result["singularities"] = sing.nodes.size();
    ctx.result["loops"] = L.loops.size();
    ctx.result["nodes"] = g.nodes.size();
    ctx.result["irregular_nodes"] = irregular;
    ctx.result["arcs"] = g.arcs.size();
    ctx.result["patches"] = g.patches.size();
    ctx.result["merged_singularities"] = g.mergedSingularities;
    // Sharp features (--align-features, thesis 5.3): lifted to M2, never crossed by a loop.
    ctx.result["feature_edges"] = L.stats.features.edges;
    ctx.result["feature_curves"] = L.stats.features.curves;
    ctx.result["unaligned_feature_edges"] = L.stats.features.unalignedEdges;
    ctx.result["feature_crossings"] = L.stats.featureCrossings;
    if (a.extraLoops > 0) {
        ctx.result["extra_loops"] = L.stats.extraLoops;
        ctx.result["singly_cut_indicators"] = L.stats.singlyCutIndicators;
        ctx.result["doubly_cut_indicators"] = L.stats.doublyCutIndicators;
    }
    {
        // Surfaces with boundary (stage 2, thesis 5.3); all 0 on a closed surface.
        std::size_t curves = 0, boundaryNodes = 0, boundaryArcs = 0;
        for (const auto& l : L.loops) curves += l.open;
        for (const auto& n : g.nodes) boundaryNodes += n.boundary;
        for (const auto& arc : g.arcs) boundaryArcs += arc.boundary;
        ctx.result["boundary_loops"] = ld.boundaryLoops();
        ctx.result["curves"] = curves;
        ctx.result["boundary_nodes"] = boundaryNodes;
        ctx.result["boundary_arcs"] = boundaryArcs;
        ctx.result["boundary_singularities"] = g.boundarySingularities;
        ctx.result["boundary_node_valences"] = boundaryValences;
    }
    ctx.result["valid"] = g.validity.valid;
    if (!g.validity.valid) ctx.result["invalid_reason"] = g.validity.failure;
    ctx.result["separated"] = L.separated;
    ctx.result["euler_characteristic"] = g.validity.expectedEuler;
    ctx.result["refinements"] = st.refinements;
    if (st.refinementOverBudget) ctx.result["refinement_over_budget"] = true;
    ctx.result["removed_loops"] = st.removedLoops;
    ctx.result["layout_faces"] = ld.sampleCount();
    if (!a.quads.empty()) {
        ctx.result["quads"] = quads.mesh.quads.size();
        ctx.result["quad_size"] = quads.quadSize;
        ctx.result["flipped_quads"] = quads.flippedQuads;
        ctx.result["degenerate_quads"] = quads.degenerateQuads;
        ctx.result["patches_from_parameterisation"] = quads.patchesFromParameterisation;
        ctx.result["patches_from_tutte"] = quads.patchesFromTutte;
        if (ld.boundaryLoops() > 0) ctx.result["arcs_along_boundary"] = quads.arcsAlongBoundary;
        if (!quads.failure.empty()) ctx.result["quads_failure"] = quads.failure;
        else if (!quads.mesh.quads.empty()) ctx.result["quad_mesh"] = a.quads;
    }
    if (embed) {
        // Energies per unit area (dimensionless) besides the raw (6.1) values.
        const double A = emb.surfaceArea;
        ctx.result["E_init"] = emb.initialEnergy;
        ctx.result["E_final"] = emb.param.energy;
        ctx.result["E_seamless"] = emb.unconstrainedEnergy;
        ctx.result["E_final_per_area"] = A > 0 ? emb.param.energy / A : 0.0;
        if (std::isfinite(emb.quality.conformal)) ctx.result["E_confor"] = emb.quality.conformal;
        if (std::isfinite(emb.quality.angleDeg)) ctx.result["E_angle_deg"] = emb.quality.angleDeg;
        if (std::isfinite(emb.quality.planar)) ctx.result["E_planar"] = emb.quality.planar;
        ctx.result["folds"] = emb.quality.folds;
        ctx.result["collapsed_faces"] = emb.quality.collapsed; // left out of E_confor like folds
        ctx.result["folds_without_constraints"] = emb.foldsWithoutConstraints;
        ctx.result["cone_defects"] = emb.param.coneDefects; // branch points and flattened cones (no fold)
        ctx.result["forced_folds"] = emb.param.forcedFolds; // of folds: no map meeting the constraints unfolds them
        ctx.result["fold_free_solves"] = emb.param.foldFreeSolves;
        ctx.result["fold_free_widenings"] = emb.param.foldFreeWidenings; // rounds went on with more rings
        // 6.4.2: the iso-lines traced from the nodes form the layout again.
        ctx.result["base_complex_matches"] = traced.matchesLayout;
        if (!traced.matchesLayout) ctx.result["base_complex_mismatch"] = traced.mismatch;
        ctx.result["traced_arcs"] = traced.matchedArcs; // arcs whose iso-lines join their nodes
        ctx.result["failed_traces"] = traced.failedTraces;
        ctx.result["node_steps"] = emb.nodeSteps;
        ctx.result["node_moves"] = emb.nodeMoves;
        ctx.result["blocked_node_moves"] = emb.blockedNodeMoves;
        ctx.result["spaced_arcs"] = emb.spacedArcs; // held at the minimal node spacing (6.9)
        if (a.integerSizes) ctx.result["integer_arcs"] = emb.integerArcs; // lengths k·q, k ≥ 1 (6.7)
        ctx.result["layouts_embedded"] = layoutsEmbedded; // 2: the first layout's map folded (--layouts)
        ctx.result["along_loop_factor"] = keptAlongFactor; // of the layout kept: 1, or 2 for the second
        ctx.result["norm_ratio"] = a.normRatio; // 6.4.3: anisotropic norm of (6.1)
        ctx.result["sizing"] = a.sizing;        // 6.4.3: curl-reducing sizing field
        if (a.sizing && !emb.param.targetLength.empty()) {
            const auto [lo, hi] = std::minmax_element(emb.param.targetLength.begin(), emb.param.targetLength.end());
            ctx.result["sizing_range"] = {*lo, *hi}; // target gradient length, scale 1
        }
        ctx.result["fixed_nodes"] = emb.fixedNodes;
        ctx.result["constrained_arcs"] = emb.constrainedArcs;
        ctx.result["unconstrained_arcs"] = emb.unconstrainedArcs;
        ctx.result["label_disagreements"] = emb.labelDisagreements;
        ctx.result["guiding_field_mismatches"] = emb.topologyMismatches;
        if (ld.boundaryLoops() > 0) { // surfaces with boundary only: closed-surface output unchanged
            ctx.result["boundary_constraints"] = emb.param.boundaryConstraints;
            ctx.result["unaligned_boundary_edges"] = emb.param.unalignedBoundaryEdges;
            ctx.result["moved_boundary_turns"] = emb.movedBoundaryTurns;
            ctx.result["relocated_boundary_nodes"] = emb.relocatedBoundaryNodes;
        }
        ctx.result["surface_area"] = A;
        if (!a.param.empty()) ctx.result["param"] = a.param;
    }

    if (!a.preview.empty()) {
        auto t = ctx.phase("preview");
        RenderOptions ro;
        // The quad mesh's edges (each once), under the arcs.
        for (const auto& f : quads.mesh.quads)
            for (int k = 0; k < 4; ++k) {
                const std::uint32_t u = f[std::size_t(k)], v = f[std::size_t((k + 1) % 4)];
                if (u > v) continue; // the quad on the other side draws it
                RenderOptions::Segment sg;
                for (int c = 0; c < 3; ++c)
                    sg.a[c] = quads.mesh.positions[u][std::size_t(c)], sg.b[c] = quads.mesh.positions[v][std::size_t(c)];
                sg.rgb = {0.15, 0.15, 0.2};
                sg.widthPx = 1;
                ro.segments.push_back(sg);
            }
        for (std::size_t arc = 0; arc < g.arcs.size(); ++arc) {
            const std::vector<layout::Vec3> pts = arcPolyline(ld, g, arc, embed ? &emb : nullptr, L.loops, embed ? &traced : nullptr);
            for (std::size_t k = 0; k + 1 < pts.size(); ++k) {
                RenderOptions::Segment sg;
                for (int q = 0; q < 3; ++q) sg.a[q] = pts[k][q], sg.b[q] = pts[k + 1][q];
                sg.rgb = {0.95, 0.55, 0.05};
                sg.widthPx = 2;
                ro.segments.push_back(sg);
            }
        }
        if (embed && quads.mesh.quads.empty()) {
            // About 40 iso-lines across the model's extent.
            double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
            for (std::uint32_t c = 0; c < ld.cellCount(); ++c)
                for (int q = 0; q < 3; ++q) {
                    lo[q] = std::min(lo[q], ld.cell(c).position[std::size_t(q)]);
                    hi[q] = std::max(hi[q], ld.cell(c).position[std::size_t(q)]);
                }
            const double diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                                          (hi[2] - lo[2]) * (hi[2] - lo[2]));
            addIsoSegments(ld, emb.param, diag / 40, ro.segments);
        }
        for (std::uint32_t i = 0; i < g.nodes.size(); ++i)
            ro.dots.push_back({nodePosition(ld, g, i, embed ? &emb : nullptr), valenceColor(g.nodes[i].valence),
                               g.nodes[i].valence == 4 ? 3.0 : 5.0});
        renderToPng(a.preview, geom, ro);
        ctx.result["preview"] = a.preview;
    }

    char line[256];
    std::snprintf(line, sizeof line,
                  "%s: %zu loops, %zu nodes (%d irregular), %zu arcs, %zu patches, %d merged singularities",
                  a.input.c_str(), L.loops.size(), g.nodes.size(), irregularCount, g.arcs.size(),
                  g.patches.size(), g.mergedSingularities);
    ctx.say(line);
    ctx.say(g.validity.valid ? std::string("  valid quad layout (D1-D4, all patches quads)")
                             : "  not a valid layout: " + g.validity.failure);
    if (st.refinements > 0)
        ctx.say("  built on the mesh refined " + std::to_string(st.refinements) + "x (1-to-4 splits)");
    if (st.refinementOverBudget)
        ctx.say("  not refined further: the finer mesh would not fit in the memory budget");
    if (embed) {
        // A surface without curvature anisotropy (a plane) has no principal directions to align to.
        char angle[48];
        if (std::isfinite(emb.quality.angleDeg)) std::snprintf(angle, sizeof angle, "angle %.2f deg", emb.quality.angleDeg);
        else std::snprintf(angle, sizeof angle, "angle n/a (no principal directions)");
        std::snprintf(line, sizeof line,
                      "  parameterised: E %.4g -> %.4g per unit area in %d node steps (seamless %.4g), conformal %.3f, "
                      "%s, %zu folds, %zu of %zu arcs constrained",
                      emb.initialEnergy / emb.surfaceArea, emb.param.energy / emb.surfaceArea, emb.nodeSteps,
                      emb.unconstrainedEnergy / emb.surfaceArea, emb.quality.conformal, angle, emb.quality.folds,
                      emb.constrainedArcs, g.arcs.size());
        ctx.say(line);
        std::snprintf(line, sizeof line, "  base complex: %zu of %zu arcs traced back as iso-lines%s, %zu cone defects",
                      traced.matchedArcs, g.arcs.size(), traced.matchesLayout ? " (the layout)" : "",
                      emb.param.coneDefects);
        ctx.say(line);
        if (!fixNodesFile.empty())
            ctx.say("  " + std::to_string(emb.fixedNodes) + " nodes held where stage 2 put them (--fix-nodes)");
    }
    if (!a.quads.empty()) {
        if (quads.mesh.quads.empty())
            ctx.say("  no quad mesh: " + (quads.failure.empty() ? std::string("the layout is not valid") : quads.failure));
        else {
            std::snprintf(line, sizeof line, "  quad mesh: %zu quads (edge %.4g), %zu facing against the surface",
                          quads.mesh.quads.size(), quads.quadSize, quads.flippedQuads);
            ctx.say(line);
        }
    }
    ctx.say("  layout written to " + a.output);
    if (!a.quads.empty() && !quads.mesh.quads.empty()) ctx.say("  quad mesh written to " + a.quads);
    if (embed && !a.param.empty()) ctx.say("  parameterisation written to " + a.param);
    else if (!a.param.empty())
        ctx.say("  no parameterisation written to " + a.param + ": stage 3 needs a valid layout");
}

} // namespace

void runLayoutJob(Context& ctx, const LayoutArgs& a) { runLayout(ctx, a, {}); }

void addLayoutCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "layout", "Quad layout of a surface (a clean mesh, closed or open with --domain mesh, or the\n"
                  "point domain of a soup or point cloud: --domain). Stage 1: principal-direction cross\n"
                  "field and singularities (as `quadcrust field`); stage 2 (--stage connectivity): dual\n"
                  "loops that separate the singularities, primalised into layout nodes, arcs and patches;\n"
                  "stage 3 (--stage embedding, the default): guiding field and the aligned parameterisation\n"
                  "constrained by the layout (--param OUT.obj writes it as texture coordinates).\n\n"
                  "Output: OBJ with object `nodes` (points, groups valence_V), `arcs` (polylines along\n"
                  "their face chains, groups arc_I) and `loops` (closed polylines, groups loop_I).\n\n"
                  "Example:\n  quadcrust layout fertility.off -o layout.obj --param param.obj --json");
    auto a = std::make_shared<LayoutArgs>();
    auto fixNodes = std::make_shared<std::string>();
    cmd->add_option("INPUT", a->input, "Closed surface: mesh, polygon soup or point cloud (any format `info` reads)")
        ->required();
    cmd->add_option("-o,--output", a->output, "Layout file (.obj): nodes, arcs and loops")->required();
    cmd->add_option("--stage", a->stage, "Last stage to run: connectivity (stage 2) or embedding (stage 3)")
        ->capture_default_str();
    cmd->add_option("--domain", a->domain.choice,
                    "Surface domain: mesh (clean manifold triangle meshes, open ones too: their boundary\n"
                    "is kept), points (the input's vertices where they close, else the crust), crust (the\n"
                    "input's crust, whose bridges close holes and gaps: a point cloud's points plus bridge\n"
                    "samples, else the crust's closed hull on the input), auto (mesh for clean closed\n"
                    "meshes, else points: holes are closed)")
        ->capture_default_str()
        ->check(CLI::IsMember({"auto", "mesh", "points", "crust"}));
    cmd->add_option("--samples", a->domain.samples,
                    "Domain over the crust: about this many samples of a polygon input (sets the voxel\n"
                    "size; 0 = twice the input's vertices, between 200 and 6000)")
        ->capture_default_str()
        ->check(CLI::Range(std::int64_t(0), std::int64_t(10000000)));
    cmd->add_option("--resolution", a->domain.resolution,
                    "Domain over the crust: voxels along the longest side (instead of --samples)")
        ->check(CLI::Range(std::int64_t(1), std::int64_t(1) << 20));
    cmd->add_option("--voxel-size", a->domain.voxelSize,
                    "Domain over the crust: voxel size in model units (instead of --samples)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--close-gaps", a->domain.closeGaps,
                    "Domain over the crust: close gaps and holes up to W (model units), W% of the\n"
                    "diagonal, or auto (twice the point spacing); default: 3% of the diagonal, for point\n"
                    "clouds at least twice their spacing");
    cmd->add_option("--memory-budget", a->memoryBudget,
                    "Peak memory allowed (e.g. 4G; default: the machine's memory): the crust build,\n"
                    "stage 2 and stage 3 are refused (exit 2) before their big allocations if their estimate\n"
                    "exceeds it, and a refinement of a coarse mesh is skipped if it would not fit");
    cmd->add_option("--param", a->param,
                    "Stage 3: write the mesh with the parameterisation: .obj = per-corner texture coordinates\n"
                    "of the global map; .ply = per vertex its patch (`patch`) and (u, v) in [0,1]^2 in it\n"
                    "(over a crust's hull: the input's vertices, each with its nearest hull vertex's values)");
    cmd->add_option("--quads", a->quads,
                    "Also write the semi-regular quad mesh (.obj, one group per patch): m x n quads per\n"
                    "patch, conforming between patches");
    cmd->add_option("--quad-size", a->quadSize,
                    "Target quad edge length for --quads (model units; 0 = about 4000 quads)")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 1e300));
    cmd->add_flag("--integer-sizes", a->integerSizes,
                  "Stage 3: make every arc's parametric length a whole multiple (at least 1) of the quad\n"
                  "size, so patches are integer k x l grids of the map (thesis 6.7, mixed-integer sizes)");
    cmd->add_option("--norm-ratio", a->normRatio,
                    "Stage 3: weight of a gradient's turn against its change of length in the map's energy\n"
                    "(1 = the plain norm; the thesis uses 10 for better alignment, 6.4.3)")
        ->capture_default_str()
        ->check(CLI::Range(1.0, 1e6));
    cmd->add_option("--layouts", a->layouts,
                    "Stage 3: when the map of the layout folds faces, build a second layout on the same mesh\n"
                    "whose loops keep off each other's mesh edges, embed it too and keep the one folding fewer\n"
                    "faces (1 = the first layout only; --fix-nodes implies 1)")
        ->capture_default_str()
        ->check(CLI::Range(1, 2));
    cmd->add_flag("--sizing", a->sizing,
                  "Stage 3: let the target quad size vary so the sized cross field has less curl and the\n"
                  "map can follow it more closely (thesis 6.4.3)");
    addFieldOptions(cmd, a->field);
    cmd->add_option("--alpha", a->alpha,
                    "Anisotropy of the loop measure (1 = geodesics, large = pure field tracing)")
        ->capture_default_str()
        ->check(CLI::Range(1.0, 1e6));
    cmd->add_option("--max-refinements", a->refinements,
                    "1-to-4 refinements of a mesh too coarse for a valid layout (0 = none)")
        ->capture_default_str()
        ->check(CLI::Range(0, 4));
    cmd->add_flag("!--shortest-indicators-only", a->homotopyIndicators,
                  "Stage 2: separate singularity pairs along their shortest path only, without the 2g\n"
                  "homotopy-basis classes per pair and the self-pairs (the comparison of thesis 5.2.2)");
    cmd->add_flag("--separate-from-boundary", a->separateFromBoundary,
                  "Stage 2 on an open surface: keep singularities out of the boundary's regions (one more\n"
                  "separation indicator per singularity, to the boundary); by default they may become corners\n"
                  "on the boundary, as in the thesis");
    cmd->add_option("--extra-loops", a->extraLoops,
                    "Stage 2: add up to N loops beyond the minimal arrangement, each cutting a singularity\n"
                    "pair's connection on its second M2 sheet, which changes how irregular nodes connect\n"
                    "(thesis 5.3; 0 = topologically minimal)")
        ->capture_default_str()
        ->check(CLI::Range(0, 100));
    cmd->add_option("--node-steps", a->nodeSteps,
                    "Stage 3: node optimisation steps at most (0 = nodes stay where stage 2 put them)")
        ->capture_default_str()
        ->check(CLI::Range(0, 1000));
    cmd->add_option("--fix-nodes", *fixNodes,
                    "Stage 3: hold layout nodes where stage 2 put them (thesis 6.5.2). FILE: one point\n"
                    "`x y z` per line (model units; blank lines and # comments skipped), each fixing the\n"
                    "stage-2 node nearest to it; node optimisation and the move of boundary nodes onto\n"
                    "corners leave those nodes alone");
    cmd->add_option("--preview", a->preview,
                    "Also write a PNG: the mesh with the layout arcs and nodes, and the quad mesh's edges\n"
                    "(with --quads) or else the parameterisation's iso-lines (stage 3)");
    cmd->callback([&ctx, a, fixNodes] {
        if (a->stage != "connectivity" && a->stage != "embedding")
            throw CLI::ValidationError("--stage", "unknown stage '" + a->stage +
                                                      "'; use 'connectivity' (stage 2) or 'embedding' (stage 3)");
        if (!a->param.empty() && a->stage != "embedding")
            throw CLI::ValidationError("--param", "needs --stage embedding (the parameterisation is stage 3)");
        if (!fixNodes->empty() && a->stage != "embedding")
            throw CLI::ValidationError("--fix-nodes", "needs --stage embedding (nodes are optimised in stage 3)");
        if (!a->param.empty() && lowerExtensionOf(a->param) != "obj" && lowerExtensionOf(a->param) != "ply")
            throw CLI::ValidationError("--param", "must end in .obj or .ply, got '" + a->param + "'");
        if (!a->quads.empty() && lowerExtensionOf(a->quads) != "obj")
            throw CLI::ValidationError("--quads", "must end in .obj, got '" + a->quads + "'");
        if (!a->memoryBudget.empty()) {
            try {
                parseMemorySize(a->memoryBudget);
            } catch (const std::invalid_argument& e) {
                throw CLI::ValidationError("--memory-budget", e.what());
            }
        }
        if (lowerExtensionOf(a->output) != "obj")
            throw CLI::ValidationError("--output", "must end in .obj, got '" + a->output + "'");
        ctx.run = [&ctx, a, fixNodes] { runLayout(ctx, *a, *fixNodes); };
    });
}

} // namespace quadcrust::tools
