// SPDX-License-Identifier: MPL-2.0
/// @file layout_embedding_test.cpp
/// @brief Stage 3: the guiding field and the layout-constrained parameterisation (thesis 6.3, 6.4).
#include "layout/layout_embedding.h"

#include "io/read.h"
#include "layout/dual_loop_layout.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

using test::LayoutRun;

} // namespace

/// The cube's layout is its 6 sides; the unfolded cube satisfies every node connection
/// constraint, so the constrained map is still exact: zero energy, conformal, no folds.
TEST(LayoutEmbedding, CubeSidesAreExactSquares)
{
    const LayoutRun r(test::makeCube(8), 45);
    ASSERT_TRUE(r.layout.graph.validity.valid);
    ASSERT_EQ(r.layout.graph.patches.size(), 6u);
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    EXPECT_EQ(e.constrainedArcs, 12u);
    EXPECT_EQ(e.unconstrainedArcs, 0u);
    EXPECT_EQ(e.topologyMismatches, 0);
    EXPECT_LT(e.param.maxConstraintResidual, 1e-9);
    EXPECT_EQ(e.labelDisagreements, 0u);
    EXPECT_LT(e.param.energy / e.surfaceArea, 1e-6);
    EXPECT_EQ(e.quality.folds, 0u);
    EXPECT_NEAR(e.quality.conformal, 2.0, 1e-4);
}

/// The labels have teeth: with every arc's label swapped the constraints force nodes onto
/// lines across the field, and the map degenerates (energy of the order of the area).
TEST(LayoutEmbedding, SwappedLabelsBreakTheMap)
{
    const LayoutRun r(test::makeCube(8), 45);
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    const TriangleMeshDomain& d = e.domain(r.domain);
    std::vector<IsoLineConstraint> swapped;
    const QuadLayoutGraph& g = r.layout.graph;
    for (std::size_t a = 0; a < g.arcs.size(); ++a) {
        IsoLineConstraint c;
        c.faceChain = g.arcs[a].faceChain;
        c.startCell = g.nodes[g.arcs[a].nodes[0]].cell;
        c.endCell = g.nodes[g.arcs[a].nodes[1]].cell;
        c.labelAt = c.faceChain.size() - 1;
        // The label the embedding used, read in the last chart, swapped.
        swapped.push_back(c);
    }
    // Solve once with label 0 and once with label 1 everywhere: at most one of them can be the
    // cube's (every side has arcs of both labels), both are far from exact.
    for (int lab : {0, 1}) {
        for (IsoLineConstraint& c : swapped) c.label = lab;
        const AlignedParam p = computeAlignedParam(d, e.guidingField, swapped);
        EXPECT_GT(p.energy / e.surfaceArea, 0.05) << "label " << lab;
    }
}

/// Shared clean models: the constrained map of the stage-2 layout, its quality (thesis Table
/// 6.2 measures) and the count of folds before node optimisation.
TEST(LayoutEmbedding, SharedModels)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    for (const char* file : {"clean/eight.off", "clean/block.off"}) {
        SCOPED_TRACE(file);
        const LayoutRun r(io::read(dir + "/" + file));
        ASSERT_TRUE(r.layout.graph.validity.valid);
        const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
        std::printf("[ stage3 ] %-18s patches %4zu | arcs %zu constrained, %zu not | E %.4g (seamless %.4g) per area | "
                    "confor %.4f | angle %.2f deg | planar %.3f | folds %zu | label disagreements %zu | moved %d | mismatches %d | residual %.2g | node steps %d (moves %d, solves %d) E_init %.4g | folds without constraints %zu, constrained faces %zu, QP solves %d\n",
                    file, r.layout.graph.patches.size(), e.constrainedArcs, e.unconstrainedArcs,
                    e.param.energy / e.surfaceArea, e.unconstrainedEnergy / e.surfaceArea, e.quality.conformal,
                    e.quality.angleDeg, e.quality.planar, e.quality.folds, e.labelDisagreements, e.movedSingularities, e.topologyMismatches,
                    e.param.maxConstraintResidual, e.nodeSteps, e.nodeMoves, e.nodeSolves, e.initialEnergy / e.surfaceArea, e.foldsWithoutConstraints,
                    e.param.orientationConstrainedFaces, e.param.foldFreeSolves);
        EXPECT_EQ(e.topologyMismatches, 0);
        EXPECT_LT(e.param.maxConstraintResidual, 1e-8);
        EXPECT_GE(e.param.energy, e.unconstrainedEnergy * (1 - 1e-9));
        // Node optimisation: accepted steps never raise the residual, and it does fall here.
        ASSERT_EQ(e.energyHistory.size(), std::size_t(e.nodeSteps) + 1);
        for (std::size_t i = 1; i < e.energyHistory.size(); ++i) EXPECT_LT(e.energyHistory[i], e.energyHistory[i - 1]);
        EXPECT_GT(e.nodeSteps, 0);
        EXPECT_LT(e.param.energy, 0.9 * e.initialEnergy);
        EXPECT_DOUBLE_EQ(e.energyHistory.front(), e.initialEnergy);
        // The fold-free last solve: no folds left, at a small price in energy (1.01× on block).
        EXPECT_EQ(e.quality.folds, 0u);
        if (e.foldsWithoutConstraints == 0) EXPECT_DOUBLE_EQ(e.energyHistory.back(), e.param.energy);
        else {
            EXPECT_GE(e.param.energy, e.energyHistory.back() * (1 - 1e-9));
            EXPECT_LT(e.param.energy, 1.1 * e.energyHistory.back());
            EXPECT_GT(e.param.foldFreeSolves, 0);
        }
    }
}

/// A loop that crosses itself passes the crossing vertex twice, on M4 sheets a quarter turn
/// apart. An arc crossing the loop next to that vertex takes its label from the pass it
/// crosses; with the other pass's sheet it was labelled the wrong way, and on 3holes.off the
/// strip of loop 2 (which crosses itself twice) was forced to zero width: 12 arcs of zero
/// parametric length in the first solve, two patches collapsed to a point, 119 folds. Now no
/// constrained arc is shorter than 5% of the median.
TEST(LayoutEmbedding, ArcsAtASelfCrossingTakeTheLabelOfThePassTheyCross)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const test::LayoutRun r(io::read(dir + "/clean/3holes.off"));
    ASSERT_TRUE(r.layout.graph.validity.valid);
    std::size_t selfCrossings = 0;
    for (const LayoutPatch& p : r.layout.graph.patches) selfCrossings += p.loops[0] == p.loops[1];
    ASSERT_GT(selfCrossings, 0u); // the case this is about
    LayoutEmbeddingOptions o;
    o.maxNodeSteps = 0; // the first solve, before nodes move
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout, o);
    std::vector<double> len;
    for (const Vec2& x : e.param.constraintDelta) len.push_back(std::abs(x[1]));
    ASSERT_GT(len.size(), 50u);
    std::vector<double> sorted = len;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::printf("3holes: %zu self-crossing patches, shortest arc %.3g of median %.3g, %zu folds\n", selfCrossings,
                sorted.front(), median, e.quality.folds);
    EXPECT_GT(sorted.front(), 0.05 * median);
    EXPECT_LT(e.quality.folds, 60u);
}

/// Ipopt seldom finds a point where every orientation constraint of the last solve holds: on
/// fertility.off and 3holes.off it ran to its iteration limit and the map kept all its folds
/// (38 and 31). Now the iterate that folds least is kept, and with elastic constraints the
/// program stays solvable where the constraints cannot all hold; a round that removes no fold
/// is repeated with a 10× penalty. Fertility ends with 0 folds with elastic constraints and 8
/// with hard ones (1 elastic without the growing penalty; 11 and 10, 8 of them forced by the
/// constraints, before node optimisation took back moves that collapse arcs).
TEST(LayoutEmbedding, HardAndElasticOrientationConstraintsRemoveMostFolds)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const test::LayoutRun r(io::read(dir + "/clean/fertility.off"));
    ASSERT_TRUE(r.layout.graph.validity.valid);
    LayoutEmbeddingOptions hard;
    hard.param.foldFreeSlackWeight = 0;
    const LayoutEmbedding h = embedLayout(r.domain, r.field, r.report.nodes, r.layout, hard);
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout, LayoutEmbeddingOptions{});
    std::printf("fertility: %zu folds without orientation constraints, %zu with hard ones, %zu with elastic ones "
                "(%d solves, %d Ipopt iterations)\n",
                e.foldsWithoutConstraints, h.quality.folds, e.quality.folds, e.param.foldFreeSolves,
                e.param.foldFreeIterations);
    EXPECT_EQ(h.foldsWithoutConstraints, e.foldsWithoutConstraints); // the same map until the last solve
    ASSERT_GT(e.foldsWithoutConstraints, 20u);
    EXPECT_LE(h.quality.folds * 2, h.foldsWithoutConstraints);
    EXPECT_LE(e.quality.folds * 2, e.foldsWithoutConstraints);
    EXPECT_EQ(e.quality.folds, 0u);
    EXPECT_GT(e.param.foldFreeSolves, 0);
    // Forced folds are folds that no map meeting the constraints can undo: the constraints are
    // the same for both solves, so are they.
    EXPECT_LE(e.param.forcedFolds, e.param.folds);
    EXPECT_EQ(h.param.forcedFolds, e.param.forcedFolds);
    // Node optimisation keeps the constraints matched to the layout: one singular node's step
    // used to force a whole poly-chord to zero width (11 arcs of length 0, 8 forced folds).
    EXPECT_GT(e.blockedNodeMoves, 0);
    EXPECT_EQ(e.param.forcedFolds, 0u);
    double mean = 0;
    for (const auto& dl : e.param.constraintDelta) mean += std::abs(dl[1]);
    mean /= double(e.param.constraintDelta.size());
    std::size_t zeroLength = 0;
    for (const auto& dl : e.param.constraintDelta) zeroLength += std::abs(dl[1]) <= 1e-9 * mean;
    EXPECT_EQ(zeroLength, 0u);
}

/// Mixed-integer sizes (6.7): with LayoutEmbeddingOptions::integerSize every constrained arc's
/// parametric length in its direction is a whole multiple k ≥ 1 of the quad size, exactly (the
/// lengths are held by affine constraints), and the map of eight.off still does not fold.
TEST(LayoutEmbedding, IntegerSizesMakeArcLengthsWholeMultiplesOfTheQuadSize)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const LayoutRun r(io::read(dir + "/clean/eight.off"));
    ASSERT_TRUE(r.layout.graph.validity.valid);
    LayoutEmbeddingOptions o;
    o.integerSize = 0.07;
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout, o);
    ASSERT_GT(e.integerArcs, 0u);
    EXPECT_DOUBLE_EQ(e.integerSize, 0.07);
    ASSERT_EQ(e.param.constraintSign.size(), e.param.constraintDelta.size());
    std::size_t whole = 0;
    for (std::size_t k = 0; k < e.param.constraintDelta.size(); ++k) {
        if (e.param.constraintSign[k] == 0) continue;
        const double units = e.param.constraintSign[k] * e.param.constraintDelta[k][1] / 0.07;
        EXPECT_GE(units, 1 - 1e-9) << "arc " << k;
        EXPECT_NEAR(units, std::round(units), 1e-7) << "arc " << k;
        ++whole;
    }
    EXPECT_EQ(whole, e.integerArcs);
    EXPECT_EQ(e.quality.folds, 0u);
    // Without the option the lengths are not whole multiples.
    const LayoutEmbedding free = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    std::size_t fractional = 0;
    for (std::size_t k = 0; k < free.param.constraintDelta.size(); ++k) {
        const double units = std::abs(free.param.constraintDelta[k][1]) / 0.07;
        fractional += std::abs(units - std::round(units)) > 1e-3;
    }
    EXPECT_GT(fractional, 0u);
}

/// The curl-reducing sizing field (6.4.3; the thesis uses it for all its examples) lets the map
/// follow the guiding field more closely: on eight.off E_angle_deg falls from 4.55° to 3.75°,
/// still without folds and with every arc traced back. The target lengths vary round the mean
/// 1 (the scale) and stay inside the clamp.
TEST(LayoutEmbedding, SizingFieldImprovesAlignmentOnEight)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const LayoutRun r(io::read(dir + "/clean/eight.off"));
    ASSERT_TRUE(r.layout.graph.validity.valid);
    const LayoutEmbedding plain = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    LayoutEmbeddingOptions o;
    o.param.curlSizing = true;
    const LayoutEmbedding sized = embedLayout(r.domain, r.field, r.report.nodes, r.layout, o);
    EXPECT_EQ(sized.quality.folds, 0u);
    EXPECT_LT(sized.quality.angleDeg, plain.quality.angleDeg - 0.5);
    const auto [lo, hi] = std::minmax_element(sized.param.targetLength.begin(), sized.param.targetLength.end());
    EXPECT_LT(*lo, 0.8);
    EXPECT_GT(*hi, 1.25);
    EXPECT_GE(*lo, 1 / 4.0 / 2);
    for (double len : plain.param.targetLength) ASSERT_EQ(len, 1.0);
}

/// When the fold-free rounds stall with the unknowns of a few rings round the folds free, they
/// go on once with a wider neighbourhood (AlignedParamOptions::foldFreeWideRings) from the best
/// map so far: with only the folded faces' own unknowns free (zero rings), 3holes keeps 18 of
/// its 28 folds; widened to four rings once those rounds stall, it ends with none.
TEST(LayoutEmbedding, StalledFoldFreeRoundsGoOnWithWiderRings)
{
    const std::string dir = test::sharedDataDir();
    if (dir.empty()) return;
    const LayoutRun r(io::read(dir + "/clean/3holes.off"));
    ASSERT_TRUE(r.layout.graph.validity.valid);
    LayoutEmbeddingOptions narrow;
    narrow.param.foldFreeRings = 0;
    narrow.param.foldFreeWideRings = 0; // no widening
    const LayoutEmbedding a = embedLayout(r.domain, r.field, r.report.nodes, r.layout, narrow);
    LayoutEmbeddingOptions wide = narrow;
    wide.param.foldFreeWideRings = 4;
    const LayoutEmbedding b = embedLayout(r.domain, r.field, r.report.nodes, r.layout, wide);
    EXPECT_EQ(a.param.foldFreeWidenings, 0);
    ASSERT_GT(a.quality.folds, 0u);
    EXPECT_EQ(b.param.foldFreeWidenings, 1);
    EXPECT_LT(b.quality.folds, a.quality.folds);
}
