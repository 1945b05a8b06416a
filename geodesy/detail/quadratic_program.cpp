// SPDX-License-Identifier: MPL-2.0
/// @file quadratic_program.cpp
/// @brief Sparse convex QP with linear inequalities as an Ipopt TNLP.
#include "geodesy/detail/quadratic_program.h"

#include <Eigen/Dense>

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpIpoptData.hpp>
#include <IpOrigIpoptNLP.hpp>
#include <IpTNLPAdapter.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <array>
#include <map>
#include <utility>

namespace quadcrust::geodesy::detail {

void QuadraticProgram::addRow(const Form& terms, double b)
{
    for (const auto& t : terms) {
        cols.push_back(t.first);
        values.push_back(t.second);
    }
    rowStart.push_back(cols.size());
    lower.push_back(b);
}

namespace {

class QpProblem final : public Ipopt::TNLP {
public:
    explicit QpProblem(const QuadraticProgram& qp) : mQp(qp)
    {
        // Ipopt wants each Hessian entry once: the objective's and the determinants' patterns merged.
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> slot;
        const auto at = [&](std::uint32_t i, std::uint32_t j) {
            const auto key = std::make_pair(std::max(i, j), std::min(i, j));
            auto it = slot.find(key);
            if (it != slot.end()) return it->second;
            slot.emplace(key, mHRow.size());
            mHRow.push_back(key.first);
            mHCol.push_back(key.second);
            mHVal.push_back(0);
            return mHRow.size() - 1;
        };
        for (const auto& e : qp.q) mHVal[at(e.row, e.col)] += e.value;
        for (const auto& det : qp.determinants) {
            Det dd;
            // The gradient's support: every variable of the four forms, once.
            std::map<std::uint32_t, std::array<double, 4>> coef;
            const QuadraticProgram::Form* f[4] = {&det.a, &det.b, &det.c, &det.d};
            for (int k = 0; k < 4; ++k)
                for (const auto& t : *f[k]) coef[t.first][std::size_t(k)] += t.second;
            for (const auto& cv : coef) {
                dd.vars.push_back(cv.first);
                dd.coef.push_back(cv.second);
            }
            // ∂²/∂xi∂xj of ad − bc: a_i d_j + a_j d_i − b_i c_j − b_j c_i.
            for (std::size_t i = 0; i < dd.vars.size(); ++i)
                for (std::size_t j = 0; j <= i; ++j) {
                    const auto& ci = dd.coef[i];
                    const auto& cj = dd.coef[j];
                    const double h = ci[0] * cj[3] + cj[0] * ci[3] - ci[1] * cj[2] - cj[1] * ci[2];
                    if (h == 0) continue;
                    dd.hSlot.push_back(at(dd.vars[i], dd.vars[j]));
                    dd.hVal.push_back(h);
                }
            mDets.push_back(std::move(dd));
        }
        mObjH = mHVal;
        mLinearNnz = qp.cols.size();
        mNnzJac = mLinearNnz;
        for (const Det& d : mDets) mNnzJac += d.vars.size();
        // Slacks of elastic determinants follow the program's variables.
        for (std::size_t i = 0; i < qp.determinants.size(); ++i)
            if (qp.determinants[i].slackWeight > 0) {
                mDets[i].slack = std::uint32_t(qp.variables + mSlackOf.size());
                mSlackOf.push_back(i);
                ++mNnzJac;
            }
    }
    QuadraticProgramResult result;

    bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnzJac, Ipopt::Index& nnzH,
                      IndexStyleEnum& style) override
    {
        n = Ipopt::Index(mQp.variables + mSlackOf.size());
        m = Ipopt::Index(mQp.lower.size() + mQp.determinants.size());
        nnzJac = Ipopt::Index(mNnzJac);
        nnzH = Ipopt::Index(mHVal.size());
        style = C_STYLE;
        return true;
    }
    bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                         Ipopt::Number* gu) override
    {
        for (Ipopt::Index i = 0; i < Ipopt::Index(mQp.variables); ++i) {
            xl[i] = mQp.xl.empty() ? -2e19 : mQp.xl[std::size_t(i)];
            xu[i] = mQp.xu.empty() ? 2e19 : mQp.xu[std::size_t(i)];
        }
        for (Ipopt::Index i = Ipopt::Index(mQp.variables); i < n; ++i) xl[i] = 0, xu[i] = 2e19;
        for (Ipopt::Index r = 0; r < m; ++r) {
            const std::size_t i = std::size_t(r);
            gl[r] = i < mQp.lower.size() ? mQp.lower[i] : mQp.determinants[i - mQp.lower.size()].lower;
            gu[r] = 2e19;
        }
        return true;
    }
    bool get_starting_point(Ipopt::Index, bool initX, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                            Ipopt::Index, bool, Ipopt::Number*) override
    {
        if (!initX) return true;
        const std::size_t nv = mQp.variables;
        for (std::size_t i = 0; i < nv; ++i) x[i] = mQp.start.empty() ? 0 : mQp.start[i];
        // Each slack starts where its constraint holds at the starting point.
        for (std::size_t k = 0; k < mSlackOf.size(); ++k) {
            const std::size_t i = mSlackOf[k];
            const auto f = forms(mDets[i], x);
            x[nv + k] = std::max(0.0, mQp.determinants[i].lower - (f[0] * f[3] - f[1] * f[2]));
        }
        return true;
    }
    bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override
    {
        f = 0;
        for (Ipopt::Index i = 0; i < Ipopt::Index(mQp.variables); ++i) f += mQp.c[std::size_t(i)] * x[i];
        for (std::size_t k = 0; k < mSlackOf.size(); ++k)
            f += mQp.determinants[mSlackOf[k]].slackWeight * x[mQp.variables + k];
        for (std::size_t k = 0; k < mObjH.size(); ++k)
            f += (mHRow[k] == mHCol[k] ? 0.5 : 1.0) * mObjH[k] * x[mHRow[k]] * x[mHCol[k]];
        return true;
    }
    bool eval_grad_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number* g) override
    {
        for (Ipopt::Index i = 0; i < Ipopt::Index(mQp.variables); ++i) g[i] = mQp.c[std::size_t(i)];
        for (std::size_t k = 0; k < mSlackOf.size(); ++k)
            g[mQp.variables + k] = mQp.determinants[mSlackOf[k]].slackWeight;
        for (std::size_t k = 0; k < mObjH.size(); ++k) {
            g[mHRow[k]] += mObjH[k] * x[mHCol[k]];
            if (mHRow[k] != mHCol[k]) g[mHCol[k]] += mObjH[k] * x[mHRow[k]];
        }
        return true;
    }
    bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override
    {
        const std::size_t lin = mQp.lower.size();
        for (std::size_t r = 0; r < lin; ++r) {
            double v = 0;
            for (std::size_t k = mQp.rowStart[r]; k < mQp.rowStart[r + 1]; ++k) v += mQp.values[k] * x[mQp.cols[k]];
            g[r] = v;
        }
        for (std::size_t i = 0; i < mDets.size(); ++i) {
            const auto f = forms(mDets[i], x);
            g[lin + i] = f[0] * f[3] - f[1] * f[2] + (mDets[i].slack ? x[mDets[i].slack] : 0.0);
        }
        return true;
    }
    bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* rows,
                    Ipopt::Index* cols, Ipopt::Number* values) override
    {
        const std::size_t lin = mQp.lower.size();
        for (std::size_t r = 0; r < lin; ++r)
            for (std::size_t k = mQp.rowStart[r]; k < mQp.rowStart[r + 1]; ++k) {
                if (values) values[k] = mQp.values[k];
                else {
                    rows[k] = Ipopt::Index(r);
                    cols[k] = Ipopt::Index(mQp.cols[k]);
                }
            }
        std::size_t k = mLinearNnz;
        for (std::size_t i = 0; i < mDets.size(); ++i) {
            const Det& dd = mDets[i];
            std::array<double, 4> f{};
            if (values) f = forms(dd, x);
            for (std::size_t j = 0; j < dd.vars.size(); ++j, ++k) {
                if (values) {
                    const auto& c = dd.coef[j];
                    values[k] = c[0] * f[3] + f[0] * c[3] - c[1] * f[2] - f[1] * c[2];
                } else {
                    rows[k] = Ipopt::Index(lin + i);
                    cols[k] = Ipopt::Index(dd.vars[j]);
                }
            }
            if (dd.slack) {
                if (values) values[k] = 1;
                else {
                    rows[k] = Ipopt::Index(lin + i);
                    cols[k] = Ipopt::Index(dd.slack);
                }
                ++k;
            }
        }
        return true;
    }
    bool intermediate_callback(Ipopt::AlgorithmMode mode, Ipopt::Index iter, Ipopt::Number, Ipopt::Number,
                               Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number, Ipopt::Number,
                               Ipopt::Number, Ipopt::Index, const Ipopt::IpoptData* data,
                               Ipopt::IpoptCalculatedQuantities* cq) override
    {
        if (!mMonitor || mode != Ipopt::RegularMode || !data || !cq) return true;
        // Ipopt 3.11 has no TNLP::get_curr_iterate: the iterate is read through the adapter,
        // which also puts back the variables it removed as fixed.
        auto* orig = dynamic_cast<Ipopt::OrigIpoptNLP*>(Ipopt::GetRawPtr(cq->GetIpoptNLP()));
        auto* adapter = orig ? dynamic_cast<Ipopt::TNLPAdapter*>(Ipopt::GetRawPtr(orig->nlp())) : nullptr;
        if (!adapter || !Ipopt::IsValid(data->curr())) return true;
        mIterate.resize(mQp.variables + mSlackOf.size());
        adapter->ResortX(*data->curr()->x(), mIterate.data());
        return mMonitor(int(iter), mIterate.data());
    }
    IterateMonitor mMonitor;
    bool eval_h(Ipopt::Index, const Ipopt::Number*, bool, Ipopt::Number objFactor, Ipopt::Index,
                const Ipopt::Number* lambda, bool, Ipopt::Index, Ipopt::Index* rows, Ipopt::Index* cols,
                Ipopt::Number* values) override
    {
        if (!values) {
            for (std::size_t k = 0; k < mHRow.size(); ++k) {
                rows[k] = Ipopt::Index(mHRow[k]);
                cols[k] = Ipopt::Index(mHCol[k]);
            }
            return true;
        }
        for (std::size_t k = 0; k < mObjH.size(); ++k) values[k] = objFactor * mObjH[k];
        const std::size_t lin = mQp.lower.size();
        for (std::size_t i = 0; i < mDets.size(); ++i)
            for (std::size_t j = 0; j < mDets[i].hSlot.size(); ++j)
                values[mDets[i].hSlot[j]] += lambda[lin + i] * mDets[i].hVal[j];
        return true;
    }
    void finalize_solution(Ipopt::SolverReturn status, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                           const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*,
                           Ipopt::Number, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override
    {
        result.succeeded = status == Ipopt::SUCCESS || status == Ipopt::STOP_AT_ACCEPTABLE_POINT;
        result.stopped = status == Ipopt::USER_REQUESTED_STOP;
        result.x.assign(x, x + mQp.variables);
        result.slack.assign(x + mQp.variables, x + n);
    }

private:
    struct Det {
        std::vector<std::uint32_t> vars;
        std::vector<std::array<double, 4>> coef; ///< per variable: its weight in a, b, c, d
        std::vector<std::size_t> hSlot;
        std::vector<double> hVal;
        std::uint32_t slack = 0; ///< the slack's index (0: a hard constraint; index 0 is never a slack)
    };
    std::vector<std::size_t> mSlackOf; ///< per slack, its determinant
    std::vector<double> mIterate;
    static std::array<double, 4> forms(const Det& dd, const Ipopt::Number* x)
    {
        std::array<double, 4> f{};
        for (std::size_t j = 0; j < dd.vars.size(); ++j)
            for (int k = 0; k < 4; ++k) f[std::size_t(k)] += dd.coef[j][std::size_t(k)] * x[dd.vars[j]];
        return f;
    }
    const QuadraticProgram& mQp;
    std::vector<std::uint32_t> mHRow, mHCol;
    std::vector<double> mHVal, mObjH;
    std::vector<Det> mDets;
    std::size_t mLinearNnz = 0, mNnzJac = 0;
};

} // namespace

bool determinantCanBePositive(const QuadraticProgram::Determinant& det)
{
    // The matrix [[a·x, b·x], [c·x, d·x]] ranges over the column space of the 4 × k coefficient
    // matrix; the determinant is the quadratic form ½ mᵀ Q m on m = (a, b, c, d), and it takes a
    // positive value there iff Q restricted to an orthonormal basis of that space does.
    std::map<std::uint32_t, Eigen::Vector4d> column;
    const QuadraticProgram::Form* f[4] = {&det.a, &det.b, &det.c, &det.d};
    for (int k = 0; k < 4; ++k)
        for (const auto& t : *f[k]) column.try_emplace(t.first, Eigen::Vector4d::Zero()).first->second(k) += t.second;
    if (column.empty()) return false;
    Eigen::MatrixXd a(4, Eigen::Index(column.size()));
    Eigen::Index j = 0;
    for (const auto& c : column) a.col(j++) = c.second;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullU);
    const Eigen::VectorXd& sv = svd.singularValues();
    Eigen::Index rank = 0;
    while (rank < sv.size() && sv(rank) > 1e-12 * sv(0)) ++rank;
    if (rank == 0) return false;
    Eigen::Matrix4d q = Eigen::Matrix4d::Zero();
    q(0, 3) = q(3, 0) = 1;
    q(1, 2) = q(2, 1) = -1;
    const Eigen::MatrixXd basis = svd.matrixU().leftCols(rank);
    const Eigen::MatrixXd restricted = basis.transpose() * q * basis;
    return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(restricted).eigenvalues().maxCoeff() > 1e-9;
}

QuadraticProgramResult solveQuadraticProgram(const QuadraticProgram& qp, int maxIterations, double tolerance,
                                             const IterateMonitor& monitor)
{
    Ipopt::SmartPtr<QpProblem> problem = new QpProblem(qp);
    problem->mMonitor = monitor;
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetIntegerValue("max_iter", maxIterations);
    app->Options()->SetNumericValue("tol", tolerance);
    const bool linear = qp.determinants.empty();
    app->Options()->SetStringValue("hessian_constant", linear ? "yes" : "no");
    app->Options()->SetStringValue("jac_c_constant", "yes");
    app->Options()->SetStringValue("jac_d_constant", linear ? "yes" : "no");
    app->Options()->SetStringValue("mu_strategy", "adaptive");
    // MUMPS' automatic ordering picks METIS on some programs (fandisk's fold-free solve), and
    // Debian's METIS build orders differently from run to run, so the solve's round-off and, through
    // the nonconvex determinant constraints, the fold count varied between identical runs. AMD is
    // deterministic (and was faster there: 22-26 s against 28 s).
    app->Options()->SetIntegerValue("mumps_pivot_order", 0);
    QuadraticProgramResult r;
    if (app->Initialize() != Ipopt::Solve_Succeeded) return r;
    app->OptimizeTNLP(problem);
    r = problem->result;
    if (r.x.size() != qp.variables) r.x = qp.start;
    if (IsValid(app->Statistics())) r.iterations = app->Statistics()->IterationCount();
    return r;
}

} // namespace quadcrust::geodesy::detail
