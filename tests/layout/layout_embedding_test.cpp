// SPDX-License-Identifier: MPL-2.0
/// @file layout_embedding_test.cpp
/// @brief Stage 3: the guiding field and the layout-constrained parameterisation (thesis 6.3, 6.4).
#include "layout/layout_embedding.h"

#include "io/read.h"
#include "layout/dual_loop_layout.h"
#include "layout/quad_extraction.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"
#include "tests/layout/shapes.h"
#include "tests/layout/stage1_fixture.h"
#include "tests/support/test_data.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <set>

using namespace quadcrust;
using namespace quadcrust::layout;

namespace {

/// Stages 1 and 2 on a mesh.
struct LayoutRun : test::Stage1 {
    explicit LayoutRun(const io::RawGeometry& g, double featureAngle = 0)
        : test::Stage1(g, featureAngle), layout(buildDualLoopLayout(domain, field, report.nodes))
    {}
    DualLoopLayout layout;
};

/// V − E + F of a quad mesh, and whether every edge has exactly two quads (closed, conforming).
long quadEuler(const QuadMesh& q, bool& closedConforming)
{
    std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
    for (const auto& f : q.quads)
        for (int k = 0; k < 4; ++k) {
            const std::uint32_t a = f[std::size_t(k)], b = f[std::size_t((k + 1) % 4)];
            ++edges[{std::min(a, b), std::max(a, b)}];
        }
    closedConforming = true;
    for (const auto& e : edges) closedConforming = closedConforming && e.second == 2;
    return long(q.positions.size()) - long(edges.size()) + long(q.quads.size());
}

} // namespace

/// The cube's six sides are its patches: each is read as a square of the parameterisation,
/// every face belongs to exactly one, and the 8 × 8 quad mesh per side is the cube's grid.
TEST(QuadExtraction, CubeGivesSixSquarePatchesAndAConformingGrid)
{
    const LayoutRun r(test::makeCube(8), 45);
    const LayoutEmbedding e = embedLayout(r.domain, r.field, r.report.nodes, r.layout);
    ExtractionOptions xo;
    xo.quadSize = 0.25; // side 2 → 8 quads
    const LayoutExtraction x = extractLayout(e.domain(r.domain), e.param, r.layout.graph, r.layout.loops, e.nodeCell, xo);
    EXPECT_EQ(x.patchesWithoutCorners, 0u);
    EXPECT_EQ(x.uncoveredFaces, 0u);
    EXPECT_EQ(x.multiplyCoveredFaces, 0u);
    std::map<std::uint32_t, int> perPatch;
    for (std::uint32_t p : x.facePatch) ++perPatch[p];
    EXPECT_EQ(perPatch.size(), 6u);
    for (const auto& pp : perPatch) EXPECT_EQ(pp.second, 128) << "patch " << pp.first; // 8 × 8 × 2 faces
    for (const PatchChart& pc : x.patches) {
        EXPECT_EQ(pc.m, 8);
        EXPECT_EQ(pc.n, 8);
        for (int k = 0; k < 4; ++k) {
            const Vec2 a = pc.corners[std::size_t(k)], b = pc.corners[std::size_t((k + 1) % 4)];
            EXPECT_NEAR(std::hypot(b[0] - a[0], b[1] - a[1]), 2.0, 1e-6);
        }
    }
    EXPECT_EQ(x.quads.quads.size(), 6u * 64);
    EXPECT_EQ(x.gridPointsOutside, 0u);
    EXPECT_LT(x.maxSeamGap, 1e-9);
    bool conforming = false;
    EXPECT_EQ(quadEuler(x.quads, conforming), 2);
    EXPECT_TRUE(conforming);
    // The grid points are the cube's lattice points: on the surface, at multiples of 1/4.
    for (const Vec3& p : x.quads.positions) {
        EXPECT_NEAR(std::max({std::abs(p[0]), std::abs(p[1]), std::abs(p[2])}), 1.0, 1e-9);
        for (double c : p) EXPECT_NEAR(c * 4, std::round(c * 4), 1e-6);
    }
}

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
        // A closed conforming quad mesh with the surface's χ (the grid's sharing of arc and node
        // points follows the layout's combinatorics). Coverage and seam gaps are only printed:
        // folds and unconstrained arcs still spoil them on these models.
        ExtractionOptions xo;
        xo.quadSize = std::sqrt(e.surfaceArea / 2000);
        const LayoutExtraction x = extractLayout(e.domain(r.domain), e.param, r.layout.graph, r.layout.loops, e.nodeCell, xo);
        bool conforming = false;
        const long chi = quadEuler(x.quads, conforming);
        std::printf("[ stage3 ] %-18s extraction: %zu patches without corners, %zu faces uncovered, %zu multiply | "
                    "%zu quads, chi %ld, conforming %d, %zu grid points outside, seam gap %.3g\n",
                    file, x.patchesWithoutCorners, x.uncoveredFaces, x.multiplyCoveredFaces, x.quads.quads.size(), chi,
                    int(conforming), x.gridPointsOutside, x.maxSeamGap);
        EXPECT_EQ(chi, r.domain.eulerCharacteristic());
        EXPECT_TRUE(conforming);
    }
}
