// SPDX-License-Identifier: MPL-2.0
/// @file sizing_field.cpp
/// @brief Curl-reducing sizing field (see the header).
#include "layout/sizing_field.h"

#include "io/errors.h"
#include "layout/cross_field.h"
#include "layout/detail/greedy_mixed_integer.h"
#include "layout/detail/vec.h"
#include "layout/triangle_mesh_domain.h"

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <algorithm>
#include <cmath>
#include <string>

namespace quadcrust::layout {

std::vector<double> curlReducingSizing(const TriangleMeshDomain& d, const CrossField& field,
                                       const SizingFieldOptions& opts)
{
    using detail::V3;
    const std::size_t S = d.sampleCount(), L = d.linkCount(), C = d.cellCount();
    if (field.theta.size() != S || field.periodJump.size() != L)
        throw InputError("", "sizing field: the cross field does not belong to this mesh");
    if (!(opts.maxFactor >= 1))
        throw InputError("", "sizing field: the largest factor must be at least 1, got " + std::to_string(opts.maxFactor));

    // === ∇θ per face, in its frame: across each link the field turns by −r (r the smoothness
    // residual, the connection included) over the dual edge from this face's centroid to the
    // neighbour's, unfolded across the shared edge into this face's plane.
    std::vector<Eigen::Matrix2d> normal(S, Eigen::Matrix2d::Zero());
    std::vector<Eigen::Vector2d> rhs(S, Eigen::Vector2d::Zero());
    std::vector<int> links(S, 0);
    for (std::uint32_t l = 0; l < L; ++l) {
        const DomainLink& k = d.link(l);
        const auto ca = d.sampleCells(k.a), cb = d.sampleCells(k.b);
        std::uint32_t shared[2];
        int n = 0;
        for (std::uint32_t c : ca)
            if (n < 2 && std::find(cb.begin(), cb.end(), c) != cb.end()) shared[n++] = c;
        if (n != 2) continue;
        const V3 p = d.cell(shared[0]).position, q = d.cell(shared[1]).position;
        const V3 e = detail::sub(q, p);
        const double el = detail::norm(e);
        if (!(el > 0)) continue;
        const V3 eh = detail::scale(e, 1 / el);
        const V3 m = detail::scale(detail::add(p, q), 0.5);
        const double r = linkResidual(d, field, l);
        for (int side = 0; side < 2; ++side) {
            const std::uint32_t s = side ? k.b : k.a, t = side ? k.a : k.b;
            const TangentFrame &fs = d.frame(s), &ft = d.frame(t);
            // Centroid to edge midpoint in s, then the neighbour's centroid unfolded: its part
            // along the edge kept, its distance from the edge laid out beyond it.
            const V3 toEdge = detail::sub(m, fs.origin);
            V3 out = detail::sub(toEdge, detail::scale(eh, detail::dot(toEdge, eh)));
            const double outLen = detail::norm(out);
            if (!(outLen > 0)) continue;
            out = detail::scale(out, 1 / outLen);
            const V3 beyond = detail::sub(ft.origin, m);
            const double along = detail::dot(beyond, eh);
            const double away = detail::norm(detail::sub(beyond, detail::scale(eh, along)));
            const V3 dual = detail::add(toEdge, detail::add(detail::scale(eh, along), detail::scale(out, away)));
            const Eigen::Vector2d g(detail::dot(dual, fs.e1), detail::dot(dual, fs.e2));
            // Going s → t the angle changes by −r from a to b, by +r from b to a.
            const double change = side ? r : -r;
            normal[s] += g * g.transpose();
            rhs[s] += g * change;
            ++links[s];
        }
    }

    // === P1 Poisson fit of ∇s to J·∇θ: Σ_t A_t |∇s − J∇θ_t|², with a faint pull to 0 (the
    // constant is free; the normalisation below fixes it).
    std::vector<Eigen::Triplet<double>> hT;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(Eigen::Index(C));
    double areaSum = 0;
    for (std::uint32_t s = 0; s < S; ++s) {
        const auto cells = d.sampleCells(s);
        const TangentFrame& f = d.frame(s);
        Eigen::Vector2d p[3];
        for (int i = 0; i < 3; ++i) {
            const V3 x = detail::sub(d.cell(cells[i]).position, f.origin);
            p[i] = {detail::dot(x, f.e1), detail::dot(x, f.e2)};
        }
        const double a2 = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[1] - p[0]).y() * (p[2] - p[0]).x();
        if (!(a2 > 0)) continue;
        const double area = a2 / 2;
        areaSum += area;
        Eigen::Vector2d target = Eigen::Vector2d::Zero();
        if (links[s] >= 2 && std::abs(normal[s].determinant()) > 1e-12 * normal[s].squaredNorm()) {
            const Eigen::Vector2d gradTheta = normal[s].ldlt().solve(rhs[s]);
            target = {-gradTheta.y(), gradTheta.x()}; // J·∇θ
        }
        Eigen::Vector2d grad[3];
        for (int i = 0; i < 3; ++i) {
            const Eigen::Vector2d& a = p[(i + 1) % 3];
            const Eigen::Vector2d& b = p[(i + 2) % 3];
            grad[i] = {-(b.y() - a.y()) / a2, (b.x() - a.x()) / a2};
        }
        for (int i = 0; i < 3; ++i) {
            g(cells[i]) += area * grad[i].dot(target);
            for (int j = 0; j < 3; ++j) hT.emplace_back(cells[i], cells[j], area * grad[i].dot(grad[j]));
        }
    }
    if (!(areaSum > 0)) return std::vector<double>(S, 1.0);
    const double pull = 1e-9;
    for (std::uint32_t c = 0; c < C; ++c) hT.emplace_back(c, c, pull);
    const auto n = Eigen::Index(C);
    Eigen::SparseMatrix<double> H(n, n);
    H.setFromTriplets(hT.begin(), hT.end());
    detail::GreedyRoundingOptions ro;
    const Eigen::VectorXd sol = detail::solveGreedyMixedInteger(H, g, std::vector<char>(C, 0),
                                                                std::vector<double>(C, std::nan("")), ro);

    // === Per face e^s, s the mean of its corners', clamped; then Σ A σ² = Σ A.
    std::vector<double> factor(S, 1.0);
    double mean = 0;
    for (std::uint32_t s = 0; s < S; ++s) {
        const auto cells = d.sampleCells(s);
        mean += d.sampleArea(s) * (sol(cells[0]) + sol(cells[1]) + sol(cells[2])) / 3;
    }
    mean /= areaSum;
    const double cap = std::log(opts.maxFactor);
    double sq = 0, area = 0;
    for (std::uint32_t s = 0; s < S; ++s) {
        const auto cells = d.sampleCells(s);
        const double v = (sol(cells[0]) + sol(cells[1]) + sol(cells[2])) / 3 - mean;
        factor[s] = std::exp(std::clamp(v, -cap, cap));
        sq += d.sampleArea(s) * factor[s] * factor[s];
        area += d.sampleArea(s);
    }
    const double k = sq > 0 ? std::sqrt(area / sq) : 1.0;
    for (double& f : factor) f *= k;
    return factor;
}

} // namespace quadcrust::layout
