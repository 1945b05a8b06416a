// SPDX-License-Identifier: MPL-2.0
/// @file cross_field.cpp
/// @brief Cross field by greedy mixed-integer least squares [BZK09]: angle per sample, integer
/// period jump per link outside a dual spanning forest, integer turns for soft alignment
/// (chosen from a smooth 4-direction field, see initialTurns()).
#include "layout/cross_field.h"

#include "io/errors.h"
#include "io/progress.h"
#include "layout/detail/greedy_mixed_integer.h"

#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace quadcrust::layout {

namespace {

constexpr double kQuarter = M_PI / 2;

/// Variable numbering of one solve; −1 marks a quantity held constant.
struct Numbering {
    std::vector<int> theta, jump;
    std::vector<char> isInteger;
    int n = 0;
    int add(bool integer)
    {
        isInteger.push_back(integer);
        return n++;
    }
};

/// Accumulates Σ w (Σ coef·x + c)² into the normal equations H x = g.
class Energy {
public:
    explicit Energy(int n) : mG(Eigen::VectorXd::Zero(n)), mN(n) {}
    void term(const std::pair<int, double>* coef, int k, double c, double w)
    {
        for (int i = 0; i < k; ++i) {
            if (coef[i].first < 0) continue;
            mG(coef[i].first) -= w * c * coef[i].second;
            for (int j = 0; j < k; ++j)
                if (coef[j].first >= 0)
                    mT.emplace_back(coef[i].first, coef[j].first, w * coef[i].second * coef[j].second);
        }
    }
    Eigen::SparseMatrix<double> matrix() const
    {
        Eigen::SparseMatrix<double> H(mN, mN);
        H.setFromTriplets(mT.begin(), mT.end());
        H.makeCompressed();
        return H;
    }
    const Eigen::VectorXd& rhs() const { return mG; }

private:
    std::vector<Eigen::Triplet<double>> mT;
    Eigen::VectorXd mG;
    int mN;
};

bool isHard(CrossConstraint c) { return c == CrossConstraint::Feature || c == CrossConstraint::Boundary; }

/// Builds and solves the energy. With @p integersFree the period jumps off the forest are
/// unknowns (greedy rounding); otherwise they are taken from @p f. Alignment turns are always
/// taken from @p f (chosen by initialTurns()).
void solve(const SurfaceDomain& d, CrossField& f, const CrossFieldOptions& opts, bool integersFree)
{
    const std::size_t ns = d.sampleCount(), nl = d.linkCount();
    Numbering num;
    num.theta.assign(ns, -1);
    num.jump.assign(nl, -1);
    for (std::size_t s = 0; s < ns; ++s)
        if (!isHard(f.constraint[s]) && !f.gaugeFixed[s]) num.theta[s] = num.add(false);
    if (integersFree) {
        for (std::size_t l = 0; l < nl; ++l)
            if (!f.treeLink[l]) num.jump[l] = num.add(true);
    }

    // === Energy: smoothness (4.6) over links + soft principal alignment (6.3.2).
    Energy e(num.n);
    auto thetaConst = [&](std::size_t s) {
        return num.theta[s] >= 0 ? 0.0 : (isHard(f.constraint[s]) ? f.target[s] : 0.0);
    };
    for (std::uint32_t l = 0; l < nl; ++l) {
        const DomainLink& k = d.link(l);
        const std::pair<int, double> coef[3] = {
            {num.theta[k.a], 1.0}, {num.theta[k.b], -1.0}, {num.jump[l], kQuarter}};
        double c = thetaConst(k.a) - thetaConst(k.b) + k.transport;
        if (num.jump[l] < 0) c += kQuarter * f.periodJump[l];
        e.term(coef, 3, c, k.weight);
    }
    if (opts.alignmentWeight > 0)
        for (std::uint32_t s = 0; s < ns; ++s) {
            if (f.constraint[s] != CrossConstraint::Principal) continue;
            const std::pair<int, double> coef[1] = {{num.theta[s], 1.0}};
            const double c = thetaConst(s) - f.target[s] - kQuarter * f.alignTurns[s];
            e.term(coef, 1, c, opts.alignmentWeight);
        }

    // === Solve (greedy rounding when integers are free).
    detail::GreedyRoundingOptions go;
    go.maxRounds = opts.maxRoundingSolves;
    go.progress = opts.progress;
    detail::GreedyRoundingReport rep;
    const Eigen::VectorXd x = detail::solveGreedyMixedInteger(
        e.matrix(), e.rhs(), num.isInteger,
        std::vector<double>(std::size_t(num.n), std::numeric_limits<double>::quiet_NaN()), go, &rep);
    f.solves += rep.solves;
    if (integersFree) f.integerVariables = rep.integers;

    // === Read back.
    for (std::size_t s = 0; s < ns; ++s)
        f.theta[s] = num.theta[s] >= 0 ? x(num.theta[s]) : thetaConst(s);
    if (integersFree) {
        for (std::size_t l = 0; l < nl; ++l)
            f.periodJump[l] = num.jump[l] >= 0 ? int(std::lround(x(num.jump[l]))) : 0;
    }
    f.smoothnessEnergy = 0;
    for (std::uint32_t l = 0; l < nl; ++l) {
        const double r = linkResidual(d, f, l);
        f.smoothnessEnergy += d.link(l).weight * r * r;
    }
}

/// Chooses which of the four cross directions each soft constraint pulls on (6.3.2: the
/// assignment "modulo quarter turns"). Left as free integers next to free period jumps, these
/// turns make the relaxation meaningless (every residual can be absorbed, the relaxed energy
/// is 0), so greedy rounding would pick them at random. They are instead read off the
/// smoothest aligned 4-direction field in the representation z = e^{4iθ} [RVAL09], which needs
/// no integers: a plain sparse least-squares solve. Its angles, unwrapped along the spanning
/// forest, also give the period-jump solve its starting representatives.
void initialTurns(const SurfaceDomain& d, CrossField& f, const CrossFieldOptions& opts,
                  const std::vector<std::uint32_t>& order, const std::vector<std::uint32_t>& parentLink)
{
    const std::size_t ns = d.sampleCount(), nl = d.linkCount();
    std::vector<int> var(ns, -1);
    int n = 0;
    for (std::size_t s = 0; s < ns; ++s)
        if (!isHard(f.constraint[s]) && !f.gaugeFixed[s]) var[s] = (n += 2) - 2;
    // Known z of fixed samples: hard ones point at their target, gauge roots at angle 0.
    auto fixedZ = [&](std::size_t s) {
        const double a = isHard(f.constraint[s]) ? 4 * f.target[s] : 0.0;
        return std::array<double, 2>{std::cos(a), std::sin(a)};
    };
    Energy e(n);
    for (std::uint32_t l = 0; l < nl; ++l) {
        const DomainLink& k = d.link(l);
        const double c = std::cos(4 * k.transport), sn = std::sin(4 * k.transport);
        const int xa = var[k.a], xb = var[k.b];
        const auto za = fixedZ(k.a), zb = fixedZ(k.b);
        // Re: c·xa − s·ya − xb ; Im: s·xa + c·ya − yb
        const std::pair<int, double> re[4] = {{xa, c}, {xa < 0 ? -1 : xa + 1, -sn}, {xb, -1.0}, {-1, 0.0}};
        const std::pair<int, double> im[4] = {{xa, sn}, {xa < 0 ? -1 : xa + 1, c}, {xb < 0 ? -1 : xb + 1, -1.0}, {-1, 0.0}};
        const double reC = (xa < 0 ? c * za[0] - sn * za[1] : 0.0) - (xb < 0 ? zb[0] : 0.0);
        const double imC = (xa < 0 ? sn * za[0] + c * za[1] : 0.0) - (xb < 0 ? zb[1] : 0.0);
        e.term(re, 3, reC, k.weight);
        e.term(im, 3, imC, k.weight);
    }
    for (std::uint32_t s = 0; s < ns; ++s) {
        if (f.constraint[s] != CrossConstraint::Principal || var[s] < 0) continue;
        const std::pair<int, double> re[1] = {{var[s], 1.0}}, im[1] = {{var[s] + 1, 1.0}};
        e.term(re, 1, -std::cos(4 * f.target[s]), opts.alignmentWeight);
        e.term(im, 1, -std::sin(4 * f.target[s]), opts.alignmentWeight);
    }
    Eigen::VectorXd z;
    if (n > 0) {
        detail::GreedyRoundingOptions go;
        detail::GreedyRoundingReport rep;
        z = detail::solveGreedyMixedInteger(e.matrix(), e.rhs(), std::vector<char>(std::size_t(n), 0),
                                            std::vector<double>(std::size_t(n), std::numeric_limits<double>::quiet_NaN()),
                                            go, &rep);
        f.solves += rep.solves;
    }
    // === Angles unwrapped along the forest (parents come first in `order`).
    for (std::uint32_t s : order) {
        double a0;
        if (var[s] >= 0) a0 = 0.25 * std::atan2(z(var[s] + 1), z(var[s]));
        else a0 = isHard(f.constraint[s]) ? f.target[s] : 0.0;
        const std::uint32_t l = parentLink[s];
        if (l == kNoIndex || var[s] < 0) {
            f.theta[s] = a0;
        } else {
            const DomainLink& k = d.link(l);
            const double want = k.b == s ? f.theta[k.a] + k.transport : f.theta[k.b] - k.transport;
            f.theta[s] = a0 + kQuarter * std::round((want - a0) / kQuarter);
        }
        if (f.constraint[s] == CrossConstraint::Principal)
            f.alignTurns[s] = int(std::lround((f.theta[s] - f.target[s]) / kQuarter));
    }
}

} // namespace

double linkResidual(const SurfaceDomain& d, const CrossField& f, std::uint32_t l)
{
    const DomainLink& k = d.link(l);
    return f.theta[k.a] + k.transport + kQuarter * f.periodJump[l] - f.theta[k.b];
}

std::vector<std::uint32_t> sharpFeatureLinks(const SurfaceDomain& d, double angleDeg)
{
    std::vector<std::uint32_t> links;
    if (!(angleDeg > 0)) return links;
    const double thr = angleDeg * M_PI / 180;
    for (std::uint32_t l = 0; l < d.linkCount(); ++l)
        if (d.dihedralAngle(l) >= thr) links.push_back(l);
    return links;
}

CrossField computeCrossField(const SurfaceDomain& d, const CrossFieldOptions& opts)
{
    if (!(opts.alignmentWeight >= 0) || !std::isfinite(opts.alignmentWeight))
        throw InputError("", "cross field: alignment weight must be finite and >= 0, got " +
                                 std::to_string(opts.alignmentWeight));
    if (!(opts.featureAngleDeg >= 0 && opts.featureAngleDeg <= 180))
        throw InputError("", "cross field: feature angle must be in [0, 180] degrees, got " +
                                 std::to_string(opts.featureAngleDeg));
    const std::size_t ns = d.sampleCount(), nl = d.linkCount();
    CrossField f;
    f.theta.assign(ns, 0);
    f.periodJump.assign(nl, 0);
    f.constraint.assign(ns, CrossConstraint::Free);
    f.target.assign(ns, 0);
    f.alignTurns.assign(ns, 0);
    f.gaugeFixed.assign(ns, 0);
    f.treeLink.assign(nl, 0);
    if (opts.alignmentWeight > 0) f.curvature = estimateCurvature(d, opts.curvature);

    // === Constraints: boundary (hard) > sharp feature (hard) > reliable principal (soft).
    {
        std::vector<double> strength(ns, 0);
        for (std::uint32_t l : sharpFeatureLinks(d, opts.featureAngleDeg)) {
            const double a = d.dihedralAngle(l);
            const Vec3 crease = d.creaseDirection(l);
            for (std::uint32_t s : {d.link(l).a, d.link(l).b})
                if (a > strength[s]) {
                    strength[s] = a;
                    f.constraint[s] = CrossConstraint::Feature;
                    f.target[s] = angleInFrame(d.frame(s), crease);
                }
        }
    }
    if (opts.alignBoundary)
        for (std::uint32_t s = 0; s < ns; ++s) {
            Vec3 t;
            if (!d.boundaryTangent(s, t)) continue;
            f.constraint[s] = CrossConstraint::Boundary;
            f.target[s] = angleInFrame(d.frame(s), t);
        }
    if (opts.alignmentWeight > 0)
        for (std::uint32_t s = 0; s < ns; ++s)
            if (f.constraint[s] == CrossConstraint::Free && f.curvature.samples[s].reliable) {
                f.constraint[s] = CrossConstraint::Principal;
                f.target[s] = f.curvature.samples[s].maxAngle;
            }

    // === Dual spanning forest: one tree per hard sample (their angles are fixed, so a tree
    // must not join two of them), then one tree per remaining component. Jumps on tree links
    // are 0: rotating the crosses along the tree absorbs them.
    std::vector<char> seen(ns, 0);
    std::vector<std::uint32_t> parentLink(ns, kNoIndex);
    std::vector<std::uint32_t> queue;
    queue.reserve(ns);
    auto grow = [&](std::size_t head) {
        for (; head < queue.size(); ++head) {
            const std::uint32_t u = queue[head];
            for (std::uint32_t l : d.sampleLinks(u)) {
                const DomainLink& k = d.link(l);
                const std::uint32_t v = k.a == u ? k.b : k.a;
                if (seen[v]) continue;
                seen[v] = 1;
                f.treeLink[l] = 1;
                parentLink[v] = l;
                queue.push_back(v);
            }
        }
    };
    for (std::uint32_t s = 0; s < ns; ++s)
        if (isHard(f.constraint[s])) {
            seen[s] = 1;
            queue.push_back(s);
        }
    grow(0);
    for (std::uint32_t s = 0; s < ns; ++s) {
        if (seen[s]) continue;
        const std::size_t first = queue.size();
        seen[s] = 1;
        queue.push_back(s);
        grow(first);
        // Gauge: a component without any constraint may rotate freely; hold its root.
        bool constrained = false;
        for (std::size_t i = first; i < queue.size(); ++i)
            constrained = constrained || f.constraint[queue[i]] != CrossConstraint::Free;
        if (!constrained) f.gaugeFixed[s] = 1;
    }

    initialTurns(d, f, opts, queue, parentLink);
    solve(d, f, opts, true);
    return f;
}

void resolveAngles(const SurfaceDomain& d, CrossField& f, const CrossFieldOptions& opts)
{
    solve(d, f, opts, false);
}

} // namespace quadcrust::layout
