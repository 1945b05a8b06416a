// SPDX-License-Identifier: MPL-2.0
/// @file quadratic_program.h
/// @brief Sparse quadratic programs with linear and determinant inequality constraints, solved
/// by Ipopt (Wächter and Biegler 2006): minimise ½ xᵀQx + cᵀx subject to A x ≥ b,
/// (a·x)(d·x) − (b·x)(c·x) ≥ e (a 2×2 determinant of linear forms, e.g. a map's Jacobian) and
/// xl ≤ x ≤ xu.
/// Eigen- and Ipopt-free header: the solver stays inside geodesy's sources.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

namespace quadcrust::geodesy::detail {

/// @brief The program; Q symmetric positive semi-definite, given by its lower triangle.
struct QuadraticProgram {
    std::size_t variables = 0;
    struct Entry {
        std::uint32_t row = 0, col = 0; ///< row ≥ col for Q
        double value = 0;
    };
    std::vector<Entry> q;               ///< lower triangle of Q (duplicates are summed)
    std::vector<double> c;              ///< linear term, one per variable
    /// Constraint rows A x ≥ b, in compressed form: row r's entries are [rowStart[r], rowStart[r+1]).
    std::vector<std::size_t> rowStart{0};
    std::vector<std::uint32_t> cols;
    std::vector<double> values;
    std::vector<double> lower;          ///< b, one per row
    /// Bounds per variable (empty: free); equal bounds fix a variable.
    std::vector<double> xl, xu;
    std::vector<double> start;          ///< starting point (empty: zero)

    using Form = std::vector<std::pair<std::uint32_t, double>>;
    /// Determinant constraints det [[a·x, b·x], [c·x, d·x]] ≥ lower.
    struct Determinant {
        Form a, b, c, d;
        double lower = 0;
        /// > 0: an elastic constraint det + s ≥ lower with a slack s ≥ 0 that costs slackWeight·s
        /// in the objective (an exact penalty: s = 0 where the multiplier stays below the weight),
        /// so the program stays feasible where the hard constraints cannot all hold.
        double slackWeight = 0;
    };
    std::vector<Determinant> determinants;

    /// @brief Appends the row Σ values·x[cols] ≥ b.
    void addRow(const Form& terms, double b);
};

struct QuadraticProgramResult {
    std::vector<double> x;       ///< the program's variables (slacks left out)
    std::vector<double> slack;   ///< per elastic determinant, in order
    bool succeeded = false; ///< Ipopt reported success (or an acceptable point)
    int iterations = 0;
    bool stopped = false;   ///< the monitor ended the solve
};

/// @brief Called after each regular iteration with its number and the iterate (the program's
/// variables, then the slacks); returning false ends the solve (QuadraticProgramResult::stopped).
using IterateMonitor = std::function<bool(int, const double*)>;

/// @brief Whether some x makes det [[a·x, b·x], [c·x, d·x]] positive. False when the four forms
/// confine the matrix to a subspace where the determinant is never positive (a·x = b·x = 0 for
/// every x, or an anti-conformal subspace [[p, q], [q, −p]]): then no lower bound > 0 can hold.
bool determinantCanBePositive(const QuadraticProgram::Determinant& det);

/// @brief Solves the program with Ipopt's interior point method (exact constant Hessian).
QuadraticProgramResult solveQuadraticProgram(const QuadraticProgram& qp, int maxIterations = 500, double tolerance = 1e-9,
                                             const IterateMonitor& monitor = {});

} // namespace quadcrust::geodesy::detail
