// SPDX-License-Identifier: MPL-2.0
/// @file layout_domain.cpp
/// @brief Choosing and building the domain of `quadcrust layout` (see layout_domain.h).
#include "tools/layout_domain.h"

#include "io/errors.h"
#include "io/mesh_stats.h"
#include "io/raw_geometry.h"
#include "layout/crust_samples.h"
#include "tools/cli_context.h"
#include "tools/crust_options.h"
#include "tools/memory_budget.h"
#include "voxel/voxelize.h"

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace quadcrust::tools {

namespace {

/// One line naming what keeps @p geom from the mesh domain (open meshes are welcome there).
void requireCleanMesh(const io::RawGeometry& geom, const io::MeshStats& s)
{
    const std::string& file = geom.sourcePath;
    const std::string only = "; --domain mesh takes clean manifold triangle meshes only (--domain auto "
                             "takes the point domain for such input)";
    if (s.kind == io::GeometryKind::Points)
        throw InputError(file, "layout: a point set (" + std::to_string(s.vertices) + " points, no faces)" + only);
    if (s.kind == io::GeometryKind::Soup)
        throw InputError(file, "layout: a polygon soup (" + std::to_string(s.duplicatePositionVertices) +
                                   " vertices at duplicate positions, " + std::to_string(s.nonmanifoldEdges) +
                                   " non-manifold edges, " + std::to_string(s.components) + " components)" + only);
    if (s.nonmanifoldVertices > 0)
        throw InputError(file, "layout: " + std::to_string(s.nonmanifoldVertices) + " non-manifold vertices" + only);
    // Orientation and degenerate faces: the mesh domain names the first offending face itself.
}

} // namespace

bool isCleanClosedMesh(const io::MeshStats& s, bool allowBoundary)
{
    return s.kind == io::GeometryKind::Mesh && s.nonmanifoldVertices == 0 && (allowBoundary || s.boundaryEdges == 0) &&
           s.inconsistentEdges == 0 && s.degenerateFaces == 0;
}

namespace {

std::string formatNumber(double x)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", x);
    return buf;
}

/// Gap width of the layout's crust: the user's, else what closes the holes a scan leaves (a
/// point cloud: twice its spacing, or 3% of the diagonal for holes, whichever is larger; a
/// polygon input: 3% of the diagonal, the soup's cracks and the scan's holes).
double layoutGapWidth(const LayoutDomainArgs& d, const io::RawGeometry& geom)
{
    if (!d.closeGaps.empty()) return gapWidth(d.closeGaps, geom);
    const double holes = voxel::gapWidthFromPercent(voxel::boundingBox(geom), 3.0);
    return geom.faceCount() == 0 ? std::max(voxel::autoGapWidth(geom), holes) : holes;
}

/// Voxel size of the layout's crust: the user's, else the one that gives about d.samples
/// samples (polygons: their area over the samples, about 0.8 cells apart; points: twice their
/// spacing, so that nearly every cell holds a point and bridges appear in holes only).
double layoutVoxelSize(const LayoutDomainArgs& d, const io::RawGeometry& geom)
{
    if (d.voxelSize > 0) return d.voxelSize;
    if (d.resolution > 0) return 0;
    if (geom.faceCount() == 0) return voxel::autoGapWidth(geom, 2.0);
    double area = 0;
    for (std::size_t f = 0; f < geom.faceCount(); ++f) {
        const std::uint32_t* v = geom.faceBegin(f);
        for (std::uint32_t k = 1; k + 1 < geom.faceDegree(f); ++k) {
            const auto& a = geom.positions[v[0]];
            const auto& b = geom.positions[v[k]];
            const auto& c = geom.positions[v[k + 1]];
            const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
            const double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
            const double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2], z = u[0] * w[1] - u[1] * w[0];
            area += 0.5 * std::sqrt(x * x + y * y + z * z);
        }
    }
    // Small inputs get a small crust: a few hundred samples describe an octahedron as well as
    // thousands do, at a fraction of the layout's time.
    const std::int64_t samples =
        d.samples > 0 ? d.samples : std::clamp<std::int64_t>(2 * std::int64_t(geom.vertexCount()), 200, 6000);
    return area > 0 ? std::sqrt(area / double(samples)) * 1.25 : 0;
}

/// The domain over the crust of @p geom, into @p s: for point input the point domain over the
/// crust's samples (the input points kept, bridge samples added; refused where it stays open),
/// for polygon input the crust's hull as a triangle mesh (closed by construction), where the
/// crust encloses a volume (else the input is an open surface: refused). The crust's JSON keys
/// go to @p ctx.
void crustDomain(Context& ctx, const io::RawGeometry& geom, const LayoutDomainArgs& d, Stage1& s)
{
    voxel::VoxelizeOptions vo;
    vo.voxelSize = layoutVoxelSize(d, geom);
    vo.resolution = d.resolution > 0 ? d.resolution : 256;
    vo.closeGaps = layoutGapWidth(d, geom);
    vo.memoryBudget = d.budget.bytes;
    vo.planNodeNormals = false;
    vo.countNodes = false;
    vo.progress = ctx.progress();
    voxel::VoxelizeResult vr;
    try {
        vr = voxel::voxelize(geom, vo);
    } catch (const voxel::MemoryBudgetError& e) {
        refuseOverBudget(d.budget, geom.sourcePath, "layout",
                         std::string("the layout's crust needs ") + (e.lowerBound() ? "more than " : "at least ") +
                             formatMemorySize(e.needed()));
    }
    // A handful of cells is no surface: its hull would be a box around a few points.
    constexpr std::uint64_t kMinCells = 32;
    if (vr.solidCells < kMinCells)
        throw InputError(geom.sourcePath, "layout: the point domain is open and the crust at voxel size " +
                                              formatNumber(vr.voxelSize) + " has only " +
                                              std::to_string(vr.solidCells) + " cells (at least " +
                                              std::to_string(kMinCells) + " are needed for a surface)");
    nlohmann::json j;
    j["voxel_size"] = vr.voxelSize;
    j["close_gaps"] = vr.closeGaps;
    j["solid_cells"] = vr.solidCells;
    j["bridge_cells"] = vr.bridgeCells;
    ctx.result["bridge_cells"] = vr.bridgeCells;
    s.overCrust = true;
    if (geom.faceCount() == 0) {
        // Point clouds keep their points (results attach to them); the hull is for polygons,
        // whose elements it lies on (a hull over points alone folds where both sides of the
        // crust reach the same points).
        const layout::CrustSamples cs = layout::sampleCrust(geom, vr.crust);
        auto dom = std::make_unique<layout::PointDomain>(cs.points, layout::PointDomainOptions{}, &vr.crust);
        if (dom->boundaryLoops() > 0) {
            const io::MeshStats st = io::computeStats(dom->complex());
            throw InputError(geom.sourcePath,
                             "layout: the point domain of " + std::to_string(dom->cellCount()) +
                                 " points and crust samples (voxel size " + formatNumber(vr.voxelSize) +
                                 ", gaps closed up to " + formatNumber(vr.closeGaps) + ") is open (" +
                                 std::to_string(st.boundaryLoops) + " boundary loops, " +
                                 std::to_string(st.boundaryEdges) +
                                 " boundary edges); layout needs a closed surface (a larger --close-gaps closes "
                                 "wider holes)");
        }
        j["kind"] = "samples";
        j["input_points"] = cs.stats.inputPoints;
        j["bridge_samples"] = cs.stats.bridgeSamples;
        ctx.result["crust"] = j;
        ctx.note(geom.sourcePath + ": point domain over its crust: " + std::to_string(cs.stats.inputPoints) +
                 " input points and " + std::to_string(cs.stats.bridgeSamples) + " samples on " +
                 std::to_string(vr.bridgeCells) + " bridge cells");
        s.points = std::move(dom);
        return;
    }
    layout::CrustHull hull = layout::crustHull(geom, vr.crust);
    // Without a cavity the crust is a sheet: its hull would wrap both sides of an open surface.
    if (hull.stats.cavityCells == 0)
        throw InputError(geom.sourcePath, "layout: the point domain of the input's vertices is open, and its crust "
                                          "(voxel size " + formatNumber(vr.voxelSize) + ", gaps closed up to " +
                                              formatNumber(vr.closeGaps) +
                                              ") encloses no volume: an open surface; layout needs a closed surface "
                                              "(a larger --close-gaps closes wider holes, a larger --samples resolves thin parts)" +
                                              (isCleanClosedMesh(io::computeStats(geom), true)
                                                   ? std::string("; as a clean open mesh it runs on the mesh "
                                                                 "domain with --domain mesh")
                                                   : std::string()));
    j["kind"] = "hull";
    j["hull_vertices"] = hull.mesh.vertexCount();
    j["hull_faces"] = hull.mesh.faceCount();
    j["cavity_cells"] = hull.stats.cavityCells;
    j["held_back"] = hull.stats.heldBack;
    ctx.result["crust"] = j;
    ctx.note(geom.sourcePath + ": layout on the hull of its crust: " + std::to_string(hull.mesh.vertexCount()) +
             " vertices (" + std::to_string(hull.stats.heldBack) + " held off the input where it folds), " +
             std::to_string(vr.bridgeCells) + " bridge cells");
    s.domain = std::make_unique<layout::TriangleMeshDomain>(hull.mesh);
}

} // namespace

Stage1 runLayoutStage1(Context& ctx, const io::RawGeometry& geom, const FieldArgs& a, const LayoutDomainArgs& d)
{
    const std::string& choice = d.choice;
    if (choice != "auto" && choice != "mesh" && choice != "points" && choice != "crust")
        throw std::invalid_argument("runLayoutStage1: unknown domain '" + choice + "'");
    return runStage1(ctx, a, [&](Stage1& s) {
        bool mesh = choice == "mesh";
        if (choice == "auto" || mesh) {
            const io::MeshStats st = io::computeStats(geom);
            if (mesh) requireCleanMesh(geom, st);
            else mesh = isCleanClosedMesh(st); // auto closes the holes of open input (point domain, crust)
        }
        if (mesh) {
            s.domain = std::make_unique<layout::TriangleMeshDomain>(geom);
            return;
        }
        if (choice != "crust") {
            // The vertices first (the domain ignores faces and welds soup vertices): where they
            // describe a closed surface, results attach to them one to one.
            // Polygons the vertices cannot describe (too few, degenerate) still have a crust.
            try {
                s.points = std::make_unique<layout::PointDomain>(geom);
            } catch (const InputError&) {
                if (geom.faceCount() == 0) throw;
            }
            if (s.points && s.points->boundaryLoops() == 0) return;
            s.points.reset();
        }
        crustDomain(ctx, geom, d, s);
    });
}

} // namespace quadcrust::tools
