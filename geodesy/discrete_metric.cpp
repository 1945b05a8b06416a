// SPDX-License-Identifier: MPL-2.0
/// @file discrete_metric.cpp
/// @brief Discrete metric and triangle-inequality repair (thesis 9.4.1, problem 9.3) with Ipopt.
#include "geodesy/discrete_metric.h"

#include "geodesy/surface_norm.h"
#include "io/errors.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <string>

namespace quadcrust::geodesy {

namespace {

/// ℓ_i ≤ ℓ_j + ℓ_k − ε for the three rotations of triangle f.
bool violates(const std::vector<double>& l, const std::array<std::uint32_t, 3>& e, double eps)
{
    for (int i = 0; i < 3; ++i)
        if (l[e[i]] > l[e[(i + 1) % 3]] + l[e[(i + 2) % 3]] - eps) return true;
    return false;
}

/// The quadratic program (9.3) as an Ipopt TNLP: n = edges, m = 3·faces linear constraints
/// g = ℓ_j + ℓ_k − ℓ_i ≥ ε, objective Σ(ℓ' − ℓ)² with a constant diagonal Hessian.
class RepairProblem final : public Ipopt::TNLP {
public:
    RepairProblem(const SurfaceMesh& mesh, const std::vector<double>& target, double eps)
        : mMesh(mesh), mTarget(target), mEps(eps), mResult(target)
    {}

    const std::vector<double>& result() const { return mResult; }
    bool succeeded() const { return mOk; }

    bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnzJac, Ipopt::Index& nnzH,
                      IndexStyleEnum& style) override
    {
        n = static_cast<Ipopt::Index>(mTarget.size());
        m = static_cast<Ipopt::Index>(3 * mMesh.faceCount());
        nnzJac = 3 * m;
        nnzH = n;
        style = C_STYLE;
        return true;
    }
    bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m,
                         Ipopt::Number* gl, Ipopt::Number* gu) override
    {
        for (Ipopt::Index i = 0; i < n; ++i) {
            xl[i] = mEps; // lengths stay positive
            xu[i] = 2e19;
        }
        for (Ipopt::Index i = 0; i < m; ++i) {
            gl[i] = mEps;
            gu[i] = 2e19;
        }
        return true;
    }
    bool get_starting_point(Ipopt::Index n, bool initX, Ipopt::Number* x, bool, Ipopt::Number*,
                            Ipopt::Number*, Ipopt::Index, bool, Ipopt::Number*) override
    {
        if (initX)
            for (Ipopt::Index i = 0; i < n; ++i) x[i] = std::max(mTarget[i], mEps);
        return true;
    }
    bool eval_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number& f) override
    {
        f = 0;
        for (Ipopt::Index i = 0; i < n; ++i) f += (x[i] - mTarget[i]) * (x[i] - mTarget[i]);
        return true;
    }
    bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* g) override
    {
        for (Ipopt::Index i = 0; i < n; ++i) g[i] = 2 * (x[i] - mTarget[i]);
        return true;
    }
    bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override
    {
        for (std::uint32_t f = 0; f < mMesh.faceCount(); ++f) {
            const auto& e = mMesh.faceEdges(f);
            for (int i = 0; i < 3; ++i)
                g[3 * f + i] = x[e[(i + 1) % 3]] + x[e[(i + 2) % 3]] - x[e[i]];
        }
        return true;
    }
    bool eval_jac_g(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index,
                    Ipopt::Index* rows, Ipopt::Index* cols, Ipopt::Number* values) override
    {
        Ipopt::Index k = 0;
        for (std::uint32_t f = 0; f < mMesh.faceCount(); ++f) {
            const auto& e = mMesh.faceEdges(f);
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j, ++k) {
                    if (values) {
                        values[k] = j == 0 ? -1.0 : 1.0;
                    } else {
                        rows[k] = static_cast<Ipopt::Index>(3 * f + i);
                        cols[k] = static_cast<Ipopt::Index>(e[(i + j) % 3]);
                    }
                }
        }
        return true;
    }
    bool eval_h(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number objFactor, Ipopt::Index,
                const Ipopt::Number*, bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
                Ipopt::Number* values) override
    {
        for (Ipopt::Index i = 0; i < n; ++i) {
            if (values) values[i] = 2 * objFactor;
            else rows[i] = cols[i] = i;
        }
        return true;
    }
    void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x,
                           const Ipopt::Number*, const Ipopt::Number*, Ipopt::Index,
                           const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                           const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override
    {
        mOk = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
        mResult.assign(x, x + n);
    }

private:
    const SurfaceMesh& mMesh;
    const std::vector<double>& mTarget;
    double mEps;
    std::vector<double> mResult;
    bool mOk = false;
};

} // namespace

std::vector<double> discreteEdgeLengths(const SurfaceNorm& norm)
{
    const SurfaceMesh& mesh = norm.mesh();
    std::vector<double> l(mesh.edgeCount());
    for (std::uint32_t e = 0; e < mesh.edgeCount(); ++e) {
        const Vec3 d = mesh.position(mesh.edge(e)[1]) - mesh.position(mesh.edge(e)[0]);
        l[e] = 0.5 * (norm.edgeNorm(e, d) + norm.edgeNorm(e, -1.0 * d));
    }
    return l;
}

std::size_t countTriangleViolations(const SurfaceMesh& mesh, const std::vector<double>& lengths,
                                    double epsilon)
{
    std::size_t n = 0;
    for (std::uint32_t f = 0; f < mesh.faceCount(); ++f)
        if (violates(lengths, mesh.faceEdges(f), epsilon)) ++n;
    return n;
}

TriangleRepairResult repairTriangleInequality(const SurfaceMesh& mesh, const std::vector<double>& lengths,
                                              const TriangleRepairOptions& opts)
{
    if (lengths.size() != mesh.edgeCount())
        throw InputError("", "triangle repair: " + std::to_string(lengths.size()) + " lengths for " +
                                 std::to_string(mesh.edgeCount()) + " edges");
    double mean = 0;
    for (double l : lengths) {
        if (!std::isfinite(l) || l < 0)
            throw InputError("", "triangle repair: edge length " + std::to_string(l) + " is invalid");
        mean += l;
    }
    mean = lengths.empty() ? 0 : mean / static_cast<double>(lengths.size());
    const double eps = opts.epsilonFraction * mean;
    // Counting with a slightly smaller slack than the one enforced keeps solver round-off
    // (constraints met to ~1e-9 relative) from being reported as violations.
    const double countEps = 0.5 * eps;

    TriangleRepairResult r;
    r.lengths = lengths;
    r.violatedBefore = countTriangleViolations(mesh, lengths, eps);
    if (r.violatedBefore == 0) return r;

    if (opts.method == TriangleRepairMethod::LeastSquares) {
        Ipopt::SmartPtr<RepairProblem> problem = new RepairProblem(mesh, lengths, eps);
        Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
        app->Options()->SetIntegerValue("print_level", 0);
        app->Options()->SetStringValue("sb", "yes");
        app->Options()->SetIntegerValue("max_iter", opts.maxIterations);
        app->Options()->SetNumericValue("tol", 1e-10 * std::max(mean * mean, 1e-300));
        app->Options()->SetStringValue("hessian_constant", "yes");
        app->Options()->SetStringValue("jac_c_constant", "yes");
        app->Options()->SetStringValue("jac_d_constant", "yes");
        app->Options()->SetStringValue("mu_strategy", "adaptive");
        if (app->Initialize() != Ipopt::Solve_Succeeded) {
            r.solverSucceeded = false;
        } else {
            app->OptimizeTNLP(problem);
            r.solverSucceeded = problem->succeeded();
            r.lengths = problem->result();
        }
    } else {
        for (int it = 0; it < opts.maxIterations; ++it) {
            bool changed = false;
            for (std::uint32_t f = 0; f < mesh.faceCount(); ++f) {
                const auto& e = mesh.faceEdges(f);
                for (int i = 0; i < 3; ++i) {
                    double& li = r.lengths[e[i]];
                    const double lj = r.lengths[e[(i + 1) % 3]], lk = r.lengths[e[(i + 2) % 3]];
                    if (li > lj + lk - eps) {
                        li = std::max(lj + lk - eps, std::max(std::abs(lj - lk) + eps, eps));
                        changed = true;
                    }
                }
            }
            if (!changed) break;
        }
    }
    for (std::size_t i = 0; i < lengths.size(); ++i)
        r.maxChange = std::max(r.maxChange, std::abs(r.lengths[i] - lengths[i]));
    r.violatedAfter = countTriangleViolations(mesh, r.lengths, countEps);
    return r;
}

} // namespace quadcrust::geodesy
