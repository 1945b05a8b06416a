// SPDX-License-Identifier: MPL-2.0
/// @file field_options.cpp
#include "tools/field_options.h"

#include "io/raw_geometry.h"
#include "tools/cli_context.h"

#include <CLI/CLI.hpp>

namespace quadcrust::tools {

void addFieldOptions(CLI::App* cmd, FieldArgs& a)
{
    cmd->add_option("--align-features", a.featureDeg,
                    "Hard-align the field to sharp edges whose dihedral angle is at least DEG degrees")
        ->check(CLI::Range(0.0, 180.0));
    cmd->add_option("--integration-radius", a.radius,
                    "Curvature neighbourhood radius in model units (0 = two rings of faces)")
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--alignment-weight", a.weight,
                    "Weight of the soft principal-direction alignment (0 = smoothest field only)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--anisotropy", a.anisotropy,
                    "Principal directions count as reliable where |k1 - k2| x radius reaches this")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    cmd->add_option("--rounding-solves", a.solves,
                    "Upper bound on re-solves of the greedy mixed-integer rounding (more = slower, "
                    "closer to one-at-a-time rounding)")
        ->capture_default_str()
        ->check(CLI::Range(1, 100000));
}

Stage1 runStage1(Context& ctx, const io::RawGeometry& geom, const FieldArgs& a,
                 const std::function<void()>& checkInput)
{
    return runStage1(ctx, a, [&](Stage1& s) {
        if (checkInput) checkInput();
        s.domain = std::make_unique<layout::TriangleMeshDomain>(geom);
    });
}

Stage1 runStage1(Context& ctx, const FieldArgs& a, const std::function<void(Stage1&)>& buildDomain)
{
    Stage1 s;
    {
        auto t = ctx.phase("domain");
        buildDomain(s);
    }
    const layout::TriangleMeshDomain& mesh = s.mesh();
    layout::CrossFieldOptions fo;
    fo.featureAngleDeg = a.featureDeg;
    fo.alignmentWeight = a.weight;
    fo.curvature.integrationRadius = a.radius;
    fo.curvature.anisotropyThreshold = a.anisotropy;
    fo.maxRoundingSolves = a.solves;
    fo.curvature.progress = fo.progress = ctx.progress();
    {
        auto t = ctx.phase("cross_field");
        s.field = layout::computeCrossField(mesh, fo);
    }
    {
        auto t = ctx.phase("singularities");
        s.singularities = layout::findSingularities(mesh, s.field, fo);
    }
    return s;
}

} // namespace quadcrust::tools
