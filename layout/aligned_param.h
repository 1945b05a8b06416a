// SPDX-License-Identifier: MPL-2.0
/// @file aligned_param.h
/// @brief Field-aligned global parameterisation with rigid transitions and node connection
/// constraints (thesis 6.4, 6.4.1; energy (6.1) after Bommes, Zimmer and Kobbelt [BZK09],
/// transitions from the period jumps [KNP07], iso-line constraints (6.3) after [MPKZ10]).
///
/// The parameterisation is piecewise linear with one (u, v) per triangle corner. The mesh is
/// cut into a disc along the complement of a dual spanning tree, pruned of dangling branches
/// that lead to no singular vertex; the cross field is combed on the disc (quarter turns per
/// sample so that no uncut link carries a period jump), so corners around a vertex that are
/// not separated by the cut share their unknowns. Across a cut link a→b the charts differ by
/// a rigid transition (u, v)_b = R·(u, v)_a + t with R a rotation by a multiple of π/2 fixed by
/// the period jump and t a free translation per cut link. All constraints (transitions, node
/// connections, gauge) are linear and homogeneous and are eliminated exactly (sparse Gaussian
/// elimination on the constraint rows) before one sparse Cholesky solve of the reduced energy.
///
/// On a surface with boundary the dual tree's complement, pruned, keeps paths that end on the
/// boundary (cuts between boundary loops, and from singularities to the boundary); with a
/// boundary-aligned field every boundary edge is made an iso-line of the parameter whose
/// gradient is normal to it (one more homogeneous row per edge), so the boundary maps onto
/// axis-parallel segments that turn only where the field turns against the boundary.
#pragma once

#include "layout/surface_domain.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace quadcrust::layout {

struct CrossField;
class TriangleMeshDomain;

/// @brief A node connection constraint (6.3): the parameter λ of the start node, carried
/// along the face chain through the transitions it crosses, equals that of the end node.
struct IsoLineConstraint {
    /// Consecutive samples share an edge, or a vertex (then the chain turns round it the
    /// shorter way). The first sample has @c startCell as a corner, the last @c endCell; an
    /// end given as kNoIndex is the centroid of its end sample (a node without a vertex).
    std::vector<std::uint32_t> faceChain;
    std::uint32_t startCell = kNoIndex;
    std::uint32_t endCell = kNoIndex;
    /// Which parameter is constant along the curve, named by the field at faceChain[labelAt]:
    /// 0 the one whose gradient follows theta there (± a half turn), 1 the other one; carried
    /// along the chain through the transitions to the other samples.
    int label = 0;
    std::size_t labelAt = 0;
    /// The way the curve runs from the start to the end node: quarter turns from the field's
    /// theta at faceChain[labelAt] (so label = direction mod 2 names the other parameter); −1
    /// unknown. It gives the sign the arc's parametric length should have
    /// (AlignedParam::constraintSign).
    int direction = -1;
    /// Node spacing (thesis 6.9): when finite (and direction known), the arc's parametric length
    /// in its direction is held at this value (parametric units), so the two nodes keep their
    /// order and distance along their iso-line. NaN: free.
    double spacing = std::numeric_limits<double>::quiet_NaN();
};

/// @brief Options for computeAlignedParam().
struct AlignedParamOptions {
    /// Target gradient length of u and v (parametric units per model unit).
    double scale = 1;
    /// Anisotropic norm (thesis 6.4.3 after [BZK09]): a deviation of ∇u or ∇v across its target
    /// direction (a turn) costs this many times one along it (a change of length). 1 is the
    /// plain norm of (6.1); the thesis uses 10.
    double anisotropy = 1;
    /// Curl-reducing sizing field (thesis 6.4.3 after [RLL*06]): the target length varies over
    /// the surface by the factor curlReducingSizing() computes from the field given (so it
    /// follows the singularities as nodes move); false: the same length everywhere.
    bool curlSizing = false;
    double maxSizing = 4; ///< SizingFieldOptions::maxFactor
    /// Impose the node connection constraints; false only measures them (constraintDelta) on
    /// the seamless map, e.g. to check labels against the field.
    bool enforceConstraints = true;
    /// Surfaces with boundary: every boundary edge along one of the field's directions (within
    /// boundaryToleranceDeg) is made an iso-line of the other parameter, so the boundary maps
    /// onto straight parametric segments that turn only where the field turns against the
    /// boundary (the boundary arcs of a layout, thesis 6.3). No effect on closed surfaces.
    bool alignBoundary = true;
    double boundaryToleranceDeg = 20;
    /// Fold-free last solve (6.5.3, "Ipopt with orientation constraints"): if the map folds
    /// faces, minimise (6.1) again subject to det [∇u; ∇v] ≥ ε² on the folded faces and the faces
    /// round their vertices, growing the set while new folds appear, at most foldFreeRounds times.
    /// A round's map is kept only if it folds fewer faces than the one before; a round that
    /// removes none is repeated with elastic constraints of a higher weight, so the rounds end
    /// after at most three such repeats (foldFreeMaxWeightGrowth) or foldFreeRounds in all.
    bool foldFree = false;
    int foldFreeRounds = 12;
    /// Rings of faces round the constrained ones whose unknowns the constrained solve may move
    /// (the rest of the map is held).
    int foldFreeRings = 4;
    /// When the rounds stop removing folds with foldFreeRings (every penalty tried), they go on
    /// once with this many rings, for up to foldFreeWideRounds more rounds (≤ foldFreeRings: never).
    int foldFreeWideRings = 8;
    int foldFreeWideRounds = 4;
    /// The constrained solve is tried only when at most this fraction of the faces fold.
    double foldFreeMaxFraction = 0.05;
    double foldFreeMinStretch = 0.3; ///< ε as a fraction of scale
    /// > 0: the orientation constraints are elastic, a violation s costing this weight times the
    /// mean area of the constrained faces times s (0: hard constraints, and a solve that cannot
    /// meet them all is discarded).
    double foldFreeSlackWeight = 100;
    /// A round that removes no fold is solved again with the slack weight times this factor,
    /// up to foldFreeMaxWeightGrowth times the start (the rounds count towards foldFreeRounds).
    double foldFreeWeightGrowth = 10;
    double foldFreeMaxWeightGrowth = 1000;
    /// Ipopt iterations per constrained solve, and how many may pass without an iterate that
    /// folds fewer faces before the solve stops.
    int foldFreeMaxIterations = 100;
    int foldFreePatience = 40;
    /// Stiffening rounds after the constrained solve where folds remain (e.g. the constraints
    /// could not all be met): the weight of folded faces and their rings doubles per round.
    int stiffeningRounds = 10;
};

/// @brief The parameterisation and its bookkeeping.
struct AlignedParam {
    /// Per sample: (u, v) of its corners, in the order of TriangleMeshDomain::sampleCells.
    std::vector<std::array<Vec2, 3>> cornerUV;
    /// Per sample: the combed cross direction (radians, sample frame): ∇u should follow it,
    /// ∇v the direction a quarter turn further.
    std::vector<double> chartAngle;
    /// Per sample: the target length of ∇u and ∇v (AlignedParamOptions::scale, times the
    /// sizing factor with AlignedParamOptions::curlSizing).
    std::vector<double> targetLength;
    double anisotropy = 1; ///< AlignedParamOptions::anisotropy of the energy
    std::vector<char> cutLink;           ///< per link: on the cut (charts differ across it)
    /// Per link: quarter turns q of the transition (u, v)_b = R(q·π/2)(u, v)_a + t (0 off the cut).
    std::vector<int> transitionTurns;
    std::vector<Vec2> translation;       ///< per link: t (zero off the cut)
    /// (6.1): Σ_t A_t (|∇u − s_t·U_t|² + |∇v − s_t·V_t|²), in the anisotropic norm
    /// (gradientResidual()) where AlignedParamOptions::anisotropy ≠ 1.
    double energy = 0;
    std::size_t folds = 0;               ///< samples with non-positive parametric area
    std::size_t foldsWithoutOrientationConstraints = 0; ///< folds of the plain least-squares map
    /// Folds the constraints force: samples whose Jacobian the transition and node connection
    /// constraints confine to det ≤ 0, so no map meeting them unfolds the sample (e.g. in a
    /// poly-chord forced to zero width). Counted only with AlignedParamOptions::foldFree.
    std::size_t forcedFolds = 0;
    /// Inner vertices round which the map turns by another angle than the field's cone (4 −
    /// index quarter turns) with none of their faces folded: branch points and flattened cones
    /// (slivers round a singularity), non-injective although det > 0 everywhere. Counted only.
    std::size_t coneDefects = 0;
    std::size_t orientationConstrainedFaces = 0;
    int foldFreeSolves = 0, stiffeningSolves = 0;
    int foldFreeWidenings = 0; ///< times the fold-free rounds went on with foldFreeWideRings
    int foldFreeIterations = 0; ///< Ipopt iterations over all constrained solves
    std::size_t unknowns = 0, freeUnknowns = 0;
    std::size_t constraints = 0, redundantConstraints = 0;
    /// Boundary edges made iso-lines (AlignedParamOptions::alignBoundary), and boundary edges
    /// left free because no field direction runs along them.
    std::size_t boundaryConstraints = 0, unalignedBoundaryEdges = 0;
    /// Largest violation of a transition or node constraint after the solve (parametric units).
    double maxConstraintResidual = 0;
    /// Per node connection constraint: the end node minus the carried start node in the last
    /// sample's chart, as (labelled component, other component): the first is 0 when the
    /// constraint is imposed, the second is the arc's signed parametric length.
    std::vector<Vec2> constraintDelta;
    /// Per node connection constraint: the sign constraintDelta[1] has when the end node lies
    /// ahead of the start node in the constraint's direction (IsoLineConstraint::direction),
    /// ±1; 0 where the direction is unknown or runs along the constant parameter.
    std::vector<int> constraintSign;
};

/// @brief The integrand of (6.1) on one face: |∇u − U|² + |∇v − J·U|², with the parts of each
/// deviation across its target direction weighted by @p anisotropy (U the target of ∇u, its
/// length the target length; all in one 2D frame).
double gradientResidual(const Vec2& gu, const Vec2& gv, const Vec2& U, double anisotropy);

/// @brief Computes the aligned parameterisation of a closed or open manifold triangle mesh.
/// @param field cross field with integer period jumps (its singular cells end up on the cut)
/// @param constraints node connection constraints; none gives the plain seamless map (6.1–6.2)
/// @throw InputError on an invalid constraint (chain of non-adjacent samples, cells that are
///        not corners of the end samples, label other than 0/1) or non-positive scale;
///        RuntimeError if the sparse solve fails
AlignedParam computeAlignedParam(const TriangleMeshDomain& domain, const CrossField& field,
                                 const std::vector<IsoLineConstraint>& constraints = {},
                                 const AlignedParamOptions& opts = {});

/// @brief Parameterisation quality over the surface (thesis Table 6.2), measured over the faces
/// that are not folded (a fold's distortion is unbounded; folds are counted instead).
struct ParamQuality {
    /// (1/A) ∫ (σ1/σ2 + σ2/σ1), σ the singular values of the Jacobian; 2 for a conformal map.
    /// Over the faces neither folded nor collapsed (σ2 < 10⁻³ σ1): a single nearly degenerate
    /// map triangle made it about 10¹² on 3holes, fertility and spot.
    double conformal = 0;
    /// Mean angle (degrees) between ∇u, ∇v and the nearest principal direction, weighted by
    /// (κ1 − κ2)² · area; NaN without curvature.
    double angleDeg = 0;
    /// (1/√A) ∫ |II(∇u/|∇u|, ∇v/|∇v|)|: how far the infinitesimal quads are from planar.
    double planar = 0;
    std::size_t folds = 0;
    /// Faces not folded but flattened to slivers (σ2 < 10⁻³ σ1): left out of conformal.
    std::size_t collapsed = 0;
};

/// @brief Per-sample principal curvatures for ParamQuality (kMax along maxAngle in the sample
/// frame); empty vectors skip the curvature measures.
ParamQuality measureParamQuality(const TriangleMeshDomain& domain, const AlignedParam& param,
                                 const std::vector<double>& kMax, const std::vector<double>& kMin,
                                 const std::vector<double>& maxAngle);

} // namespace quadcrust::layout
