// SPDX-License-Identifier: MPL-2.0
/// @file greedy_mixed_integer.cpp
/// @brief Greedy rounding with CHOLMOD: the sparsity pattern is analysed once; fixing a
/// variable only turns its row and column into an identity row, so every re-solve is a
/// numeric refactorisation of the same pattern.
#include "layout/detail/greedy_mixed_integer.h"

#include "io/errors.h"
#include "io/progress.h"

#include <Eigen/CholmodSupport>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace quadcrust::layout::detail {

Eigen::VectorXd solveGreedyMixedInteger(const Eigen::SparseMatrix<double>& H, const Eigen::VectorXd& g,
                                        const std::vector<char>& isInteger,
                                        const std::vector<double>& fixedValue,
                                        const GreedyRoundingOptions& opts,
                                        GreedyRoundingReport* report)
{
    const Eigen::Index n = H.rows();
    std::vector<char> fixed(std::size_t(n), 0);
    Eigen::VectorXd xFixed = Eigen::VectorXd::Zero(n);
    for (Eigen::Index i = 0; i < n; ++i)
        if (!std::isnan(fixedValue[std::size_t(i)])) {
            fixed[std::size_t(i)] = 1;
            xFixed(i) = fixedValue[std::size_t(i)];
        }
    std::size_t freeInts = 0;
    for (Eigen::Index i = 0; i < n; ++i) freeInts += isInteger[std::size_t(i)] && !fixed[std::size_t(i)];
    if (report) {
        report->integers = freeInts;
        report->solves = 0;
    }
    if (n == 0) return Eigen::VectorXd();

    // CHOLMOD simplicial LDLᵀ: no BLAS threads inside, so results never depend on threads.
    // The ordering is AMD only: left to choose, CHOLMOD also tries METIS on systems whose AMD
    // fill is high, and METIS orderings are not reproducible (see solveQuadraticProgram).
    Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>> solver;
    solver.cholmod().nmethods = 1;
    solver.cholmod().method[0].ordering = CHOLMOD_AMD;
    solver.analyzePattern(H);
    if (solver.info() != Eigen::Success)
        throw RuntimeError("", "cross field: CHOLMOD could not analyse the system");

    Eigen::SparseMatrix<double> A = H;
    Eigen::VectorXd x;
    const std::size_t perRound =
        std::max<std::size_t>(1, (freeInts + std::size_t(std::max(1, opts.maxRounds)) - 1) /
                                     std::size_t(std::max(1, opts.maxRounds)));
    quadcrust::detail::ProgressPhase phase(opts.progress, "mixed-integer rounding", freeInts);
    std::size_t rounded = 0;
    std::vector<Eigen::Index> cand;
    while (true) {
        // === Eliminate fixed variables: identity rows/columns, their columns moved right.
        Eigen::VectorXd b = g;
        for (Eigen::Index c = 0; c < n; ++c) {
            const bool fc = fixed[std::size_t(c)];
            for (Eigen::SparseMatrix<double>::InnerIterator it(A, c), ih(H, c); it; ++it, ++ih) {
                const Eigen::Index r = it.row();
                const bool fr = fixed[std::size_t(r)];
                if (fc && !fr) b(r) -= ih.value() * xFixed(c);
                it.valueRef() = (fc || fr) ? (r == c ? 1.0 : 0.0) : ih.value();
            }
        }
        for (Eigen::Index i = 0; i < n; ++i)
            if (fixed[std::size_t(i)]) b(i) = xFixed(i);
        solver.factorize(A);
        if (solver.info() != Eigen::Success)
            throw RuntimeError("", "cross field: CHOLMOD factorisation failed (system not positive definite)");
        x = solver.solve(b);
        if (report) ++report->solves;
        if (!x.allFinite()) throw RuntimeError("", "cross field: the linear solve produced non-finite values");

        // === Fix the most certain integers (closest to an integer; ties by index).
        cand.clear();
        for (Eigen::Index i = 0; i < n; ++i)
            if (isInteger[std::size_t(i)] && !fixed[std::size_t(i)]) cand.push_back(i);
        if (cand.empty()) break;
        auto dist = [&](Eigen::Index i) { return std::abs(x(i) - std::round(x(i))); };
        std::stable_sort(cand.begin(), cand.end(),
                         [&](Eigen::Index a, Eigen::Index c) { return dist(a) < dist(c); });
        std::size_t k = 0;
        while (k < cand.size() && (k < perRound || dist(cand[k]) <= opts.certainTolerance)) {
            fixed[std::size_t(cand[k])] = 1;
            xFixed(cand[k]) = std::round(x(cand[k]));
            ++k;
        }
        rounded += k;
        phase.update(rounded);
    }
    for (Eigen::Index i = 0; i < n; ++i)
        if (fixed[std::size_t(i)]) x(i) = xFixed(i);
    return x;
}

} // namespace quadcrust::layout::detail
