// SPDX-License-Identifier: MPL-2.0
/// @file layout_embedding.h
/// @brief Stage 3 driver, first part (thesis 6.3, 6.4): the guiding field in the topology of
/// the layout, node connection constraints with a consistent arc labelling, and the
/// layout-constrained aligned parameterisation with its quality measures (Table 6.2).
///
/// Guiding field: the stage-1 field already has one singularity per irregular node where the
/// layout separated them; singularities that share a node (merged) are moved onto the node's
/// vertex by editing period jumps along a shortest vertex path, and the angles re-solved with
/// the integers held (resolveAngles), so every irregular node carries exactly its index
/// 4 − valence. The field's turning numbers along homology cycles are those of the field the
/// loops were traced in, which the layout inherits (the loops follow it); the turning-number
/// construction of 6.3.1 for layouts from other sources is not implemented.
///
/// Arc labels: an arc is dual to a loop segment and crosses it once; the loop runs along one
/// of the field's two directions there, and the arc is iso-parametric in that direction's
/// parameter (a loop along u crosses arcs of constant u). The label is read where the arc's
/// face chain crosses its loop and carried along the chain through the transitions. This
/// replaces the combinatorial propagation (6.4), (6.5) with the loops' own directions.
///
/// Surfaces with boundary (6.3, "for each boundary loop … turning number"): the stage-1 field
/// is boundary-aligned (hard), so it turns against the boundary only at boundary vertices
/// (boundary cell indices, +1 at a convex right angle). The layout wants those turns at its
/// boundary nodes, 3 − valence quarters each (a node on a boundary vertex has no turning
/// number of its own). A boundary node first moves along its stretch of boundary onto the
/// vertex where the field turns most (a corner of the boundary; stage 2 only knew the
/// region), else stays; the region's singularities and the other turns of its stretch are
/// then moved onto that vertex by period-jump edits along vertex paths inside the region (they
/// cross no loop), so round every boundary loop the field turns as the closest cycle of arcs
/// says. Boundary arcs get no node connection constraint: the parameterisation makes every
/// boundary edge an iso-line (AlignedParamOptions::alignBoundary), so the boundary between two
/// consecutive boundary nodes, where the field does not turn, is one iso-line through both.
/// Turns the edits cannot move (a corner vertex with a single triangle has no inner edge) stay
/// and are counted in topologyMismatches. In node optimisation (6.5) a boundary node of
/// valence 3 (no turn of its own) slides along its stretch of boundary, one boundary vertex per
/// step, by the same estimator restricted to the boundary; corners (valence ≠ 3) stay.
///
/// Nodes are embedded in their representative vertex; a regular node whose region is too narrow
/// to hold a vertex sits at the centroid of its face. Arcs whose face chain is empty (thin
/// regions between loops that run along each other have no faces) get no constraint:
/// reported as unconstrainedArcs.
/// Node optimisation (6.5) moves nodes between mesh vertices: every node's descent direction
/// comes from the 1-ring estimator of 6.6.1 (the residual with u, v and the field held, here
/// differentiated numerically in the vertex's tangent plane), the step length is α·(2/3)·|d̃|
/// (6.6.2), and the node goes to the ring vertex nearest to the target point; singularities
/// move with their nodes by period-jump edits, arcs gain the face at the new vertex, the field's
/// angles and the map are re-solved, and the step is kept only if the residual fell (else the
/// step length is halved). A step whose map has more arcs of zero parametric length than before
/// (a singular node's move broke the constraints' match with the layout, e.g. forced a
/// poly-chord to zero width, which can lower (6.1)) is solved again without its singular nodes'
/// moves, which are not proposed again; the thesis' limit of each step to the node's Voronoi
/// cell is not built. The thesis' continuous positioning (relocating a vertex under the
/// node) is not implemented. The last solve adds linear orientation constraints where the map
/// folds (AlignedParamOptions::foldFree).
///
/// Selective optimisation (6.5.2): nodes the user fixes (LayoutEmbeddingOptions::fixedNodes)
/// are disregarded in the gradient descent and are not moved onto their stretch's corner
/// either, so each stays on its stage-2 vertex; the field and the arcs are still fitted to it
/// (its singularities and its stretch's boundary turns are moved onto that vertex as for every
/// node). A boundary node fixed away from the corner of its stretch can leave the corner's
/// turn off the nodes (a one-triangle corner cannot give it away: topologyMismatches).
#pragma once

#include "layout/aligned_param.h"
#include "layout/cross_field.h"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

namespace quadcrust::layout {

struct DualLoopLayout;
class TriangleMeshDomain;

/// @brief Options for embedLayout().
struct LayoutEmbeddingOptions {
    AlignedParamOptions param;
    CrossFieldOptions field;   ///< for re-solving the guiding field's angles
    /// Node optimisation (6.5): descent steps at most (0 = nodes stay at their stage-2
    /// vertices), halvings of the step after a rejected one, and the damping α of the step
    /// length α·(2/3)·|d̃| (6.6.2).
    int maxNodeSteps = 25;
    int maxHalvings = 5;
    double stepDamping = 0.75;
    /// Nodes held where stage 2 put them (6.5.2): ids of DualLoopLayout::graph.nodes, in any
    /// order, repeats counted once. They take no descent step and no move onto a boundary corner.
    std::vector<std::uint32_t> fixedNodes;
    /// Solve the final map once more with orientation constraints where it folds (6.5.3).
    bool foldFree = true;
    /// The fold-free solve runs only where the map folds at most this many faces before it
    /// (e.g. to compare a second layout with a first one only where it starts better).
    std::size_t foldFreeAtMost = std::numeric_limits<std::size_t>::max();
    /// Node spacing (6.9): an arc whose parametric length falls below this many default quad
    /// sizes (√(area / 4000), in parametric units), or whose nodes swap order along their
    /// iso-line, is held at that length in the following solves. 0: off.
    double nodeSpacing = 0.25;
    /// Mixed-integer sizes (6.7): > 0 (model units, the quad size q) rounds every constrained
    /// arc's parametric length after node optimisation to the nearest whole multiple k·q·scale,
    /// k ≥ 1, and holds it there in the last solves, so each patch is a k × l grid of the map.
    /// 0: off.
    double integerSize = 0;
};

/// @brief The constrained parameterisation of a layout.
struct LayoutEmbedding {
    /// The refined mesh the layout was built on (null: the input mesh).
    std::shared_ptr<const TriangleMeshDomain> refined;
    CrossField guidingField;          ///< on domain(input)
    AlignedParam param;
    ParamQuality quality;
    /// (6.1) of the seamless map without node connection constraints, for comparison.
    double unconstrainedEnergy = 0;
    std::vector<int> arcLabel;        ///< per arc: 0 iso-u, 1 iso-v (chart of its crossing face), −1 none
    std::size_t constrainedArcs = 0, unconstrainedArcs = 0;
    /// Constrained arcs whose labelled parameter changes more along them than the other one in
    /// the seamless map without node constraints (a sign of a wrong label; 0 expected).
    std::size_t labelDisagreements = 0;
    int movedSingularities = 0;       ///< merged singularities moved onto their node's vertex
    /// Surfaces with boundary: boundary nodes moved along the boundary onto the vertex of their
    /// stretch where the stage-1 field turns most (a corner), and boundary cells whose turning
    /// (boundary index) was then moved onto the vertex of their region's boundary node.
    int relocatedBoundaryNodes = 0;
    int movedBoundaryTurns = 0;
    /// Arcs along the surface boundary: iso-lines through the parameterisation's boundary rows
    /// (AlignedParamOptions::alignBoundary), without a node connection constraint of their own.
    std::size_t boundaryArcs = 0;
    /// Cells whose index in the guiding field is not 4 − valence of a node there, boundary
    /// cells whose boundary index is not 3 − valence of a boundary node there (0 expected).
    int topologyMismatches = 0;
    double surfaceArea = 0;           ///< model units²
    /// Node optimisation: (6.1) before the first step, after every accepted step (never rising),
    /// accepted steps, node moves over them, and the solves tried.
    double initialEnergy = 0;
    std::vector<double> energyHistory;
    int nodeSteps = 0, nodeMoves = 0, nodeSolves = 0;
    /// Moves of singular nodes taken back because their step's map had more arcs of zero
    /// parametric length than before (such a move is not proposed again).
    int blockedNodeMoves = 0;
    /// Arcs held at the minimal spacing (LayoutEmbeddingOptions::nodeSpacing) by the end: their
    /// length fell below it or changed sign against the layout's order in some solve.
    std::size_t spacedArcs = 0;
    /// Arcs whose parametric length was rounded to a multiple of LayoutEmbeddingOptions::integerSize.
    std::size_t integerArcs = 0;
    double integerSize = 0; ///< the unit they were rounded to (parametric units; 0: not rounded)
    /// Distinct nodes of LayoutEmbeddingOptions::fixedNodes: held on their stage-2 vertex.
    std::size_t fixedNodes = 0;
    /// Folds of the final map without the orientation constraints of the last solve.
    std::size_t foldsWithoutConstraints = 0;
    std::vector<std::uint32_t> nodeCell;            ///< per node: its vertex at the end (kNoIndex: none)
    /// per arc: its face chain at the end (empty: unconstrained, or a boundary arc)
    std::vector<std::vector<std::uint32_t>> arcChain;
    double secondsField = 0, secondsParam = 0, secondsNodes = 0, secondsFoldFree = 0;

    const TriangleMeshDomain& domain(const TriangleMeshDomain& input) const { return refined ? *refined : input; }
};

namespace detail {
/// @brief The ring vertex node optimisation moves the node at vertex @p v to, or kNoIndex to
/// stay (exposed for tests).
std::uint32_t proposeNodeMove(const TriangleMeshDomain& d, const AlignedParam& param, std::uint32_t v, double damping,
                              double scale, const std::vector<char>& occupied);
/// @brief The boundary neighbour a boundary node at vertex @p v slides to (one of @p allowed),
/// or kNoIndex to stay: the estimator of 6.6.1 on the vertex's fan, restricted to the
/// boundary direction (exposed for tests).
std::uint32_t proposeBoundaryNodeMove(const TriangleMeshDomain& d, const AlignedParam& param, std::uint32_t v,
                                      double damping, double scale, const std::vector<char>& occupied,
                                      const std::vector<std::uint32_t>& allowed);
} // namespace detail

/// @brief Estimated peak bytes of embedLayout() beyond what the process holds when it starts,
/// for a layout on @p faces faces (those of DualLoopLayout::domain(), refined or not).
///
/// Measured, not derived: stage 3's peak resident size above the resident size at its start
/// (`layout` with the peak reset there) was 0.15–4 KiB per face on joint_42k, fertility, block,
/// bunny_libigl and spot, but 58 KiB per face on casting (258 → 834 MiB), where MUMPS'
/// factorisation of the fold-free Ipopt programs (AlignedParamOptions::foldFree; measured with
/// up to 5 rounds, not yet with 12: each round's program is freed before the next, so more
/// rounds need not raise the peak) takes it. Whether and how large those programs are depends on where the map folds,
/// which is not known before the solves, so the estimate is casting's rate with a fifth to
/// spare: 72 KiB per face, many times the use on meshes that fold little.
std::uint64_t estimateEmbeddingBytes(std::size_t faces);

/// @brief Parameterises a valid dual loop layout (from buildDualLoopLayout on @p input and
/// @p field, with @p field's curvature for the quality measures).
/// @throw InputError if the layout is not valid or a fixed node id is not one of its nodes;
/// RuntimeError if a solve fails
LayoutEmbedding embedLayout(const TriangleMeshDomain& input, const CrossField& field,
                            const std::vector<struct Singularity>& singularities, const DualLoopLayout& layout,
                            const LayoutEmbeddingOptions& opts = {});

} // namespace quadcrust::layout
