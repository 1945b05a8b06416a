// SPDX-License-Identifier: MPL-2.0
/// @file greedy_mixed_integer.h
/// @brief Greedy mixed-integer least squares after [BZK09, BZK12]: solve the relaxation, fix
/// the integer variables that are closest to an integer, re-solve, repeat. Private to layout/
/// (Eigen in the interface).
#pragma once

#include <Eigen/Sparse>

#include <cstddef>
#include <vector>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::layout::detail {

/// @brief Options of the greedy rounding.
struct GreedyRoundingOptions {
    /// Upper bound on re-solves: each round fixes at least 1/maxRounds of the integer
    /// variables (the most certain ones), so the cost is bounded on big meshes.
    int maxRounds = 32;
    /// Integer variables this close to an integer are fixed together with the most certain one.
    double certainTolerance = 0.02;
    ProgressSink* progress = nullptr;
};

/// @brief What the solver did.
struct GreedyRoundingReport {
    int solves = 0;
    std::size_t integers = 0;
};

/// @brief Minimises xᵀHx − 2gᵀx with some variables integer.
/// @param H symmetric positive definite (both triangles stored), n×n
/// @param g right-hand side, size n
/// @param isInteger per variable
/// @param fixedValue per variable: NaN = free, else the variable is fixed to that value
///        (integer or not) before the solve
/// @throw RuntimeError if a factorisation fails (the system is not positive definite).
Eigen::VectorXd solveGreedyMixedInteger(const Eigen::SparseMatrix<double>& H, const Eigen::VectorXd& g,
                                        const std::vector<char>& isInteger,
                                        const std::vector<double>& fixedValue,
                                        const GreedyRoundingOptions& opts,
                                        GreedyRoundingReport* report = nullptr);

} // namespace quadcrust::layout::detail
