// SPDX-License-Identifier: MPL-2.0
/// @file discrete_metric.h
/// @brief The discrete metric of thesis 9.4.1: intrinsic edge lengths ℓ_g(e) = ‖e‖_{g_e}, and the
/// repair of violated triangle inequalities by the least-squares problem (9.3), solved with Ipopt
/// (A. Wächter, L. T. Biegler, Math. Programming 106, 2006), or by a cheaper per-triangle fix.
#pragma once

#include "geodesy/surface_mesh.h"

#include <cstddef>
#include <vector>

namespace quadcrust::geodesy {

class SurfaceNorm;

/// @brief ℓ_g per edge: the mean of the edge norm in both directions (equal for symmetric norms).
std::vector<double> discreteEdgeLengths(const SurfaceNorm& norm);

/// @brief Number of triangles whose lengths violate a triangle inequality by more than
/// @p epsilon (model units; ℓ_i > ℓ_j + ℓ_k − epsilon counts as violated when epsilon > 0).
std::size_t countTriangleViolations(const SurfaceMesh& mesh, const std::vector<double>& lengths,
                                    double epsilon = 0.0);

/// @brief How repairTriangleInequality() works.
enum class TriangleRepairMethod {
    LeastSquares, ///< (9.3) with Ipopt: closest lengths (L2) meeting all 3F inequalities
    Iterative,    ///< shorten the longest edge of each violated triangle until none is left
};

/// @brief Options for repairTriangleInequality().
struct TriangleRepairOptions {
    TriangleRepairMethod method = TriangleRepairMethod::LeastSquares;
    /// ε of (9.3) as a fraction of the mean edge length: every triangle keeps at least this slack.
    double epsilonFraction = 1e-4;
    int maxIterations = 1000; ///< Ipopt iterations or sweeps of the iterative fix
};

/// @brief Repaired lengths and what happened.
struct TriangleRepairResult {
    std::vector<double> lengths;
    std::size_t violatedBefore = 0; ///< triangles violating ℓ_i ≤ ℓ_j + ℓ_k − ε before
    std::size_t violatedAfter = 0;  ///< and after (0 unless the solver gave up)
    double maxChange = 0;           ///< largest |ℓ' − ℓ| (model units)
    bool solverSucceeded = true;    ///< Ipopt status (always true for Iterative)
};

/// @brief Closest edge lengths that satisfy every triangle inequality with slack ε.
/// Unchanged input is returned when nothing is violated (no solver call).
/// @throw InputError if @p lengths does not have one entry per edge or has a non-finite entry
TriangleRepairResult repairTriangleInequality(const SurfaceMesh& mesh, const std::vector<double>& lengths,
                                              const TriangleRepairOptions& opts = {});

} // namespace quadcrust::geodesy
