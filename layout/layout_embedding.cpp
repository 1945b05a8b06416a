// SPDX-License-Identifier: MPL-2.0
/// @file layout_embedding.cpp
/// @brief Guiding field, arc constraints and the constrained parameterisation of a layout.
#include "layout/layout_embedding.h"

#include "io/errors.h"
#include "layout/covering.h"
#include "layout/detail/vec.h"
#include "layout/dual_loop_layout.h"
#include "layout/quad_extraction.h"
#include "layout/refinement.h"
#include "layout/singularities.h"
#include "layout/triangle_mesh_domain.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <set>
#include <string>
#include <utility>

namespace quadcrust::layout {

namespace {

/// A triangle of a vertex's fan, flattened, with its corners' (u, v) and the guiding direction.
struct FanTriangle {
    Vec2 p[3];
    int at = 0; ///< corner of the moving vertex
    Vec2 uv[3];
    Vec2 U;
    double anisotropy = 1;
};

/// The residual of (6.1) on a fan with u, v and the field held (6.6.1), the moving vertex at @p x
/// (∞ once a triangle flips): what both node-move estimators differentiate.
double fanResidual(const std::vector<FanTriangle>& tris, const Vec2& x)
{
    double e = 0;
    for (const FanTriangle& t : tris) {
        Vec2 p[3] = {t.p[0], t.p[1], t.p[2]};
        p[t.at] = x;
        const double a2 = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
        if (a2 <= 0) return std::numeric_limits<double>::infinity();
        Vec2 gu{0, 0}, gv{0, 0};
        for (int i = 0; i < 3; ++i) {
            const Vec2& q1 = p[(i + 1) % 3];
            const Vec2& q2 = p[(i + 2) % 3];
            const Vec2 g{-(q2[1] - q1[1]) / a2, (q2[0] - q1[0]) / a2};
            for (int k = 0; k < 2; ++k) {
                gu[k] += t.uv[i][0] * g[k];
                gv[k] += t.uv[i][1] * g[k];
            }
        }
        e += 0.5 * a2 * gradientResidual(gu, gv, t.U, t.anisotropy);
    }
    return e;
}

/// A flat chart of a vertex's fan: origin p0, first axis t1 (a given direction projected onto
/// the plane normal to n), second axis n × t1.
struct FanChart {
    layout::detail::V3 p0, t1, t2;
    Vec2 flat(const layout::detail::V3& q) const
    {
        const layout::detail::V3 r = layout::detail::sub(q, p0);
        return Vec2{layout::detail::dot(r, t1), layout::detail::dot(r, t2)};
    }
};

/// The chart at @p p0 with normal @p n (unit) and first axis along @p axis; false if @p axis is
/// (nearly) normal.
bool makeFanChart(const layout::detail::V3& n, const layout::detail::V3& p0, const layout::detail::V3& axis, FanChart& c)
{
    const layout::detail::V3 t1 = layout::detail::sub(axis, layout::detail::scale(n, layout::detail::dot(n, axis)));
    if (layout::detail::norm(t1) <= 1e-12) return false;
    c.p0 = p0;
    c.t1 = layout::detail::normalized(t1);
    c.t2 = layout::detail::cross(n, c.t1);
    return true;
}

/// The faces @p fan round vertex @p v flattened into @p chart, with their corners' (u, v) and the
/// guiding direction at length @p scale; false if a direction is normal to the chart.
bool fanTriangles(const TriangleMeshDomain& d, const AlignedParam& param, std::uint32_t v,
                  const std::vector<std::uint32_t>& fan, const FanChart& chart, double scale,
                  std::vector<FanTriangle>& tris)
{
    tris.clear();
    for (std::uint32_t s : fan) {
        FanTriangle t;
        const auto cells = d.sampleCells(s);
        for (int i = 0; i < 3; ++i) {
            t.p[i] = chart.flat(d.cell(cells[i]).position);
            t.uv[i] = param.cornerUV[s][std::size_t(i)];
            if (cells[i] == v) t.at = i;
        }
        const Vec2 U = chart.flat(layout::detail::add(chart.p0, directionInFrame(d.frame(s), param.chartAngle[s])));
        const double len = std::hypot(U[0], U[1]);
        if (len <= 1e-12) return false;
        const double target = param.targetLength.empty() ? scale : param.targetLength[s];
        t.U = {target * U[0] / len, target * U[1] / len};
        t.anisotropy = param.anisotropy;
        tris.push_back(t);
    }
    return true;
}

} // namespace

namespace detail {

std::uint32_t proposeNodeMove(const TriangleMeshDomain& d, const AlignedParam& param, std::uint32_t v, double damping,
                              double scale, const std::vector<char>& occupied)
{
    using layout::detail::V3;
    const DomainCell& cell = d.cell(v);
    if (cell.boundary || cell.cycle.empty()) return kNoIndex;
    // Tangent plane at the vertex: the common 2D chart of its 1-ring (the thesis uses the
    // geodesic polar map; the orthogonal projection is a simpler chart with the same origin).
    std::vector<std::uint32_t> ring;
    V3 n{0, 0, 0};
    for (const CellStep& st : cell.cycle) {
        const std::uint32_t s = st.forward ? d.link(st.link).a : d.link(st.link).b;
        ring.push_back(s);
        n = layout::detail::add(n, layout::detail::scale(d.frame(s).normal, d.sampleArea(s)));
    }
    if (layout::detail::norm(n) <= 0) return kNoIndex;
    n = layout::detail::normalized(n);
    FanChart chart;
    if (!makeFanChart(n, cell.position, d.frame(ring[0]).e1, chart)) return kNoIndex;
    std::vector<FanTriangle> tris;
    if (!fanTriangles(d, param, v, ring, chart, scale, tris)) return kNoIndex;
    double meanEdge = 0;
    for (const FanTriangle& t : tris)
        for (int i = 0; i < 3; ++i)
            if (i != t.at) meanEdge += std::hypot(t.p[i][0], t.p[i][1]);
    meanEdge /= double(2 * tris.size());
    // Local residual with u, v and the field held (6.6.1), the node's vertex at @p x.
    const auto energy = [&](const Vec2& x) { return fanResidual(tris, x); };
    const double eps = 1e-3 * meanEdge;
    const Vec2 grad{(energy({eps, 0}) - energy({-eps, 0})) / (2 * eps), (energy({0, eps}) - energy({0, -eps})) / (2 * eps)};
    const double g = std::hypot(grad[0], grad[1]);
    if (!std::isfinite(g) || g <= 0) return kNoIndex;
    // Step length α·(2/3)·|d̃| along −d̃ (6.6.2); the node goes to the ring vertex nearest to
    // the target point, or stays.
    const double l = damping * (2.0 / 3.0) * g;
    const Vec2 q{-l * grad[0] / g, -l * grad[1] / g};
    std::uint32_t best = kNoIndex;
    double bestDist = std::hypot(q[0], q[1]);
    for (std::uint32_t s : ring) {
        const auto cells = d.sampleCells(s);
        for (std::uint32_t c : cells) {
            if (c == v || occupied[c] || d.cell(c).boundary) continue;
            const Vec2 p = chart.flat(d.cell(c).position);
            const double dist = std::hypot(p[0] - q[0], p[1] - q[1]);
            if (dist < bestDist - 1e-12 * meanEdge) bestDist = dist, best = c;
        }
    }
    return best;
}

std::uint32_t proposeBoundaryNodeMove(const TriangleMeshDomain& d, const AlignedParam& param, std::uint32_t v,
                                      double damping, double scale, const std::vector<char>& occupied,
                                      const std::vector<std::uint32_t>& allowed)
{
    using layout::detail::V3;
    const DomainCell& cell = d.cell(v);
    if (!cell.boundary || cell.cycle.empty()) return kNoIndex;
    // The fan of faces at the vertex (a half-disc) and its two boundary neighbours: the cells of
    // its faces that share a boundary edge with it (an edge of one face only).
    std::vector<std::uint32_t> fan;
    for (const CellStep& st : cell.cycle)
        for (std::uint32_t s : {d.link(st.link).a, d.link(st.link).b})
            if (std::find(fan.begin(), fan.end(), s) == fan.end()) fan.push_back(s);
    std::vector<std::uint32_t> ends;
    for (std::uint32_t s : fan)
        for (std::uint32_t c : d.sampleCells(s)) {
            if (c == v || !d.cell(c).boundary) continue;
            int faces = 0;
            for (std::uint32_t t : fan) faces += d.sampleHasCell(t, c);
            if (faces == 1 && std::find(ends.begin(), ends.end(), c) == ends.end()) ends.push_back(c);
        }
    if (ends.size() != 2) return kNoIndex;
    V3 n{0, 0, 0};
    for (std::uint32_t s : fan) n = layout::detail::add(n, layout::detail::scale(d.frame(s).normal, d.sampleArea(s)));
    if (layout::detail::norm(n) <= 0) return kNoIndex;
    n = layout::detail::normalized(n);
    // The chart: the boundary direction (from one neighbour to the other) and the inward normal.
    FanChart chart;
    if (!makeFanChart(n, cell.position, layout::detail::sub(d.cell(ends[1]).position, d.cell(ends[0]).position), chart))
        return kNoIndex;
    std::vector<FanTriangle> tris;
    if (!fanTriangles(d, param, v, fan, chart, scale, tris)) return kNoIndex;
    // The residual of (6.1) on the fan with u, v and the field held (6.6.1), the vertex at x.
    const auto energy = [&](double x) { return fanResidual(tris, {x, 0}); };
    const Vec2 a = chart.flat(d.cell(ends[0]).position), b = chart.flat(d.cell(ends[1]).position);
    const double eps = 1e-3 * std::min(std::abs(a[0]), std::abs(b[0]));
    if (!(eps > 0)) return kNoIndex;
    const double g = (energy(eps) - energy(-eps)) / (2 * eps);
    if (!std::isfinite(g) || g == 0) return kNoIndex;
    // Step α·(2/3)·|d̃| along −d̃ (6.6.2), restricted to the boundary: to the neighbour on that
    // side if the target is nearer to it than to the vertex.
    const double l = damping * (2.0 / 3.0) * std::abs(g);
    const std::uint32_t w = g > 0 ? ends[0] : ends[1];
    const double xw = g > 0 ? a[0] : b[0], q = g > 0 ? -l : l;
    if (occupied[w] || std::find(allowed.begin(), allowed.end(), w) == allowed.end()) return kNoIndex;
    return std::abs(q - xw) < std::abs(q) ? w : kNoIndex;
}

} // namespace detail

namespace {

/// Moves @p quarters quarter turns of index from cell @p from along @p path by period-jump edits
/// on its links (one quarter per pass, see moveQuarter in singularities.cpp); negative indices
/// move the other way round.
void moveIndexAlong(const TriangleMeshDomain& d, const std::vector<CellStep>& path, std::uint32_t from, int quarters,
                    std::vector<int>& periodJump)
{
    for (int q = 0; q < std::abs(quarters); ++q) {
        std::uint32_t at = from;
        for (const CellStep& st : path) {
            const bool fromFirst = d.link(st.link).cells[0] == at;
            periodJump[st.link] += (fromFirst ? -1 : 1) * (quarters > 0 ? 1 : -1);
            const auto& cells = d.link(st.link).cells;
            at = st.forward ? cells[1] : cells[0];
        }
    }
}

/// Shortest chain of cells from @p from to @p to through edges both of whose faces lie in
/// region @p region (so the period-jump edits along it stay inside the region and cross no
/// loop); empty if there is none.
std::vector<CellStep> regionCellPath(const TriangleMeshDomain& d, const std::vector<std::uint32_t>& sampleRegion,
                                     std::uint32_t region, std::uint32_t from, std::uint32_t to)
{
    return d.cellPath(from, to, [&](std::uint32_t l) {
        return sampleRegion[d.link(l).a] == region && sampleRegion[d.link(l).b] == region;
    });
}

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

} // namespace

std::uint64_t estimateEmbeddingBytes(std::size_t faces) { return std::uint64_t(faces) * (72u << 10); }

LayoutEmbedding embedLayout(const TriangleMeshDomain& input, const CrossField& field,
                            const std::vector<Singularity>& singularities, const DualLoopLayout& layout,
                            const LayoutEmbeddingOptions& opts)
{
    const QuadLayoutGraph& graph = layout.graph;
    if (!graph.validity.valid)
        throw InputError("", "layout embedding: the layout is not valid (" + graph.validity.failure + ")");
    // Nodes the user holds (6.5.2), checked before any work.
    std::vector<char> fixed(graph.nodes.size(), 0);
    for (std::uint32_t i : opts.fixedNodes) {
        if (i >= graph.nodes.size())
            throw InputError("", "layout embedding: fixed node " + std::to_string(i) + " out of range (the layout has " +
                                     std::to_string(graph.nodes.size()) + " nodes)");
        fixed[i] = 1;
    }
    LayoutEmbedding out;
    out.fixedNodes = std::size_t(std::count(fixed.begin(), fixed.end(), 1));
    const auto t0 = Clock::now();

    // === The mesh and field the layout refers to (refinement repeated exactly)
    std::vector<std::uint32_t> inputSample; // per sample of the domain: the input sample it lies in
    CrossField guide;
    if (layout.stats.refinements > 0) {
        RefinedDomain current;
        for (int level = 1; level <= layout.stats.refinements; ++level) {
            current = level == 1 ? refineForLayout(input, field, singularities)
                                 : refineForLayout(*current.domain, current.field, current.singularities);
            if (level == 1) inputSample = current.parentSample;
            else
                for (std::uint32_t& p : current.parentSample) p = inputSample[p];
            if (level > 1) inputSample = current.parentSample;
        }
        out.refined = current.domain;
        guide = current.field;
    } else {
        guide = field;
    }
    const TriangleMeshDomain& d = out.domain(input);
    if (graph.regions.sampleRegion.size() != d.sampleCount())
        throw InputError("", "layout embedding: the layout does not belong to this mesh");

    // The loops were lifted in this field: their M4 vertices name its sheets.
    const BranchedCovering m4(d, guide, 4);
    const CrossField loopField = guide;

    // === Boundary nodes onto the boundary's turns (surfaces with boundary, 6.3)
    // The field turns against the boundary (boundary cell indices, e.g. +1 at a convex right
    // angle of a boundary-aligned field) where the layout has its boundary corners: at the
    // boundary nodes, by 3 − valence quarters. A boundary node goes to the vertex of its stretch
    // of boundary where the stage-1 field turns most (a corner of the boundary; stage 2 only
    // knew the region), and stays where it is if the field does not turn there. Every other
    // turn inside the stretch, and the singularities of the region, are then moved onto the
    // node's vertex, so the turning number along every boundary loop is that of the closest
    // cycle of arcs (Σ 3 − valence round it). Interior arcs at a moved node get their face
    // chain extended through the region to the new vertex. A fixed node stays where the user
    // wants it: the turns are moved onto its stage-2 vertex instead.
    std::vector<std::uint32_t> nodeAt(graph.nodes.size());
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) nodeAt[i] = graph.nodes[i].cell;
    std::vector<std::vector<std::uint32_t>> chains(graph.arcs.size());
    for (std::size_t ai = 0; ai < graph.arcs.size(); ++ai) chains[ai] = graph.arcs[ai].faceChain;
    bool hasBoundary = false;
    for (std::uint32_t c = 0; c < d.cellCount() && !hasBoundary; ++c) hasBoundary = d.cell(c).boundary;
    // The inner cells of a boundary node's stretches (their ends are curve ends, shared with the
    // next region).
    const auto stretchCells = [&](const LayoutNode& n) {
        std::vector<std::uint32_t> cells;
        for (const BoundarySegment& seg : graph.regions.boundarySegments) {
            if (seg.region != n.region) continue;
            const std::size_t first = seg.wholeLoop ? 0 : 1, last = seg.wholeLoop ? seg.cells.size() : seg.cells.size() - 1;
            for (std::size_t i = first; i < last; ++i) cells.push_back(seg.cells[i]);
        }
        return cells;
    };
    if (hasBoundary) {
        const std::vector<int> bidx = boundaryCellIndices(d, guide);
        for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
            const LayoutNode& n = graph.nodes[i];
            if (!n.boundary || n.cell == kNoIndex || !d.cell(n.cell).boundary || fixed[i]) continue;
            // Turns move along inner edges only: a vertex without one (a corner with a single
            // triangle) keeps its turn and receives none. The node goes where the fewest turns
            // are stuck away from it, then where the field turns most, else stays.
            const std::vector<std::uint32_t> cells = stretchCells(n);
            const auto stuck = [&](std::uint32_t at) {
                int count = 0;
                for (std::uint32_t x : cells)
                    count += x != at && bidx[x] != 0 && (d.cell(x).cycle.empty() || d.cell(at).cycle.empty());
                return count;
            };
            std::uint32_t best = n.cell;
            int bestStuck = stuck(best);
            for (std::uint32_t c : cells) {
                const int k = stuck(c);
                if (k < bestStuck || (k == bestStuck && std::abs(bidx[c]) > std::abs(bidx[best]))) best = c, bestStuck = k;
            }
            if (best == n.cell) continue;
            // The chains of the interior arcs at the node: from a face at the new vertex through
            // the region's faces to the chain's end at the node (a disc: any such path will do).
            const std::vector<std::uint32_t>& region = graph.regions.sampleRegion;
            std::vector<std::uint32_t> parent(d.sampleCount(), kNoIndex);
            std::vector<char> seen(d.sampleCount(), 0);
            std::vector<std::uint32_t> queue;
            for (std::uint32_t s = 0; s < d.sampleCount(); ++s)
                if (region[s] == n.region && d.sampleHasCell(s, best)) seen[s] = 1, queue.push_back(s);
            for (std::size_t h = 0; h < queue.size(); ++h)
                for (std::uint32_t l : d.sampleLinks(queue[h])) {
                    const std::uint32_t o = d.link(l).a == queue[h] ? d.link(l).b : d.link(l).a;
                    if (seen[o] || region[o] != n.region) continue;
                    seen[o] = 1;
                    parent[o] = queue[h];
                    queue.push_back(o);
                }
            const auto toNewVertex = [&](std::uint32_t face) { // face … first face at the new vertex
                std::vector<std::uint32_t> path;
                for (std::uint32_t f = face; f != kNoIndex; f = parent[f]) path.push_back(f);
                return path;
            };
            bool reachable = true;
            for (std::size_t ai = 0; ai < graph.arcs.size(); ++ai) {
                const LayoutArc& arc = graph.arcs[ai];
                if (arc.boundary || chains[ai].empty()) continue;
                for (int end = 0; end < 2; ++end)
                    if (arc.nodes[std::size_t(end)] == i) {
                        const std::uint32_t f = end == 0 ? chains[ai].front() : chains[ai].back();
                        reachable = reachable && seen[f];
                    }
            }
            if (!reachable) continue; // a chain end outside the region: leave the node
            for (std::size_t ai = 0; ai < graph.arcs.size(); ++ai) {
                const LayoutArc& arc = graph.arcs[ai];
                if (arc.boundary || chains[ai].empty()) continue;
                std::vector<std::uint32_t>& ch = chains[ai];
                if (arc.nodes[0] == i) {
                    std::vector<std::uint32_t> path = toNewVertex(ch.front());
                    std::reverse(path.begin(), path.end()); // new vertex … chain's first face
                    ch.insert(ch.begin(), path.begin(), path.end() - 1);
                }
                if (arc.nodes[1] == i) {
                    const std::vector<std::uint32_t> path = toNewVertex(ch.back());
                    ch.insert(ch.end(), path.begin() + 1, path.end());
                }
            }
            nodeAt[i] = best;
            ++out.relocatedBoundaryNodes;
        }
    }

    // === Guiding field: every singularity onto its node's vertex
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
        const LayoutNode& n = graph.nodes[i];
        const std::uint32_t at0 = nodeAt[i];
        if (at0 == kNoIndex) continue;
        for (std::uint32_t si : n.singularities) {
            const std::uint32_t from = layout.singularities[si].cell;
            if (from == at0) continue;
            // Into a boundary node through its region only (the node was moved, or is not where
            // the singularity is): the edits then cross none of the loops round the region.
            const std::vector<CellStep> path =
                n.boundary ? regionCellPath(d, graph.regions.sampleRegion, n.region, from, at0) : d.cellPath(from, at0);
            moveIndexAlong(d, path, from, layout.singularities[si].indexQuarters, guide.periodJump);
            ++out.movedSingularities;
        }
    }
    if (hasBoundary) {
        // The other turns of a boundary node's stretches onto its vertex, like singularities (a
        // vertex without an inner edge, e.g. a corner with one triangle, cannot give its turn
        // away: it shows as a mismatch below).
        const std::vector<int> bidx = boundaryCellIndices(d, guide);
        for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
            const LayoutNode& n = graph.nodes[i];
            const std::uint32_t to = nodeAt[i];
            if (!n.boundary || to == kNoIndex || !d.cell(to).boundary) continue;
            for (std::uint32_t from : stretchCells(n)) {
                const int quarters = bidx[from];
                if (from == to || quarters == 0) continue;
                const std::vector<CellStep> path = regionCellPath(d, graph.regions.sampleRegion, n.region, from, to);
                if (path.empty()) continue;
                moveIndexAlong(d, path, from, quarters, guide.periodJump);
                ++out.movedBoundaryTurns;
            }
        }
        // A curve end is shared by the two regions it separates: its turn goes, a quarter at a
        // time, to the neighbouring boundary node still short of its 3 − valence quarters.
        std::vector<int> current = boundaryCellIndices(d, guide);
        std::vector<int> deficit(graph.nodes.size(), 0);
        for (std::size_t i = 0; i < graph.nodes.size(); ++i)
            if (graph.nodes[i].boundary && nodeAt[i] != kNoIndex && d.cell(nodeAt[i]).boundary)
                deficit[i] = 3 - graph.nodes[i].valence - current[nodeAt[i]];
        std::vector<std::uint32_t> regionNode(graph.regions.count, kNoIndex);
        for (std::size_t i = 0; i < graph.nodes.size(); ++i)
            if (graph.nodes[i].region < regionNode.size()) regionNode[graph.nodes[i].region] = std::uint32_t(i);
        std::vector<std::pair<std::uint32_t, std::uint32_t>> ends; // (curve end, boundary node beside it)
        for (const BoundarySegment& seg : graph.regions.boundarySegments) {
            if (seg.wholeLoop || seg.cells.size() < 2 || seg.region >= regionNode.size()) continue;
            const std::uint32_t node = regionNode[seg.region];
            if (node == kNoIndex || !graph.nodes[node].boundary) continue;
            ends.push_back({seg.cells.front(), node});
            ends.push_back({seg.cells.back(), node});
        }
        std::sort(ends.begin(), ends.end());
        for (std::size_t a = 0; a < ends.size();) {
            std::size_t b = a;
            while (b < ends.size() && ends[b].first == ends[a].first) ++b;
            const std::uint32_t e = ends[a].first;
            while (current[e] != 0) {
                const int sign = current[e] > 0 ? 1 : -1;
                // The node beside it short of quarters of this sign the most, reachable inside
                // its region.
                std::uint32_t pick = kNoIndex;
                std::vector<CellStep> path;
                for (std::size_t k = a; k < b; ++k) {
                    const std::uint32_t i = ends[k].second;
                    if (deficit[i] * sign <= 0 || (pick != kNoIndex && deficit[i] * sign <= deficit[pick] * sign)) continue;
                    std::vector<CellStep> p = regionCellPath(d, graph.regions.sampleRegion, graph.nodes[i].region, e, nodeAt[i]);
                    if (p.empty()) continue;
                    pick = i;
                    path = std::move(p);
                }
                if (pick == kNoIndex) break;
                moveIndexAlong(d, path, e, sign, guide.periodJump);
                current[e] -= sign;
                deficit[pick] -= sign;
                ++out.movedBoundaryTurns;
            }
            a = b;
        }
    }
    if (out.movedSingularities || out.movedBoundaryTurns) resolveAngles(d, guide, opts.field);
    {
        const std::vector<int> idx = cellIndices(d, guide);
        std::vector<int> expected(d.cellCount(), 0);
        for (std::size_t i = 0; i < graph.nodes.size(); ++i)
            if (nodeAt[i] != kNoIndex) expected[nodeAt[i]] = graph.nodes[i].boundary ? 3 - graph.nodes[i].valence : 4 - graph.nodes[i].valence;
        for (std::uint32_t c = 0; c < d.cellCount(); ++c)
            if (!d.cell(c).boundary) out.topologyMismatches += idx[c] != expected[c];
        if (hasBoundary) {
            const std::vector<int> bidx = boundaryCellIndices(d, guide);
            for (std::uint32_t c = 0; c < d.cellCount(); ++c)
                if (d.cell(c).boundary) out.topologyMismatches += bidx[c] != expected[c];
        }
    }
    out.secondsField = since(t0);

    // === Node connection constraints
    const auto t1 = Clock::now();
    std::vector<std::set<std::pair<std::uint32_t, std::uint32_t>>> loopEdges(layout.loops.size());
    for (std::size_t i = 0; i < layout.loops.size(); ++i) {
        const DualLoop& loop = layout.loops[i];
        for (std::size_t j = 0; j < loop.edgeCount(); ++j) {
            const std::uint32_t a = loop.vertices[j].cell, b = loop.edgeEnd(j).cell;
            loopEdges[i].insert({std::min(a, b), std::max(a, b)});
        }
    }
    std::vector<IsoLineConstraint> cons;
    std::vector<std::uint32_t> consArc;
    out.arcLabel.assign(graph.arcs.size(), -1);
    for (std::size_t ai = 0; ai < graph.arcs.size(); ++ai) {
        const LayoutArc& arc = graph.arcs[ai];
        const std::vector<std::uint32_t>& chain = chains[ai];
        const LayoutNode& n0 = graph.nodes[arc.nodes[0]];
        const LayoutNode& n1 = graph.nodes[arc.nodes[1]];
        const std::uint32_t at0 = nodeAt[arc.nodes[0]], at1 = nodeAt[arc.nodes[1]];
        if (arc.boundary) {
            // Along the surface boundary between two boundary nodes: an iso-line through the
            // boundary rows of the parameterisation (the field turns against the boundary only
            // at boundary nodes, see above), which imply its node connection.
            ++out.boundaryArcs;
            continue;
        }
        if (chain.empty()) {
            ++out.unconstrainedArcs;
            continue;
        }
        // A node without a vertex (a region too narrow for one) sits at its face's centroid.
        const std::uint32_t c0 = at0 != kNoIndex && d.sampleHasCell(chain.front(), at0) ? at0 : kNoIndex;
        const std::uint32_t c1 = at1 != kNoIndex && d.sampleHasCell(chain.back(), at1) ? at1 : kNoIndex;
        if (arc.loop >= layout.loops.size() || (c0 == kNoIndex && !n0.singularities.empty()) ||
            (c1 == kNoIndex && !n1.singularities.empty())) {
            ++out.unconstrainedArcs;
            continue;
        }
        // Where the chain crosses its loop: the direction the loop follows there (its M4 sheet
        // in the face before the crossing) decides the label.
        int label = -1, direction = -1;
        std::size_t at = 0;
        const DualLoop& crossed = layout.loops[arc.loop];
        for (std::size_t i = 0; i + 1 < chain.size() && label < 0; ++i) {
            const std::uint32_t l = d.linkBetween(chain[i], chain[i + 1]);
            if (l == kNoIndex) continue;
            const DomainLink& k = d.link(l);
            std::uint32_t e[2], n = 0;
            for (std::uint32_t c : d.sampleCells(k.a))
                if (d.sampleHasCell(k.b, c) && n < 2) e[n++] = c;
            if (n != 2 || !loopEdges[arc.loop].count({std::min(e[0], e[1]), std::max(e[0], e[1])})) continue;
            // The loop's M4 vertex at e[0] on the pass along this edge: a loop that crosses
            // itself passes e[0] twice, on sheets a quarter turn apart, and the other pass's
            // vertex labels the arc the wrong way (3holes: loop 2's strip forced to zero width,
            // 12 arcs of zero length).
            std::uint32_t at0 = kNoIndex;
            for (std::size_t j = 0; j < crossed.edgeCount() && at0 == kNoIndex; ++j) {
                const LoopVertex &p = crossed.vertices[j], &q = crossed.edgeEnd(j);
                if ((p.cell == e[0] && q.cell == e[1]) || (p.cell == e[1] && q.cell == e[0]))
                    at0 = p.cell == e[0] ? p.m4Vertex : q.m4Vertex;
            }
            for (int sheet = 0; sheet < 4 && label < 0; ++sheet)
                if (m4.liftedCell(e[0], m4.liftedSample(chain[i], sheet)) == at0) {
                    // The loop's direction there, against the guiding field's angle (re-solved
                    // angles move continuously, so the nearest quarter turn is the sheet's).
                    const double dirAngle = loopField.theta[chain[i]] + sheet * (M_PI / 2);
                    const long quarters = std::lround((dirAngle - guide.theta[chain[i]]) / (M_PI / 2));
                    label = int((quarters % 2 + 2) % 2);
                    // The arc runs from the loop's left (nodes[0]) to its right: a quarter
                    // turn clockwise from the loop's direction.
                    direction = int(((quarters - 1) % 4 + 4) % 4);
                }
            at = i;
            if (label < 0) break;
        }
        if (label < 0) {
            ++out.unconstrainedArcs;
            continue;
        }
        IsoLineConstraint c;
        c.faceChain = chain;
        c.startCell = c0;
        c.endCell = c1;
        c.label = label;
        c.labelAt = at;
        c.direction = direction;
        cons.push_back(std::move(c));
        consArc.push_back(std::uint32_t(ai));
        out.arcLabel[ai] = label;
    }
    out.constrainedArcs = cons.size();

    // === Solve: the seamless map for reference, then with the layout's constraints
    const AlignedParam free = computeAlignedParam(d, guide, {}, opts.param);
    out.unconstrainedEnergy = free.energy;
    {
        AlignedParamOptions measure = opts.param;
        measure.enforceConstraints = false;
        const AlignedParam seamless = computeAlignedParam(d, guide, cons, measure);
        for (const Vec2& delta : seamless.constraintDelta)
            out.labelDisagreements += std::abs(delta[0]) > std::abs(delta[1]);
    }
    // Node spacing (6.9): an arc whose parametric length in its direction (from the loop's
    // left to its right) falls below the minimal spacing, or below zero (its nodes swapped
    // order along their iso-line, which the node connection constraints alone allow), is held
    // at the minimal spacing in the following solves.
    const double minSpacing = opts.nodeSpacing * opts.param.scale * defaultQuadSize(d);
    const auto addSpacing = [&](std::vector<IsoLineConstraint>& cs, const AlignedParam& p) {
        std::size_t added = 0;
        if (!(minSpacing > 0) || p.constraintSign.size() != cs.size()) return added;
        for (std::size_t k = 0; k < cs.size(); ++k) {
            if (std::isfinite(cs[k].spacing) || p.constraintSign[k] == 0) continue;
            if (p.constraintSign[k] * p.constraintDelta[k][1] >= minSpacing) continue;
            cs[k].spacing = minSpacing;
            ++added;
        }
        return added;
    };
    // The map of @p cs, solved again (up to 3 times) while solving adds spacing rows; the
    // repeat solves are counted in @p resolves.
    const auto solveSpaced = [&](const CrossField& field, std::vector<IsoLineConstraint>& cs, int& resolves) {
        AlignedParam p = computeAlignedParam(d, field, cs, opts.param);
        for (int round = 0; round < 3 && addSpacing(cs, p) > 0; ++round) {
            ++resolves;
            p = computeAlignedParam(d, field, cs, opts.param);
        }
        return p;
    };
    int initialResolves = 0; // part of the first map, not of node optimisation
    out.param = solveSpaced(guide, cons, initialResolves);
    out.initialEnergy = out.param.energy;
    out.energyHistory.push_back(out.param.energy);
    out.secondsParam = since(t1);

    // === Node optimisation (6.5): estimated descent steps, accepted while the residual falls
    const auto t2 = Clock::now();
    out.nodeCell.resize(graph.nodes.size());
    for (std::size_t i = 0; i < graph.nodes.size(); ++i) out.nodeCell[i] = nodeAt[i];
    if (opts.maxNodeSteps > 0 && !cons.empty()) {
        // Nodes move when every constrained arc at them starts or ends at their vertex.
        std::vector<char> movable(graph.nodes.size(), 0);
        for (std::size_t i = 0; i < graph.nodes.size(); ++i)
            movable[i] = graph.nodes[i].cell != kNoIndex && !d.cell(graph.nodes[i].cell).boundary;
        // Boundary nodes without a turn of their own (valence 3: an arc meets a straight stretch)
        // slide along their stretch of boundary; corners stay where the boundary turns.
        std::vector<std::vector<std::uint32_t>> stretch(graph.nodes.size());
        for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
            const LayoutNode& n = graph.nodes[i];
            if (!n.boundary || n.valence != 3 || nodeAt[i] == kNoIndex || !d.cell(nodeAt[i]).boundary) continue;
            stretch[i] = stretchCells(n);
            movable[i] = 1;
        }
        for (std::size_t k = 0; k < cons.size(); ++k) {
            const LayoutArc& arc = graph.arcs[consArc[k]];
            if (cons[k].startCell == kNoIndex) movable[arc.nodes[0]] = 0;
            if (cons[k].endCell == kNoIndex) movable[arc.nodes[1]] = 0;
        }
        // Fixed nodes are disregarded in the descent (6.5.2); they still occupy their vertex.
        for (std::size_t i = 0; i < graph.nodes.size(); ++i)
            if (fixed[i]) movable[i] = 0;
        double stepScale = 1;
        int halvings = 0;
        // The link across mesh edge (from, to), or kNoIndex.
        const auto edgeLinkOf = [&](std::uint32_t from, std::uint32_t to) {
            for (const CellStep& st : d.cell(from).cycle) {
                const auto& cc = d.link(st.link).cells;
                if ((cc[0] == from && cc[1] == to) || (cc[0] == to && cc[1] == from)) return st.link;
            }
            return kNoIndex;
        };
        // Constrained arcs of (structurally) zero parametric length in a map.
        const auto collapsedArcs = [&](const AlignedParam& p) {
            double mean = 0;
            for (const Vec2& dl : p.constraintDelta) mean += std::abs(dl[1]);
            mean /= double(std::max<std::size_t>(p.constraintDelta.size(), 1));
            std::size_t n = 0;
            for (const Vec2& dl : p.constraintDelta) n += std::abs(dl[1]) <= 1e-9 * mean;
            return n;
        };
        std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> bannedMove(graph.nodes.size());
        for (int step = 0; step < opts.maxNodeSteps; ++step) {
            std::vector<char> occupied(d.cellCount(), 0);
            for (std::uint32_t c : out.nodeCell)
                if (c != kNoIndex) occupied[c] = 1;
            // Proposals from the current solution (all nodes at once, as in the thesis).
            std::vector<std::uint32_t> target(graph.nodes.size(), kNoIndex);
            std::size_t moves = 0;
            for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
                if (!movable[i]) continue;
                const std::uint32_t t =
                    graph.nodes[i].boundary
                        ? detail::proposeBoundaryNodeMove(d, out.param, out.nodeCell[i], opts.stepDamping * stepScale,
                                                          opts.param.scale, occupied, stretch[i])
                        : detail::proposeNodeMove(d, out.param, out.nodeCell[i], opts.stepDamping * stepScale,
                                                  opts.param.scale, occupied);
                if (t == kNoIndex) continue;
                const std::pair<std::uint32_t, std::uint32_t> move{out.nodeCell[i], t};
                if (std::find(bannedMove[i].begin(), bannedMove[i].end(), move) != bannedMove[i].end()) continue;
                occupied[t] = 1; // one node per vertex, first come first served
                target[i] = t;
                ++moves;
            }
            if (moves == 0) {
                if (++halvings > opts.maxHalvings) break;
                stepScale *= 0.5;
                continue;
            }
            // The field, constraints and map of the step that makes the moves in target.
            CrossField trialField;
            std::vector<IsoLineConstraint> trialCons;
            const auto solveTrial = [&](const std::vector<std::uint32_t>& target) {
                trialField = guide;
                trialCons = cons;
                bool fieldEdited = false;
                for (std::size_t i = 0; i < graph.nodes.size(); ++i) {
                    if (target[i] == kNoIndex) continue;
                    const std::uint32_t from = out.nodeCell[i], to = target[i];
                    std::uint32_t face = kNoIndex;
                    if (graph.nodes[i].boundary) {
                        // Along a boundary edge: no turn moves with the node (valence 3), the arcs
                        // start in the edge's face.
                        for (const CellStep& st : d.cell(from).cycle)
                            for (std::uint32_t s : {d.link(st.link).a, d.link(st.link).b})
                                if (d.sampleHasCell(s, to)) face = s;
                        if (face == kNoIndex) continue;
                    } else {
                        const std::uint32_t edgeLink = edgeLinkOf(from, to);
                        if (edgeLink == kNoIndex) continue;
                        // The node's singularity moves with it, one edge over.
                        const int quarters = 4 - graph.nodes[i].valence;
                        moveIndexAlong(d, {CellStep{edgeLink, d.link(edgeLink).cells[0] == from}}, from, quarters,
                                       trialField.periodJump);
                        fieldEdited = fieldEdited || quarters != 0;
                        face = d.link(edgeLink).a;
                    }
                    // Arcs at the node now start in a face at the new vertex, next to the old one.
                    for (std::size_t k = 0; k < cons.size(); ++k) {
                        const LayoutArc& arc = graph.arcs[consArc[k]];
                        IsoLineConstraint& c = trialCons[k];
                        if (arc.nodes[0] == i && c.startCell == from) {
                            if (c.faceChain.front() != face) {
                                c.faceChain.insert(c.faceChain.begin(), face);
                                ++c.labelAt;
                            }
                            c.startCell = to;
                        }
                        if (arc.nodes[1] == i && c.endCell == from) {
                            if (c.faceChain.back() != face) c.faceChain.push_back(face);
                            c.endCell = to;
                        }
                    }
                }
                if (fieldEdited) resolveAngles(d, trialField, opts.field);
                ++out.nodeSolves;
                return solveSpaced(trialField, trialCons, out.nodeSolves);
            };
            AlignedParam trial = solveTrial(target);
            if (trial.energy < out.param.energy && collapsedArcs(trial) > collapsedArcs(out.param)) {
                // Arcs forced to zero length: a singular node's move broke the constraints' match
                // with the layout, and the collapsed strip lowered (6.1). On fertility one step so
                // forced a whole poly-chord to zero width (11 arcs of length 0, 8 folds no solve
                // could undo). The step is tried again without the singular nodes' moves, and
                // those moves are not proposed again.
                for (std::size_t i = 0; i < graph.nodes.size(); ++i)
                    if (target[i] != kNoIndex && graph.nodes[i].valence != 4 && !graph.nodes[i].boundary) {
                        bannedMove[i].push_back({out.nodeCell[i], target[i]});
                        target[i] = kNoIndex;
                        ++out.blockedNodeMoves;
                    }
                trial = solveTrial(target);
            }
            if (trial.energy < out.param.energy) {
                guide = std::move(trialField);
                cons = std::move(trialCons);
                out.param = std::move(trial);
                for (std::size_t i = 0; i < graph.nodes.size(); ++i)
                    if (target[i] != kNoIndex) out.nodeCell[i] = target[i], ++out.nodeMoves;
                out.energyHistory.push_back(out.param.energy);
                ++out.nodeSteps;
            } else {
                if (++halvings > opts.maxHalvings) break;
                stepScale *= 0.5;
            }
        }
    }
    out.secondsNodes = since(t2);
    const auto t3 = Clock::now();
    for (const IsoLineConstraint& c : cons) out.spacedArcs += std::isfinite(c.spacing);
    if (opts.integerSize > 0 && out.param.constraintSign.size() == cons.size()) {
        // Mixed-integer sizes (6.7), rounded once: arcs of one poly-chord have one length, so
        // they round alike and the patches of a chord keep their common width.
        const double unit = opts.integerSize * opts.param.scale;
        out.integerSize = unit;
        for (std::size_t k = 0; k < cons.size(); ++k) {
            const int sign = out.param.constraintSign[k];
            if (sign == 0) continue;
            cons[k].spacing = unit * double(std::max(1L, std::lround(sign * out.param.constraintDelta[k][1] / unit)));
            ++out.integerArcs;
        }
        out.param = computeAlignedParam(d, guide, cons, opts.param);
    }
    out.foldsWithoutConstraints = out.param.folds;
    if (opts.foldFree && out.param.folds > 0 && out.param.folds <= opts.foldFreeAtMost) {
        // The last iteration with orientation constraints (6.5.3).
        AlignedParamOptions last = opts.param;
        last.foldFree = true;
        out.param = computeAlignedParam(d, guide, cons, last);
    }
    out.arcChain.assign(graph.arcs.size(), {});
    for (std::size_t k = 0; k < cons.size(); ++k) out.arcChain[consArc[k]] = cons[k].faceChain;
    out.secondsFoldFree = since(t3);

    // === Quality against the input's principal directions
    const std::vector<SampleCurvature>& curv = field.curvature.samples;
    std::vector<double> kMax, kMin, maxAngle;
    if (curv.size() == input.sampleCount()) {
        kMax.resize(d.sampleCount());
        kMin.resize(d.sampleCount());
        maxAngle.resize(d.sampleCount());
        for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
            const std::uint32_t p = inputSample.empty() ? s : inputSample[s];
            kMax[s] = curv[p].kMax;
            kMin[s] = curv[p].kMin;
            maxAngle[s] = inputSample.empty() ? curv[p].maxAngle
                                              : angleInFrame(d.frame(s), directionInFrame(input.frame(p), curv[p].maxAngle));
        }
    }
    out.quality = measureParamQuality(d, out.param, kMax, kMin, maxAngle);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) out.surfaceArea += d.sampleArea(s);
    guide.curvature = {};
    out.guidingField = std::move(guide);
    return out;
}

} // namespace quadcrust::layout
