// SPDX-License-Identifier: MPL-2.0
/// @file dual_loops.cpp
/// @brief Dual loops on the covering M4 (thesis 5.2.1, [CBK12]): the covering mesh, its k-disc
/// meta-graph under the c_α tensor norm, static constraints (branch points, admissible sector),
/// whisker flags against accepted loops, loop closing, and cut-and-reconnect on M2.
#include "layout/dual_loops.h"

#include "geodesy/stvd_meta_graph.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "layout/cross_field.h"
#include "layout/detail/vec.h"
#include "layout/triangle_mesh_domain.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <set>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace quadcrust::layout {

namespace {

using geodesy::SurfaceMesh;
using geodesy::VertexFlags;

/// Per-vertex state of the front with respect to one curve it stands on (whisker flags).
enum : std::uint8_t { kFree = 0, kFromLeft = 1, kFromRight = 2 };

std::uint8_t sideState(int side) { return side > 0 ? kFromLeft : kFromRight; }

constexpr std::size_t kMaxCurvesPerVertex = 32; // 2 flag bits each in a 64-bit VertexFlags

} // namespace

namespace detail {

int sideOfCurve(const SurfaceMesh& m, std::uint32_t x, std::uint32_t prev, std::uint32_t next, std::uint32_t y)
{
    if (y == prev || y == next) return 0;
    const std::uint32_t sp = m.findSlot(x, prev), sn = m.findSlot(x, next), sy = m.findSlot(x, y);
    if (sp == geodesy::kNone || sn == geodesy::kNone || sy == geodesy::kNone) return 0;
    double period = m.ringAngle(x);
    for (std::uint32_t s = m.slotBegin(x); s < m.slotEnd(x); ++s) {
        const std::uint32_t e = m.slotEdge(s);
        // A boundary vertex's polar angles do not wrap round; no neighbour lies in the gap.
        if (m.edgeFaceEnd(e) - m.edgeFaceBegin(e) < 2) {
            period += 2 * M_PI;
            break;
        }
    }
    auto ccw = [period](double from, double to) {
        double d = std::fmod(to - from, period);
        return d < 0 ? d + period : d;
    };
    const double an = m.slotAngle(sn);
    return ccw(an, m.slotAngle(sy)) < ccw(an, m.slotAngle(sp)) ? 1 : -1;
}

} // namespace detail

struct DualLoopBuilder::Impl {
    Impl(const TriangleMeshDomain& d, const CrossField& f, const DualLoopOptions& o)
        : domain(d), field(f), opts(o), cov4(d, f, 4), cov2(d, f, 2),
          mesh4(liftTriangleMesh(d, cov4)), mesh2(liftTriangleMesh(d, cov2))
    {}

    const TriangleMeshDomain& domain;
    const CrossField& field;
    DualLoopOptions opts;
    BranchedCovering cov4, cov2;
    LiftedTriangleMesh mesh4, mesh2;
    std::unique_ptr<SurfaceMesh> sm4, sm2;
    std::unique_ptr<geodesy::TensorNorm> norm;
    std::unique_ptr<geodesy::StvdMetaGraph> graph;
    std::vector<std::uint32_t> m4ToM2, deck2;
    std::vector<std::array<std::uint32_t, 2>> m2ToM4; ///< per M2 vertex: the M4 vertices over it
    std::vector<char> branch;
    /// Per M4 vertex: over a boundary vertex of the mesh (where curves end, thesis 5.3).
    std::vector<char> boundary;
    bool hasBoundary = false;
    /// Cells where accepted curves end: no second curve may end there.
    std::unordered_set<std::uint32_t> usedEnds;
    std::vector<DualLoop> accepted;
    /// Curves on M4 the front may not cross: both pre-images of every accepted loop's M2 image.
    std::vector<std::vector<std::uint32_t>> curves;
    std::vector<char> curveOpen; ///< per curve: the pre-image of an open curve (no wrap at the ends)
    /// Per M4 vertex: (curve, position on it), sorted by curve.
    std::vector<std::vector<std::pair<std::uint32_t, std::uint32_t>>> onCurve;
    /// The lifted feature curves on M2 (each once, not both pre-images), and whether each is open.
    std::vector<std::vector<std::uint32_t>> featureM2;
    std::vector<char> featureM2Open;
    FeatureCurveStats featureStats;
    /// Base mesh edges (cell pairs) accepted loops run along.
    std::unordered_set<std::uint64_t> loopEdges;
    /// Per meta-edge: whether a vertex of its chain lies on a curve (else walk() has nothing to do).
    std::vector<char> nearCurve;
    /// Per curve and position: where in sideTable the curveSide() of each neighbour of the
    /// vertex starts (one entry per slot); sideOfCurve() is dear and the curves are fixed.
    std::vector<std::vector<std::uint32_t>> sideOffset;
    std::vector<std::int8_t> sideTable;

    static std::uint64_t cellKey(std::uint32_t a, std::uint32_t b)
    {
        return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    }
    /// Edges of a vertex sequence: all n of a closed one, n − 1 of an open one.
    static std::size_t edges(const std::vector<std::uint32_t>& seq, bool open)
    {
        return open ? (seq.empty() ? 0 : seq.size() - 1) : seq.size();
    }
    int sharedEdges(const std::vector<std::uint32_t>& seq, bool open) const
    {
        int n = 0;
        for (std::size_t i = 0; i < edges(seq, open) && !loopEdges.empty(); ++i)
            n += int(loopEdges.count(cellKey(mesh4.vertexCell[seq[i]], mesh4.vertexCell[seq[(i + 1) % seq.size()]])));
        return n;
    }

    /// Neighbour of position @p pos on curve @p c; kNoIndex past the end of an open curve.
    std::uint32_t curveNeighbour(std::uint32_t c, std::uint32_t pos, int delta) const
    {
        const auto& cv = curves[c];
        const std::size_t n = cv.size();
        const long at = long(pos) + delta;
        if (curveOpen[c] && (at < 0 || at >= long(n))) return kNoIndex;
        return cv[std::size_t(at + long(n)) % n];
    }
    int curveSide(std::uint32_t c, std::uint32_t pos, std::uint32_t y) const
    {
        const std::uint32_t x = curves[c][pos];
        return detail::sideOfCurve(*sm4, x, curveNeighbour(c, pos, -1), curveNeighbour(c, pos, 1), y);
    }

    /// curveSide(c, pos, slotTarget(slot)) for a slot leaving curves[c][pos], from the table
    /// accept() fills.
    int curveSideBySlot(std::uint32_t c, std::uint32_t pos, std::uint32_t slot) const
    {
        return sideTable[sideOffset[c][pos] + (slot - sm4->slotBegin(curves[c][pos]))];
    }

    /// Runs the whisker state machine along meta-edge @p e's chain: false if the chain crosses
    /// a curve; @p to gets the states at the target.
    bool walk(std::uint32_t e, VertexFlags from, VertexFlags& to) const
    {
        struct State {
            std::uint32_t curve, pos;
            std::uint8_t st;
        };
        to = 0;
        if (!nearCurve[e]) return true;
        std::uint32_t x = graph->origin(e);
        std::array<State, kMaxCurvesPerVertex> bufA{}, bufB{};
        State* cur = bufA.data();
        State* next = bufB.data();
        std::size_t nc = 0;
        for (std::size_t j = 0; j < onCurve[x].size(); ++j)
            cur[nc++] = {onCurve[x][j].first, onCurve[x][j].second, std::uint8_t((from >> (2 * j)) & 3)};
        for (const std::uint32_t* s = graph->chainBegin(e); s != graph->chainEnd(e); ++s) {
            const std::uint32_t y = sm4->slotTarget(*s);
            const std::uint32_t back = sm4->slotTwin(*s); // y → x
            const bool backOk = back >= sm4->slotBegin(y) && back < sm4->slotEnd(y) && sm4->slotTarget(back) == x;
            std::size_t nn = 0;
            for (const auto& [c, py] : onCurve[y]) {
                std::uint8_t st = kFree;
                const State* at = nullptr;
                for (std::size_t j = 0; j < nc; ++j)
                    if (cur[j].curve == c) at = &cur[j];
                if (at && (curveNeighbour(c, at->pos, 1) == y || curveNeighbour(c, at->pos, -1) == y)) {
                    st = at->st; // running along the curve
                } else {
                    // arriving from one side
                    st = sideState(backOk ? curveSideBySlot(c, py, back) : curveSide(c, py, x));
                }
                next[nn++] = {c, py, st};
            }
            // Leaving a curve (or jumping along a chord of it) must go back to the side it came from.
            for (std::size_t j = 0; j < nc; ++j) {
                const State& a = cur[j];
                if (curveNeighbour(a.curve, a.pos, 1) == y || curveNeighbour(a.curve, a.pos, -1) == y) continue;
                const std::uint8_t leave = sideState(curveSideBySlot(a.curve, a.pos, *s));
                if (a.st != kFree && a.st != leave) return false;
            }
            std::swap(cur, next);
            nc = nn;
            x = y;
        }
        for (std::size_t j = 0; j < nc; ++j) to |= VertexFlags(cur[j].st) << (2 * j);
        return true;
    }

    /// The mesh path a meta-edge stands for, as the vertices after its origin. The chain measure
    /// only sees the chain's end points, so of the chains between two vertices the graph may
    /// keep a zigzag one; the shortest path with at most as many edges whose inner vertices are
    /// free (no branch point, no accepted loop, so it cannot cross one) represents the same
    /// step better. Falls back to the graph's chain, always when an end lies on an accepted
    /// loop: there the side the chain leaves or arrives on is what the whisker flags allowed.
    std::vector<std::uint32_t> straightChain(std::uint32_t e) const
    {
        const std::uint32_t u = graph->origin(e), w = graph->target(e);
        const std::size_t hops = onCurve[u].empty() && onCurve[w].empty()
                                     ? std::size_t(graph->chainEnd(e) - graph->chainBegin(e))
                                     : 0;
        struct Entry {
            std::uint32_t v;
            double len;
            std::uint32_t parent;
        };
        std::vector<std::vector<Entry>> layer(hops + 1);
        layer[0].push_back({u, 0.0, kNoIndex});
        double best = std::numeric_limits<double>::infinity();
        std::size_t bestLayer = 0, bestIndex = 0;
        for (std::size_t t = 1; t <= hops; ++t) {
            std::unordered_map<std::uint32_t, std::size_t> index;
            for (std::uint32_t i = 0; i < layer[t - 1].size(); ++i) {
                const Entry x = layer[t - 1][i];
                if (x.v == w) continue;
                if (t > 1 && (branch[x.v] || boundary[x.v] || !onCurve[x.v].empty())) continue;
                for (std::uint32_t sl = sm4->slotBegin(x.v); sl < sm4->slotEnd(x.v); ++sl) {
                    const std::uint32_t y = sm4->slotTarget(sl);
                    const double len = x.len + detail::norm(detail::sub(sm4->position(y), sm4->position(x.v)));
                    const auto [it, fresh] = index.emplace(y, layer[t].size());
                    if (fresh) layer[t].push_back({y, len, i});
                    else if (len < layer[t][it->second].len) layer[t][it->second] = {y, len, i};
                }
            }
            const auto it = index.find(w);
            if (it != index.end() && layer[t][it->second].len < best) {
                best = layer[t][it->second].len;
                bestLayer = t;
                bestIndex = it->second;
            }
        }
        if (bestLayer == 0) {
            std::vector<std::uint32_t> chain;
            for (const std::uint32_t* sl = graph->chainBegin(e); sl != graph->chainEnd(e); ++sl)
                chain.push_back(sm4->slotTarget(*sl));
            return chain;
        }
        std::vector<std::uint32_t> path(bestLayer);
        for (std::size_t t = bestLayer, i = bestIndex; t > 0; --t) {
            path[t - 1] = layer[t][i].v;
            i = layer[t][i].parent;
        }
        return path;
    }

    LoopVertex vertex(std::uint32_t v) const
    {
        LoopVertex lv;
        lv.m4Vertex = v;
        lv.cell = mesh4.vertexCell[v];
        lv.m2Vertex = m4ToM2[v];
        lv.position = sm4->position(v);
        return lv;
    }

    std::vector<std::uint32_t> m2Sequence(const std::vector<std::uint32_t>& seq) const
    {
        std::vector<std::uint32_t> m(seq.size());
        for (std::size_t i = 0; i < seq.size(); ++i) m[i] = m4ToM2[seq[i]];
        return m;
    }

    /// Visits every pair of opposite passes of a loop through the same M2 vertices (a run
    /// i..i+r against j−r..j) and reports whether pass two crosses pass one; stops when
    /// @p visit returns true.
    template <class Visit>
    void forEachSelfMeeting(const std::vector<std::uint32_t>& m, Visit&& visit) const
    {
        const std::size_t n = m.size();
        if (n < 3) return;
        auto at = [&](long i) { return m[std::size_t((i % long(n) + long(n)) % long(n))]; };
        std::unordered_map<std::uint32_t, std::vector<long>> where;
        for (std::size_t i = 0; i < n; ++i) where[m[i]].push_back(long(i));
        for (long i = 0; i < long(n); ++i) {
            const auto& w = where[m[std::size_t(i)]];
            for (long j : w) {
                if (j <= i) continue;
                if (at(i - 1) == at(j + 1)) continue; // not the start of the run
                long r = 0;
                while (i + r + 1 < j - r - 1 && at(i + r + 1) == at(j - r - 1)) ++r;
                const int in = detail::sideOfCurve(*sm2, at(i + r), at(i + r - 1), at(i + r + 1), at(j - r - 1));
                const int out = detail::sideOfCurve(*sm2, at(i), at(i - 1), at(i + 1), at(j + 1));
                const bool crossing = in != 0 && out != 0 && in != out;
                if (visit(std::size_t(i), std::size_t(j), crossing)) return;
            }
        }
    }

    /// Cuts out sub-loops between two visits of the same M4 vertex; keeps the part through the
    /// start (the longer one if both pass it). Returns the number removed.
    int removeLassos(std::vector<std::uint32_t>& seq) const
    {
        int removed = 0;
        for (bool again = true; again;) {
            again = false;
            std::unordered_map<std::uint32_t, std::size_t> first;
            for (std::size_t j = 0; j < seq.size() && !again; ++j) {
                const auto [it, fresh] = first.emplace(seq[j], j);
                if (fresh) continue;
                const std::size_t i = it->second;
                std::vector<std::uint32_t> inner(seq.begin() + long(i), seq.begin() + long(j));
                std::vector<std::uint32_t> outer(seq.begin() + long(j), seq.end());
                outer.insert(outer.end(), seq.begin(), seq.begin() + long(i));
                if (i == 0 && inner.size() > outer.size()) seq = inner;
                else if (i == 0) seq = outer;
                else seq.erase(seq.begin() + long(i), seq.begin() + long(j));
                ++removed;
                again = true;
            }
        }
        return removed;
    }

    /// Resolves one transversal self-crossing on M2 by cut-and-reconnect (thesis 5.2.1): the
    /// part between the two passes is reversed (on the opposite M4 sheets) and reconnected so
    /// the passes only graze. Returns false if there is none.
    bool reconnectOnce(std::vector<std::uint32_t>& seq, std::uint32_t start) const
    {
        const std::vector<std::uint32_t> m = m2Sequence(seq);
        std::size_t ci = 0, cj = 0;
        bool found = false;
        forEachSelfMeeting(m, [&](std::size_t i, std::size_t j, bool crossing) {
            if (!crossing || seq[i] == seq[j]) return false;
            ci = i;
            cj = j;
            found = true;
            return true;
        });
        if (!found) return false;
        const std::size_t n = seq.size();
        std::vector<std::uint32_t> out(seq.begin() + long(ci), seq.begin() + long(cj) + 1);
        for (std::size_t t = 1; t < n - (cj - ci); ++t) out.push_back(deck2[seq[(ci + n - t) % n]]);
        if (std::find(out.begin(), out.end(), start) == out.end()) {
            // The start lay on the reversed part: the same loop, traversed the other way.
            std::reverse(out.begin(), out.end());
            for (auto& v : out) v = deck2[v];
        }
        const auto it = std::find(out.begin(), out.end(), start);
        if (it != out.end()) std::rotate(out.begin(), it, out.end());
        seq.swap(out);
        return true;
    }

    bool adjacentCycle(const std::vector<std::uint32_t>& seq) const
    {
        for (std::size_t i = 0; i < seq.size(); ++i)
            if (sm4->findSlot(seq[i], seq[(i + 1) % seq.size()]) == geodesy::kNone) return false;
        return seq.size() >= 3;
    }

    /// An open curve: consecutive vertices adjacent, boundary vertices at both ends (over two
    /// different cells) and nowhere else.
    bool boundaryCurve(const std::vector<std::uint32_t>& seq) const
    {
        if (seq.size() < 3 || !boundary[seq.front()] || !boundary[seq.back()] ||
            mesh4.vertexCell[seq.front()] == mesh4.vertexCell[seq.back()])
            return false;
        for (std::size_t i = 0; i + 1 < seq.size(); ++i) {
            if (sm4->findSlot(seq[i], seq[i + 1]) == geodesy::kNone) return false;
            if (i > 0 && boundary[seq[i]]) return false;
        }
        return true;
    }

    DualLoop makeLoop(const std::vector<std::uint32_t>& seq, bool open = false) const
    {
        DualLoop loop;
        loop.found = true;
        loop.open = open;
        for (std::uint32_t v : seq) loop.vertices.push_back(vertex(v));
        for (std::size_t i = 0; i < edges(seq, open); ++i)
            loop.length += detail::norm(detail::sub(sm4->position(seq[(i + 1) % seq.size()]), sm4->position(seq[i])));
        return loop;
    }

    /// Transversal crossings of @p b with @p a on M2. @p a may pass a vertex more than once (a
    /// loop may graze itself on M2): every pass of a is a curve of its own, and a run of b along
    /// one pass is read against that pass. With one pass per vertex only, a stretch of b along
    /// the second pass of a grazing vertex was read against the first, and a crossing there went
    /// unseen (rocker-arm.obj with 256 rounding solves: loops 6 and 8 crossed on M2, D1).
    int crossings(const std::vector<std::uint32_t>& a, bool aOpen, const std::vector<std::uint32_t>& b, bool bOpen) const
    {
        const std::size_t na = a.size(), nb = b.size();
        if (na < (aOpen ? 2 : 3) || nb < 3) return 0;
        std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> passes;
        for (std::uint32_t i = 0; i < na; ++i) passes[a[i]].push_back(i);
        // Past the end of an open curve there is no vertex (kNoIndex: sideOfCurve gives 0).
        auto at = [](const std::vector<std::uint32_t>& c, bool open, long i) {
            const long n = long(c.size());
            if (open && (i < 0 || i >= n)) return kNoIndex;
            return c[std::size_t((i % n + n) % n)];
        };
        auto atA = [&](long i) { return at(a, aOpen, i); };
        auto atB = [&](long i) { return at(b, bOpen, i); };
        int count = 0;
        for (long i = 0; i < long(nb); ++i) {
            const auto it = passes.find(b[std::size_t(i)]);
            if (it == passes.end()) continue;
            for (const std::uint32_t p : it->second) {
                const std::uint32_t prevA = atA(long(p) - 1), nextA = atA(long(p) + 1), prevB = atB(i - 1);
                if (prevB != kNoIndex && (prevB == prevA || prevB == nextA)) continue; // inside a run along this pass, not its start
                // The run b[i] .. b[i + len] along this pass, in the direction b leaves.
                const std::uint32_t b1 = atB(i + 1);
                const long dir = b1 == kNoIndex ? 0 : b1 == nextA ? 1 : b1 == prevA ? -1 : 0;
                long q = long(p), len = 0;
                if (dir != 0)
                    while (len + 1 < long(nb) && atA(q + dir) != kNoIndex && atA(q + dir) == atB(i + len + 1)) {
                        q += dir;
                        ++len;
                    }
                const int in = detail::sideOfCurve(*sm2, a[p], prevA, nextA, prevB);
                const int out = detail::sideOfCurve(*sm2, atA(q), atA(q - 1), atA(q + 1), atB(i + len + 1));
                if (in != 0 && out != 0 && in != out) ++count;
            }
        }
        return count;
    }
    /// Whether an M2 sequence crosses no lifted feature curve.
    bool clearOfFeatures(const std::vector<std::uint32_t>& m2, bool open) const
    {
        for (std::size_t f = 0; f < featureM2.size(); ++f)
            if (crossings(featureM2[f], featureM2Open[f] != 0, m2, open) > 0) return false;
        return true;
    }

    /// Registers an M4 curve the front may run along but not cross (an accepted loop's
    /// pre-image or a lifted feature), marking its vertices in @p touched.
    void addCurve(const std::vector<std::uint32_t>& cv, bool open, std::vector<char>& touched)
    {
        const std::uint32_t id = std::uint32_t(curves.size());
        for (std::uint32_t p = 0; p < cv.size(); ++p)
            if (onCurve[cv[p]].size() >= kMaxCurvesPerVertex)
                throw RuntimeError("", "dual loops: more than 32 loops through one vertex");
        curves.push_back(cv);
        curveOpen.push_back(open ? 1 : 0);
        std::vector<std::uint32_t>& offsets = sideOffset.emplace_back(cv.size());
        for (std::uint32_t p = 0; p < cv.size(); ++p) {
            const std::uint32_t x = cv[p];
            onCurve[x].emplace_back(id, p);
            touched[x] = 1;
            offsets[p] = std::uint32_t(sideTable.size());
            for (std::uint32_t sl = sm4->slotBegin(x); sl < sm4->slotEnd(x); ++sl)
                sideTable.push_back(std::int8_t(curveSide(id, p, sm4->slotTarget(sl))));
        }
    }
    /// Static whiskers: meta-edges that cross a curve inside their chain are never allowed.
    void forbidCrossingMetaEdges(const std::vector<char>& touched)
    {
        geodesy::StvdMetaGraph& g = *graph;
        for (std::uint32_t e = 0; e < g.metaEdgeCount(); ++e) {
            bool near = touched[g.origin(e)] != 0;
            for (const std::uint32_t* sl = g.chainBegin(e); sl != g.chainEnd(e) && !near; ++sl)
                near = touched[sm4->slotTarget(*sl)] != 0;
            if (!near) continue;
            nearCurve[e] = 1;
            if (g.forbidden(e)) continue;
            VertexFlags to = 0;
            if (!walk(e, 0, to)) g.setForbidden(e, true);
        }
        g.listAllowed();
    }

    void liftFeatures(double angleDeg);

    std::vector<std::uint32_t> m4Sequence(const DualLoop& l) const
    {
        std::vector<std::uint32_t> s;
        for (const auto& v : l.vertices) s.push_back(v.m4Vertex);
        return s;
    }
    std::vector<std::uint32_t> m2Sequence(const DualLoop& l) const
    {
        std::vector<std::uint32_t> s;
        for (const auto& v : l.vertices) s.push_back(v.m2Vertex);
        return s;
    }
};

DualLoopBuilder::DualLoopBuilder(const TriangleMeshDomain& d, const CrossField& f, const DualLoopOptions& o)
{
    if (!(o.alpha >= 1) || !std::isfinite(o.alpha))
        throw InputError("", "dual loops: alpha must be a finite number >= 1, got " + std::to_string(o.alpha));
    if (o.k < 1) throw InputError("", "dual loops: STVD depth k must be >= 1, got " + std::to_string(o.k));
    if (!(o.maxDeviationDeg > 0 && o.maxDeviationDeg < 90))
        throw InputError("", "dual loops: maximal deviation must be in (0, 90) degrees, got " +
                                 std::to_string(o.maxDeviationDeg));
    if (!(o.alongLoopCostFactor >= 1) || !std::isfinite(o.alongLoopCostFactor))
        throw InputError("", "dual loops: the along-loop cost factor must be a finite number >= 1, got " +
                                 std::to_string(o.alongLoopCostFactor));
    mImpl = std::make_unique<Impl>(d, f, o);
    Impl& m = *mImpl;

    // === The covering meshes; the M4 one carries the lifted direction field per triangle.
    m.sm4 = std::make_unique<SurfaceMesh>(m.mesh4.geometry);
    m.sm2 = std::make_unique<SurfaceMesh>(m.mesh2.geometry);
    if (m.sm4->faceCount() != m.cov4.liftedSampleCount())
        throw RuntimeError("", "dual loops: the covering mesh lost triangles");
    const std::size_t nv4 = m.sm4->vertexCount();
    m.m4ToM2.assign(nv4, kNoIndex);
    m.deck2.assign(nv4, kNoIndex);
    m.branch.assign(nv4, 0);
    m.onCurve.assign(nv4, {});
    std::vector<geodesy::Vec3> dirs(m.sm4->faceCount());
    for (std::uint32_t ls = 0; ls < m.cov4.liftedSampleCount(); ++ls) {
        dirs[ls] = m.cov4.direction(ls);
        const std::uint32_t s = m.cov4.sampleOf(ls);
        const int i = m.cov4.sheetOf(ls);
        const auto& t4 = m.sm4->triangle(ls);
        const auto& t4r = m.sm4->triangle(m.cov4.deck(ls, 2));
        const std::uint32_t* t2 = m.mesh2.geometry.faceBegin(m.cov2.liftedSample(s, i));
        for (int k = 0; k < 3; ++k) {
            m.m4ToM2[t4[k]] = t2[k];
            m.deck2[t4[k]] = t4r[k];
        }
    }
    for (std::uint32_t v = 0; v < nv4; ++v) m.branch[v] = m.mesh4.vertexRamification[v] > 1;
    m.m2ToM4.assign(m.sm2->vertexCount(), {kNoIndex, kNoIndex});
    for (std::uint32_t v = 0; v < nv4; ++v) {
        auto& over = m.m2ToM4[m.m4ToM2[v]];
        if (over[0] == kNoIndex) over[0] = v;
        else if (over[0] != v && over[1] == kNoIndex) over[1] = v;
    }
    m.boundary.assign(nv4, 0);
    for (std::uint32_t v = 0; v < nv4; ++v) {
        m.boundary[v] = d.cell(m.mesh4.vertexCell[v]).boundary ? 1 : 0;
        m.hasBoundary = m.hasBoundary || m.boundary[v];
    }

    // === c_α as a tensor norm, its meta-graph, and the static constraints.
    m.norm = std::make_unique<geodesy::TensorNorm>(geodesy::directionFieldNorm(*m.sm4, dirs, o.alpha));
    m.graph = std::make_unique<geodesy::StvdMetaGraph>(*m.norm, o.k);
    const double cosMax = std::cos(o.maxDeviationDeg * M_PI / 180) - 1e-9;
    geodesy::StvdMetaGraph& g = *m.graph;
    for (std::uint32_t e = 0; e < g.metaEdgeCount(); ++e) {
        // Fronts stop at the boundary: no step leaves a boundary vertex or runs through one
        // (a chain may end on one, where a curve then ends).
        bool bad = m.branch[g.origin(e)] != 0 || m.boundary[g.origin(e)] != 0;
        for (const std::uint32_t* s = g.chainBegin(e); s + 1 < g.chainEnd(e) && !bad; ++s)
            bad = m.boundary[m.sm4->slotTarget(*s)] != 0;
        const geodesy::Vec3 D = geodesy::operator-(m.sm4->position(g.target(e)), m.sm4->position(g.origin(e)));
        for (const std::uint32_t* s = g.chainBegin(e); s != g.chainEnd(e) && !bad; ++s) {
            bad = m.branch[m.sm4->slotTarget(*s)] != 0;
            const std::uint32_t edge = m.sm4->slotEdge(*s);
            for (std::uint32_t i = m.sm4->edgeFaceBegin(edge); i < m.sm4->edgeFaceEnd(edge) && !bad; ++i) {
                const std::uint32_t face = m.sm4->edgeFace(i);
                const geodesy::Vec3& nrm = m.sm4->faceNormal(face);
                const geodesy::Vec3 p = geodesy::operator-(D, geodesy::operator*(geodesy::dot(D, nrm), nrm));
                const double len = geodesy::norm(p);
                bad = !(len > 0) || geodesy::dot(p, dirs[face]) < cosMax * len;
            }
        }
        if (bad) g.setForbidden(e, true);
    }
    g.listAllowed();
    m.nearCurve.assign(g.metaEdgeCount(), 0);
    if (o.featureAngleDeg > 0) m.liftFeatures(o.featureAngleDeg);
}

void DualLoopBuilder::Impl::liftFeatures(double angleDeg)
{
    // === Each sharp edge on the sheet of a side's field that runs along it, in both
    // directions (the two pre-images of its M2 image); 20° as the boundary rows of stage 3.
    const double cosTol = std::cos(20 * M_PI / 180);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> lifted;
    for (const std::uint32_t l : sharpFeatureLinks(domain, angleDeg)) {
        ++featureStats.edges;
        const DomainLink& k = domain.link(l);
        const auto ca = domain.sampleCells(k.a), cb = domain.sampleCells(k.b);
        std::array<std::uint32_t, 2> ends{kNoIndex, kNoIndex};
        int found = 0;
        for (int i = 0; i < 3; ++i)
            if (found < 2 && std::find(cb.begin(), cb.end(), ca[std::size_t(i)]) != cb.end()) ends[std::size_t(found++)] = ca[std::size_t(i)];
        if (found < 2) continue;
        const detail::V3 along = detail::sub(domain.cell(ends[1]).position, domain.cell(ends[0]).position);
        const double len = detail::norm(along);
        bool done = false;
        for (const std::uint32_t sample : {k.a, k.b}) {
            if (done || !(len > 0)) break;
            int best = 0;
            double bestDot = -2;
            for (int sheet = 0; sheet < 4; ++sheet) {
                const double c = detail::dot(cov4.direction(cov4.liftedSample(sample, sheet)), along) / len;
                if (c > bestDot) bestDot = c, best = sheet;
            }
            if (bestDot < cosTol) continue;
            const auto corners = domain.sampleCells(sample);
            const auto& t = sm4->triangle(cov4.liftedSample(sample, best));
            std::uint32_t u = kNoIndex, v = kNoIndex;
            for (int c = 0; c < 3; ++c) {
                if (corners[std::size_t(c)] == ends[0]) u = t[std::size_t(c)];
                if (corners[std::size_t(c)] == ends[1]) v = t[std::size_t(c)];
            }
            lifted.emplace_back(u, v);
            lifted.emplace_back(deck2[v], deck2[u]);
            done = true;
        }
        if (!done) ++featureStats.unalignedEdges;
    }
    if (lifted.empty()) return;
    std::sort(lifted.begin(), lifted.end());
    lifted.erase(std::unique(lifted.begin(), lifted.end()), lifted.end());

    // === Chains: a curve runs on through a vertex with one lifted edge in and one out, and
    // ends elsewhere (a corner, where the lift changes sheet; a branch; a branch point).
    const std::size_t nv = sm4->vertexCount();
    std::vector<std::uint32_t> outEdge(nv, kNoIndex), outs(nv, 0), ins(nv, 0);
    for (std::uint32_t i = 0; i < lifted.size(); ++i) {
        ++outs[lifted[i].first];
        ++ins[lifted[i].second];
        outEdge[lifted[i].first] = i;
    }
    auto through = [&](std::uint32_t x) { return outs[x] == 1 && ins[x] == 1 && !branch[x]; };
    std::vector<char> used(lifted.size(), 0), touched(nv, 0);
    std::set<std::pair<std::uint32_t, std::uint32_t>> storedM2;
    auto add = [&](const std::vector<std::uint32_t>& chain, bool open) {
        addCurve(chain, open, touched);
        const std::vector<std::uint32_t> m2 = m2Sequence(chain);
        if (storedM2.count({m2[1], m2[0]})) return; // the other pre-image of a stored curve
        for (std::size_t i = 0; i + 1 < m2.size(); ++i) storedM2.insert({m2[i], m2[i + 1]});
        if (!open) storedM2.insert({m2.back(), m2.front()});
        featureM2.push_back(m2);
        featureM2Open.push_back(open ? 1 : 0);
        ++featureStats.curves;
    };
    auto follow = [&](std::uint32_t e, std::vector<std::uint32_t>& chain) {
        chain.assign(1, lifted[e].first);
        for (;;) {
            used[e] = 1;
            const std::uint32_t y = lifted[e].second;
            if (y == chain.front()) return false; // closed
            chain.push_back(y);
            if (!through(y) || used[outEdge[y]]) return true;
            e = outEdge[y];
        }
    };
    std::vector<std::uint32_t> chain;
    for (std::uint32_t e = 0; e < lifted.size(); ++e)
        if (!used[e] && !through(lifted[e].first)) {
            follow(e, chain);
            add(chain, true);
        }
    // What is left are closed chains through vertices that all continue them.
    for (std::uint32_t e = 0; e < lifted.size(); ++e)
        if (!used[e]) {
            const bool open = follow(e, chain);
            add(chain, open || chain.size() < 3);
        }
    forbidCrossingMetaEdges(touched);
}

DualLoopBuilder::~DualLoopBuilder() = default;

std::uint32_t DualLoopBuilder::m4Vertex(std::uint32_t cell, std::uint32_t sample, int sheet) const
{
    const Impl& m = *mImpl;
    if (sample >= m.domain.sampleCount()) return kNoIndex;
    const auto corners = m.domain.sampleCells(sample);
    const auto& t = m.sm4->triangle(m.cov4.liftedSample(sample, sheet));
    for (int k = 0; k < 3; ++k)
        if (corners[k] == cell) return t[k];
    return kNoIndex;
}

std::uint32_t DualLoopBuilder::reversedM4Vertex(std::uint32_t v) const { return mImpl->deck2[v]; }
bool DualLoopBuilder::isBranchPoint(std::uint32_t v) const { return mImpl->branch[v] != 0; }
const BranchedCovering& DualLoopBuilder::m4() const { return mImpl->cov4; }
const BranchedCovering& DualLoopBuilder::m2() const { return mImpl->cov2; }
const std::vector<DualLoop>& DualLoopBuilder::accepted() const { return mImpl->accepted; }
std::size_t DualLoopBuilder::metaEdgeCount() const { return mImpl->graph->metaEdgeCount(); }

std::size_t DualLoopBuilder::forbiddenMetaEdgeCount() const
{
    std::size_t n = 0;
    for (std::uint32_t e = 0; e < mImpl->graph->metaEdgeCount(); ++e) n += mImpl->graph->forbidden(e);
    return n;
}

DualLoop DualLoopBuilder::build(std::uint32_t start) const
{
    const Impl& m = *mImpl;
    const geodesy::StvdMetaGraph& g = *m.graph;
    if (start >= m.sm4->vertexCount())
        throw InputError("", "dual loops: start vertex " + std::to_string(start) + " out of range");
    if (m.branch[start] || m.boundary[start]) return {};
    const bool constrained = m.opts.forbidCrossings && !m.curves.empty();

    std::vector<std::vector<std::uint32_t>> acceptedM2;
    for (const DualLoop& a : m.accepted) acceptedM2.push_back(m.m2Sequence(a));
    // No crossing of an accepted loop or curve, nor of a lifted feature, on M2.
    auto clearOnM2 = [&](const std::vector<std::uint32_t>& m2, bool open) {
        if (!m.opts.forbidCrossings) return true;
        for (std::size_t i = 0; i < acceptedM2.size(); ++i)
            if (m.crossings(acceptedM2[i], m.accepted[i].open, m2, open) != 0) return false;
        return m.clearOfFeatures(m2, open);
    };
    // The closed-loop search below never passes a boundary vertex (the meta-graph forbids it).
    std::vector<std::uint32_t> predecessor(m.sm4->vertexCount(), kNoIndex);

    // === One closing meta-edge (u → start) expanded into a cycle of M4 vertices, repaired
    // locally (lassos on M4, self-crossings on M2) and validated: simple on M4, no
    // self-crossing on M2, no crossing of accepted loops. Not found if it fails.
    struct Closing {
        double cost;
        std::uint32_t edge;
    };
    // Vertices from a source to an end along a propagation tree, with the meta-edges used.
    auto trace = [&](std::uint32_t from, std::uint32_t end, const std::vector<std::uint32_t>& pred,
                     std::vector<std::uint32_t>& metas) {
        metas.clear();
        for (std::uint32_t v = end; v != from;) {
            const std::uint32_t e = pred[v];
            metas.push_back(e);
            v = g.origin(e);
        }
        std::reverse(metas.begin(), metas.end());
        std::vector<std::uint32_t> seq{from};
        for (std::uint32_t e : metas) {
            const std::vector<std::uint32_t> step = m.straightChain(e);
            seq.insert(seq.end(), step.begin(), step.end());
        }
        return seq;
    };
    auto attempt = [&](const Closing& closing) -> DualLoop {
        std::vector<std::uint32_t> metas;
        std::vector<std::uint32_t> seq = trace(start, g.origin(closing.edge), predecessor, metas);
        metas.push_back(closing.edge);
        const std::vector<std::uint32_t> last = m.straightChain(closing.edge);
        seq.insert(seq.end(), last.begin(), last.end());
        seq.pop_back(); // the start again

        int lassos = m.removeLassos(seq), reconnections = 0;
        while (reconnections < 16 && m.reconnectOnce(seq, start)) {
            ++reconnections;
            lassos += m.removeLassos(seq);
        }
        if (seq.empty() || seq.front() != start || !m.adjacentCycle(seq)) return {};
        std::vector<std::uint32_t> sorted = seq;
        std::sort(sorted.begin(), sorted.end());
        if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return {};
        bool ok = true;
        const std::vector<std::uint32_t> m2 = m.m2Sequence(seq);
        m.forEachSelfMeeting(m2, [&](std::size_t, std::size_t, bool crossing) { return !(ok = !crossing); });
        if (!ok || !clearOnM2(m2, false)) return {};
        DualLoop loop = m.makeLoop(seq);
        loop.cost = closing.cost;
        loop.alphaCost = 0;
        for (std::uint32_t e : metas) loop.alphaCost += g.weight(e);
        loop.sharedEdges = m.sharedEdges(seq, false);
        loop.reconnections = reconnections;
        loop.lassosRemoved = lassos;
        return loop;
    };

    // === Front propagation on M4 from the start, closing meta-edges back into it tried
    // cheapest first (ties: smaller meta-edge id). Once a vertex settles at distance d, every
    // closing not yet known costs at least d, so those cheaper than d can be tried already:
    // the propagation stops at the first valid one instead of covering all of M4, and tries
    // the same closings in the same order as a full propagation would.
    auto later = [](const Closing& a, const Closing& b) { return a.cost > b.cost || (a.cost == b.cost && a.edge > b.edge); };
    std::priority_queue<Closing, std::vector<Closing>, decltype(later)> closings(later);
    const std::size_t maxTries = std::size_t(std::max(1, m.opts.maxClosingCandidates));
    std::size_t tried = 0;
    DualLoop result;
    auto tryCheaperThan = [&](double bound) {
        while (!result.found && tried < maxTries && !closings.empty() && closings.top().cost < bound) {
            const Closing c = closings.top();
            closings.pop();
            ++tried;
            result = attempt(c);
        }
        return result.found || tried >= maxTries;
    };
    // Meta-edges into the start come from its k-ring (the graph's chains are hop-shortest).
    std::vector<std::uint32_t> closingEdge(m.sm4->vertexCount(), kNoIndex);
    {
        std::vector<std::uint32_t> ring{start}, frontier{start}, nextFrontier;
        std::vector<char> seen(m.sm4->vertexCount(), 0);
        seen[start] = 1;
        for (int hop = 1; hop <= g.k() && !frontier.empty(); ++hop) {
            nextFrontier.clear();
            for (std::uint32_t x : frontier)
                for (std::uint32_t s = m.sm4->slotBegin(x); s < m.sm4->slotEnd(x); ++s) {
                    const std::uint32_t y = m.sm4->slotTarget(s);
                    if (seen[y]) continue;
                    seen[y] = 1;
                    ring.push_back(y);
                    nextFrontier.push_back(y);
                }
            frontier.swap(nextFrontier);
        }
        for (std::uint32_t u : ring) {
            if (u == start) continue;
            std::uint32_t lo = g.edgeBegin(u), hi = g.edgeEnd(u);
            while (lo < hi) {
                const std::uint32_t mid = lo + (hi - lo) / 2;
                if (g.target(mid) < start) lo = mid + 1;
                else hi = mid;
            }
            if (lo != g.edgeEnd(u) && g.target(lo) == start) closingEdge[u] = lo;
        }
    }
    geodesy::MetaGraphQuery q;
    if (constrained)
        q.transition = [&m](std::uint32_t e, VertexFlags from, VertexFlags& to) { return m.walk(e, from, to); };
    // The first boundary vertex the front settles where no accepted curve ends (thesis 5.3).
    auto freeEnd = [&m](std::uint32_t u) { return m.boundary[u] && !m.usedEnds.count(m.mesh4.vertexCell[u]); };
    std::uint32_t forwardEnd = kNoIndex;
    double forwardDistance = std::numeric_limits<double>::infinity();
    q.settled = [&](std::uint32_t u, double d, std::uint32_t pred, VertexFlags flags) {
        predecessor[u] = pred;
        if (forwardEnd == kNoIndex && u != start && freeEnd(u)) forwardEnd = u, forwardDistance = d;
        if (tryCheaperThan(d)) return true;
        const std::uint32_t lo = closingEdge[u];
        if (lo == kNoIndex || g.forbidden(lo)) return false;
        VertexFlags to = 0;
        if (constrained && !m.walk(lo, flags, to)) return false;
        closings.push({d + g.cost(lo), lo});
        return false;
    };
    g.distance({start}, q, m.opts.progress);
    tryCheaperThan(std::numeric_limits<double>::infinity());
    result.closingsTried = result.found ? int(tried) : 0;
    if (!m.hasBoundary || forwardEnd == kNoIndex) return result.found ? result : DualLoop{};

    // === Boundaries (thesis 5.3): a second front from the start in the opposite direction (on
    // the opposite M4 sheet). Two fronts of radius r meet once the loop has length 2r, and both
    // reach the boundary at radius max(forward, backward): the curve wins if that comes first.
    const double loopHalf = result.found ? result.cost / 2 : std::numeric_limits<double>::infinity();
    if (!(forwardDistance < loopHalf)) return result;
    const std::uint32_t back = m.deck2[start];
    std::vector<std::uint32_t> backPredecessor(m.sm4->vertexCount(), kNoIndex);
    std::uint32_t backwardEnd = kNoIndex;
    double backwardDistance = std::numeric_limits<double>::infinity();
    geodesy::MetaGraphQuery qb;
    qb.transition = q.transition;
    qb.settled = [&](std::uint32_t u, double d, std::uint32_t pred, VertexFlags) {
        backPredecessor[u] = pred;
        if (d >= loopHalf) return true;
        if (u != back && freeEnd(u) && m.mesh4.vertexCell[u] != m.mesh4.vertexCell[forwardEnd]) {
            backwardEnd = u;
            backwardDistance = d;
            return true;
        }
        return false;
    };
    g.distance({back}, qb, nullptr);
    if (backwardEnd == kNoIndex) return result;
    std::vector<std::uint32_t> metasF, metasB;
    const std::vector<std::uint32_t> fwd = trace(start, forwardEnd, predecessor, metasF);
    const std::vector<std::uint32_t> bwd = trace(back, backwardEnd, backPredecessor, metasB);
    // The backward half walked the other way round on the sheets of the forward direction.
    std::vector<std::uint32_t> seq;
    for (std::size_t i = bwd.size(); i-- > 1;) seq.push_back(m.deck2[bwd[i]]);
    seq.insert(seq.end(), fwd.begin(), fwd.end());
    bool ok = m.boundaryCurve(seq);
    if (ok) {
        std::vector<std::uint32_t> sorted = seq;
        std::sort(sorted.begin(), sorted.end());
        ok = std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
    }
    const std::vector<std::uint32_t> m2 = m.m2Sequence(seq);
    if (ok) m.forEachSelfMeeting(m2, [&](std::size_t, std::size_t, bool crossing) { return !(ok = !crossing); });
    if (!ok || !clearOnM2(m2, true)) return result; // the two halves cross each other or an accepted loop on M2
    DualLoop curve = m.makeLoop(seq, true);
    curve.cost = forwardDistance + backwardDistance;
    curve.alphaCost = 0;
    for (std::uint32_t e : metasF) curve.alphaCost += g.weight(e);
    for (std::uint32_t e : metasB) curve.alphaCost += g.weight(e);
    curve.sharedEdges = m.sharedEdges(seq, true);
    return curve;
}

DualLoop DualLoopBuilder::liftCycle(std::uint32_t start, const std::vector<std::uint32_t>& cells) const
{
    const Impl& m = *mImpl;
    if (start >= m.sm4->vertexCount() || cells.size() < 3 || m.mesh4.vertexCell[start] != cells[0]) return {};
    std::vector<std::uint32_t> seq{start};
    std::uint32_t cur = start;
    for (std::size_t t = 1; t <= cells.size(); ++t) {
        const std::uint32_t c = cells[t % cells.size()];
        std::uint32_t nextV = kNoIndex;
        for (std::uint32_t s = m.sm4->slotBegin(cur); s < m.sm4->slotEnd(cur); ++s)
            if (m.mesh4.vertexCell[m.sm4->slotTarget(s)] == c) nextV = m.sm4->slotTarget(s);
        if (nextV == kNoIndex || m.branch[nextV]) return {};
        cur = nextV;
        if (t < cells.size()) seq.push_back(cur);
    }
    if (cur != start) return {};
    return m.makeLoop(seq);
}

void DualLoopBuilder::accept(const DualLoop& loop)
{
    Impl& m = *mImpl;
    const std::vector<std::uint32_t> seq = m.m4Sequence(loop);
    if (!loop.found || (loop.open ? !m.boundaryCurve(seq) : !m.adjacentCycle(seq)))
        throw InputError("", loop.open ? "dual loops: accepted curve is not a path on M4 between two boundary vertices"
                                       : "dual loops: accepted loop is not a closed cycle on M4");
    if (loop.open && (m.usedEnds.count(loop.vertices.front().cell) || m.usedEnds.count(loop.vertices.back().cell)))
        throw InputError("", "dual loops: accepted curve ends where another curve ends");
    std::vector<std::uint32_t> sorted = seq;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
        throw InputError("", "dual loops: accepted loop repeats an M4 vertex");
    m.accepted.push_back(loop);
    if (loop.open) {
        m.usedEnds.insert(loop.vertices.front().cell);
        m.usedEnds.insert(loop.vertices.back().cell);
    }

    // === Steps along its mesh edges cost more from now on (where loops share edges the
    // factor applies once, it does not compound).
    bool added = false;
    for (std::size_t i = 0; i < Impl::edges(seq, loop.open); ++i)
        added |= m.loopEdges.insert(m.cellKey(m.mesh4.vertexCell[seq[i]], m.mesh4.vertexCell[seq[(i + 1) % seq.size()]])).second;
    if (added && m.opts.alongLoopCostFactor != 1) {
        const SurfaceMesh& sm = *m.sm4;
        std::vector<double> factor(sm.edgeCount(), 1.0);
        for (std::uint32_t v = 0; v < sm.vertexCount(); ++v)
            for (std::uint32_t s = sm.slotBegin(v); s < sm.slotEnd(v); ++s)
                if (m.loopEdges.count(m.cellKey(m.mesh4.vertexCell[v], m.mesh4.vertexCell[sm.slotTarget(s)])))
                    factor[sm.slotEdge(s)] = m.opts.alongLoopCostFactor;
        m.graph->setMeshEdgeCostFactors(factor);
    }
    if (!m.opts.forbidCrossings) return;

    // === Both pre-images of its M2 image become curves the front may run along, not cross.
    std::vector<char> touched(m.sm4->vertexCount(), 0);
    std::vector<std::uint32_t> reversed(seq.size());
    for (std::size_t i = 0; i < seq.size(); ++i) reversed[i] = m.deck2[seq[i]];
    m.addCurve(seq, loop.open, touched);
    m.addCurve(reversed, loop.open, touched);
    m.forbidCrossingMetaEdges(touched);
}

DualLoop DualLoopBuilder::repairOnM2(const DualLoop& loop) const
{
    const Impl& m = *mImpl;
    std::vector<std::uint32_t> seq = m.m4Sequence(loop);
    if (!loop.found || seq.empty()) return {};
    if (loop.open) return m.boundaryCurve(seq) ? loop : DualLoop{}; // built whole, nothing to repair
    const std::uint32_t start = seq.front();
    int lassos = m.removeLassos(seq), reconnections = 0;
    while (reconnections < 16 && m.reconnectOnce(seq, start)) {
        ++reconnections;
        lassos += m.removeLassos(seq);
    }
    if (!m.adjacentCycle(seq)) return {};
    DualLoop out = m.makeLoop(seq);
    out.cost = loop.cost;
    out.alphaCost = loop.alphaCost;
    out.sharedEdges = mImpl->sharedEdges(seq, false);
    out.reconnections = reconnections;
    out.lassosRemoved = lassos;
    return out;
}

int DualLoopBuilder::crossingsOnM2(const DualLoop& a, const DualLoop& b) const
{
    return mImpl->crossings(mImpl->m2Sequence(a), a.open, mImpl->m2Sequence(b), b.open);
}

int DualLoopBuilder::featureCrossingsOnM2(const DualLoop& loop) const
{
    const Impl& m = *mImpl;
    const std::vector<std::uint32_t> m2 = m.m2Sequence(loop);
    int n = 0;
    for (std::size_t f = 0; f < m.featureM2.size(); ++f) n += m.crossings(m.featureM2[f], m.featureM2Open[f] != 0, m2, loop.open);
    return n;
}

const FeatureCurveStats& DualLoopBuilder::featureCurves() const { return mImpl->featureStats; }

std::array<std::vector<std::uint32_t>, 2> DualLoopBuilder::liftPathToM2(const std::vector<std::uint32_t>& cells) const
{
    const Impl& m = *mImpl;
    std::array<std::vector<std::uint32_t>, 2> lifts;
    if (cells.empty() || cells[0] >= m.domain.cellCount()) return lifts;
    const std::uint32_t lc0 = m.cov2.liftedCellBegin(cells[0]);
    if (m.cov2.liftedCellEnd(cells[0]) - lc0 != 2 || m.domain.cell(cells[0]).boundary) return lifts; // a branch point
    for (int sheet = 0; sheet < 2; ++sheet) {
        std::vector<std::uint32_t>& path = lifts[std::size_t(sheet)];
        path.push_back(lc0 + std::uint32_t(sheet)); // lifted vertex = lifted cell
        for (std::size_t i = 1; i < cells.size(); ++i) {
            const std::uint32_t w = path.back();
            std::uint32_t next = kNoIndex;
            for (std::uint32_t sl = m.sm2->slotBegin(w); sl < m.sm2->slotEnd(w); ++sl)
                if (m.mesh2.vertexCell[m.sm2->slotTarget(sl)] == cells[i]) next = m.sm2->slotTarget(sl);
            if (next == kNoIndex || m.mesh2.vertexRamification[next] > 1 || m.domain.cell(cells[i]).boundary)
                return {};
            path.push_back(next);
        }
    }
    return lifts;
}

int DualLoopBuilder::crossingsOnM2(const std::vector<std::uint32_t>& m2Path, const DualLoop& loop) const
{
    return mImpl->crossings(m2Path, true, mImpl->m2Sequence(loop), loop.open);
}

std::vector<std::uint32_t> DualLoopBuilder::m4VerticesOver(std::uint32_t m2Vertex) const
{
    std::vector<std::uint32_t> out;
    if (m2Vertex >= mImpl->m2ToM4.size()) return out;
    for (std::uint32_t v : mImpl->m2ToM4[m2Vertex])
        if (v != kNoIndex) out.push_back(v);
    return out;
}

int DualLoopBuilder::sharedEdges(const DualLoop& loop) const
{
    return mImpl->sharedEdges(mImpl->m4Sequence(loop), loop.open);
}

int DualLoopBuilder::selfCrossingsOnM2(const DualLoop& loop) const
{
    int n = 0;
    mImpl->forEachSelfMeeting(mImpl->m2Sequence(loop), [&](std::size_t, std::size_t, bool crossing) {
        n += crossing;
        return false;
    });
    return n;
}

} // namespace quadcrust::layout
