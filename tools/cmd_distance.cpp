// SPDX-License-Identifier: MPL-2.0
/// @file cmd_distance.cpp
/// @brief `quadcrust distance INPUT …`: defect-tolerant geodesic distances on the crust (thesis
/// 10.3, the default), or anisotropic distances on the input triangle mesh (`--domain mesh`,
/// thesis chapter 9).
#include "geodesy/crust_distance.h"
#include "geodesy/crust_sweep.h"
#include "geodesy/surface_distance.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/detail/file_buffer.h"
#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/write.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
#include "tools/memory_budget.h"
#include "tools/render.h"
#include "voxel/voxelize.h"

#include <CLI/CLI.hpp>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace quadcrust::tools {

namespace {

/// @brief What --metric asked for.
struct MetricSpec {
    enum class Kind { Iso, Field, Curvature } kind = Kind::Iso;
    double gamma = 1.0;
    std::string fieldFile; ///< optional, for Kind::Field
};

/// @brief Parses `iso`, `field:GAMMA[:FIELD.txt]` or `curvature:GAMMA`.
/// @throw CLI::ValidationError (usage error) on anything else
MetricSpec parseMetric(const std::string& text)
{
    MetricSpec m;
    if (text == "iso") return m;
    const auto colon = text.find(':');
    const std::string kind = text.substr(0, colon);
    if (colon == std::string::npos || (kind != "field" && kind != "curvature"))
        throw CLI::ValidationError("--metric", "expected iso, field:GAMMA[:FIELD.txt] or "
                                               "curvature:GAMMA, got '" + text + "'");
    m.kind = kind == "field" ? MetricSpec::Kind::Field : MetricSpec::Kind::Curvature;
    std::string rest = text.substr(colon + 1);
    if (m.kind == MetricSpec::Kind::Field) {
        const auto c2 = rest.find(':');
        if (c2 != std::string::npos) {
            m.fieldFile = rest.substr(c2 + 1);
            rest = rest.substr(0, c2);
            if (m.fieldFile.empty())
                throw CLI::ValidationError("--metric", "empty field file name in '" + text + "'");
        }
    }
    std::size_t used = 0;
    try {
        m.gamma = std::stod(rest, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used == 0 || used != rest.size() || !std::isfinite(m.gamma) || m.gamma < 1.0)
        throw CLI::ValidationError("--metric", "anisotropy GAMMA must be a number >= 1, got '" +
                                               rest + "'");
    return m;
}

/// @brief Reads a direction field: one vector "x y z" per line (blanks or commas between),
/// `#` comment lines allowed; one per input vertex or one per input face.
std::vector<geodesy::Vec3> readFieldFile(const std::string& path)
{
    io::detail::FileBuffer buf(path);
    io::detail::TextScanner sc(buf.data(), buf.size(), path);
    std::vector<geodesy::Vec3> out;
    // Every vector takes at least 6 bytes ("0 0 0\n"); reserve only what the file can hold.
    out.reserve(buf.size() / 6 + 1);
    while (true) {
        sc.skipWhitespace();
        if (sc.atEnd()) break;
        if (*sc.cursor() == '#') {
            sc.nextLine();
            continue;
        }
        geodesy::Vec3 v;
        for (int c = 0; c < 3; ++c) v[c] = sc.readDouble("a field vector component", ',');
        if (!sc.atLineEnd(',')) sc.fail("expected 3 numbers per line");
        out.push_back(v);
        sc.nextLine();
    }
    if (out.empty()) throw InputError(path, "no field vectors in the file");
    return out;
}

/// @brief The norm --metric describes, for @p mesh (built from @p geom).
std::unique_ptr<geodesy::SurfaceNorm> makeNorm(const MetricSpec& spec, const io::RawGeometry& geom,
                                               const geodesy::SurfaceMesh& mesh)
{
    using namespace geodesy;
    switch (spec.kind) {
    case MetricSpec::Kind::Iso: return std::make_unique<StandardNorm>(mesh);
    case MetricSpec::Kind::Curvature:
        return std::make_unique<TensorNorm>(curvatureNorm(mesh, spec.gamma));
    case MetricSpec::Kind::Field: break;
    }
    std::vector<Vec3> faceField;
    if (spec.fieldFile.empty()) {
        // No field given: the x axis, projected into each face plane.
        faceField = projectedConstantField(mesh, {1, 0, 0});
    } else {
        const auto field = readFieldFile(spec.fieldFile);
        if (field.size() == geom.vertexCount()) {
            faceField = vertexFieldToFaces(mesh, field);
        } else if (field.size() == geom.faceCount()) {
            faceField.resize(mesh.faceCount());
            for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) faceField[f] = field[mesh.sourceFace(f)];
        } else {
            throw InputError(spec.fieldFile, std::to_string(field.size()) + " field vectors, expected " +
                                                 std::to_string(geom.vertexCount()) +
                                                 " (one per vertex) or " +
                                                 std::to_string(geom.faceCount()) + " (one per face)");
        }
    }
    return std::make_unique<TensorNorm>(directionFieldNorm(mesh, faceField, spec.gamma));
}

/// @brief Options of `distance`; shared_ptr so the callbacks can own them.
struct DistanceArgs {
    std::string input;
    std::string domain = "crust";
    std::string method;  ///< empty: fm on the crust, stvd on the mesh
    std::string update = "circular";
    std::string nodes = "projected";
    int k = 8;
    int steiner = 5;
    std::string repair = "ipopt";
    std::string metric = "iso";
    std::vector<long long> sourceVertices;
    std::vector<std::string> sourcePoints;
    std::string sourcesFile;
    std::string output;
    std::string preview;
    CrustArgs crust;
    bool sweep = false;       ///< --sweep: the out-of-core solver (thesis 10.5.2)
    std::string memoryBudget; ///< --memory-budget SIZE (empty: none)
};

} // namespace

geodesy::Vec3 parsePoint(const std::string& text, const std::string& option)
{
    geodesy::Vec3 p{};
    std::size_t pos = 0;
    for (int c = 0; c < 3; ++c) {
        const std::size_t comma = c < 2 ? text.find(',', pos) : text.size();
        if (comma == std::string::npos)
            throw CLI::ValidationError(option, "expected X,Y,Z, got '" + text + "'");
        const std::string part = text.substr(pos, comma - pos);
        std::size_t used = 0;
        try {
            p[c] = std::stod(part, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (part.empty() || used != part.size() || !std::isfinite(p[c]))
            throw CLI::ValidationError(option, "expected X,Y,Z with finite numbers, got '" + text + "'");
        pos = comma + 1;
    }
    return p;
}

void writeVertexValues(const std::string& output, const io::RawGeometry& geom,
                       const std::string& name, const std::vector<double>& values)
{
    const std::string ext = lowerExtensionOf(output);
    if (ext == "txt") {
        io::writeTxt(output, values);
    } else if (ext == "csv") {
        std::vector<std::vector<double>> cols(4);
        for (auto& c : cols) c.reserve(geom.vertexCount());
        for (std::size_t v = 0; v < geom.vertexCount(); ++v) {
            for (int c = 0; c < 3; ++c) cols[c].push_back(geom.positions[v][c]);
            cols[3].push_back(values[v]);
        }
        io::writeCsv(output, {"x", "y", "z", name}, cols);
    } else {
        io::PlyWriteOptions po;
        io::VertexProperty p{name, {}};
        p.values.assign(values.begin(), values.end());
        po.properties.push_back(std::move(p));
        io::writePly(output, geom, po);
    }
}

namespace {

/// @brief The result line and JSON keys both domains share.
void reportDistances(Context& ctx, const DistanceArgs& a, const io::RawGeometry& geom,
                     const std::vector<double>& d, const std::string& what)
{
    std::size_t reached = 0;
    double maxD = 0;
    for (double v : d)
        if (std::isfinite(v)) ++reached, maxD = std::max(maxD, v);
    ctx.result["input"] = a.input;
    ctx.result["vertices"] = geom.vertexCount();
    ctx.result["reached"] = reached;
    ctx.result["unreached"] = geom.vertexCount() - reached;
    ctx.result["max_distance"] = maxD;
    ctx.result["output"] = a.output;
    if (!a.preview.empty()) ctx.result["preview"] = a.preview;
    if (reached < geom.vertexCount())
        ctx.note(a.input + ": " + std::to_string(geom.vertexCount() - reached) +
                 " vertices not reached (written as inf): the crust has parts not connected to "
                 "the sources; --close-gaps W bridges gaps up to W");
    ctx.say(a.input + ": " + what + ": reached " + std::to_string(reached) + " of " +
            std::to_string(geom.vertexCount()) + " vertices, max distance " + std::to_string(maxD) +
            " -> " + a.output);
}

void writePreview(Context& ctx, const DistanceArgs& a, const io::RawGeometry& geom,
                  const std::vector<double>& d, const std::vector<geodesy::Vec3>& marks)
{
    if (a.preview.empty()) return;
    auto t = ctx.phase("preview");
    RenderOptions ro;
    ro.scalar = d;
    for (const auto& m : marks) ro.dots.push_back({m, {1.0, 1.0, 1.0}, 6});
    renderToPng(a.preview, geom, ro);
}

void runMesh(Context& ctx, DistanceArgs& a, geodesy::SurfaceDistanceOptions opts, const MetricSpec& metric,
             const io::RawGeometry& geom)
{
    std::vector<std::uint32_t> sources;
    for (long long v : a.sourceVertices) {
        if (static_cast<unsigned long long>(v) >= geom.vertexCount())
            throw InputError(a.input, "--source-vertex " + std::to_string(v) + " out of range [0, " +
                                          std::to_string(geom.vertexCount()) + ")");
        sources.push_back(static_cast<std::uint32_t>(v));
    }
    std::unique_ptr<geodesy::SurfaceMesh> mesh;
    {
        auto t = ctx.phase("mesh");
        mesh = std::make_unique<geodesy::SurfaceMesh>(geom);
    }
    if (mesh->faceCount() == 0)
        throw InputError(a.input, "no triangles: --domain mesh needs a surface mesh");
    std::unique_ptr<geodesy::SurfaceNorm> norm;
    {
        auto t = ctx.phase("metric");
        norm = makeNorm(metric, geom, *mesh);
    }
    geodesy::SurfaceDistanceResult r;
    {
        auto t = ctx.phase("distance");
        opts.progress = ctx.progress();
        r = geodesy::surfaceDistance(*norm, sources, opts);
    }
    {
        auto t = ctx.phase("write");
        writeVertexValues(a.output, geom, "distance", r.distance);
    }
    std::vector<geodesy::Vec3> marks;
    for (auto v : sources) marks.push_back(geom.positions[v]);
    writePreview(ctx, a, geom, r.distance, marks);
    ctx.result["domain"] = "mesh";
    ctx.result["method"] = a.method;
    if (a.method == "stvd") ctx.result["k"] = a.k;
    if (a.method == "lanthier") ctx.result["steiner"] = a.steiner;
    if (a.method == "fmm") ctx.result["repair"] = a.repair;
    ctx.result["metric"] = a.metric;
    ctx.result["source_vertices"] = a.sourceVertices;
    reportDistances(ctx, a, geom, r.distance, a.method + " distances (" + a.metric + ")");
}

/// @brief The crust options of @p a as voxelize() takes them (grid, gaps, tiles).
voxel::VoxelizeOptions voxelizeOptions(const DistanceArgs& a, const io::RawGeometry& geom)
{
    voxel::VoxelizeOptions vo;
    vo.resolution = a.crust.resolution;
    vo.voxelSize = a.crust.voxelSize;
    vo.tileSize = a.crust.tileSize;
    vo.closeGaps = gapWidth(a.crust.closeGaps, geom);
    vo.memoryInUse = std::uint64_t(peakRssMb() * 1048576.0);
    return vo;
}

int workerThreads()
{
    return int(std::min<std::size_t>(std::size_t(tbb::this_task_arena::max_concurrency()),
                                      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
}

/// @brief Refuses a budget the in-memory solver cannot meet (--memory-budget, else the machine's
/// memory), before the crust is built: the crust build with node normals
/// (voxel::planCrustMemory()) plus the solver's per-node arrays (positions, values, flags, heap:
/// about 64 bytes per node).
void checkInMemoryBudget(const DistanceArgs& a, const io::RawGeometry& geom)
{
    const RunBudget limit = runBudget(a.memoryBudget);
    if (limit.bytes == 0 || !a.crust.crustFile.empty()) return;
    voxel::VoxelizeOptions vo = voxelizeOptions(a, geom);
    vo.memoryBudget = limit.bytes;
    const voxel::MemoryPlan plan = voxel::planCrustMemory(geom, vo, workerThreads());
    const std::uint64_t solver = std::uint64_t(64 * 1.2) * plan.counts.nodes;
    const std::uint64_t needed = plan.minimumPeak + solver;
    if (plan.fits && needed <= limit.bytes) return;
    refuseOverBudget(limit, a.input, "distance",
                     std::string("the in-memory solver needs ") + (plan.lowerBound ? "more than " : "about ") +
                         formatMemorySize(needed) + " (try --sweep)");
}

/// @brief `distance --sweep`: the sweeping solver (thesis 10.5.2); no crust is built whole.
void runSweep(Context& ctx, DistanceArgs& a, const io::RawGeometry& geom, const geodesy::CrustSources& src)
{
    const RunBudget limit = runBudget(a.memoryBudget);
    const std::uint64_t budget = limit.bytes;
    voxel::VoxelizeOptions vo = voxelizeOptions(a, geom);
    const voxel::GridSpec grid = voxel::gridFor(geom, vo);
    // === Memory: the bridge precomputation (a record-free crust, tiled to fit) and the sweep
    std::uint64_t estimate = 0;
    std::int64_t tileSize = a.crust.tileSize;
    if (budget > 0) {
        std::uint64_t bridgePhase = 0;
        if (vo.closeGaps > 0) {
            vo.memoryBudget = budget;
            vo.planNodeNormals = false;
            vo.crust.recordFaces = false;
            vo.crust.recordVertices = false;
            const voxel::MemoryPlan plan = voxel::planCrustMemory(geom, vo, workerThreads());
            if (!plan.fits)
                refuseOverBudget(limit, a.input, "distance",
                                 std::string("even for --sweep, its gap closing needs ") + (plan.lowerBound ? "more than " : "about ") +
                                     formatMemorySize(plan.minimumPeak) + " (try a smaller --close-gaps or --close-gaps 0)");
            tileSize = plan.tileSize;
            bridgePhase = plan.estimate.peak;
        }
        estimate = std::max(bridgePhase, vo.memoryInUse + geodesy::estimateSweepMemory(geom, grid, 0));
        if (estimate > budget)
            refuseOverBudget(limit, a.input, "distance",
                             "even for --sweep, it needs about " + formatMemorySize(estimate) +
                                 " (element index and front); try a lower --resolution");
    }
    geodesy::CrustSweepOptions so;
    so.distance.update = a.update == "first-order" ? geodesy::CrustUpdate::FirstOrder
                         : a.update == "dijkstra"  ? geodesy::CrustUpdate::Dijkstra
                                                   : geodesy::CrustUpdate::Circular;
    so.distance.placement = a.nodes == "lattice" ? geodesy::NodePlacement::Lattice : geodesy::NodePlacement::Projected;
    so.distance.progress = ctx.progress();
    so.closeGaps = vo.closeGaps;
    so.tileSize = tileSize;
    std::unique_ptr<geodesy::CrustSweepSolver> solver;
    {
        auto t = ctx.phase("index");
        solver = std::make_unique<geodesy::CrustSweepSolver>(geom, grid, so);
    }
    geodesy::CrustSweepField field;
    {
        auto t = ctx.phase("solve");
        field = solver->solveAtVertices(src);
    }
    {
        auto t = ctx.phase("write");
        writeVertexValues(a.output, geom, "distance", field.values);
    }
    std::vector<geodesy::Vec3> marks = src.points;
    for (auto v : src.vertices) marks.push_back(geom.positions[v]);
    writePreview(ctx, a, geom, field.values, marks);
    const std::int64_t resolution = std::max({grid.dims[0], grid.dims[1], grid.dims[2]}) - 2;
    ctx.result["domain"] = "crust";
    ctx.result["method"] = a.method;
    ctx.result["update"] = a.update;
    ctx.result["node_placement"] = a.nodes;
    ctx.result["sweep"] = true;
    ctx.result["resolution"] = resolution;
    ctx.result["voxel_size"] = grid.voxelSize;
    ctx.result["close_gaps"] = so.closeGaps;
    ctx.result["bridge_cells"] = solver->bridgeCells();
    ctx.result["projected_nodes"] = field.projectedNodes;
    ctx.result["source_nodes"] = field.sourceNodes;
    ctx.result["reached_nodes"] = field.reachedNodes;
    ctx.result["node_updates"] = field.updates;
    ctx.result["peak_live_cells"] = field.peakLiveCells;
    ctx.result["peak_live_nodes"] = field.peakLiveNodes;
    ctx.result["peak_live_blocks"] = field.peakLiveBlocks;
    ctx.result["block_builds"] = field.blockBuilds;
    ctx.result["index_mb"] = double(solver->indexBytes()) / 1048576.0;
    if (!limit.option.empty()) {
        ctx.result["memory_budget_mb"] = double(budget) / 1048576.0;
        ctx.result["memory_estimate_mb"] = double(estimate) / 1048576.0;
    }
    reportDistances(ctx, a, geom, field.values,
                    "sweeping crust distances (resolution " + std::to_string(resolution) + ", peak " +
                        std::to_string(field.peakLiveCells) + " live cells)");
}

void runCrust(Context& ctx, DistanceArgs& a, const io::RawGeometry& geom)
{
    geodesy::CrustSources src;
    for (long long v : a.sourceVertices) {
        if (static_cast<unsigned long long>(v) >= geom.vertexCount())
            throw InputError(a.input, "--source-vertex " + std::to_string(v) + " out of range [0, " +
                                          std::to_string(geom.vertexCount()) + ")");
        src.vertices.push_back(static_cast<std::uint32_t>(v));
    }
    for (const auto& s : a.sourcePoints) src.points.push_back(parsePoint(s, "--source"));
    if (!a.sourcesFile.empty()) {
        io::ReadOptions ro;
        const io::RawGeometry pts = io::read(a.sourcesFile, ro);
        src.points.insert(src.points.end(), pts.positions.begin(), pts.positions.end());
    }
    if (a.sweep) return runSweep(ctx, a, geom, src);
    checkInMemoryBudget(a, geom);
    PreparedCrust pc = prepareCrust(ctx, geom, a.crust);
    geodesy::CrustDistanceOptions o;
    o.update = a.update == "first-order" ? geodesy::CrustUpdate::FirstOrder
               : a.update == "dijkstra"  ? geodesy::CrustUpdate::Dijkstra
                                         : geodesy::CrustUpdate::Circular;
    if (a.method == "stvd") o.update = geodesy::CrustUpdate::Stvd;
    o.k = a.k;
    o.placement = a.nodes == "lattice" ? geodesy::NodePlacement::Lattice : geodesy::NodePlacement::Projected;
    o.progress = ctx.progress();
    std::unique_ptr<geodesy::CrustDistanceSolver> solver;
    geodesy::CrustDistanceField field;
    {
        auto t = ctx.phase("place_nodes");
        solver = std::make_unique<geodesy::CrustDistanceSolver>(geom, pc.crust, *pc.nodes, &pc.normals, o);
    }
    {
        auto t = ctx.phase("solve");
        field = solver->solve(src);
    }
    std::vector<double> d;
    {
        auto t = ctx.phase("interpolate");
        d = solver->atVertices(field.node);
    }
    {
        auto t = ctx.phase("write");
        writeVertexValues(a.output, geom, "distance", d);
    }
    std::vector<geodesy::Vec3> marks = src.points;
    for (auto v : src.vertices) marks.push_back(geom.positions[v]);
    writePreview(ctx, a, geom, d, marks);
    ctx.result["domain"] = "crust";
    ctx.result["method"] = a.method;
    if (a.method == "stvd") ctx.result["k"] = a.k;
    else ctx.result["update"] = a.update;
    ctx.result["node_placement"] = a.nodes;
    ctx.result["projected_nodes"] = solver->projectedNodes();
    ctx.result["source_nodes"] = field.sourceNodes;
    ctx.result["reached_nodes"] = field.reachedNodes;
    ctx.result["node_updates"] = field.updates;
    reportDistances(ctx, a, geom, d,
                    "crust distances (resolution " + std::to_string(pc.resolution) + ", " +
                        std::to_string(pc.crust.bridgeCount()) + " bridge cells)");
}

} // namespace

void addDistanceCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "distance",
        "Geodesic distances from sources.\n"
        "Default (--domain crust): defect-tolerant Fast Marching on the crust (thesis 10.3) —\n"
        "works across holes (with --close-gaps), on soups and point clouds.\n"
        "--domain mesh: isotropic or anisotropic metrics on a triangle mesh (thesis ch. 9):\n"
        "Short-Term Vector Dijkstra, Dijkstra, Fast Marching on the discrete metric, or\n"
        "Lanthier's Steiner graph.\n\n"
        "Examples:\n"
        "  quadcrust distance scan.ply --source 0.1,0.2,0.3 --close-gaps 2% -o dist.ply --preview d.png\n"
        "  quadcrust distance bunny.ply --domain mesh --method stvd --k 8 \\\n"
        "      --metric field:20 --source-vertex 0 -o dist.ply --json");
    auto a = std::make_shared<DistanceArgs>();
    cmd->add_option("INPUT", a->input, "Mesh, soup or point cloud (OBJ, OFF, PLY, STL, PCD, XYZ)")->required();
    cmd->add_option("--domain", a->domain, "Where distances propagate: crust or mesh")
        ->check(CLI::IsMember({"crust", "mesh"}))
        ->capture_default_str();
    cmd->add_option("--method", a->method,
                    "crust: fm (Fast Marching, default) or stvd (3D Short-Term Vector Dijkstra, --k); "
                    "mesh: stvd (default), dijkstra, fmm or lanthier");
    cmd->add_option("--update", a->update,
                    "crust: Fast Marching update rule — circular (virtual source, 10.3.1), "
                    "first-order (classic, lattice nodes) or dijkstra (graph shortest paths)")
        ->check(CLI::IsMember({"circular", "first-order", "dijkstra"}))
        ->capture_default_str();
    cmd->add_option("--nodes", a->nodes,
                    "crust: propagate between nodes projected onto the input (projected) or "
                    "between voxel corners (lattice, the thesis as written)")
        ->check(CLI::IsMember({"projected", "lattice"}))
        ->capture_default_str();
    cmd->add_option("--repair", a->repair,
                    "mesh fmm: fix violated triangle inequalities of the discrete metric by least "
                    "squares (ipopt), by the iterative per-triangle fix, or not (none)")
        ->check(CLI::IsMember({"ipopt", "iterative", "none"}))
        ->capture_default_str();
    cmd->add_option("--k", a->k, "STVD memory depth (edges per chain)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    cmd->add_option("--steiner", a->steiner, "mesh lanthier: Steiner points per edge")
        ->check(CLI::Range(0, 10000))
        ->capture_default_str();
    cmd->add_option("--metric", a->metric,
                    "mesh: iso | field:GAMMA[:FIELD.txt] (vectors per vertex or face; default x "
                    "axis) | curvature:GAMMA")
        ->capture_default_str();
    cmd->add_option("--source", a->sourcePoints, "Source point X,Y,Z (repeatable)")->take_all();
    cmd->add_option("--source-vertex", a->sourceVertices, "Source vertex / point index (0-based, input order; repeatable)")
        ->take_all();
    cmd->add_option("--sources", a->sourcesFile, "crust: file of source points (XYZ, PLY, ...)");
    cmd->add_option("-o,--output", a->output, "Result: .txt (one value per vertex, inf unreached), "
                                              ".csv (x,y,z,distance) or .ply (distance property)")
        ->required();
    cmd->add_option("--preview", a->preview, "Also render the distance field to this PNG");
    addCrustOptions(cmd, a->crust);
    cmd->add_flag("--sweep", a->sweep,
                  "crust: sweeping (out-of-core) Fast Marching (thesis 10.5.2): cells are created as the "
                  "front reaches them and released behind it, for resolutions whose crust does not fit "
                  "in memory; same values; JSON adds peak_live_cells");
    cmd->add_option("--memory-budget", a->memoryBudget,
                    "crust: peak memory allowed, e.g. 4G (K/M/G/T are 1024-based); refuses at once (exit 2) "
                    "if the estimate does not fit, suggesting --sweep when only the in-memory solver is too big");

    cmd->callback([&ctx, a] {
        // === Usage checks at parse time (exit code 2)
        const bool mesh = a->domain == "mesh";
        if (a->method.empty()) a->method = mesh ? "stvd" : "fm";
        geodesy::SurfaceDistanceOptions opts;
        if (mesh) {
            if (a->method == "stvd") opts.method = geodesy::SurfaceDistanceMethod::Stvd;
            else if (a->method == "dijkstra") opts.method = geodesy::SurfaceDistanceMethod::Dijkstra;
            else if (a->method == "lanthier") opts.method = geodesy::SurfaceDistanceMethod::Lanthier;
            else if (a->method == "fmm") opts.method = geodesy::SurfaceDistanceMethod::FastMarching;
            else
                throw CLI::ValidationError("--method", "expected stvd, dijkstra, fmm or lanthier for "
                                                       "--domain mesh, got '" + a->method + "'");
            if (a->sourceVertices.empty())
                throw CLI::RequiredError("--source-vertex (required with --domain mesh)");
            if (!a->sourcePoints.empty() || !a->sourcesFile.empty())
                throw CLI::ValidationError("--source", "--domain mesh takes --source-vertex only");
        } else {
            if (a->method != "fm" && a->method != "stvd")
                throw CLI::ValidationError("--method", "expected fm or stvd for --domain crust, got '" +
                                                       a->method + "'");
            if (a->sourceVertices.empty() && a->sourcePoints.empty() && a->sourcesFile.empty())
                throw CLI::RequiredError("--source, --source-vertex or --sources");
            for (const auto& s : a->sourcePoints) parsePoint(s, "--source");
            if (a->sweep && a->method == "stvd")
                throw CLI::ValidationError("--sweep", "the sweeping solver runs Fast Marching only (--method fm)");
            if (a->sweep && !a->crust.crustFile.empty())
                throw CLI::ValidationError("--sweep", "--sweep never builds the whole crust and cannot reuse --crust");
        }
        if (mesh && a->sweep) throw CLI::ValidationError("--sweep", "--sweep works on the crust, not --domain mesh");
        if (!a->memoryBudget.empty()) runBudget(a->memoryBudget); // a malformed size is a usage error
        opts.repair = a->repair == "none" ? 0 : a->repair == "iterative" ? 2 : 1;
        opts.k = a->k;
        opts.steiner = a->steiner;
        const MetricSpec metric = parseMetric(a->metric);
        const std::string ext = lowerExtensionOf(a->output);
        if (ext != "txt" && ext != "csv" && ext != "ply")
            throw CLI::ValidationError("--output", "expected a .txt, .csv or .ply file, got '" +
                                                   a->output + "'");
        if (!a->preview.empty() && lowerExtensionOf(a->preview) != "png")
            throw CLI::ValidationError("--preview", "expected a .png file, got '" + a->preview + "'");

        ctx.run = [&ctx, a, opts, metric, mesh]() mutable {
            io::RawGeometry geom = ctx.readGeometry(a->input);
            if (mesh) runMesh(ctx, *a, opts, metric, geom);
            else runCrust(ctx, *a, geom);
        };
    });
}

} // namespace quadcrust::tools
