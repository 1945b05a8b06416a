// SPDX-License-Identifier: MPL-2.0
/// @file dual_loop_layout.cpp
/// @brief Greedy singularity separation (thesis 5.2.2, steps 1–4 with lazy candidates),
/// post-validation by flood fill with pair and cycle indicators, and primalisation.
#include "layout/dual_loop_layout.h"

#include "io/errors.h"
#include "io/progress.h"
#include "layout/cross_field.h"
#include "layout/detail/vec.h"
#include "layout/refinement.h"
#include "layout/separation.h"
#include "layout/triangle_mesh_domain.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace quadcrust::layout {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::uint64_t key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

/// A separation indicator of either kind (see the header).
struct Indicator {
    bool cycle = false;
    const SeparationIndicator* path = nullptr; ///< pair SI (held by SeparationIndicators or Greedy::extra)
    std::unordered_set<std::uint64_t> crossed; ///< cycle SI: the mesh edges its face chain crosses
    std::vector<std::uint32_t> cells;          ///< cycle SI: vertices a candidate loop may start from
    std::vector<std::uint32_t> samples;        ///< cycle SI: a face at each of them (to pick M4 pre-images)
    bool alive = true;
    bool hopeless = false;                     ///< no cutting loop exists in the arrangement any more
};

struct Candidate {
    DualLoop loop;
    std::vector<std::uint32_t> cuts; ///< indicators it cuts
};

/// The base mesh as the driver needs it: faces at directed edges, vertex neighbours.
struct Base {
    explicit Base(const TriangleMeshDomain& d) : nv(d.cellCount()), tri(d.sampleCount()), nbr(d.cellCount())
    {
        for (std::uint32_t f = 0; f < tri.size(); ++f) {
            tri[f] = d.sampleCells(f);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = tri[f][k], b = tri[f][(k + 1) % 3];
                left.emplace((std::uint64_t(a) << 32) | b, f);
                nbr[a].push_back(b);
            }
        }
    }
    std::uint32_t faceLeft(std::uint32_t a, std::uint32_t b) const
    {
        const auto it = left.find((std::uint64_t(a) << 32) | b);
        return it == left.end() ? kNoIndex : it->second;
    }
    std::size_t nv;
    std::vector<std::array<std::uint32_t, 3>> tri;
    std::vector<std::vector<std::uint32_t>> nbr;
    std::unordered_map<std::uint64_t, std::uint32_t> left;
};

/// A boundary segment that turns by more than a quarter turn and a half: its region needs a
/// cut (one boundary node stands for a corner of ±90° at most).
bool turnsTooFar(const BoundarySegment& seg) { return std::abs(seg.turning) > 1.25 * M_PI / 2; }

/// Turning beyond a quarter turn, summed over the boundary segments (radians): what the
/// boundary nodes cannot stand for.
double excessTurning(const ArrangementRegions& reg)
{
    double x = 0;
    for (const BoundarySegment& seg : reg.boundarySegments) x += std::max(0.0, std::abs(seg.turning) - M_PI / 2);
    return x;
}

struct Greedy {
    Greedy(const TriangleMeshDomain& d, const std::vector<Singularity>& s, const DualLoopLayoutOptions& o,
           DualLoopBuilder& b, const SeparationIndicators& p, DualLoopLayoutStats& st)
        : domain(d), sing(s), opts(o), builder(b), pairs(p), base(d), stats(st)
    {}

    const TriangleMeshDomain& domain;
    const std::vector<Singularity>& sing;
    const DualLoopLayoutOptions& opts;
    DualLoopBuilder& builder;
    const SeparationIndicators& pairs;
    Base base;
    DualLoopLayoutStats& stats;
    std::vector<Indicator> ind;
    std::deque<SeparationIndicator> extra; ///< pair SIs from post-validation (stable addresses)
    /// Per mesh vertex the pair SIs through it (inner vertices; a loop that cuts an SI meets it
    /// there), in increasing order, and every cycle SI: what cutsOf() has to check.
    std::vector<std::vector<std::uint32_t>> byCell = std::vector<std::vector<std::uint32_t>>(base.nv);
    std::vector<std::uint32_t> cycles;
    std::vector<Candidate> cand;
    quadcrust::detail::ProgressPhase* phase = nullptr; ///< reports indicators no longer alive
    /// Propagations by start M4 vertex (found or not), kept across accepted loops while they
    /// stay admissible (invalidateCache()).
    std::unordered_map<std::uint32_t, DualLoop> built;

    void reportProgress() const
    {
        if (!phase) return;
        std::uint64_t dead = 0;
        for (const Indicator& in : ind) dead += !in.alive;
        phase->update(dead);
    }

    /// @p si must outlive the greedy run (an element of `pairs` or of `extra`).
    void addPair(const SeparationIndicator& si)
    {
        Indicator in;
        in.path = &si;
        const std::uint32_t id = std::uint32_t(ind.size());
        for (std::size_t p = 1; p + 1 < si.cells.size(); ++p)
            if (byCell[si.cells[p]].empty() || byCell[si.cells[p]].back() != id) byCell[si.cells[p]].push_back(id);
        ind.push_back(std::move(in));
    }

    /// Vertices a candidate loop of @p in may start from, each with a face to pick M4 pre-images.
    void startCells(const Indicator& in, std::vector<std::uint32_t>& cells, std::vector<std::uint32_t>& samples) const
    {
        if (in.cycle) {
            cells = in.cells;
            samples = in.samples;
            return;
        }
        const std::vector<std::uint32_t>& path = in.path->cells;
        cells.clear();
        samples.clear();
        for (std::size_t p = 1; p + 1 < path.size(); ++p) {
            const std::uint32_t f = base.faceLeft(path[p], path[p + 1]);
            if (f == kNoIndex || std::find(cells.begin(), cells.end(), path[p]) != cells.end()) continue;
            cells.push_back(path[p]);
            samples.push_back(f);
        }
    }

    void addCycle(const std::vector<std::array<std::uint32_t, 2>>& edges)
    {
        Indicator in;
        in.cycle = true;
        std::unordered_set<std::uint32_t> seen;
        for (const auto& e : edges) {
            in.crossed.insert(key(e[0], e[1]));
            for (std::uint32_t v : e)
                if (seen.insert(v).second) {
                    in.cells.push_back(v);
                    in.samples.push_back(base.faceLeft(e[0], e[1]));
                }
        }
        cycles.push_back(std::uint32_t(ind.size()));
        ind.push_back(std::move(in));
    }

    /// Heuristic I (pair SI) or the Z/2 intersection number (cycle SI); @p lc indexes the loop.
    bool cuts(const Indicator& in, const LoopCells& lc) const
    {
        if (!in.cycle) return pairs.touches(lc, *in.path) && pairs.estimateCut(builder, lc, *in.path).cut;
        // Z/2 intersection number of the loop with the face cycle: traversals of crossed edges.
        std::size_t n = 0;
        const DualLoop& l = lc.loop();
        for (std::size_t i = 0; i < l.edgeCount(); ++i) n += in.crossed.count(key(l.vertices[i].cell, l.edgeEnd(i).cell));
        return n % 2 == 1;
    }
    bool cuts(const Indicator& in, const DualLoop& loop) const { return cuts(in, LoopCells(loop, base.nv)); }

    /// The live indicators @p loop cuts, in index order: the pair SIs it meets (byCell) and
    /// the cycle SIs, checked in parallel.
    std::vector<std::uint32_t> cutsOf(const DualLoop& loop) const
    {
        const LoopCells lc(loop, base.nv);
        std::vector<char> meets(ind.size(), 0);
        for (std::uint32_t i : cycles) meets[i] = 1;
        for (const LoopVertex& v : loop.vertices)
            for (std::uint32_t i : byCell[v.cell]) meets[i] = 1;
        std::vector<std::uint32_t> check;
        for (std::uint32_t i = 0; i < ind.size(); ++i)
            if (meets[i] && ind[i].alive) check.push_back(i);
        std::vector<char> hit(check.size(), 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, check.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t k = r.begin(); k != r.end(); ++k) hit[k] = ind[check[k]].alive && cuts(ind[check[k]], lc);
        });
        std::vector<std::uint32_t> out;
        for (std::size_t k = 0; k < check.size(); ++k)
            if (hit[k]) out.push_back(check[k]);
        return out;
    }

    /// The candidate of an indicator: the c_α-cheapest loop through one of its vertices that cuts it.
    DualLoop candidateFor(const Indicator& in)
    {
        std::vector<std::uint32_t> starts, cells, samples;
        startCells(in, cells, samples);
        const std::size_t nc = cells.size();
        const std::size_t want = opts.maxStartsPerIndicator == 0 ? nc : std::max<std::size_t>(1, opts.maxStartsPerIndicator / 2);
        const std::size_t take = std::min(nc, want);
        for (std::size_t t = 0; t < take; ++t) {
            const std::size_t k = take == nc ? t : (t * nc + nc / 2) / take;
            for (int sheet : {0, 1}) {
                const std::uint32_t v = builder.m4Vertex(cells[k], samples[k], sheet);
                if (v != kNoIndex && !builder.isBranchPoint(v)) starts.push_back(v);
            }
        }
        ++stats.candidatesComputed;
        // === Propagate from the starts not in the cache (in parallel; each result goes to
        // its own slot, so the outcome does not depend on the thread count).
        std::vector<std::uint32_t> fresh;
        for (std::uint32_t v : starts)
            if (!built.count(v) && std::find(fresh.begin(), fresh.end(), v) == fresh.end()) fresh.push_back(v);
        stats.propagations += fresh.size();
        std::vector<DualLoop> loops(fresh.size());
        tbb::parallel_for(std::size_t(0), fresh.size(), [&](std::size_t k) { loops[k] = builder.build(fresh[k]); });
        for (std::size_t k = 0; k < fresh.size(); ++k) built.emplace(fresh[k], std::move(loops[k]));
        // === The cheapest that cuts the indicator (ties: the first start).
        std::vector<char> cutting(starts.size(), 0);
        tbb::parallel_for(std::size_t(0), starts.size(), [&](std::size_t k) {
            const DualLoop& l = built.at(starts[k]);
            cutting[k] = l.found && cuts(in, l);
        });
        const DualLoop* best = nullptr;
        for (std::size_t k = 0; k < starts.size(); ++k) {
            const DualLoop& l = built.at(starts[k]);
            if (cutting[k] && (!best || l.cost < best->cost)) best = &l;
        }
        return best ? *best : DualLoop{};
    }

    /// The cheapest loop already propagated (from any start) that cuts @p in and is not an
    /// accepted one; ties go to the smaller start vertex.
    DualLoop cheapestCachedCut(const Indicator& in) const
    {
        std::vector<std::uint32_t> keys;
        for (const auto& [v, l] : built)
            if (l.found) keys.push_back(v);
        std::sort(keys.begin(), keys.end());
        std::vector<char> cutting(keys.size(), 0);
        tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t k) {
            const DualLoop& l = built.at(keys[k]);
            if (!cuts(in, l)) return;
            for (const DualLoop& a : builder.accepted())
                if (sameCycle(a, l)) return;
            cutting[k] = 1;
        });
        const DualLoop* best = nullptr;
        for (std::size_t k = 0; k < keys.size(); ++k) {
            const DualLoop& l = built.at(keys[k]);
            if (cutting[k] && (!best || l.cost < best->cost)) best = &l;
        }
        return best ? *best : DualLoop{};
    }

    /// After @p accepted joined the arrangement: cached loops that cross it on M2 are no longer
    /// admissible and are dropped, and so are loops that share a mesh edge with it when steps
    /// along accepted loops cost more (their cost is out of date). The others are kept: they
    /// pass the builder's final checks as before, and since accepting a loop only forbids
    /// propagation steps or makes them dearer, a new propagation from the same start would find
    /// none cheaper; a start without a loop keeps having none.
    void invalidateCache(const DualLoop& accepted)
    {
        std::vector<std::uint32_t> keys;
        for (const auto& [v, l] : built) keys.push_back(v);
        std::sort(keys.begin(), keys.end());
        std::vector<char> drop(keys.size(), 0);
        const bool costsRise = opts.loops.alongLoopCostFactor != 1;
        const std::unordered_set<std::uint64_t> edges = loopEdges(accepted);
        tbb::parallel_for(std::size_t(0), keys.size(), [&](std::size_t k) {
            const DualLoop& l = built.at(keys[k]);
            drop[k] = l.found && ((costsRise && sharesEdge(edges, l)) || sharesEnd(accepted, l) ||
                                  builder.crossingsOnM2(accepted, l) > 0);
        });
        for (std::size_t k = 0; k < keys.size(); ++k)
            if (drop[k]) built.erase(keys[k]);
    }

    static std::unordered_set<std::uint64_t> loopEdges(const DualLoop& l)
    {
        std::unordered_set<std::uint64_t> out;
        for (std::size_t i = 0; i < l.edgeCount(); ++i) out.insert(key(l.vertices[i].cell, l.edgeEnd(i).cell));
        return out;
    }
    /// Two curves that end at one boundary vertex (the builder admits one curve per vertex).
    static bool sharesEnd(const DualLoop& a, const DualLoop& b)
    {
        if (!a.open || !b.open) return false;
        for (const LoopVertex* x : {&a.vertices.front(), &a.vertices.back()})
            for (const LoopVertex* y : {&b.vertices.front(), &b.vertices.back()})
                if (x->cell == y->cell) return true;
        return false;
    }
    static bool sharesEdge(const std::unordered_set<std::uint64_t>& edges, const DualLoop& l)
    {
        for (std::size_t i = 0; i < l.edgeCount(); ++i)
            if (edges.count(key(l.vertices[i].cell, l.edgeEnd(i).cell))) return true;
        return false;
    }

    /// Whether two loops pass the same mesh vertices (on M; a loop and its reverse, or its
    /// other M4 lift): the arrangement gains nothing from the second.
    static bool sameCycle(const DualLoop& a, const DualLoop& b)
    {
        if (a.vertices.size() != b.vertices.size()) return false;
        std::vector<std::uint32_t> x, y;
        for (const auto& v : a.vertices) x.push_back(v.cell);
        for (const auto& v : b.vertices) y.push_back(v.cell);
        std::sort(x.begin(), x.end());
        std::sort(y.begin(), y.end());
        return x == y;
    }

    /// Step 4 (and the initial set): candidates for live SIs no candidate cuts, lazily.
    void fillCandidates()
    {
        std::vector<char> covered(ind.size(), 0);
        for (const Candidate& c : cand)
            for (std::uint32_t i : c.cuts) covered[i] = 1;
        for (std::uint32_t i = 0; i < ind.size(); ++i) {
            if (!ind[i].alive || ind[i].hopeless || covered[i]) continue;
            DualLoop loop = opts.reuseCachedLoops ? cheapestCachedCut(ind[i]) : DualLoop{};
            if (!loop.found) loop = candidateFor(ind[i]);
            for (const DualLoop& a : builder.accepted())
                if (loop.found && sameCycle(a, loop)) loop = DualLoop{}; // runs along an accepted loop all the way
            if (!loop.found) {
                ind[i].hopeless = true;
                continue;
            }
            Candidate c;
            c.loop = std::move(loop);
            c.cuts = cutsOf(c.loop);
            if (!std::binary_search(c.cuts.begin(), c.cuts.end(), i)) c.cuts.insert(std::lower_bound(c.cuts.begin(), c.cuts.end(), i), i);
            for (std::uint32_t j : c.cuts) covered[j] = 1;
            cand.push_back(std::move(c));
        }
    }

    /// Steps 1–4 until no candidate is left; returns the number of loops accepted.
    std::size_t run()
    {
        std::size_t accepted = 0;
        for (;;) {
            fillCandidates();
            if (cand.empty() || builder.accepted().size() >= opts.maxLoops) break;
            // === 1. The largest candidate joins the arrangement, by plain c_α: the along-loop
            // factor picks which loop a start finds, not which goes first (a loop made dearer by
            // running along accepted ones would jump the queue; on fertility.off that costs 47
            // patches).
            std::size_t best = 0;
            for (std::size_t k = 1; k < cand.size(); ++k)
                if (cand[k].loop.alphaCost > cand[best].loop.alphaCost) best = k;
            Candidate c = std::move(cand[best]);
            cand.erase(cand.begin() + long(best));
            builder.accept(c.loop);
            invalidateCache(c.loop);
            ++accepted;
            // === 2. SIs it cuts are done.
            for (std::uint32_t i : cutsOf(c.loop)) ind[i].alive = false;
            reportProgress();
            // === 3. Candidates that cross it on M2, or cut nothing left, are dropped; so are
            // those that run along it when that costs more now (step 4 builds them afresh, and
            // the cache no longer holds their loops: see invalidateCache()).
            std::vector<Candidate> keep;
            const bool costsRose = opts.loops.alongLoopCostFactor != 1;
            const std::unordered_set<std::uint64_t> acceptedEdges = costsRose ? loopEdges(c.loop) : std::unordered_set<std::uint64_t>{};
            for (Candidate& o : cand) {
                if (opts.keepArrangementM2Simple && builder.crossingsOnM2(c.loop, o.loop) > 0) continue;
                if (sharesEnd(c.loop, o.loop)) continue;
                if (costsRose && sharesEdge(acceptedEdges, o.loop)) continue;
                std::vector<std::uint32_t> live;
                for (std::uint32_t i : o.cuts)
                    if (ind[i].alive) live.push_back(i);
                if (live.empty()) continue;
                o.cuts = std::move(live);
                keep.push_back(std::move(o));
            }
            cand = std::move(keep);
        }
        return accepted;
    }

    /// Shortest vertex path from cell a to cell b inside region r: edges no loop runs along,
    /// no singularity in between.
    SeparationIndicator pathInRegion(std::uint32_t a, std::uint32_t b, std::uint32_t r, const ArrangementRegions& reg,
                                     const std::unordered_set<std::uint64_t>& loopEdges,
                                     const std::vector<char>& singular) const
    {
        std::vector<char> target(base.nv, 0);
        target[b] = 1;
        return shortestPath({a}, target, r, &reg, loopEdges, singular);
    }

    /// Shortest vertex path from any of @p sources to a vertex marked in @p target: over edges
    /// no loop runs along, inside region r (any region without @p reg), with inner vertices
    /// neither singular nor on the surface boundary (a curve could not cross the path there).
    SeparationIndicator shortestPath(const std::vector<std::uint32_t>& sources, const std::vector<char>& target,
                                     std::uint32_t r, const ArrangementRegions* reg,
                                     const std::unordered_set<std::uint64_t>& loopEdges,
                                     const std::vector<char>& singular) const
    {
        std::vector<double> dist(base.nv, std::numeric_limits<double>::infinity());
        std::vector<std::uint32_t> pred(base.nv, kNoIndex);
        using Item = std::pair<double, std::uint32_t>;
        std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
        for (std::uint32_t a : sources) dist[a] = 0, heap.push({0.0, a});
        std::uint32_t reached = kNoIndex;
        while (!heap.empty()) {
            const auto [du, u] = heap.top();
            heap.pop();
            if (du > dist[u]) continue;
            if (target[u]) {
                reached = u;
                break;
            }
            if (pred[u] != kNoIndex && (singular[u] || domain.cell(u).boundary)) continue;
            for (std::uint32_t w : base.nbr[u]) {
                if (loopEdges.count(key(u, w))) continue;
                const std::uint32_t f = base.faceLeft(u, w);
                if (f == kNoIndex || (reg && reg->sampleRegion[f] != r)) continue;
                const double dw = du + detail::norm(detail::sub(domain.cell(w).position, domain.cell(u).position));
                if (dw < dist[w]) dist[w] = dw, pred[w] = u, heap.push({dw, w});
            }
        }
        SeparationIndicator si;
        if (reached == kNoIndex) return si;
        for (std::uint32_t v = reached; v != kNoIndex; v = pred[v]) si.cells.push_back(v);
        std::reverse(si.cells.begin(), si.cells.end());
        si.a = si.cells.front();
        si.b = si.cells.back();
        return si;
    }

    /// The thesis' boundary separation indicators (5.3): the shortest path between every pair
    /// of boundary loops, so that no region ends up holding two of them.
    void addBoundaryPairs(const std::vector<std::vector<std::uint32_t>>& boundaryLoops, const std::vector<char>& singular)
    {
        for (std::size_t i = 0; i < boundaryLoops.size(); ++i)
            for (std::size_t j = i + 1; j < boundaryLoops.size(); ++j) {
                std::vector<char> target(base.nv, 0);
                for (std::uint32_t c : boundaryLoops[j]) target[c] = 1;
                SeparationIndicator si = shortestPath(boundaryLoops[i], target, kNoIndex, nullptr, {}, singular);
                if (si.cells.size() < 3) continue;
                extra.push_back(std::move(si));
                addPair(extra.back());
                ++stats.boundaryIndicators;
            }
    }

    /// Per singularity the shortest path to the surface boundary: cut, it keeps the singularity
    /// out of the boundary's regions (DualLoopLayoutOptions::separateFromBoundary).
    void addSingularityBoundaryPaths(const std::vector<std::vector<std::uint32_t>>& boundaryLoops,
                                     const std::vector<char>& singular)
    {
        std::vector<char> target(base.nv, 0);
        for (const auto& loop : boundaryLoops)
            for (std::uint32_t c : loop) target[c] = 1;
        for (const Singularity& s : sing) {
            SeparationIndicator si = shortestPath({s.cell}, target, kNoIndex, nullptr, {}, singular);
            if (si.cells.size() < 3) continue;
            extra.push_back(std::move(si));
            addPair(extra.back());
            ++stats.boundaryIndicators;
        }
    }

    /// Generators of H1 of region r's edge-connected faces (tree–cotree [EW05] with every loop
    /// vertex contracted to one point): each as the mesh edges its closed face chain crosses.
    std::vector<std::vector<std::array<std::uint32_t, 2>>> regionCycles(std::uint32_t r, const ArrangementRegions& reg,
                                                                       const std::unordered_set<std::uint64_t>& loopEdges,
                                                                       const std::vector<char>& onLoop,
                                                                       std::size_t maxCycles) const
    {
        const std::size_t nf = base.tri.size();
        // === Dual spanning tree T* over the region's faces (breadth first).
        std::vector<std::uint32_t> parent(nf, kNoIndex), depth(nf, 0);
        std::vector<std::array<std::uint32_t, 2>> parentEdge(nf);
        std::unordered_set<std::uint64_t> treeEdge;
        for (std::uint32_t root = 0; root < nf; ++root) {
            if (reg.sampleRegion[root] != r || parent[root] != kNoIndex) continue;
            parent[root] = root;
            std::queue<std::uint32_t> q;
            q.push(root);
            while (!q.empty()) {
                const std::uint32_t f = q.front();
                q.pop();
                for (int k = 0; k < 3; ++k) {
                    const std::uint32_t a = base.tri[f][k], b = base.tri[f][(k + 1) % 3];
                    if (loopEdges.count(key(a, b))) continue;
                    const std::uint32_t g = base.faceLeft(b, a);
                    if (g == kNoIndex || parent[g] != kNoIndex) continue;
                    parent[g] = f;
                    depth[g] = depth[f] + 1;
                    parentEdge[g] = {a, b};
                    treeEdge.insert(key(a, b));
                    q.push(g);
                }
            }
        }
        // === Primal spanning forest T of the remaining free edges, loop vertices (and boundary
        // vertices) as one point.
        const std::uint32_t super = std::uint32_t(base.nv);
        std::vector<std::uint32_t> uf(base.nv + 1);
        std::iota(uf.begin(), uf.end(), 0u);
        std::function<std::uint32_t(std::uint32_t)> find = [&](std::uint32_t x) {
            while (uf[x] != x) x = uf[x] = uf[uf[x]];
            return x;
        };
        std::vector<std::vector<std::array<std::uint32_t, 2>>> out;
        // The surface boundary joins the loops' point: an annulus between a loop and a boundary
        // loop then keeps its generator, which a curve ending on that boundary cuts.
        auto point = [&](std::uint32_t v) { return onLoop[v] || domain.cell(v).boundary ? super : v; };
        for (std::uint32_t f = 0; f < nf && out.size() < maxCycles; ++f) {
            if (reg.sampleRegion[f] != r) continue;
            for (int k = 0; k < 3 && out.size() < maxCycles; ++k) {
                const std::uint32_t a = base.tri[f][k], b = base.tri[f][(k + 1) % 3];
                if (a > b || loopEdges.count(key(a, b)) || treeEdge.count(key(a, b)) || base.faceLeft(b, a) == kNoIndex)
                    continue;
                const std::uint32_t ra = find(point(a)), rb = find(point(b));
                if (ra != rb) {
                    uf[ra] = rb;
                    continue;
                }
                // === A leftover edge: its fundamental cycle in T* is a generator.
                std::uint32_t x = f, y = base.faceLeft(b, a);
                if (y == kNoIndex) continue;
                std::vector<std::array<std::uint32_t, 2>> cyc{{a, b}};
                while (x != y) {
                    if (depth[x] >= depth[y]) cyc.push_back(parentEdge[x]), x = parent[x];
                    else cyc.push_back(parentEdge[y]), y = parent[y];
                }
                out.push_back(std::move(cyc));
            }
        }
        return out;
    }

    /// Post-validation: new SIs for regions that hold two singularities or are not discs.
    /// Returns how many were added.
    std::size_t validate(std::set<std::pair<std::uint32_t, std::uint32_t>>& triedPairs, bool& separated)
    {
        const ArrangementRegions reg = arrangementRegions(domain, builder.accepted(), sing);
        separated = false;
        if (!reg.failure.empty()) return 0;
        std::unordered_set<std::uint64_t> loopEdges;
        std::vector<char> onLoop(base.nv, 0), singular(base.nv, 0);
        for (const DualLoop& l : builder.accepted())
            for (std::size_t i = 0; i < l.vertices.size(); ++i) {
                if (i < l.edgeCount()) loopEdges.insert(key(l.vertices[i].cell, l.edgeEnd(i).cell));
                onLoop[l.vertices[i].cell] = 1;
            }
        for (const Singularity& s : sing) singular[s.cell] = 1;
        std::size_t added = 0;
        bool ok = true;
        for (std::uint32_t r = 0; r < reg.count; ++r) {
            const auto& ss = reg.singularities[r];
            for (std::size_t k = 0; k + 1 < ss.size(); ++k) {
                ok = false;
                const std::uint32_t a = sing[ss[k]].cell, b = sing[ss[k + 1]].cell;
                if (!triedPairs.insert({a, b}).second) continue;
                SeparationIndicator si = pathInRegion(a, b, r, reg, loopEdges, singular);
                if (si.cells.size() < 3) continue;
                extra.push_back(std::move(si));
                addPair(extra.back());
                ++stats.addedPairIndicators;
                ++added;
            }
            if (reg.euler[r] != 1) {
                ok = false;
                for (const auto& cyc : regionCycles(r, reg, loopEdges, onLoop, 2)) {
                    addCycle(cyc);
                    ++stats.cycleIndicators;
                    ++added;
                }
            }
        }
        // === Surface boundary (5.3): a region holds one boundary segment at most (its node is
        // one point on the boundary), and that segment turns by about a quarter turn at most
        // (the corner of a patch: 90° where the node has one patch, flat with two, −90° with
        // three). Otherwise a path inside the region between two segments, or between two
        // points of the segment that split its turning, is an SI: a curve cuts it by ending on
        // the boundary in between.
        std::vector<std::vector<std::uint32_t>> segmentsOf(reg.count);
        for (std::uint32_t k = 0; k < reg.boundarySegments.size(); ++k)
            if (reg.boundarySegments[k].region != kNoIndex) segmentsOf[reg.boundarySegments[k].region].push_back(k);
        for (std::uint32_t r = 0; r < reg.count; ++r) {
            const auto& segs = segmentsOf[r];
            if (segs.empty()) continue;
            std::vector<std::uint32_t> from;
            std::vector<char> target(base.nv, 0);
            if (segs.size() > 1) {
                from = innerCells(reg.boundarySegments[segs[0]]);
                for (std::uint32_t c : innerCells(reg.boundarySegments[segs[1]])) target[c] = 1;
            } else {
                const BoundarySegment& seg = reg.boundarySegments[segs[0]];
                if (!turnsTooFar(seg)) continue;
                // The quarter of the turning on either side of its middle: a cut anywhere there
                // leaves both parts at most three quarters of the whole. The path may leave from
                // a few boundary vertices round each point (a corner may have no inner neighbour).
                const auto [lo, hi] = turningQuarters(seg);
                if (lo + 1 >= hi) continue; // too short to split
                const std::size_t reach = std::max<std::size_t>(1, (hi - lo) / 4);
                for (std::size_t t = 0; t <= reach; ++t) {
                    if (lo + t < hi) from.push_back(seg.cells[lo + t]);
                    if (hi >= lo + t + 1) target[seg.cells[hi - t]] = 1;
                }
            }
            ok = false;
            if (from.empty()) continue;
            SeparationIndicator si = shortestPath(from, target, r, &reg, loopEdges, singular);
            if (si.cells.size() < 3) continue;
            // The same path again (its region unchanged since): no new information.
            if (!triedBoundary.insert((std::uint64_t(si.a) << 32) | si.b).second) continue;
            extra.push_back(std::move(si));
            addPair(extra.back());
            ++stats.boundaryIndicators;
            ++added;
        }
        separated = ok;
        return added;
    }

    std::set<std::uint64_t> triedBoundary;

    /// The vertices of a boundary segment a path may start from: not the curve ends, unless the
    /// segment is one edge between two of them.
    static std::vector<std::uint32_t> innerCells(const BoundarySegment& seg)
    {
        if (seg.wholeLoop || seg.cells.size() <= 2) return seg.cells;
        return std::vector<std::uint32_t>(seg.cells.begin() + 1, seg.cells.end() - 1);
    }

    /// Positions along a segment where its accumulated turning passes 1/4 and 3/4 of the whole;
    /// on a whole boundary loop they lie opposite each other.
    std::pair<std::size_t, std::size_t> turningQuarters(const BoundarySegment& seg) const
    {
        const std::size_t n = seg.cells.size();
        std::vector<double> acc(n, 0);
        double sum = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const double t = domain.cell(seg.cells[i]).angleDefect;
            sum += (!seg.wholeLoop && (i == 0 || i + 1 == n)) ? t / 2 : t;
            acc[i] = sum;
        }
        const double total = sum;
        std::size_t lo = 0, hi = n - 1;
        if (seg.wholeLoop) {
            // Opposite points of the loop, half the turning apart.
            lo = 0;
            hi = n / 2;
            for (std::size_t i = 0; i < n; ++i)
                if (std::abs(acc[i]) >= std::abs(total) / 2) {
                    hi = i;
                    break;
                }
            return {lo, std::max<std::size_t>(hi, 2) < n ? std::max<std::size_t>(hi, 2) : n - 1};
        }
        for (std::size_t i = 0; i < n; ++i)
            if (std::abs(acc[i]) >= std::abs(total) / 4) {
                lo = i;
                break;
            }
        for (std::size_t i = lo; i < n; ++i)
            if (std::abs(acc[i]) >= 3 * std::abs(total) / 4) {
                hi = i;
                break;
            }
        lo = std::max<std::size_t>(lo, 1);
        hi = std::min(hi, n - 2);
        return {lo, hi};
    }
};

/// A changed arrangement's layout is kept only if it is valid, merges no more singularities,
/// has no more valence mismatches, lets boundary segments turn no further beyond a quarter
/// turn in sum and, with @p keepOffBoundary, puts no more singularities into boundary regions.
bool validAndNoWorse(const QuadLayoutGraph& g, const QuadLayoutGraph& current, bool keepOffBoundary)
{
    return g.validity.valid && g.mergedSingularities <= current.mergedSingularities &&
           !(keepOffBoundary && g.boundarySingularities > current.boundarySingularities) &&
           excessTurning(g.regions) <= excessTurning(current.regions) + 1e-9 &&
           g.validity.valenceMismatches <= current.validity.valenceMismatches;
}

/// Drops loops the layout does not need, latest first: a loop goes if the layout without it is
/// still valid, with no more merged singularities and no more valence mismatches (Theorem
/// 5.1.1) than before, and boundary segments that turn no further beyond a quarter turn in sum
/// (with @p keepOffBoundary, no more singularities in boundary regions either). Greedy separation accepts a loop for the SIs it cuts at the time; loops accepted
/// later often cut them too, and a loop then only adds patches (often thin ones, where it runs
/// along another loop).
void removeRedundantLoops(const TriangleMeshDomain& domain, const std::vector<Singularity>& singularities,
                          bool keepOffBoundary, DualLoopLayout& out)
{
    // Validity is not monotone in the set of loops, so passes repeat until none removes a loop:
    // then no single loop left can go.
    for (bool removed = true; removed;) {
        removed = false;
        for (std::size_t k = out.loops.size(); k-- > 0;) {
            std::vector<DualLoop> fewer = out.loops;
            fewer.erase(fewer.begin() + long(k));
            QuadLayoutGraph g = primalize(domain, fewer, singularities);
            if (!validAndNoWorse(g, out.graph, keepOffBoundary)) continue;
            out.loops = std::move(fewer);
            out.graph = std::move(g);
            ++out.stats.removedLoops;
            removed = true;
        }
    }
}

/// Additional loops (thesis 5.3): each pair SI lifts to two paths on M2, and an SI whose lifts
/// the arrangement cuts on one sheet only may appear in the primal layout as a separatrix
/// (curves homotopic to it), while a doubly-cut one may not. A further loop that cuts the
/// other lift changes the node connectivity. Per round, for the shortest singly-cut SIs, loops
/// are propagated from vertices along the uncut lift; the cheapest one that cuts it (an odd
/// number of crossings on M2) is added if the layout stays valid and no worse
/// (validAndNoWorse), up to DualLoopLayoutOptions::maxExtraLoops loops.
void addExtraLoops(const TriangleMeshDomain& domain, const std::vector<Singularity>& singularities,
                   const SeparationIndicators& pairs, DualLoopBuilder& builder, const DualLoopLayoutOptions& opts,
                   DualLoopLayout& out)
{
    struct Lifted {
        std::array<std::vector<std::uint32_t>, 2> lift;
        std::array<bool, 2> cut{};
        double length = 0;
        std::size_t order = 0;
    };
    std::vector<Lifted> lifted;
    for (const SeparationIndicator& si : pairs.indicators()) {
        if (si.a == si.b || si.cells.size() < 3) continue;
        Lifted x;
        x.lift = builder.liftPathToM2(std::vector<std::uint32_t>(si.cells.begin() + 1, si.cells.end() - 1));
        if (x.lift[0].empty()) continue;
        for (std::size_t i = 0; i + 1 < si.cells.size(); ++i)
            x.length += detail::norm(detail::sub(domain.cell(si.cells[i + 1]).position, domain.cell(si.cells[i]).position));
        x.order = lifted.size();
        lifted.push_back(std::move(x));
    }
    auto cutBy = [&](Lifted& x, const DualLoop& loop) {
        for (int s = 0; s < 2; ++s) x.cut[std::size_t(s)] = x.cut[std::size_t(s)] || builder.crossingsOnM2(x.lift[std::size_t(s)], loop) % 2 == 1;
    };
    tbb::parallel_for(std::size_t(0), lifted.size(), [&](std::size_t i) {
        for (const DualLoop& l : out.loops) cutBy(lifted[i], l);
    });
    // Shortest first: short connections are the likely separatrices.
    std::vector<std::size_t> byLength(lifted.size());
    std::iota(byLength.begin(), byLength.end(), std::size_t(0));
    std::stable_sort(byLength.begin(), byLength.end(), [&](std::size_t a, std::size_t b) { return lifted[a].length < lifted[b].length; });

    for (int round = 0; round < opts.maxExtraLoops; ++round) {
        struct Start {
            std::size_t si;
            std::uint32_t vertex;
        };
        std::vector<Start> starts;
        std::size_t taken = 0;
        for (std::size_t i : byLength) {
            const Lifted& x = lifted[i];
            if (x.cut[0] == x.cut[1] || taken >= opts.extraLoopIndicators) continue;
            ++taken;
            const std::vector<std::uint32_t>& path = x.lift[x.cut[0] ? 1 : 0];
            const std::size_t n = std::min<std::size_t>(path.size(), 4);
            for (std::size_t k = 0; k < n; ++k)
                for (std::uint32_t v : builder.m4VerticesOver(path[(2 * k + 1) * path.size() / (2 * n)])) starts.push_back({i, v});
        }
        if (starts.empty()) break;
        std::vector<DualLoop> loops(starts.size());
        tbb::parallel_for(std::size_t(0), starts.size(), [&](std::size_t k) { loops[k] = builder.build(starts[k].vertex); });
        out.stats.propagations += starts.size();
        // The cheapest loop per SI that cuts its uncut lift, then all of them cheapest first.
        std::map<std::size_t, std::size_t> best;
        for (std::size_t k = 0; k < starts.size(); ++k) {
            const Lifted& x = lifted[starts[k].si];
            if (!loops[k].found || builder.crossingsOnM2(x.lift[x.cut[0] ? 1 : 0], loops[k]) % 2 == 0) continue;
            const auto it = best.find(starts[k].si);
            if (it == best.end() || loops[k].cost < loops[it->second].cost) best[starts[k].si] = k;
        }
        std::vector<std::size_t> order;
        for (const auto& [si, k] : best) order.push_back(k);
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return loops[a].cost < loops[b].cost; });
        bool added = false;
        for (std::size_t k : order) {
            std::vector<DualLoop> more = out.loops;
            more.push_back(loops[k]);
            QuadLayoutGraph g = primalize(domain, more, singularities);
            if (!validAndNoWorse(g, out.graph, opts.separateFromBoundary)) continue;
            builder.accept(loops[k]);
            out.loops = std::move(more);
            out.graph = std::move(g);
            ++out.stats.extraLoops;
            tbb::parallel_for(std::size_t(0), lifted.size(), [&](std::size_t i) { cutBy(lifted[i], out.loops.back()); });
            added = true;
            break;
        }
        if (!added) break;
    }
    for (const Lifted& x : lifted) {
        out.stats.singlyCutIndicators += x.cut[0] != x.cut[1];
        out.stats.doublyCutIndicators += x.cut[0] && x.cut[1];
    }
}

/// The boundary loops of a mesh as lists of their vertices.
std::vector<std::vector<std::uint32_t>> boundaryLoops(const TriangleMeshDomain& domain)
{
    std::unordered_map<std::uint32_t, std::uint32_t> nextOnBoundary; // the surface on the left
    std::unordered_set<std::uint64_t> directed;
    for (std::uint32_t f = 0; f < domain.sampleCount(); ++f) {
        const auto t = domain.sampleCells(f);
        for (int k = 0; k < 3; ++k) directed.insert((std::uint64_t(t[k]) << 32) | t[(k + 1) % 3]);
    }
    for (std::uint32_t f = 0; f < domain.sampleCount(); ++f) {
        const auto t = domain.sampleCells(f);
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = t[k], b = t[(k + 1) % 3];
            if (!directed.count((std::uint64_t(b) << 32) | a)) nextOnBoundary[a] = b;
        }
    }
    std::vector<std::uint32_t> starts;
    for (const auto& [a, b] : nextOnBoundary) starts.push_back(a);
    std::sort(starts.begin(), starts.end());
    std::unordered_set<std::uint32_t> done;
    std::vector<std::vector<std::uint32_t>> out;
    for (std::uint32_t s : starts) {
        if (done.count(s)) continue;
        std::vector<std::uint32_t> loop;
        for (std::uint32_t v = s; done.insert(v).second;) {
            loop.push_back(v);
            const auto it = nextOnBoundary.find(v);
            if (it == nextOnBoundary.end()) break;
            v = it->second;
        }
        out.push_back(std::move(loop));
    }
    return out;
}

/// Stage 2 on one domain, without refinement.
DualLoopLayout buildOnce(const TriangleMeshDomain& domain, const CrossField& field,
                         const std::vector<Singularity>& singularities, const DualLoopLayoutOptions& opts,
                         int level)
{
    const std::string where = level == 0 ? "" : " (mesh refined " + std::to_string(level) + "x)";
    DualLoopLayout out;
    DualLoopLayoutStats& st = out.stats;
    SeparationOptions indicatorOptions = opts.indicators;
    if (opts.memoryBudget) {
        const std::uint64_t search = estimateLoopSearchBytes(domain.sampleCount());
        if (search >= opts.memoryBudget)
            throw MemoryBudgetError("dual loops" + where + ": the coverings and the loop search on " +
                                        std::to_string(domain.sampleCount()) + " faces need about " +
                                        std::to_string(search >> 20) + " MiB",
                                    search);
        indicatorOptions.memoryBudget = opts.memoryBudget - search;
    }
    auto t = Clock::now();
    DualLoopBuilder builder(domain, field, opts.loops);
    st.secondsCoverings = since(t);
    t = Clock::now();
    const SeparationIndicators pairs = [&] {
        try {
            return SeparationIndicators(domain, singularities, indicatorOptions);
        } catch (const MemoryBudgetError& e) { // the stage needs the search as well
            throw MemoryBudgetError(e.what(), estimateLoopSearchBytes(domain.sampleCount()) + e.needed());
        }
    }();
    Greedy g(domain, singularities, opts, builder, pairs, st);
    for (const SeparationIndicator& si : pairs.indicators()) {
        g.addPair(si);
        if (si.a == si.b) ++st.selfPairIndicators;
        else if (si.homotopyClass > 0) ++st.homotopyIndicators;
    }
    st.pairIndicators = pairs.indicators().size();
    {
        std::vector<char> singular(domain.cellCount(), 0);
        for (const Singularity& s : singularities) singular[s.cell] = 1;
        const auto holes = boundaryLoops(domain);
        g.addBoundaryPairs(holes, singular);
        if (opts.separateFromBoundary) g.addSingularityBoundaryPaths(holes, singular);
    }
    st.secondsIndicators = since(t);

    // === Greedy steps, then post-validation rounds with further steps.
    t = Clock::now();
    {
        quadcrust::detail::ProgressPhase phase(opts.progress, "dual loops" + where, g.ind.size());
        g.phase = &phase;
        g.run();
        g.phase = nullptr;
    }
    std::set<std::pair<std::uint32_t, std::uint32_t>> tried;
    g.validate(tried, out.separated);
    for (int round = 0; round < opts.maxPostValidationRounds && !out.separated; ++round) {
        ++st.postValidationRounds;
        quadcrust::detail::ProgressPhase phase(
            opts.progress, "dual loops" + where + ": post-validation round " + std::to_string(round + 1), g.ind.size());
        g.phase = &phase;
        const std::size_t accepted = g.run();
        g.phase = nullptr;
        if (accepted == 0) break; // the new SIs have no cutting loop: post-validation is stuck
        if (g.validate(tried, out.separated) == 0) break;
    }
    st.secondsLoops = since(t);
    out.loops = builder.accepted();
    for (const Indicator& in : g.ind)
        if (in.alive && in.hopeless) {
            ++st.hopelessIndicators;
            st.adjacentPairIndicators += !in.cycle && in.path->cells.size() < 3;
        }

    t = Clock::now();
    out.graph = primalize(domain, out.loops, singularities);
    if (opts.removeRedundantLoops && out.graph.validity.valid) removeRedundantLoops(domain, singularities, opts.separateFromBoundary, out);
    if (opts.maxExtraLoops > 0 && out.graph.validity.valid) addExtraLoops(domain, singularities, pairs, builder, opts, out);
    st.secondsPrimalise = since(t);
    st.features = builder.featureCurves();
    for (const DualLoop& l : out.loops) st.featureCrossings += builder.featureCrossingsOnM2(l);
    out.singularities = singularities;
    return out;
}

} // namespace

std::uint64_t estimateLoopSearchBytes(std::size_t faces) { return std::uint64_t(faces) * (16u << 10); }

DualLoopLayout buildDualLoopLayout(const TriangleMeshDomain& domain, const CrossField& field,
                                   const std::vector<Singularity>& singularities, const DualLoopLayoutOptions& opts)
{
    if (opts.maxPostValidationRounds < 0)
        throw InputError("", "dual loop layout: post-validation rounds must be >= 0");
    if (opts.maxRefinements < 0)
        throw InputError("", "dual loop layout: refinements must be >= 0, got " + std::to_string(opts.maxRefinements));
    for (const Singularity& s : singularities)
        if (s.cell >= domain.cellCount())
            throw InputError("", "dual loop layout: singularity cell " + std::to_string(s.cell) + " out of range");

    DualLoopLayout out = buildOnce(domain, field, singularities, opts, 0);
    // === Too coarse: refine (field and singularities carried over) and start again. The
    // seconds of every attempt count.
    RefinedDomain current;
    for (int level = 1; level <= opts.maxRefinements && !out.graph.validity.valid &&
                        (domain.sampleCount() << (2 * level)) <= opts.maxRefinedSamples;
         ++level) {
        const auto t = Clock::now();
        RefinedDomain next = level == 1 ? refineForLayout(domain, field, singularities)
                                        : refineForLayout(*current.domain, current.field, current.singularities);
        const double refineSeconds = since(t);
        const DualLoopLayoutStats before = out.stats;
        try {
            out = buildOnce(*next.domain, next.field, next.singularities, opts, level);
        } catch (const MemoryBudgetError&) {
            out.stats.refinementOverBudget = true; // the coarser result stands
            break;
        }
        current = std::move(next);
        out.refined = current.domain;
        out.stats.refinements = level;
        out.stats.secondsCoverings += before.secondsCoverings + refineSeconds;
        out.stats.secondsIndicators += before.secondsIndicators;
        out.stats.secondsLoops += before.secondsLoops;
        out.stats.secondsPrimalise += before.secondsPrimalise;
    }
    // === The along-loop factor is a preference: if the last attempt is not valid with it, the
    // same domain gets one more run with plain c_α (whose result is kept only if valid).
    if (!out.graph.validity.valid && opts.loops.alongLoopCostFactor != 1) {
        DualLoopLayoutOptions plain = opts;
        plain.loops.alongLoopCostFactor = 1;
        const int level = out.stats.refinements;
        DualLoopLayout again = out.refined ? buildOnce(*current.domain, current.field, current.singularities, plain, level)
                                           : buildOnce(domain, field, singularities, plain, level);
        DualLoopLayoutStats spent = again.stats;
        if (again.graph.validity.valid) {
            spent = out.stats;
            again.refined = out.refined;
            again.stats.refinements = level;
            out = std::move(again);
        }
        out.stats.plainRetry = true;
        out.stats.secondsCoverings += spent.secondsCoverings;
        out.stats.secondsIndicators += spent.secondsIndicators;
        out.stats.secondsLoops += spent.secondsLoops;
        out.stats.secondsPrimalise += spent.secondsPrimalise;
    }
    return out;
}

} // namespace quadcrust::layout
