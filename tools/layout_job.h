// SPDX-License-Identifier: MPL-2.0
/// @file layout_job.h
/// @brief The `layout` job (stages 1–3 and the quad mesh) as a function, for the `layout`
/// command and the demo.
#pragma once

#include "layout/dual_loop_layout.h"
#include "layout/layout_embedding.h"
#include "tools/field_options.h"
#include "tools/layout_domain.h"

#include <string>

namespace quadcrust::tools {

class Context;

/// @brief What `quadcrust layout` was asked (the command line's options, defaults as there).
struct LayoutArgs {
    std::string input, output, preview, stage = "embedding", param, quads;
    LayoutDomainArgs domain; ///< --domain and the crust options of the point domain
    std::string memoryBudget; ///< --memory-budget SIZE (empty: none)
    double quadSize = 0;
    FieldArgs field;
    double alpha = layout::DualLoopOptions{}.alpha;
    int refinements = layout::DualLoopLayoutOptions{}.maxRefinements;
    bool homotopyIndicators = layout::SeparationOptions{}.homotopyBasis; ///< off: --shortest-indicators-only
    bool separateFromBoundary = false; ///< --separate-from-boundary
    int extraLoops = 0;                ///< --extra-loops N (thesis 5.3)
    int nodeSteps = layout::LayoutEmbeddingOptions{}.maxNodeSteps;
    bool integerSizes = false; ///< --integer-sizes: arcs' parametric lengths whole multiples of q (6.7)
    double normRatio = 1;      ///< --norm-ratio: the anisotropic norm's ratio in (6.1) (6.4.3)
    bool sizing = false;       ///< --sizing: curl-reducing sizing field (6.4.3)
    int layouts = 2;           ///< --layouts: embed a second layout where the first one's map folds
};

/// @brief Runs the layout job: reads a.input, writes a.output (and a.param, a.quads, a.preview
/// where given), fills ctx.result and prints the summary lines.
/// @throw InputError on input the layout cannot take (one line, as the CLI reports it)
void runLayoutJob(Context& ctx, const LayoutArgs& a);

} // namespace quadcrust::tools
