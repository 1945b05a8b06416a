// SPDX-License-Identifier: MPL-2.0
/// @file field_options.h
/// @brief Stage 1 of the layout pipeline (cross field and singularities) as the `field` and
/// `layout` commands run it: one set of options and one sequence of phases for both.
#pragma once

#include "layout/cross_field.h"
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
    std::unique_ptr<layout::TriangleMeshDomain> domain;
    layout::CrossField field;
    layout::SingularityReport singularities;
};

/// @brief Builds the mesh domain of @p geom and its cross field and singularities, timed as the
/// phases "domain", "cross_field" and "singularities". @p checkInput (optional) runs first inside
/// the "domain" phase and may throw InputError for input the caller does not take.
Stage1 runStage1(Context& ctx, const io::RawGeometry& geom, const FieldArgs& a,
                 const std::function<void()>& checkInput = {});

} // namespace quadcrust::tools
