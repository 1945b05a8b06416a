// SPDX-License-Identifier: MPL-2.0
/// @file surface_domain.cpp
/// @brief Domain-independent parts of SurfaceDomain: crease queries and the default geodesic
/// hook (Dijkstra over the cell graph).
#include "layout/surface_domain.h"

#include "layout/detail/vec.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>
#include <utility>

namespace quadcrust::layout {

double wrapAngle(double a)
{
    a = std::remainder(a, 2 * M_PI);
    if (a <= -M_PI) a += 2 * M_PI;
    return a;
}

double angleInFrame(const TangentFrame& f, const Vec3& v)
{
    return std::atan2(detail::dot(v, f.e2), detail::dot(v, f.e1));
}

Vec3 directionInFrame(const TangentFrame& f, double theta)
{
    const double c = std::cos(theta), s = std::sin(theta);
    return {c * f.e1[0] + s * f.e2[0], c * f.e1[1] + s * f.e2[1], c * f.e1[2] + s * f.e2[2]};
}

double SurfaceDomain::dihedralAngle(std::uint32_t l) const
{
    const DomainLink& k = link(l);
    const Vec3& na = frame(k.a).normal;
    const Vec3& nb = frame(k.b).normal;
    return std::atan2(detail::norm(detail::cross(na, nb)), detail::dot(na, nb));
}

Vec3 SurfaceDomain::creaseDirection(std::uint32_t l) const
{
    const DomainLink& k = link(l);
    const Vec3 c = detail::cross(frame(k.a).normal, frame(k.b).normal);
    const double n = detail::norm(c);
    return n > 1e-12 ? detail::scale(c, 1 / n) : Vec3{0, 0, 0};
}

namespace {

/// Dijkstra over cells; cells are adjacent when a link has both of them. Returns distances
/// and, per cell, the link step that reached it (for path extraction).
void cellDijkstra(const SurfaceDomain& d, const std::vector<std::uint32_t>& sources, std::uint32_t stopAt,
                  const std::function<bool(std::uint32_t)>& allowLink, std::vector<double>& dist,
                  std::vector<CellStep>& via)
{
    const std::size_t nc = d.cellCount();
    dist.assign(nc, std::numeric_limits<double>::infinity());
    via.assign(nc, CellStep{});
    // Cell adjacency in CSR form, built once per query: cheap compared to the stages using it.
    std::vector<std::uint32_t> offs(nc + 1, 0);
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const auto& c = d.link(l).cells;
        if (c[0] == kNoIndex || c[1] == kNoIndex || (allowLink && !allowLink(l))) continue;
        ++offs[c[0] + 1];
        ++offs[c[1] + 1];
    }
    for (std::size_t i = 0; i < nc; ++i) offs[i + 1] += offs[i];
    std::vector<CellStep> adj(offs[nc]);
    std::vector<std::uint32_t> fill(offs.begin(), offs.end() - 1);
    for (std::uint32_t l = 0; l < d.linkCount(); ++l) {
        const auto& c = d.link(l).cells;
        if (c[0] == kNoIndex || c[1] == kNoIndex || (allowLink && !allowLink(l))) continue;
        adj[fill[c[0]]++] = CellStep{l, true};
        adj[fill[c[1]]++] = CellStep{l, false};
    }
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
    for (std::uint32_t s : sources)
        if (s < nc) {
            dist[s] = 0;
            heap.push({0.0, s});
        }
    while (!heap.empty()) {
        const auto [du, u] = heap.top();
        heap.pop();
        if (du > dist[u]) continue;
        if (u == stopAt) return;
        for (std::uint32_t k = offs[u]; k < offs[u + 1]; ++k) {
            const auto& c = d.link(adj[k].link).cells;
            const std::uint32_t v = adj[k].forward ? c[1] : c[0];
            const double dv = du + detail::norm(detail::sub(d.cell(v).position, d.cell(u).position));
            if (dv < dist[v]) {
                dist[v] = dv;
                via[v] = adj[k];
                heap.push({dv, v});
            }
        }
    }
}

} // namespace

std::vector<double> SurfaceDomain::cellDistances(const std::vector<std::uint32_t>& sources) const
{
    std::vector<double> dist;
    std::vector<CellStep> via;
    cellDijkstra(*this, sources, kNoIndex, {}, dist, via);
    return dist;
}

std::vector<CellStep> SurfaceDomain::cellPath(std::uint32_t from, std::uint32_t to,
                                              const std::function<bool(std::uint32_t)>& allowLink) const
{
    if (from == to || from >= cellCount() || to >= cellCount()) return {};
    std::vector<double> dist;
    std::vector<CellStep> via;
    cellDijkstra(*this, {from}, to, allowLink, dist, via);
    if (!std::isfinite(dist[to])) return {};
    std::vector<CellStep> path;
    for (std::uint32_t c = to; c != from;) {
        const CellStep st = via[c];
        path.push_back(st);
        const auto& cells = link(st.link).cells;
        c = st.forward ? cells[0] : cells[1];
    }
    std::reverse(path.begin(), path.end());
    return path;
}

} // namespace quadcrust::layout
