// SPDX-License-Identifier: MPL-2.0
/// @file aligned_param.cpp
/// @brief Field-aligned global parameterisation with layout constraints (thesis 6.4).
#include "layout/aligned_param.h"

#include "io/errors.h"
#include "layout/cross_field.h"
#include "layout/detail/chart_map.h"
#include "layout/detail/greedy_mixed_integer.h"
#include "layout/detail/union_find.h"
#include "layout/detail/vec.h"
#include "geodesy/detail/quadratic_program.h"
#include "layout/singularities.h"
#include "layout/sizing_field.h"
#include "layout/triangle_mesh_domain.h"

#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <deque>
#include <string>
#include <utility>

namespace quadcrust::layout {

namespace {

/// @brief Twice the signed area of the parametric triangle (a, b, c); a face folds where it is not > 0.
double doubleSignedArea(const Vec2& a, const Vec2& b, const Vec2& c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

constexpr double kQuarter = M_PI / 2;

int mod4(int q) { return ((q % 4) + 4) % 4; }

/// A homogeneous linear form Σ c_k x_k (terms unsorted until normalised).
using Form = std::vector<std::pair<std::uint32_t, double>>;

void normalise(Form& f)
{
    std::sort(f.begin(), f.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    Form out;
    for (const auto& t : f) {
        if (!out.empty() && out.back().first == t.first) out.back().second += t.second;
        else out.push_back(t);
    }
    out.erase(std::remove_if(out.begin(), out.end(), [](const auto& t) { return std::abs(t.second) < 1e-12; }),
              out.end());
    f = std::move(out);
}

void addScaled(Form& f, const Form& g, double s)
{
    for (const auto& t : g) f.emplace_back(t.first, s * t.second);
}

/// A pair of forms (u and v component), rotated by q quarter turns counter-clockwise.
struct FormPair {
    Form u, v;
};

FormPair rotated(const FormPair& p, int q)
{
    FormPair r;
    switch (mod4(q)) {
    case 0: r = p; break;
    case 1: addScaled(r.u, p.v, -1); r.v = p.u; break;
    case 2: addScaled(r.u, p.u, -1); addScaled(r.v, p.v, -1); break;
    default: r.u = p.v; addScaled(r.v, p.u, -1); break;
    }
    return r;
}

/// Exact elimination of homogeneous linear constraints: every eliminated unknown is kept as
/// a form over free unknowns only. Written by hand because the rows are tiny and mostly
/// telescoping (seam chains), which a general sparse QR would not exploit.
class Eliminator {
public:
    /// @param keep an unknown never eliminated (the constant 1 of affine rows), or kNoIndex
    explicit Eliminator(std::size_t n, std::uint32_t keep = kNoIndex)
        : mExpr(n), mEliminated(n, 0), mOccurs(n), mKeep(keep) {}

    /// Substitutes eliminated unknowns: the result holds free unknowns only.
    Form substitute(const Form& row) const
    {
        Form out;
        for (const auto& t : row) {
            if (mEliminated[t.first]) addScaled(out, mExpr[t.first], t.second);
            else out.push_back(t);
        }
        normalise(out);
        return out;
    }

    /// Adds a constraint row = 0; returns false if it is implied by the earlier ones.
    bool add(const Form& row)
    {
        Form r = substitute(row);
        double big = 0;
        for (const auto& t : r)
            if (t.first != mKeep) big = std::max(big, std::abs(t.second));
        if (big < 1e-9) return false;
        // Pivot: among the largest coefficients, the unknown that occurs in the fewest
        // eliminated forms (least fill), then the highest index (translations last).
        std::size_t best = r.size();
        for (std::size_t i = 0; i < r.size(); ++i) {
            if (r[i].first == mKeep || std::abs(r[i].second) < 0.99 * big) continue;
            if (best == r.size()) { best = i; continue; }
            const std::size_t oi = mOccurs[r[i].first].size(), ob = mOccurs[r[best].first].size();
            if (oi < ob || (oi == ob && r[i].first > r[best].first)) best = i;
        }
        const std::uint32_t p = r[best].first;
        const double cp = r[best].second;
        Form expr;
        for (std::size_t i = 0; i < r.size(); ++i)
            if (i != best) expr.emplace_back(r[i].first, -r[i].second / cp);
        // Replace p in every form that uses it.
        for (std::uint32_t e : mOccurs[p]) {
            Form& f = mExpr[e];
            auto it = std::find_if(f.begin(), f.end(), [p](const auto& t) { return t.first == p; });
            if (it == f.end()) continue;
            const double c = it->second;
            f.erase(it);
            addScaled(f, expr, c);
            normalise(f);
            for (const auto& t : expr) mOccurs[t.first].push_back(e);
        }
        mOccurs[p].clear();
        for (const auto& t : expr) mOccurs[t.first].push_back(p);
        mExpr[p] = std::move(expr);
        mEliminated[p] = 1;
        return true;
    }

    bool eliminated(std::uint32_t i) const { return mEliminated[i] != 0; }
    const Form& expression(std::uint32_t i) const { return mExpr[i]; }

private:
    std::vector<Form> mExpr;
    std::vector<char> mEliminated;
    std::vector<std::vector<std::uint32_t>> mOccurs;
    std::uint32_t mKeep = kNoIndex;
};

/// 2D corner positions of a sample in its frame, and its (signed) area.
struct FlatTriangle {
    std::array<Vec2, 3> p{};
    std::array<Vec2, 3> grad{}; ///< gradients of the three hat functions
    double area = 0;
};

FlatTriangle flatten(const TriangleMeshDomain& d, std::uint32_t s)
{
    FlatTriangle t;
    const TangentFrame& f = d.frame(s);
    const auto cells = d.sampleCells(s);
    for (int i = 0; i < 3; ++i) {
        const detail::V3 q = detail::sub(d.cell(cells[i]).position, f.origin);
        t.p[i] = {detail::dot(q, f.e1), detail::dot(q, f.e2)};
    }
    const Vec2 a{t.p[1][0] - t.p[0][0], t.p[1][1] - t.p[0][1]};
    const Vec2 b{t.p[2][0] - t.p[0][0], t.p[2][1] - t.p[0][1]};
    t.area = 0.5 * (a[0] * b[1] - a[1] * b[0]);
    if (t.area <= 0) return t;
    for (int i = 0; i < 3; ++i) {
        const Vec2& p1 = t.p[(i + 1) % 3];
        const Vec2& p2 = t.p[(i + 2) % 3];
        t.grad[i] = {-(p2[1] - p1[1]) / (2 * t.area), (p2[0] - p1[0]) / (2 * t.area)};
    }
    return t;
}

int cornerOf(const std::array<std::uint32_t, 3>& cells, std::uint32_t c)
{
    for (int i = 0; i < 3; ++i)
        if (cells[i] == c) return i;
    return -1;
}

} // namespace

double gradientResidual(const Vec2& gu, const Vec2& gv, const Vec2& U, double anisotropy)
{
    if (anisotropy == 1)
        return (gu[0] - U[0]) * (gu[0] - U[0]) + (gu[1] - U[1]) * (gu[1] - U[1]) + (gv[0] + U[1]) * (gv[0] + U[1]) +
               (gv[1] - U[0]) * (gv[1] - U[0]);
    const double len = std::hypot(U[0], U[1]);
    if (!(len > 0)) return gu[0] * gu[0] + gu[1] * gu[1] + gv[0] * gv[0] + gv[1] * gv[1];
    const Vec2 a{U[0] / len, U[1] / len}, b{-a[1], a[0]};
    const double ua = gu[0] * a[0] + gu[1] * a[1] - len, ub = gu[0] * b[0] + gu[1] * b[1];
    const double va = gv[0] * a[0] + gv[1] * a[1], vb = gv[0] * b[0] + gv[1] * b[1] - len;
    return ua * ua + vb * vb + anisotropy * (ub * ub + va * va);
}

AlignedParam computeAlignedParam(const TriangleMeshDomain& d, const CrossField& field,
                                 const std::vector<IsoLineConstraint>& constraints,
                                 const AlignedParamOptions& opts)
{
    if (!(opts.scale > 0) || !std::isfinite(opts.scale))
        throw InputError("", "aligned parameterisation: scale must be positive, got " + std::to_string(opts.scale));
    const std::size_t S = d.sampleCount(), L = d.linkCount(), C = d.cellCount();
    if (field.theta.size() != S || field.periodJump.size() != L)
        throw InputError("", "aligned parameterisation: the cross field does not belong to this mesh");
    if (!(opts.anisotropy > 0) || !std::isfinite(opts.anisotropy))
        throw InputError("", "aligned parameterisation: anisotropy must be positive, got " +
                                 std::to_string(opts.anisotropy));
    std::vector<std::array<std::uint32_t, 3>> corners(S);
    for (std::uint32_t s = 0; s < S; ++s) corners[s] = d.sampleCells(s);

    // The two cells of the mesh edge a link crosses.
    std::vector<std::array<std::uint32_t, 2>> edgeCells(L);
    for (std::uint32_t l = 0; l < L; ++l) {
        const DomainLink& k = d.link(l);
        int n = 0;
        for (std::uint32_t c : corners[k.a])
            if (cornerOf(corners[k.b], c) >= 0 && n < 2) edgeCells[l][n++] = c;
    }

    // === Cut graph: the complement of a dual spanning tree, pruned of dangling branches
    // Breadth-first over samples through the links @p allowed accepts; @p reach(link, from, to)
    // is called when a sample is reached first.
    const auto sampleBfs = [&](std::uint32_t root, std::vector<char>& seen, auto&& allowed, auto&& reach) {
        std::deque<std::uint32_t> q{root};
        seen[root] = 1;
        while (!q.empty()) {
            const std::uint32_t s = q.front();
            q.pop_front();
            for (std::uint32_t l : d.sampleLinks(s)) {
                const DomainLink& k = d.link(l);
                const std::uint32_t o = k.a == s ? k.b : k.a;
                if (seen[o] || !allowed(l)) continue;
                seen[o] = 1;
                reach(l, s, o);
                q.push_back(o);
            }
        }
    };
    std::vector<char> inTree(L, 0), seen(S, 0);
    std::vector<std::uint32_t> componentRoot;
    for (std::uint32_t root = 0; root < S; ++root) {
        if (seen[root]) continue;
        componentRoot.push_back(root);
        sampleBfs(root, seen, [](std::uint32_t) { return true; },
                  [&](std::uint32_t l, std::uint32_t, std::uint32_t) { inTree[l] = 1; });
    }
    const std::vector<int> index = cellIndices(d, field);
    std::vector<char> cut(L, 0);
    std::vector<int> degree(C, 0);
    std::vector<std::vector<std::uint32_t>> cellCutLinks(C);
    for (std::uint32_t l = 0; l < L; ++l) {
        if (inTree[l]) continue;
        cut[l] = 1;
        for (std::uint32_t c : edgeCells[l]) {
            ++degree[c];
            cellCutLinks[c].push_back(l);
        }
    }
    {
        std::vector<std::uint32_t> leaves;
        const auto prunable = [&](std::uint32_t c) {
            return degree[c] == 1 && index[c] == 0 && !d.cell(c).boundary;
        };
        for (std::uint32_t c = 0; c < C; ++c)
            if (prunable(c)) leaves.push_back(c);
        while (!leaves.empty()) {
            const std::uint32_t c = leaves.back();
            leaves.pop_back();
            if (!prunable(c)) continue;
            for (std::uint32_t l : cellCutLinks[c]) {
                if (!cut[l]) continue;
                cut[l] = 0;
                for (std::uint32_t e : edgeCells[l]) {
                    --degree[e];
                    if (prunable(e)) leaves.push_back(e);
                }
            }
        }
    }

    // === Comb the field on the disc: quarter turns per sample so uncut links carry no jump
    AlignedParam out;
    std::vector<int> turns(S, 0);
    std::fill(seen.begin(), seen.end(), 0);
    for (std::uint32_t root : componentRoot)
        sampleBfs(root, seen, [&](std::uint32_t l) { return !cut[l]; },
                  [&](std::uint32_t l, std::uint32_t from, std::uint32_t to) {
                      const int jump = field.periodJump[l];
                      turns[to] = mod4(d.link(l).a == from ? turns[from] - jump : turns[from] + jump);
                  });
    out.cutLink = cut;
    out.transitionTurns.assign(L, 0);
    out.chartAngle.resize(S);
    for (std::uint32_t s = 0; s < S; ++s) out.chartAngle[s] = field.theta[s] + turns[s] * kQuarter;
    out.anisotropy = opts.anisotropy;
    out.targetLength.assign(S, opts.scale);
    if (opts.curlSizing) {
        SizingFieldOptions so;
        so.maxFactor = opts.maxSizing;
        const std::vector<double> factor = curlReducingSizing(d, field, so);
        for (std::uint32_t s = 0; s < S; ++s) out.targetLength[s] *= factor[s];
    }
    const auto targetLength = [&](std::uint32_t s) { return out.targetLength[s]; };
    const auto targetResidual = [&](std::uint32_t s, const Vec2& gu, const Vec2& gv) {
        const double len = targetLength(s), phi = out.chartAngle[s];
        return gradientResidual(gu, gv, {len * std::cos(phi), len * std::sin(phi)}, opts.anisotropy);
    };
    for (std::uint32_t l = 0; l < L; ++l) {
        const DomainLink& k = d.link(l);
        // Effective jump after combing; the direction u of a, carried to b, is b's direction
        // −jump quarter turns away, so (u, v)_b = R(−jump·π/2)(u, v)_a + t.
        const int jump = mod4(field.periodJump[l] - turns[k.a] + turns[k.b]);
        if (!cut[l] && jump != 0)
            throw RuntimeError("", "aligned parameterisation: the field could not be combed on the cut mesh (link " +
                               std::to_string(l) + ")");
        out.transitionTurns[l] = mod4(-jump);
    }

    // === Unknowns: corners joined across uncut links share (u, v); two per cut link for t
    detail::UnionFind uf(3 * S);
    for (std::uint32_t l = 0; l < L; ++l) {
        if (cut[l]) continue;
        const DomainLink& k = d.link(l);
        for (std::uint32_t c : edgeCells[l])
            uf.unite(3 * k.a + std::uint32_t(cornerOf(corners[k.a], c)), 3 * k.b + std::uint32_t(cornerOf(corners[k.b], c)));
    }
    std::vector<std::uint32_t> copyOf(3 * S, kNoIndex), rootCopy(3 * S, kNoIndex);
    std::uint32_t copies = 0;
    for (std::uint32_t i = 0; i < 3 * S; ++i) {
        const std::uint32_t r = uf.find(i);
        if (rootCopy[r] == kNoIndex) rootCopy[r] = copies++;
        copyOf[i] = rootCopy[r];
    }
    std::vector<std::uint32_t> cutSlot(L, kNoIndex);
    std::uint32_t cutCount = 0;
    for (std::uint32_t l = 0; l < L; ++l)
        if (cut[l]) cutSlot[l] = cutCount++;
    // Node-spacing constraints are affine (length = spacing): their constant multiplies one
    // more unknown, held at 1 in the solves and never eliminated.
    const bool spaced = opts.enforceConstraints && std::any_of(constraints.begin(), constraints.end(),
                                                               [](const IsoLineConstraint& c) { return std::isfinite(c.spacing); });
    const std::size_t nVars = 2 * std::size_t(copies) + 2 * std::size_t(cutCount) + (spaced ? 1 : 0);
    const std::uint32_t one = spaced ? std::uint32_t(nVars - 1) : kNoIndex;
    const auto uvForms = [&](std::uint32_t s, std::uint32_t c) {
        const int i = cornerOf(corners[s], c);
        const std::uint32_t k = copyOf[3 * s + std::uint32_t(i)];
        return FormPair{Form{{2 * k, 1.0}}, Form{{2 * k + 1, 1.0}}};
    };
    // A corner's (u, v), or the centroid's for kNoIndex.
    const auto pointForms = [&](std::uint32_t s, std::uint32_t c) {
        if (c != kNoIndex) return uvForms(s, c);
        FormPair p;
        for (std::uint32_t k : corners[s]) {
            const FormPair q = uvForms(s, k);
            addScaled(p.u, q.u, 1.0 / 3);
            addScaled(p.v, q.v, 1.0 / 3);
        }
        return p;
    };
    const auto tForms = [&](std::uint32_t l) {
        const std::uint32_t j = 2 * copies + 2 * cutSlot[l];
        return FormPair{Form{{j, 1.0}}, Form{{j + 1, 1.0}}};
    };

    // === Constraint rows: gauge, transitions, node connections
    std::vector<Form> rows;
    for (std::uint32_t root : componentRoot) {
        const std::uint32_t k = copyOf[3 * root];
        rows.push_back(Form{{2 * k, 1.0}});
        rows.push_back(Form{{2 * k + 1, 1.0}});
    }
    for (std::uint32_t l = 0; l < L; ++l) {
        if (!cut[l]) continue;
        const DomainLink& k = d.link(l);
        for (std::uint32_t c : edgeCells[l]) {
            const FormPair xa = rotated(uvForms(k.a, c), out.transitionTurns[l]);
            const FormPair xb = uvForms(k.b, c), t = tForms(l);
            Form ru = xb.u, rv = xb.v;
            addScaled(ru, xa.u, -1);
            addScaled(ru, t.u, -1);
            addScaled(rv, xa.v, -1);
            addScaled(rv, t.v, -1);
            rows.push_back(std::move(ru));
            rows.push_back(std::move(rv));
        }
    }

    // Boundary edges as iso-lines (surfaces with boundary): the edge runs along ∇u's or ∇v's
    // direction of its face's combed chart, so the other parameter is constant along it. Rows
    // of consecutive edges chain through the corners they share (or the transitions between
    // their faces), so a stretch of boundary between two turns of the field is one iso-line.
    if (opts.alignBoundary) {
        const double tol = opts.boundaryToleranceDeg * M_PI / 180;
        for (std::uint32_t s = 0; s < S; ++s) {
            const auto links = d.sampleLinks(s);
            for (int i = 0; i < 3; ++i) {
                const std::uint32_t c0 = corners[s][std::size_t(i)], c1 = corners[s][std::size_t((i + 1) % 3)];
                bool inner = false;
                for (std::uint32_t l : links) {
                    const auto& e = edgeCells[l];
                    inner = inner || (e[0] == c0 && e[1] == c1) || (e[0] == c1 && e[1] == c0);
                }
                if (inner) continue;
                const TangentFrame& fr = d.frame(s);
                const detail::V3 t = detail::sub(d.cell(c1).position, d.cell(c0).position);
                const double along = std::atan2(detail::dot(t, fr.e2), detail::dot(t, fr.e1));
                const double delta = along - out.chartAngle[s];
                const double k = std::round(delta / kQuarter);
                if (!(std::abs(delta - k * kQuarter) <= tol)) {
                    ++out.unalignedBoundaryEdges;
                    continue;
                }
                // Along ±∇u (an even number of quarters): v is constant; along ±∇v: u is.
                const bool isoV = (long(k) % 2) == 0;
                const FormPair x0 = uvForms(s, c0), x1 = uvForms(s, c1);
                Form row = isoV ? x1.v : x1.u;
                addScaled(row, isoV ? x0.v : x0.u, -1);
                rows.push_back(std::move(row));
                ++out.boundaryConstraints;
            }
        }
    }

    // Composite transition along a face chain: x ↦ R(k·π/2) x + (tu, tv).
    struct Affine {
        int k = 0;
        FormPair t;
    };
    const auto cross = [&](Affine& m, std::uint32_t l, std::uint32_t from) {
        if (!cut[l]) return;
        const int q = out.transitionTurns[l];
        const FormPair t = tForms(l);
        if (d.link(l).a == from) {
            m.k += q;
            m.t = rotated(m.t, q);
            addScaled(m.t.u, t.u, 1);
            addScaled(m.t.v, t.v, 1);
        } else {
            addScaled(m.t.u, t.u, -1);
            addScaled(m.t.v, t.v, -1);
            m.k -= q;
            m.t = rotated(m.t, -q);
        }
    };
    std::vector<Form> nodeRows, lengthRows, spacingRows;
    out.constraintSign.clear();
    for (std::size_t ci = 0; ci < constraints.size(); ++ci) {
        const IsoLineConstraint& con = constraints[ci];
        const std::string where = "aligned parameterisation: constraint " + std::to_string(ci) + ": ";
        if (con.faceChain.empty() || con.label < 0 || con.label > 1 || con.labelAt >= con.faceChain.size())
            throw InputError("", where + "empty face chain, label other than 0/1 or label sample outside the chain");
        for (std::uint32_t s : con.faceChain)
            if (s >= S) throw InputError("", where + "sample " + std::to_string(s) + " out of range");
        const auto endOk = [&](std::uint32_t cell, std::uint32_t s) {
            return cell == kNoIndex || (cell < C && cornerOf(corners[s], cell) >= 0);
        };
        if (!endOk(con.startCell, con.faceChain.front()) || !endOk(con.endCell, con.faceChain.back()))
            throw InputError("", where + "the end cells are not corners of the end samples");
        Affine m;
        int turnsAtLabel = 0;
        for (std::size_t i = 0; i + 1 < con.faceChain.size(); ++i) {
            if (i == con.labelAt) turnsAtLabel = m.k;
            const std::uint32_t f = con.faceChain[i], g = con.faceChain[i + 1];
            if (f == g) continue;
            const std::uint32_t l = d.linkBetween(f, g);
            if (l != kNoIndex) {
                cross(m, l, f);
                continue;
            }
            // A vertex contact: turn round the shared vertex the shorter way.
            std::uint32_t shared = kNoIndex;
            for (std::uint32_t c : corners[f])
                if (cornerOf(corners[g], c) >= 0) shared = c;
            if (shared == kNoIndex)
                throw InputError("", where + "samples " + std::to_string(f) + " and " + std::to_string(g) +
                                         " are not adjacent");
            const std::vector<CellStep>& cyc = d.cell(shared).cycle;
            const auto from = [&](const CellStep& st) { return st.forward ? d.link(st.link).a : d.link(st.link).b; };
            const auto to = [&](const CellStep& st) { return st.forward ? d.link(st.link).b : d.link(st.link).a; };
            const std::size_t n = cyc.size();
            std::size_t fi = n, gi = n;
            for (std::size_t j = 0; j < n; ++j) {
                if (from(cyc[j]) == f) fi = j;
                if (from(cyc[j]) == g) gi = j;
            }
            if (fi == n || gi == n) {
                // Open rings (boundary cells) list samples by the links' starts; the last one
                // only appears as an end.
                for (std::size_t j = 0; j < n; ++j) {
                    if (to(cyc[j]) == f && fi == n) fi = j + 1;
                    if (to(cyc[j]) == g && gi == n) gi = j + 1;
                }
            }
            if (fi > n || gi > n) throw InputError("", where + "vertex contact outside the ring");
            const bool closed = !d.cell(shared).boundary;
            const std::size_t fwd = closed ? (gi + n - fi) % n : (gi >= fi ? gi - fi : n + 1);
            const std::size_t bwd = closed ? (fi + n - gi) % n : (fi >= gi ? fi - gi : n + 1);
            if (fwd <= bwd)
                for (std::size_t j = 0; j < fwd; ++j) {
                    const CellStep& st = cyc[(fi + j) % n];
                    cross(m, st.link, from(st));
                }
            else
                for (std::size_t j = 0; j < bwd; ++j) {
                    const CellStep& st = cyc[(fi + n - 1 - j) % n];
                    cross(m, st.link, to(st));
                }
        }
        if (con.labelAt + 1 == con.faceChain.size()) turnsAtLabel = m.k;
        // An odd number of quarter turns between the label's chart and the last one swaps u, v.
        // The label names a direction of theta; the combed chart there is turns[] further.
        const int label = (con.label + turns[con.faceChain[con.labelAt]] + (m.k - turnsAtLabel)) & 1;
        const FormPair x0 = rotated(pointForms(con.faceChain.front(), con.startCell), m.k);
        const FormPair x1 = pointForms(con.faceChain.back(), con.endCell);
        for (int comp : {label, 1 - label}) {
            Form row = comp == 0 ? x1.u : x1.v;
            addScaled(row, comp == 0 ? x0.u : x0.v, -1);
            addScaled(row, comp == 0 ? m.t.u : m.t.v, -1);
            (comp == label ? nodeRows : lengthRows).push_back(std::move(row));
        }
        // The direction in the last chart: theta's quarter turns less the comb's, then the
        // chain's transitions after the label's sample.
        int sign = 0;
        if (con.direction >= 0) {
            const Vec2 dir = detail::rotQuarter({1, 0}, con.direction - turns[con.faceChain[con.labelAt]] + (m.k - turnsAtLabel));
            sign = int(std::lround(dir[std::size_t(1 - label)]));
        }
        out.constraintSign.push_back(sign);
        if (spaced && std::isfinite(con.spacing) && sign != 0) {
            Form row = lengthRows.back();
            row.emplace_back(one, -sign * con.spacing);
            spacingRows.push_back(std::move(row));
        }
    }
    if (opts.enforceConstraints) rows.insert(rows.end(), nodeRows.begin(), nodeRows.end());
    rows.insert(rows.end(), spacingRows.begin(), spacingRows.end());

    // === Eliminate
    Eliminator elim(nVars, one);
    for (const Form& r : rows)
        if (!elim.add(r)) ++out.redundantConstraints;
    out.unknowns = nVars;
    out.constraints = rows.size();
    std::vector<std::uint32_t> column(nVars, kNoIndex);
    std::uint32_t F = 0;
    for (std::uint32_t i = 0; i < nVars; ++i)
        if (!elim.eliminated(i)) column[i] = F++;
    out.freeUnknowns = F;

    // === Energy (6.1) on the corner unknowns (per-face weights for stiffening), reduced to the free ones
    std::vector<FlatTriangle> flat(S);
    for (std::uint32_t s = 0; s < S; ++s) flat[s] = flatten(d, s);
    const auto expand = [&](std::uint32_t var, auto&& emit) {
        if (!elim.eliminated(var)) emit(column[var], 1.0);
        else
            for (const auto& t : elim.expression(var)) emit(column[t.first], t.second);
    };
    std::vector<Eigen::Triplet<double>> mT;
    for (std::uint32_t i = 0; i < 2 * copies; ++i)
        expand(i, [&](std::uint32_t col, double c) { mT.emplace_back(i, col, c); });
    Eigen::SparseMatrix<double> M(Eigen::Index(2 * copies), Eigen::Index(F));
    M.setFromTriplets(mT.begin(), mT.end());
    Eigen::SparseMatrix<double> Hr;
    Eigen::VectorXd gr;
    const auto assemble = [&](const std::vector<double>& weight) {
        std::vector<Eigen::Triplet<double>> hT;
        Eigen::VectorXd g = Eigen::VectorXd::Zero(Eigen::Index(2 * copies));
        for (std::uint32_t s = 0; s < S; ++s) {
            const FlatTriangle& t = flat[s];
            if (t.area <= 0) continue;
            const double w = t.area * weight[s];
            const double len = targetLength(s), phi = out.chartAngle[s];
            const Vec2 U{len * std::cos(phi), len * std::sin(phi)};
            const Vec2 V{-U[1], U[0]};
            // The anisotropic norm weights the parts across U (for ∇u) and across V (for ∇v);
            // the plain norm keeps the isotropic form.
            const double aniso = opts.anisotropy;
            const Vec2 a{std::cos(phi), std::sin(phi)}, b{-a[1], a[0]}; // unit U and V
            for (int i = 0; i < 3; ++i) {
                const std::uint32_t ki = copyOf[3 * s + std::uint32_t(i)];
                g(2 * ki) += w * (t.grad[i][0] * U[0] + t.grad[i][1] * U[1]);
                g(2 * ki + 1) += w * (t.grad[i][0] * V[0] + t.grad[i][1] * V[1]);
                const double ia = t.grad[i][0] * a[0] + t.grad[i][1] * a[1];
                const double ib = t.grad[i][0] * b[0] + t.grad[i][1] * b[1];
                for (int j = 0; j < 3; ++j) {
                    const std::uint32_t kj = copyOf[3 * s + std::uint32_t(j)];
                    if (aniso == 1) {
                        const double h = w * (t.grad[i][0] * t.grad[j][0] + t.grad[i][1] * t.grad[j][1]);
                        hT.emplace_back(2 * ki, 2 * kj, h);
                        hT.emplace_back(2 * ki + 1, 2 * kj + 1, h);
                        continue;
                    }
                    const double ja = t.grad[j][0] * a[0] + t.grad[j][1] * a[1];
                    const double jb = t.grad[j][0] * b[0] + t.grad[j][1] * b[1];
                    hT.emplace_back(2 * ki, 2 * kj, w * (ia * ja + aniso * ib * jb));
                    hT.emplace_back(2 * ki + 1, 2 * kj + 1, w * (ib * jb + aniso * ia * ja));
                }
            }
        }
        Eigen::SparseMatrix<double> H(Eigen::Index(2 * copies), Eigen::Index(2 * copies));
        H.setFromTriplets(hT.begin(), hT.end());
        Hr = M.transpose() * H * M;
        // Every column keeps a diagonal entry (zero where no energy term sees it: a translation,
        // the constant of node-spacing rows), so the solver can hold it fixed in the same pattern.
        Eigen::SparseMatrix<double> zero(Hr.rows(), Hr.cols());
        zero.setIdentity();
        zero *= 0.0;
        Hr += zero;
        gr = M.transpose() * g;
    };
    std::vector<double> weight(S, 1.0);
    assemble(weight);
    std::vector<double> fixedValue(F, std::numeric_limits<double>::quiet_NaN());
    {
        // Free translations that no energy term sees (their rows were all redundant) are pinned.
        Eigen::VectorXd diag = Hr.diagonal();
        for (std::uint32_t i = 0; i < F; ++i)
            if (!(diag(i) > 1e-14)) fixedValue[i] = 0;
        if (spaced) fixedValue[column[one]] = 1;
    }
    detail::GreedyRoundingOptions ro;
    Eigen::VectorXd y =
        F ? detail::solveGreedyMixedInteger(Hr, gr, std::vector<char>(F, 0), fixedValue, ro) : Eigen::VectorXd();

    // === Read back
    std::vector<double> x(nVars, 0);
    std::vector<char> folded(S, 0);
    std::vector<std::vector<std::uint32_t>> cellFaces(C);
    for (std::uint32_t s = 0; s < S; ++s)
        for (std::uint32_t c : corners[s]) cellFaces[c].push_back(s);
    // Cone defects: inner vertices round which the map turns by another angle than the field's
    // cone, (4 − index) quarter turns, although none of their faces folds — a branch point, or
    // a singular vertex whose faces were flattened into a smaller cone (joint.off: a valence-5
    // node in a cone of one quarter turn, slivers round it). det > 0 does not see them.
    const auto countConeDefects = [&] {
        std::size_t n = 0;
        for (std::uint32_t c = 0; c < C; ++c) {
            if (d.cell(c).boundary || cellFaces[c].empty()) continue;
            double sum = 0;
            bool anyFolded = false;
            for (std::uint32_t f : cellFaces[c]) {
                anyFolded = anyFolded || folded[f];
                const int i = cornerOf(corners[f], c);
                const auto& uv = out.cornerUV[f];
                const Vec2 &p = uv[std::size_t(i)], &a = uv[std::size_t((i + 1) % 3)], &b = uv[std::size_t((i + 2) % 3)];
                const double ax = a[0] - p[0], ay = a[1] - p[1], bx = b[0] - p[0], by = b[1] - p[1];
                sum += std::atan2(ax * by - ay * bx, ax * bx + ay * by);
            }
            n += !anyFolded && std::abs(sum - (4 - index[c]) * kQuarter) > kQuarter / 2;
        }
        return n;
    };
    const auto readBack = [&](const Eigen::VectorXd& sol) {
        for (std::uint32_t i = 0; i < nVars; ++i) {
            double v = 0;
            expand(i, [&](std::uint32_t col, double c) { v += c * sol(col); });
            x[i] = v;
        }
        out.maxConstraintResidual = 0;
        for (std::size_t r = 0; r < rows.size(); ++r) {
            double v = 0;
            for (const auto& t : rows[r]) v += t.second * x[t.first];
            out.maxConstraintResidual = std::max(out.maxConstraintResidual, std::abs(v));
        }
        const auto evaluate = [&](const Form& f) {
            double v = 0;
            for (const auto& t : f) v += t.second * x[t.first];
            return v;
        };
        out.constraintDelta.clear();
        for (std::size_t r = 0; r < nodeRows.size(); ++r)
            out.constraintDelta.push_back({evaluate(nodeRows[r]), evaluate(lengthRows[r])});
        out.cornerUV.resize(S);
        out.translation.assign(L, Vec2{0, 0});
        for (std::uint32_t l = 0; l < L; ++l)
            if (cut[l]) {
                const std::uint32_t j = 2 * copies + 2 * cutSlot[l];
                out.translation[l] = {x[j], x[j + 1]};
            }
        out.energy = 0;
        out.folds = 0;
        for (std::uint32_t s = 0; s < S; ++s) {
            const FlatTriangle& t = flat[s];
            Vec2 gu{0, 0}, gv{0, 0};
            for (int i = 0; i < 3; ++i) {
                const std::uint32_t k = copyOf[3 * s + std::uint32_t(i)];
                out.cornerUV[s][i] = {x[2 * k], x[2 * k + 1]};
                for (int a = 0; a < 2; ++a) {
                    gu[a] += x[2 * k] * t.grad[i][a];
                    gv[a] += x[2 * k + 1] * t.grad[i][a];
                }
            }
            const auto& uv = out.cornerUV[s];
            folded[s] = !(doubleSignedArea(uv[0], uv[1], uv[2]) > 0);
            out.folds += folded[s];
            if (t.area <= 0) continue;
            out.energy += t.area * targetResidual(s, gu, gv);
        }
        out.coneDefects = countConeDefects();
    };
    readBack(y);
    out.foldsWithoutOrientationConstraints = out.folds;

    // det [∇u; ∇v] of sample s as four linear forms in the free unknowns: ∇u = (a, b), ∇v = (c, d)
    // in the face frame.
    const auto orientation = [&](std::uint32_t s) {
        Form f[4];
        for (int i = 0; i < 3; ++i) {
            const std::uint32_t k = copyOf[3 * s + std::uint32_t(i)];
            const Vec2& gi = flat[s].grad[i];
            for (int j = 0; j < 4; ++j)
                expand(2 * k + std::uint32_t(j / 2), [&](std::uint32_t col, double v) { f[j].emplace_back(col, v * gi[j % 2]); });
        }
        for (Form& g : f) normalise(g);
        return geodesy::detail::QuadraticProgram::Determinant{f[0], f[1], f[2], f[3], 0.0};
    };
    const auto countForcedFolds = [&] {
        out.forcedFolds = 0;
        for (std::uint32_t s = 0; s < S; ++s)
            if (folded[s] && !geodesy::detail::determinantCanBePositive(orientation(s))) ++out.forcedFolds;
    };
    if (opts.foldFree) countForcedFolds();

    // === Fold-free last solve: orientation constraints on folded faces and their rings
    if (opts.foldFree && out.folds > 0 && F > 0) {
        std::vector<char> constrained(S, 0);
        // Many folds mean a map far from injective (e.g. a layout too coarse for its mesh):
        // the constrained solve would be slow and seldom feasible, so only stiffening runs.
        const bool tryConstrained = double(out.folds) <= opts.foldFreeMaxFraction * double(S);
        double weightGrowth = 1;
        int rings = opts.foldFreeRings, roundLimit = opts.foldFreeRounds;
        for (int round = 0; tryConstrained && round < roundLimit && out.folds > 0; ++round) {
            for (std::uint32_t s = 0; s < S; ++s)
                if (folded[s])
                    for (std::uint32_t c : corners[s])
                        for (std::uint32_t f : cellFaces[c]) constrained[f] = 1;
            geodesy::detail::QuadraticProgram qp;
            qp.variables = F;
            for (int k = 0; k < Hr.outerSize(); ++k)
                for (Eigen::SparseMatrix<double>::InnerIterator it(Hr, k); it; ++it)
                    if (it.row() >= it.col())
                        qp.q.push_back({std::uint32_t(it.row()), std::uint32_t(it.col()), 2 * it.value()});
            qp.c.resize(F);
            for (std::uint32_t i = 0; i < F; ++i) qp.c[i] = -2 * gr(i);
            // Only the unknowns near the constrained faces move (the others are held at the
            // current solution): the program stays small on big meshes.
            std::vector<char> nearFace = constrained;
            for (int grow = 0; grow < rings; ++grow) {
                std::vector<char> next = nearFace;
                for (std::uint32_t s = 0; s < S; ++s)
                    if (nearFace[s])
                        for (std::uint32_t c : corners[s])
                            for (std::uint32_t f : cellFaces[c]) next[f] = 1;
                nearFace.swap(next);
            }
            std::vector<char> active(F, 0);
            for (std::uint32_t s = 0; s < S; ++s)
                if (nearFace[s])
                    for (int i = 0; i < 3; ++i)
                        for (std::uint32_t comp = 0; comp < 2; ++comp)
                            expand(2 * copyOf[3 * s + std::uint32_t(i)] + comp,
                                   [&](std::uint32_t col, double) { active[col] = 1; });
            qp.xl.assign(F, -2e19);
            qp.xu.assign(F, 2e19);
            for (std::uint32_t i = 0; i < F; ++i) {
                if (!std::isnan(fixedValue[i])) qp.xl[i] = qp.xu[i] = fixedValue[i];
                else if (!active[i]) qp.xl[i] = qp.xu[i] = y(i);
            }
            qp.start.assign(y.data(), y.data() + F);
            for (std::uint32_t s = 0; s < S; ++s) {
                if (!constrained[s] || flat[s].area <= 0) continue;
                // Kept where no map can meet it (forcedFolds): its slack then pulls det up to
                // 0, a collapsed face rather than a fold (dropping those made fandisk fold more,
                // 28 -> 41).
                geodesy::detail::QuadraticProgram::Determinant det = orientation(s);
                const double eps = opts.foldFreeMinStretch * targetLength(s);
                det.lower = eps * eps;
                qp.determinants.push_back(std::move(det));
            }
            if (opts.foldFreeSlackWeight > 0) {
                // Elastic constraints: where they cannot all hold (or Ipopt cannot find a point
                // where they do) the solve still ends in a map with fewer folds.
                double area = 0;
                std::size_t n = 0;
                for (std::uint32_t s = 0; s < S; ++s)
                    if (constrained[s] && flat[s].area > 0) area += flat[s].area, ++n;
                const double w = weightGrowth * opts.foldFreeSlackWeight * area / double(std::max<std::size_t>(n, 1));
                for (auto& det : qp.determinants) det.slackWeight = w;
            }
            // Ipopt's iterates are watched: the one with the fewest folds is kept, and the solve
            // ends once foldFreePatience iterations have not improved on it (the first iterates
            // may fold more than the start: the interior point method moves off it first).
            const auto foldsOf = [&](const double* z) {
                const Eigen::VectorXd full = M * Eigen::Map<const Eigen::VectorXd>(z, Eigen::Index(F));
                std::size_t n = 0;
                const auto corner = [&](std::uint32_t s, int i) {
                    const std::uint32_t k = copyOf[3 * s + std::uint32_t(i)];
                    return Vec2{full(2 * k), full(2 * k + 1)};
                };
                for (std::uint32_t s = 0; s < S; ++s) n += !(doubleSignedArea(corner(s, 0), corner(s, 1), corner(s, 2)) > 0);
                return n;
            };
            std::size_t bestFolds = std::numeric_limits<std::size_t>::max();
            int bestIteration = 0;
            std::vector<double> bestX;
            const auto monitor = [&](int iteration, const double* z) {
                const std::size_t n = foldsOf(z);
                if (n < bestFolds) {
                    bestFolds = n;
                    bestIteration = iteration;
                    bestX.assign(z, z + F);
                }
                return iteration - bestIteration < opts.foldFreePatience;
            };
            const geodesy::detail::QuadraticProgramResult res =
                geodesy::detail::solveQuadraticProgram(qp, opts.foldFreeMaxIterations, 1e-9, monitor);
            ++out.foldFreeSolves;
            out.foldFreeIterations += res.iterations;
            out.orientationConstrainedFaces = std::size_t(std::count(constrained.begin(), constrained.end(), 1));
            // The last iterate unless an earlier one folds less; a round that removes no fold is
            // repeated with a higher penalty, or ends the constrained solves (stiffening follows).
            if (res.x.size() == F && foldsOf(res.x.data()) <= bestFolds) bestX = res.x;
            if (bestX.size() != F) break;
            const Eigen::VectorXd candidate = Eigen::Map<const Eigen::VectorXd>(bestX.data(), Eigen::Index(F));
            const std::vector<char> before = folded;
            const AlignedParam keep = out;
            readBack(candidate);
            if (out.folds >= keep.folds) {
                out = keep;
                folded = before;
                // A penalty below the constraints' multipliers leaves slacks (folds) at the
                // optimum: the next round raises it (bunny_libigl 72 -> 20 folds, 3holes 3 -> 0).
                if (opts.foldFreeSlackWeight > 0 && weightGrowth * opts.foldFreeWeightGrowth <= opts.foldFreeMaxWeightGrowth) {
                    weightGrowth *= opts.foldFreeWeightGrowth;
                    continue;
                }
                // Stuck with the near unknowns only: once, free a wider neighbourhood and start
                // the penalties again from the best map so far (it is kept unless a round folds
                // less, so this never adds folds).
                if (opts.foldFreeWideRings > rings) {
                    rings = opts.foldFreeWideRings;
                    weightGrowth = 1;
                    roundLimit = std::max(roundLimit, round + 1 + opts.foldFreeWideRounds);
                    ++out.foldFreeWidenings;
                    continue;
                }
                break;
            }
            y = candidate;
        }
        // Where the constrained solve fails (constraints that cannot all hold) or leaves folds:
        // stiffening [BZK09], doubling the weight of folded faces and their rings per round.
        std::vector<char> ring(S, 0);
        AlignedParam best = out; // stiffening does not fold less every round: keep the best map
        for (int round = 0; round < opts.stiffeningRounds && out.folds > 0; ++round) {
            for (std::uint32_t s = 0; s < S; ++s)
                if (folded[s])
                    for (std::uint32_t c : corners[s])
                        for (std::uint32_t f : cellFaces[c]) ring[f] = 1;
            for (std::uint32_t s = 0; s < S; ++s)
                if (ring[s]) weight[s] = std::min(weight[s] * 2, 1e6), ring[s] = 0;
            assemble(weight);
            y = detail::solveGreedyMixedInteger(Hr, gr, std::vector<char>(F, 0), fixedValue, ro);
            readBack(y);
            ++out.stiffeningSolves;
            if (out.folds < best.folds) best = out;
        }
        const int solves = out.stiffeningSolves;
        if (best.folds < out.folds) out = std::move(best);
        out.stiffeningSolves = solves;
        for (std::uint32_t s = 0; s < S; ++s) {
            const auto& uv = out.cornerUV[s];
            folded[s] = !(doubleSignedArea(uv[0], uv[1], uv[2]) > 0);
        }
        countForcedFolds();
    }
    return out;
}

constexpr double kCollapsedRatio = 1e-3; // σ2/σ1 below this: a collapsed face (ParamQuality::collapsed)

ParamQuality measureParamQuality(const TriangleMeshDomain& d, const AlignedParam& param,
                                 const std::vector<double>& kMax, const std::vector<double>& kMin,
                                 const std::vector<double>& maxAngle)
{
    ParamQuality q;
    const std::size_t S = d.sampleCount();
    const bool curv = kMax.size() == S && kMin.size() == S && maxAngle.size() == S;
    double area = 0, confArea = 0, conf = 0, angle = 0, angleW = 0, planar = 0;
    for (std::uint32_t s = 0; s < S; ++s) {
        const FlatTriangle t = flatten(d, s);
        const auto& uv = param.cornerUV[s];
        const bool folded = !(doubleSignedArea(uv[0], uv[1], uv[2]) > 0);
        if (folded) ++q.folds;
        if (t.area <= 0) continue;
        Vec2 gu{0, 0}, gv{0, 0};
        for (int i = 0; i < 3; ++i)
            for (int a = 0; a < 2; ++a) {
                gu[a] += uv[i][0] * t.grad[i][a];
                gv[a] += uv[i][1] * t.grad[i][a];
            }
        area += t.area;
        if (folded) continue; // folded faces are counted, not measured
        confArea += t.area;
        // Singular values of the 2×2 Jacobian [∇u; ∇v].
        const double a = gu[0], b = gu[1], c = gv[0], e = gv[1];
        const double fro = a * a + b * b + c * c + e * e, det = std::abs(a * e - b * c);
        const double disc = std::sqrt(std::max(0.0, fro * fro - 4 * det * det));
        // σ2 = det/σ1 keeps small singular values accurate where fro − disc cancels.
        const double s1 = std::sqrt(0.5 * (fro + disc)), s2 = s1 > 0 ? det / s1 : 0;
        if (s2 > kCollapsedRatio * s1) {
            conf += t.area * (s1 / s2 + s2 / s1);
        } else { // flattened to a sliver: one such face would decide the mean
            ++q.collapsed;
            confArea -= t.area;
        }
        if (!curv) continue;
        const double m = maxAngle[s];
        const auto deviation = [m](const Vec2& gr) {
            const double ang = std::atan2(gr[1], gr[0]) - m;
            return std::abs(ang - kQuarter * std::round(ang / kQuarter));
        };
        const double w = (kMax[s] - kMin[s]) * (kMax[s] - kMin[s]) * t.area;
        angle += w * 0.5 * (deviation(gu) + deviation(gv));
        angleW += w;
        const double nu = std::hypot(gu[0], gu[1]), nv = std::hypot(gv[0], gv[1]);
        if (nu > 0 && nv > 0) {
            const Vec2 d1{std::cos(m), std::sin(m)}, d2{-d1[1], d1[0]};
            const Vec2 x{gu[0] / nu, gu[1] / nu}, y{gv[0] / nv, gv[1] / nv};
            const double ii = kMax[s] * (x[0] * d1[0] + x[1] * d1[1]) * (y[0] * d1[0] + y[1] * d1[1]) +
                              kMin[s] * (x[0] * d2[0] + x[1] * d2[1]) * (y[0] * d2[0] + y[1] * d2[1]);
            planar += t.area * std::abs(ii);
        }
    }
    q.conformal = confArea > 0 ? conf / confArea : 0;
    q.angleDeg = curv && angleW > 0 ? angle / angleW * 180 / M_PI : std::numeric_limits<double>::quiet_NaN();
    q.planar = curv && area > 0 ? planar / std::sqrt(area) : std::numeric_limits<double>::quiet_NaN();
    return q;
}

} // namespace quadcrust::layout
