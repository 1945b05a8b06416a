// SPDX-License-Identifier: MPL-2.0
/// @file layout_domain.cpp
/// @brief Choosing and building the domain of `quadcrust layout` (see layout_domain.h).
#include "tools/layout_domain.h"

#include "io/errors.h"
#include "io/mesh_stats.h"
#include "io/raw_geometry.h"
#include "tools/cli_context.h"

#include <stdexcept>

namespace quadcrust::tools {

namespace {

/// One line naming what keeps @p geom from the mesh domain.
void requireCleanClosedMesh(const io::RawGeometry& geom, const io::MeshStats& s)
{
    const std::string& file = geom.sourcePath;
    const std::string only = "; --domain mesh takes clean closed manifold triangle meshes only (--domain auto "
                             "takes the point domain for such input)";
    if (s.kind == io::GeometryKind::Points)
        throw InputError(file, "layout: a point set (" + std::to_string(s.vertices) + " points, no faces)" + only);
    if (s.kind == io::GeometryKind::Soup)
        throw InputError(file, "layout: a polygon soup (" + std::to_string(s.duplicatePositionVertices) +
                                   " vertices at duplicate positions, " + std::to_string(s.nonmanifoldEdges) +
                                   " non-manifold edges, " + std::to_string(s.components) + " components)" + only);
    if (s.nonmanifoldVertices > 0)
        throw InputError(file, "layout: " + std::to_string(s.nonmanifoldVertices) + " non-manifold vertices" + only);
    if (s.boundaryEdges > 0)
        throw InputError(file, "layout: the mesh is open (" + std::to_string(s.boundaryLoops) + " boundary loops, " +
                                   std::to_string(s.boundaryEdges) + " boundary edges)" + only);
    // Orientation and degenerate faces: the mesh domain names the first offending face itself.
}

} // namespace

bool isCleanClosedMesh(const io::MeshStats& s)
{
    return s.kind == io::GeometryKind::Mesh && s.nonmanifoldVertices == 0 && s.boundaryEdges == 0 &&
           s.inconsistentEdges == 0 && s.degenerateFaces == 0;
}

Stage1 runLayoutStage1(Context& ctx, const io::RawGeometry& geom, const FieldArgs& a, const std::string& choice)
{
    if (choice != "auto" && choice != "mesh" && choice != "points")
        throw std::invalid_argument("runLayoutStage1: unknown domain '" + choice + "'");
    return runStage1(ctx, a, [&](Stage1& s) {
        bool mesh = choice == "mesh";
        if (choice != "points") {
            const io::MeshStats st = io::computeStats(geom);
            if (mesh) requireCleanClosedMesh(geom, st);
            else mesh = isCleanClosedMesh(st);
        }
        if (mesh) {
            s.domain = std::make_unique<layout::TriangleMeshDomain>(geom);
            return;
        }
        // The vertices (the domain ignores faces and welds soup vertices); no crust, so no
        // bridges: holes the domain does not fill itself stay holes.
        s.points = std::make_unique<layout::PointDomain>(geom);
        const layout::PointDomain& d = *s.points;
        if (d.boundaryLoops() > 0) {
            const io::MeshStats cs = io::computeStats(d.complex());
            throw InputError(geom.sourcePath,
                             "layout: the point domain of " + std::to_string(d.cellCount()) + " points is open (" +
                                 std::to_string(cs.boundaryLoops) + " boundary loops, " +
                                 std::to_string(cs.boundaryEdges) +
                                 " boundary edges left after filling holes of up to " +
                                 std::to_string(layout::PointDomainOptions{}.maxHoleEdges) +
                                 " edges); layout needs a closed surface");
        }
    });
}

} // namespace quadcrust::tools
