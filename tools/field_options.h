// SPDX-License-Identifier: MPL-2.0
/// @file field_options.h
/// @brief Stage 1 of the layout pipeline (cross field and singularities) as the `field` and
/// `layout` commands run it: one set of options and one sequence of phases for both.
#pragma once

#include "layout/cross_field.h"
#include "layout/point_domain.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"

#include <functional>
#include <memory>

namespace CLI {
class App;
}

namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::tools {

class Context;

/// @brief The cross-field options shared by `field` and `layout`.
struct FieldArgs {
    double featureDeg = 0; ///< --align-features DEG (0 = none)
    double radius = 0;     ///< --integration-radius (0 = two rings of faces)
    double weight = layout::CrossFieldOptions{}.alignmentWeight;
    double anisotropy = layout::CurvatureOptions{}.anisotropyThreshold;
    int solves = layout::CrossFieldOptions{}.maxRoundingSolves;
};

/// @brief Declares --align-features, --integration-radius, --alignment-weight, --anisotropy and
/// --rounding-solves on @p cmd, bound to @p a (which must outlive the parse).
void addFieldOptions(CLI::App* cmd, FieldArgs& a);

/// @brief What stage 1 produced.
struct Stage1 {
    std::unique_ptr<layout::TriangleMeshDomain> domain; ///< the mesh domain (null when `points` is set)
    std::unique_ptr<layout::PointDomain> points;        ///< the point domain, when stage 1 ran on one
    bool overCrust = false;                             ///< `points` is over the crust's samples
    layout::CrossField field;
    layout::SingularityReport singularities;

    /// @brief The triangles stage 1 ran on: the mesh domain, or the point domain's complex.
    const layout::TriangleMeshDomain& mesh() const { return domain ? *domain : points->triangleDomain(); }
};

/// @brief Builds the mesh domain of @p geom and its cross field and singularities, timed as the
/// phases "domain", "cross_field" and "singularities". @p checkInput (optional) runs first inside
/// the "domain" phase and may throw InputError for input the caller does not take.
Stage1 runStage1(Context& ctx, const io::RawGeometry& geom, const FieldArgs& a,
                 const std::function<void()>& checkInput = {});

/// @brief The general version: @p buildDomain sets `domain` or `points` of the Stage1 it is
/// given, inside the "domain" phase (and may throw InputError); the cross field and the
/// singularities are then computed on Stage1::mesh().
Stage1 runStage1(Context& ctx, const FieldArgs& a, const std::function<void(Stage1&)>& buildDomain);

} // namespace quadcrust::tools
