// SPDX-License-Identifier: MPL-2.0
/// @file stage1_fixture.h
/// @brief Stage 1 on a test mesh, as the layout suites need it: the domain, the cross field
/// (optionally aligned to sharp features) and its singularities; LayoutRun adds stage 2.
#pragma once

#include "io/raw_geometry.h"
#include "layout/cross_field.h"
#include "layout/dual_loop_layout.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"

namespace quadcrust::test {

struct Stage1 {
    /// @param featureAngleDeg CrossFieldOptions::featureAngleDeg (45 keeps a cube's field on its edges)
    explicit Stage1(const io::RawGeometry& g, double featureAngleDeg = 0) : domain(g)
    {
        layout::CrossFieldOptions o;
        o.featureAngleDeg = featureAngleDeg;
        field = layout::computeCrossField(domain, o);
        report = layout::findSingularities(domain, field, o);
    }
    layout::TriangleMeshDomain domain;
    layout::CrossField field;
    layout::SingularityReport report;
};

/// Stages 1 and 2 on a mesh (default stage-2 options).
struct LayoutRun : Stage1 {
    explicit LayoutRun(const io::RawGeometry& g, double featureAngleDeg = 0)
        : Stage1(g, featureAngleDeg), layout(layout::buildDualLoopLayout(domain, field, report.nodes))
    {}
    layout::DualLoopLayout layout;
};

} // namespace quadcrust::test
