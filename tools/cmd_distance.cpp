// SPDX-License-Identifier: MPL-2.0
/// @file cmd_distance.cpp
/// @brief `quadcrust distance INPUT --domain mesh …`: anisotropic geodesic distances on the input
/// triangle mesh (thesis chapter 9). The crust domain ([G]) joins this command later as the
/// default; until then `--domain crust` is a usage error.
#include "geodesy/surface_distance.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/detail/file_buffer.h"
#include "io/detail/text_scanner.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/write.h"
#include "tools/cli_context.h"

#include <CLI/CLI.hpp>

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

std::string extensionOf(const std::string& path)
{
    const auto dot = path.find_last_of('.');
    const auto slash = path.find_last_of('/');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
    return io::detail::toLower(path.substr(dot + 1));
}

/// @brief Options of `distance`; shared_ptr so the callbacks can own them.
struct DistanceArgs {
    std::string input;
    std::string domain = "crust";
    std::string method = "stvd";
    int k = 8;
    int steiner = 5;
    std::string repair = "ipopt";
    std::string metric = "iso";
    long long sourceVertex = -1;
    std::string output;
};

} // namespace

void addDistanceCommand(CLI::App& app, Context& ctx)
{
    auto* cmd = app.add_subcommand(
        "distance",
        "Geodesic distances from a source.\n"
        "On the input triangle mesh (--domain mesh) with isotropic or anisotropic metrics\n"
        "(thesis ch. 9): Short-Term Vector Dijkstra, Dijkstra, Fast Marching on the discrete\n"
        "metric, or Lanthier's Steiner graph.\n\n"
        "Example:\n"
        "  quadcrust distance bunny.ply --domain mesh --method stvd --k 8 \\\n"
        "      --metric field:20 --source-vertex 0 -o dist.ply --json");
    auto a = std::make_shared<DistanceArgs>();
    cmd->add_option("INPUT", a->input, "Mesh file (OBJ, OFF, PLY, STL)")->required();
    cmd->add_option("--domain", a->domain,
                    "Where distances propagate: crust (default; not available yet) or mesh")
        ->check(CLI::IsMember({"crust", "mesh"}))
        ->capture_default_str();
    cmd->add_option("--method", a->method, "mesh: stvd, dijkstra, fmm or lanthier")
        ->capture_default_str();
    cmd->add_option("--repair", a->repair,
                    "fmm: fix violated triangle inequalities of the discrete metric by least "
                    "squares (ipopt), by the iterative per-triangle fix, or not (none)")
        ->check(CLI::IsMember({"ipopt", "iterative", "none"}))
        ->capture_default_str();
    cmd->add_option("--k", a->k, "STVD memory depth (edges per chain)")
        ->check(CLI::Range(1, 1000))
        ->capture_default_str();
    cmd->add_option("--steiner", a->steiner, "Lanthier: Steiner points per edge")
        ->check(CLI::Range(0, 10000))
        ->capture_default_str();
    cmd->add_option("--metric", a->metric,
                    "iso | field:GAMMA[:FIELD.txt] (vectors per vertex or face; default x axis) | "
                    "curvature:GAMMA")
        ->capture_default_str();
    cmd->add_option("--source-vertex", a->sourceVertex, "Source vertex index (0-based, input order)");
    cmd->add_option("-o,--output", a->output, "Result: .txt (one value per vertex, inf unreached), "
                                              ".csv (x,y,z,distance) or .ply (distance property)")
        ->required();

    cmd->callback([&ctx, a] {
        // === Usage checks at parse time (exit code 2)
        if (a->domain == "crust")
            throw CLI::ValidationError("--domain", "crust: not available yet (use --domain mesh)");
        geodesy::SurfaceDistanceOptions opts;
        if (a->method == "stvd") opts.method = geodesy::SurfaceDistanceMethod::Stvd;
        else if (a->method == "dijkstra") opts.method = geodesy::SurfaceDistanceMethod::Dijkstra;
        else if (a->method == "lanthier") opts.method = geodesy::SurfaceDistanceMethod::Lanthier;
        else if (a->method == "fmm") opts.method = geodesy::SurfaceDistanceMethod::FastMarching;
        else
            throw CLI::ValidationError("--method", "expected stvd, dijkstra, fmm or lanthier for "
                                                   "--domain mesh, got '" + a->method + "'");
        opts.repair = a->repair == "none" ? 0 : a->repair == "iterative" ? 2 : 1;
        opts.k = a->k;
        opts.steiner = a->steiner;
        const MetricSpec metric = parseMetric(a->metric);
        if (a->sourceVertex < 0)
            throw CLI::RequiredError("--source-vertex (required with --domain mesh)");
        const std::string ext = extensionOf(a->output);
        if (ext != "txt" && ext != "csv" && ext != "ply")
            throw CLI::ValidationError("--output", "expected a .txt, .csv or .ply file, got '" +
                                                   a->output + "'");

        ctx.run = [&ctx, a, opts, metric, ext]() mutable {
            io::RawGeometry geom;
            {
                auto t = ctx.phase("read");
                io::ReadOptions ro;
                ro.progress = ctx.progress();
                geom = io::read(a->input, ro);
            }
            if (static_cast<unsigned long long>(a->sourceVertex) >= geom.vertexCount())
                throw InputError(a->input, "--source-vertex " + std::to_string(a->sourceVertex) +
                                               " out of range [0, " +
                                               std::to_string(geom.vertexCount()) + ")");
            std::unique_ptr<geodesy::SurfaceMesh> mesh;
            {
                auto t = ctx.phase("mesh");
                mesh = std::make_unique<geodesy::SurfaceMesh>(geom);
            }
            if (mesh->faceCount() == 0)
                throw InputError(a->input, "no triangles: --domain mesh needs a surface mesh");
            std::unique_ptr<geodesy::SurfaceNorm> norm;
            {
                auto t = ctx.phase("metric");
                norm = makeNorm(metric, geom, *mesh);
            }
            geodesy::SurfaceDistanceResult r;
            {
                auto t = ctx.phase("distance");
                opts.progress = ctx.progress();
                r = geodesy::surfaceDistance(*norm, {static_cast<std::uint32_t>(a->sourceVertex)}, opts);
            }
            {
                auto t = ctx.phase("write");
                if (ext == "txt") {
                    io::writeTxt(a->output, r.distance);
                } else if (ext == "csv") {
                    std::vector<std::vector<double>> cols(4);
                    for (auto& c : cols) c.reserve(geom.vertexCount());
                    for (std::size_t v = 0; v < geom.vertexCount(); ++v) {
                        for (int c = 0; c < 3; ++c) cols[c].push_back(geom.positions[v][c]);
                        cols[3].push_back(r.distance[v]);
                    }
                    io::writeCsv(a->output, {"x", "y", "z", "distance"}, cols);
                } else {
                    io::PlyWriteOptions po;
                    io::VertexProperty p{"distance", {}};
                    p.values.assign(r.distance.begin(), r.distance.end());
                    po.properties.push_back(std::move(p));
                    io::writePly(a->output, geom, po);
                }
            }
            const std::size_t unreached = geom.vertexCount() - r.reached;
            ctx.result["input"] = a->input;
            ctx.result["domain"] = "mesh";
            ctx.result["method"] = a->method;
            if (a->method == "stvd") ctx.result["k"] = a->k;
            if (a->method == "lanthier") ctx.result["steiner"] = a->steiner;
            if (a->method == "fmm") ctx.result["repair"] = a->repair;
            ctx.result["metric"] = a->metric;
            ctx.result["source_vertex"] = a->sourceVertex;
            ctx.result["vertices"] = geom.vertexCount();
            ctx.result["reached"] = r.reached;
            ctx.result["unreached"] = unreached;
            ctx.result["max_distance"] = r.maxDistance;
            ctx.result["output"] = a->output;
            ctx.say(a->input + ": " + a->method + " distances from vertex " +
                    std::to_string(a->sourceVertex) + " (" + a->metric + "): reached " +
                    std::to_string(r.reached) + " of " + std::to_string(geom.vertexCount()) +
                    " vertices, max distance " + std::to_string(r.maxDistance) + " -> " + a->output);
        };
    });
}

} // namespace quadcrust::tools
