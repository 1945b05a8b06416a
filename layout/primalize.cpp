// SPDX-License-Identifier: MPL-2.0
/// @file primalize.cpp
/// @brief Primalisation of a dual loop arrangement (thesis 5.2.3, [CBK12]): regions by
/// union–find over faces (and the strips between loops sharing edges), crossings as
/// interleaving chords of vertex rings, segments, arcs with breadth-first face chains, the
/// rotation system, and the checks (D1)–(D4) of 5.1.1. Written by hand: no library we use
/// builds arrangements of curves that run along mesh edges.
#include "layout/primalize.h"

#include "io/errors.h"
#include "layout/triangle_mesh_domain.h"

#include <algorithm>
#include <deque>
#include <numeric>
#include <string>
#include <unordered_map>
#include <unordered_set>

namespace quadcrust::layout {

namespace {

std::uint64_t key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(a) << 32) | b; }

struct UnionFind {
    explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    std::uint32_t find(std::uint32_t x)
    {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(std::uint32_t a, std::uint32_t b) { parent[find(a)] = find(b); }
    std::vector<std::uint32_t> parent;
};

/// Rings of a consistently oriented manifold triangle mesh: neighbours of every vertex in
/// counter-clockwise order, the face between ring positions p and p + 1, and the face on the
/// left of every directed edge. A boundary vertex's ring is open: it starts and ends at its two
/// boundary neighbours and has one face fewer than neighbours.
struct BaseMesh {
    explicit BaseMesh(const TriangleMeshDomain& d)
    {
        const std::size_t nv = d.cellCount(), nf = d.sampleCount();
        tri.resize(nf);
        std::vector<std::vector<std::array<std::uint32_t, 3>>> wedges(nv); // (x, y, face): ccw x → y
        for (std::uint32_t f = 0; f < nf; ++f) {
            tri[f] = d.sampleCells(f);
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = tri[f][k], b = tri[f][(k + 1) % 3], c = tri[f][(k + 2) % 3];
                wedges[a].push_back({b, c, f});
                leftFace.emplace(key(a, b), f);
            }
        }
        ring.resize(nv);
        ringFace.resize(nv);
        onBoundary.assign(nv, 0);
        for (std::uint32_t v = 0; v < nv; ++v) {
            auto& w = wedges[v];
            if (w.empty()) continue;
            std::unordered_map<std::uint32_t, std::size_t> from;
            std::unordered_set<std::uint32_t> ends;
            for (std::size_t i = 0; i < w.size(); ++i) from.emplace(w[i][0], i), ends.insert(w[i][1]);
            // An open fan starts at the wedge whose first neighbour ends no other wedge.
            std::size_t i = 0;
            for (std::size_t j = 0; j < w.size(); ++j)
                if (!ends.count(w[j][0])) i = j, onBoundary[v] = 1;
            const std::size_t first = i;
            for (std::size_t t = 0; t < w.size(); ++t) {
                ring[v].push_back(w[i][0]);
                ringFace[v].push_back(w[i][2]);
                const auto it = from.find(w[i][1]);
                if (it == from.end()) {
                    if (onBoundary[v] && t + 1 == w.size()) ring[v].push_back(w[i][1]);
                    else manifold = false;
                    break;
                }
                i = it->second;
            }
            if (ringFace[v].size() != w.size() || (!onBoundary[v] && i != first)) manifold = false;
            if (onBoundary[v]) closed = false;
        }
    }
    int position(std::uint32_t v, std::uint32_t w) const
    {
        for (std::size_t p = 0; p < ring[v].size(); ++p)
            if (ring[v][p] == w) return int(p);
        return -1;
    }
    std::uint32_t left(std::uint32_t u, std::uint32_t w) const
    {
        const auto it = leftFace.find(key(u, w));
        return it == leftFace.end() ? kNoIndex : it->second;
    }
    std::vector<std::array<std::uint32_t, 3>> tri;
    std::vector<std::vector<std::uint32_t>> ring, ringFace;
    std::unordered_map<std::uint64_t, std::uint32_t> leftFace;
    std::vector<char> onBoundary;
    bool closed = true;   ///< no boundary vertex
    bool manifold = true; ///< every ring is one fan
};

/// One pass of a loop through a vertex: a chord of the vertex's ring from `in` to `out`.
struct Pass {
    std::uint32_t loop, index, cell;
    int in, out;                     ///< ring positions
    std::vector<std::uint32_t> crossings; ///< along the chord, from `in` to `out`
};

/// A crossing of passes a and b; rays counter-clockwise start with a's outgoing one.
struct Crossing {
    std::uint32_t cell, a, b;
    bool bRightToLeft;                  ///< b enters from a's right
    /// Union–find element (face, strip or disc piece) of each quadrant q0..q3 (q_k after ray k).
    std::array<std::uint32_t, 4> face;
    std::array<std::uint32_t, 4> segment{kNoIndex, kNoIndex, kNoIndex, kNoIndex}; ///< per ray
    std::array<bool, 4> outgoing{};
};

/// Counter-clockwise steps from ring position a to b.
int ccw(int a, int b, int d) { return ((b - a) % d + d) % d; }
/// Ring position q lies left of the chord (strictly between out and in, counter-clockwise).
bool leftOf(const Pass& c, int q, int d) { return ccw(c.out, q, d) < ccw(c.out, c.in, d); }
bool interleave(const Pass& c1, const Pass& c2, int d) { return leftOf(c1, c2.in, d) != leftOf(c1, c2.out, d); }

/// Everything primalize() and arrangementRegions() share: passes, strands along edges and
/// their order where loops run along each other, regions, crossings.
///
/// Union–find elements: faces [0, F), then the thin strips between consecutive parallel
/// strands of a shared edge, then pieces of vertex discs that touch no gap of the ring.
struct Arrangement {
    Arrangement(const TriangleMeshDomain& d, const std::vector<DualLoop>& loops, const std::vector<Singularity>& sing)
        : mesh(d), loopsRef(loops), uf(0)
    {
        if (!mesh.manifold) throw InputError("", "primalize: the mesh is not a consistently oriented manifold");
        const std::size_t nv = d.cellCount(), nf = d.sampleCount();
        atCell.resize(nv);
        passOf.resize(loops.size());
        std::vector<char> singular(nv, 0);
        for (const Singularity& s : sing) singular[s.cell] = 1;
        // === Passes; strand i of a loop runs along its edge i → i+1.
        for (std::uint32_t l = 0; l < loops.size() && failure.empty(); ++l) {
            const auto& vs = loops[l].vertices;
            const std::size_t n = vs.size();
            const bool open = loops[l].open;
            if (n < 3) failure = "loop " + std::to_string(l) + " has fewer than 3 vertices";
            for (std::uint32_t i = 0; i < n && failure.empty(); ++i) {
                const std::uint32_t v = vs[i].cell, p = vs[(i + n - 1) % n].cell, q = vs[(i + 1) % n].cell;
                // An open curve's end is a chord from its one neighbour to the ring's gap (-1).
                const bool head = open && i == 0, tail = open && i + 1 == n;
                Pass ps{l, i, v, head ? -1 : mesh.position(v, p), tail ? -1 : mesh.position(v, q), {}};
                const std::string at = std::to_string(l) + " at index " + std::to_string(i);
                if ((!head && ps.in < 0) || (!tail && ps.out < 0) || ps.in == ps.out)
                    failure = "loop " + at + " is not a path of adjacent vertices";
                else if (singular[v])
                    failure = "loop " + std::to_string(l) + " passes singularity cell " + std::to_string(v);
                else if (bool(mesh.onBoundary[v]) != (head || tail))
                    failure = (head || tail) ? "curve " + at + " ends inside the surface"
                                             : "loop " + at + " passes boundary vertex " + std::to_string(v);
                passOf[l].push_back(std::uint32_t(passes.size()));
                atCell[v].push_back(std::uint32_t(passes.size()));
                if (!tail) edgeStrands[key(std::min(v, q), std::max(v, q))].push_back(std::uint32_t(passes.size()));
                passes.push_back(ps);
            }
        }
        for (std::uint32_t v = 0; v < nv && failure.empty(); ++v)
            if (mesh.onBoundary[v] && atCell[v].size() > 1)
                failure = "two curves end at boundary vertex " + std::to_string(v);
        if (!failure.empty()) return;
        orderStrands();
        if (!failure.empty()) return;
        // === Strips between parallel strands, then regions.
        std::uint32_t next = std::uint32_t(nf);
        for (auto& [k, order] : edgeStrands) {
            stripBase[k] = next;
            next += std::uint32_t(order.size() - 1);
            for (std::size_t i = 0; i + 1 < order.size(); ++i) stripEdge.push_back(k);
        }
        uf = UnionFind(next);
        extra.assign(nf, {});
        for (std::uint32_t f = 0; f < nf; ++f)
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = mesh.tri[f][k], b = mesh.tri[f][(k + 1) % 3];
                if (isLoopEdge(a, b)) continue;
                const std::uint32_t g = mesh.left(b, a);
                if (g != kNoIndex) uf.unite(f, g);
            }
        for (std::uint32_t v = 0; v < nv && failure.empty(); ++v)
            if (atCell[v].size() >= 2) vertexChords(v);
    }

    bool isLoopEdge(std::uint32_t a, std::uint32_t b) const { return edgeStrands.count(key(std::min(a, b), std::max(a, b))) > 0; }

    /// Cell at step k of strand s walked from its edge's smaller end (k = 0) to its larger (k = 1);
    /// kNoIndex past the ends of an open curve.
    std::uint32_t walkCell(std::uint32_t s, long k) const
    {
        const Pass& p = passes[s];
        const auto& vs = loopsRef[p.loop].vertices;
        const long n = long(vs.size());
        const std::uint32_t a = vs[p.index].cell, b = vs[std::size_t((p.index + 1) % n)].cell;
        const long at = a < b ? long(p.index) + k : long(p.index) + 1 - k;
        if (loopsRef[p.loop].open && (at < 0 || at >= n)) return kNoIndex;
        return vs[std::size_t(((at % n) + n) % n)].cell;
    }

    /// Left-to-right order (looking from the smaller end to the larger) of the strands on every
    /// shared edge, from where each pair diverges: at the far end of the shared run the strand
    /// that leaves first counter-clockwise is on the right, at the near end on the left.
    void orderStrands()
    {
        for (auto& [k, order] : edgeStrands) {
            if (order.size() < 2) continue;
            if (order.size() > 32) {
                failure = "more than 32 loops run along one mesh edge";
                return;
            }
            auto leftOfPair = [&](std::uint32_t s, std::uint32_t t, int& verdict) {
                // verdict: +1 s left of t, −1 right, 0 undecided; failure if the ends disagree.
                int fwd = 0, bwd = 0;
                const long cap = long(std::min(loopsRef[passes[s].loop].vertices.size(),
                                               loopsRef[passes[t].loop].vertices.size()));
                for (long step = 1; step <= cap && fwd == 0; ++step) {
                    const std::uint32_t c = walkCell(s, step), ns = walkCell(s, step + 1), nt = walkCell(t, step + 1);
                    if (c == kNoIndex || walkCell(t, step) != c || ns == kNoIndex || nt == kNoIndex) break;
                    if (ns == nt) continue;
                    const int d = int(mesh.ring[c].size());
                    const int q = mesh.position(c, walkCell(s, step - 1));
                    fwd = ccw(q, mesh.position(c, ns), d) < ccw(q, mesh.position(c, nt), d) ? -1 : 1;
                }
                for (long step = 0; step >= -cap && bwd == 0; --step) {
                    const std::uint32_t c = walkCell(s, step), ns = walkCell(s, step - 1), nt = walkCell(t, step - 1);
                    if (c == kNoIndex || walkCell(t, step) != c || ns == kNoIndex || nt == kNoIndex) break;
                    if (ns == nt) continue;
                    const int d = int(mesh.ring[c].size());
                    const int q = mesh.position(c, walkCell(s, step + 1));
                    bwd = ccw(q, mesh.position(c, ns), d) < ccw(q, mesh.position(c, nt), d) ? 1 : -1;
                }
                verdict = fwd != 0 ? fwd : bwd;
                if (fwd != 0 && bwd != 0 && fwd != bwd) {
                    // They cross along the shared run (on M they pass transversally, typically on
                    // different M2 sheets): keep the order of one end for the whole run, taken
                    // consistently along it (the end the lower loop runs towards), so the
                    // crossing shows up once, as interleaving chords at the other end.
                    const std::uint32_t p = passes[s].loop < passes[t].loop ||
                                                    (passes[s].loop == passes[t].loop && passes[s].index < passes[t].index)
                                                ? s
                                                : t;
                    const auto& vs = loopsRef[passes[p].loop].vertices;
                    const bool forward = vs[passes[p].index].cell < vs[(passes[p].index + 1) % vs.size()].cell;
                    verdict = forward ? fwd : bwd;
                }
                return true;
            };
            bool ok = true;
            std::vector<std::uint32_t> sorted = order;
            std::stable_sort(sorted.begin(), sorted.end(), [&](std::uint32_t s, std::uint32_t t) {
                int v = 0;
                if (s == t) return false;
                if (!leftOfPair(s, t, v)) ok = false;
                if (v == 0) ok = false;
                return v > 0;
            });
            for (std::size_t i = 0; i + 1 < sorted.size() && ok; ++i) {
                int v = 0;
                ok = leftOfPair(sorted[i], sorted[i + 1], v) && v > 0;
            }
            if (!ok) {
                failure = "(D1) loops running along mesh edge " + std::to_string(k >> 32) + "-" +
                          std::to_string(k & 0xffffffffu) + " cross each other or coincide";
                return;
            }
            order = sorted;
        }
    }

    /// Ring position refined by lanes: the strands of slot p at v, counter-clockwise.
    struct Lane {
        std::uint64_t edge;
        std::size_t count;
        bool atSmallEnd; // v is the edge's smaller end: counter-clockwise runs right to left
    };
    Lane lane(std::uint32_t v, int p) const
    {
        const std::uint32_t w = mesh.ring[v][std::size_t(p)];
        const std::uint64_t k = key(std::min(v, w), std::max(v, w));
        return {k, edgeStrands.at(k).size(), v < w};
    }
    /// Counter-clockwise lane index of strand s in slot p at v.
    int laneIndex(std::uint32_t v, int p, std::uint32_t s) const
    {
        const Lane ln = lane(v, p);
        const auto& order = edgeStrands.at(ln.edge);
        const int r = int(std::find(order.begin(), order.end(), s) - order.begin());
        return ln.atSmallEnd ? int(ln.count) - 1 - r : r;
    }
    /// Element between counter-clockwise lanes j and j+1 of slot p at v (a strip).
    std::uint32_t stripElement(std::uint32_t v, int p, int j) const
    {
        const Lane ln = lane(v, p);
        const int r = ln.atSmallEnd ? int(ln.count) - 2 - j : j;
        return stripBase.at(ln.edge) + std::uint32_t(r);
    }
    /// Elements left and right of strand s walked from cell u to cell w.
    std::pair<std::uint32_t, std::uint32_t> sides(std::uint32_t s, std::uint32_t u, std::uint32_t w) const
    {
        const std::uint64_t k = key(std::min(u, w), std::max(u, w));
        const auto& order = edgeStrands.at(k);
        const std::size_t r = std::size_t(std::find(order.begin(), order.end(), s) - order.begin()), m = order.size();
        const std::uint32_t x = std::min(u, w), y = std::max(u, w);
        // Left-to-right from x to y: left face of x→y, strips, left face of y→x.
        const std::uint32_t l = r == 0 ? mesh.left(x, y) : stripBase.at(k) + std::uint32_t(r - 1);
        const std::uint32_t rt = r + 1 == m ? mesh.left(y, x) : stripBase.at(k) + std::uint32_t(r);
        return u == x ? std::make_pair(l, rt) : std::make_pair(rt, l);
    }

    /// Gaps between passes at vertex v (lanes refine shared slots), grouped by their side of
    /// every pass; crossings.
    void vertexChords(std::uint32_t v)
    {
        const auto& ids = atCell[v];
        const int ring = int(mesh.ring[v].size());
        const std::size_t k = ids.size();
        if (k > 64) {
            failure = "more than 64 loop passes at vertex " + std::to_string(v);
            return;
        }
        constexpr int K = 64; // lanes per slot at most (32 strands per edge)
        const int d = ring * K;
        // Refined chord of each pass: its in-strand is the previous edge's.
        std::vector<Pass> ch(k);
        const auto& loops = loopsRef;
        for (std::size_t t = 0; t < k; ++t) {
            const Pass& p = passes[ids[t]];
            const std::size_t n = loops[p.loop].vertices.size();
            const std::uint32_t inStrand = passOf[p.loop][(p.index + n - 1) % n];
            ch[t] = p;
            ch[t].in = p.in * K + laneIndex(v, p.in, inStrand);
            ch[t].out = p.out * K + laneIndex(v, p.out, ids[t]);
        }
        std::vector<int> ends;
        for (const Pass& c : ch) {
            ends.push_back(c.in);
            ends.push_back(c.out);
        }
        std::sort(ends.begin(), ends.end());
        auto signature = [&](auto&& sideOf) {
            std::uint64_t sg = 0;
            for (std::size_t t = 0; t < k; ++t) sg |= std::uint64_t(sideOf(t) ? 1 : 0) << t;
            return sg;
        };
        // Gap j starts at ends[j]: a strip if the next end is in the same slot, else faces.
        std::unordered_map<std::uint64_t, std::uint32_t> gapElem, gaps, gapFace;
        for (std::size_t j = 0; j < ends.size(); ++j) {
            const int e = ends[j], e2 = ends[(j + 1) % ends.size()];
            const int slot = e / K;
            const std::uint32_t el = (e2 / K == slot && e2 > e) ? stripElement(v, slot, e % K)
                                                               : mesh.ringFace[v][std::size_t(slot)];
            const std::uint64_t sig = signature([&](std::size_t t) { return leftOf(ch[t], e, d); });
            const auto [it, fresh] = gapElem.emplace(sig, el);
            ++gaps[sig];
            if (!fresh) uf.unite(it->second, el);
            if (el < mesh.tri.size()) {
                const auto [fi, ff] = gapFace.emplace(sig, el);
                if (!ff) {
                    extra[el].push_back(fi->second);
                    extra[fi->second].push_back(el);
                }
            }
        }
        for (const auto& [sig, el] : gapElem) pieces.push_back({el, gaps[sig]});
        // === Crossings; three passes crossing pairwise have a piece of the disc between them.
        std::size_t pairs = 0;
        std::vector<std::vector<char>> x(k, std::vector<char>(k, 0));
        for (std::size_t a = 0; a < k; ++a)
            for (std::size_t b = a + 1; b < k; ++b)
                if (interleave(ch[a], ch[b], d)) x[a][b] = x[b][a] = 1, ++pairs;
        for (std::size_t a = 0; a < k; ++a)
            for (std::size_t b = a + 1; b < k; ++b)
                for (std::size_t c = b + 1; c < k && x[a][b]; ++c)
                    if (x[a][c] && x[b][c]) {
                        failure = "(D2) three loop passes cross at vertex " + std::to_string(v);
                        return;
                    }
        for (std::size_t a = 0; a < k; ++a)
            for (std::size_t b = a + 1; b < k; ++b) {
                if (!x[a][b]) continue;
                const Pass &A = ch[a], &B = ch[b];
                Crossing c;
                c.cell = v;
                c.a = ids[a];
                c.b = ids[b];
                c.bRightToLeft = !leftOf(A, B.in, d);
                // Quadrant q_k: sides (of a, of b). R→L gives rays a+, b+, a−, b−; L→R a+, b−, a−, b+.
                static constexpr bool kRL[4][2] = {{true, false}, {true, true}, {false, true}, {false, false}};
                static constexpr bool kLR[4][2] = {{true, true}, {true, false}, {false, false}, {false, true}};
                for (int q = 0; q < 4; ++q) {
                    const bool sa = c.bRightToLeft ? kRL[q][0] : kLR[q][0];
                    const bool sb = c.bRightToLeft ? kRL[q][1] : kLR[q][1];
                    const std::uint64_t sig = signature([&](std::size_t t) {
                        if (t == a) return sa;
                        if (t == b) return sb;
                        // The crossing point's side of C: C crosses at most one of a, b.
                        return x[t][a] ? leftOf(ch[t], B.in, d) : leftOf(ch[t], A.in, d);
                    });
                    auto it = gapElem.find(sig);
                    if (it == gapElem.end()) {
                        // A piece of the disc that touches no gap (bundles crossing bundles, a
                        // "#"): a small region of its own, with crossings for corners.
                        const std::uint32_t el = std::uint32_t(uf.parent.size());
                        uf.parent.push_back(el);
                        pieceCell.push_back(v);
                        pieces.push_back({el, 0});
                        it = gapElem.emplace(sig, el).first;
                    }
                    c.face[std::size_t(q)] = it->second;
                }
                const std::uint32_t id = std::uint32_t(crossings.size());
                crossings.push_back(c);
                passes[c.a].crossings.push_back(id);
                passes[c.b].crossings.push_back(id);
            }
        if (gapElem.size() != 1 + k + pairs) {
            failure = "(D3) the loop passes at vertex " + std::to_string(v) + " bound " + std::to_string(gapElem.size()) +
                      " pieces instead of " + std::to_string(1 + k + pairs);
            return;
        }
        // === Order of crossings along each chord: C comes before B on A if C lies on the
        // side of B where A starts (B and C do not cross each other, see the D2 check).
        for (std::size_t t = 0; t < k; ++t) {
            const std::uint32_t id = ids[t];
            auto other = [&](std::uint32_t cr) -> const Pass& {
                const std::uint32_t o = crossings[cr].a == id ? crossings[cr].b : crossings[cr].a;
                return ch[std::size_t(std::find(ids.begin(), ids.end(), o) - ids.begin())];
            };
            const Pass& A = ch[t];
            std::sort(passes[id].crossings.begin(), passes[id].crossings.end(), [&](std::uint32_t c1, std::uint32_t c2) {
                if (c1 == c2) return false;
                const Pass &C = other(c1), &B = other(c2);
                return leftOf(B, C.in, d) == leftOf(B, A.in, d);
            });
        }
    }

    BaseMesh mesh;
    const std::vector<DualLoop>& loopsRef;
    UnionFind uf;
    std::vector<std::vector<std::uint32_t>> extra; ///< face adjacency through vertices (grazing)
    std::vector<Pass> passes;
    std::vector<std::vector<std::uint32_t>> atCell, passOf;
    std::vector<Crossing> crossings;
    /// Pieces of the vertex discs at multi-pass vertices: an element of each and how many gaps
    /// of the ring it joins (each adds 1 − gaps to its region's Euler characteristic).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pieces;
    /// Strands (pass ids) per loop edge, left to right from the smaller end once ordered.
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> edgeStrands;
    std::unordered_map<std::uint64_t, std::uint32_t> stripBase;
    std::vector<std::uint64_t> stripEdge;      ///< per strip (element − F): its edge key
    std::vector<std::uint32_t> pieceCell;      ///< per interior piece (after the strips): its vertex
    std::vector<std::uint32_t> elementRegion; ///< set by makeRegions
    std::string failure;
};

ArrangementRegions makeRegions(Arrangement& ar, const TriangleMeshDomain& d, const std::vector<Singularity>& sing)
{
    ArrangementRegions r;
    r.failure = ar.failure;
    const std::size_t nf = d.sampleCount();
    if (ar.uf.parent.size() < nf) return r; // the loops could not be read
    r.sampleRegion.assign(nf, kNoIndex);
    std::unordered_map<std::uint32_t, std::uint32_t> id;
    for (std::uint32_t f = 0; f < nf; ++f) {
        const auto [it, fresh] = id.emplace(ar.uf.find(f), std::uint32_t(id.size()));
        r.sampleRegion[f] = it->second;
    }
    r.facedCount = id.size();
    ar.elementRegion = r.sampleRegion;
    // Regions made of strips only: thin regions between loops running along each other,
    // bounded by crossings on both ends (a regular node with no face to stand for it).
    for (std::uint32_t e = std::uint32_t(nf); e < ar.uf.parent.size(); ++e) {
        const auto [it, fresh] = id.emplace(ar.uf.find(e), std::uint32_t(id.size()));
        ar.elementRegion.push_back(it->second);
    }
    r.count = id.size();
    r.singularities.assign(r.count, {});
    r.euler.assign(r.count, 0);
    for (std::uint32_t i = 0; i < sing.size(); ++i) {
        const std::uint32_t c = sing[i].cell;
        if (!ar.mesh.ringFace[c].empty()) r.singularities[r.sampleRegion[ar.mesh.ringFace[c][0]]].push_back(i);
    }
    // === Euler characteristic of each region's edge-connected faces, free edges and free vertices.
    for (std::uint32_t f = 0; f < nf; ++f) {
        const std::uint32_t reg = r.sampleRegion[f];
        ++r.euler[reg];
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = ar.mesh.tri[f][k], b = ar.mesh.tri[f][(k + 1) % 3];
            if ((a < b || ar.mesh.left(b, a) == kNoIndex) && !ar.isLoopEdge(a, b)) --r.euler[reg];
        }
    }
    for (std::uint32_t v = 0; v < d.cellCount(); ++v)
        if (ar.atCell[v].empty() && !ar.mesh.ringFace[v].empty()) ++r.euler[r.sampleRegion[ar.mesh.ringFace[v][0]]];
    for (std::size_t e = 0; e < ar.stripEdge.size(); ++e) ++r.euler[ar.elementRegion[nf + e]]; // strips
    for (const auto& [el, gaps] : ar.pieces)
        if (ar.elementRegion[el] != kNoIndex) r.euler[ar.elementRegion[el]] += 1 - long(gaps);
    // === Boundary loops (the surface on the left: from v on to its ring's first neighbour), cut
    // at the curve ends.
    r.boundarySegmentCount.assign(r.count, 0);
    std::vector<char> walked(d.cellCount(), 0);
    for (std::uint32_t v0 = 0; v0 < d.cellCount(); ++v0) {
        if (!ar.mesh.onBoundary[v0] || walked[v0]) continue;
        std::vector<std::uint32_t> loop;
        for (std::uint32_t v = v0; !walked[v] && ar.mesh.onBoundary[v] && loop.size() <= d.cellCount();) {
            walked[v] = 1;
            loop.push_back(v);
            v = ar.mesh.ring[v].front();
        }
        const std::size_t n = loop.size();
        std::vector<std::size_t> ends;
        for (std::size_t i = 0; i < n; ++i)
            if (!ar.atCell[loop[i]].empty()) ends.push_back(i);
        auto turning = [&](std::uint32_t c) { return d.cell(c).angleDefect; };
        if (ends.empty()) {
            BoundarySegment seg;
            seg.wholeLoop = true;
            seg.cells = loop;
            for (std::uint32_t c : loop) seg.turning += turning(c);
            seg.region = r.sampleRegion[ar.mesh.ringFace[loop[0]][0]];
            r.boundarySegments.push_back(std::move(seg));
            continue;
        }
        for (std::size_t k = 0; k < ends.size(); ++k) {
            const std::size_t from = ends[k], to = ends[(k + 1) % ends.size()];
            BoundarySegment seg;
            for (std::size_t i = from;; i = (i + 1) % n) {
                seg.cells.push_back(loop[i]);
                seg.turning += (i == from || i == to) ? turning(loop[i]) / 2 : turning(loop[i]);
                if (seg.cells.size() > 1 && i == to) break;
            }
            const std::uint32_t f = ar.mesh.left(seg.cells[0], seg.cells[1]);
            seg.region = f == kNoIndex ? kNoIndex : r.sampleRegion[f];
            r.boundarySegments.push_back(std::move(seg));
        }
    }
    // The count above leaves out the loops' vertices and edges: nothing on a closed frontier
    // cycle, but one for every stretch of curves between two curve ends, which a boundary
    // segment closes off.
    for (const BoundarySegment& seg : r.boundarySegments)
        if (seg.region != kNoIndex) {
            ++r.boundarySegmentCount[seg.region];
            if (!seg.wholeLoop) ++r.euler[seg.region];
        }
    if (r.failure.empty()) ar.failure.clear();
    else ar.failure = r.failure;
    return r;
}

} // namespace

ArrangementRegions arrangementRegions(const TriangleMeshDomain& domain, const std::vector<DualLoop>& loops,
                                      const std::vector<Singularity>& singularities)
{
    Arrangement ar(domain, loops, singularities);
    return makeRegions(ar, domain, singularities);
}

QuadLayoutGraph primalize(const TriangleMeshDomain& domain, const std::vector<DualLoop>& loops,
                          const std::vector<Singularity>& singularities)
{
    Arrangement ar(domain, loops, singularities);
    QuadLayoutGraph out;
    out.regions = makeRegions(ar, domain, singularities);
    LayoutValidity& val = out.validity;
    val.expectedEuler = domain.eulerCharacteristic();
    auto fail = [&](const std::string& why) {
        if (val.failure.empty()) val.failure = why;
    };
    if (!ar.failure.empty()) {
        fail(ar.failure);
        return out;
    }
    const ArrangementRegions& reg = out.regions;
    auto regionOf = [&](std::uint32_t el) { return ar.elementRegion[el]; };

    // === Segments: the stretches of every loop between consecutive crossing events.
    struct Event {
        std::uint32_t crossing, index;
        bool isA;
    };
    struct Segment {
        std::uint32_t loop, first, edges; // first loop index, number of mesh edges
        std::uint32_t left = kNoIndex, right = kNoIndex;
        bool boundaryStart = false, boundaryEnd = false; ///< an end of an open curve on the boundary
    };
    std::vector<Segment> segs;
    bool d1 = true, d3 = true, d4 = true;
    for (std::uint32_t l = 0; l < loops.size(); ++l) {
        std::vector<Event> ev;
        for (std::uint32_t pid : ar.passOf[l])
            for (std::uint32_t cr : ar.passes[pid].crossings) ev.push_back({cr, ar.passes[pid].index, ar.crossings[cr].a == pid});
        if (ev.empty()) {
            d3 = false;
            fail("(D3) loop " + std::to_string(l) + " crosses no loop");
            continue;
        }
        const std::uint32_t n = std::uint32_t(loops[l].vertices.size()), m = std::uint32_t(ev.size());
        const std::uint32_t base = std::uint32_t(segs.size());
        const bool open = loops[l].open;
        // An open curve has a segment more: from its first end to the first crossing (k = 0,
        // no e0) and from the last crossing to its other end (k = m, no e1).
        const std::uint32_t count = open ? m + 1 : m;
        for (std::uint32_t k = 0; k < count; ++k) {
            const bool head = open && k == 0, tail = open && k == m;
            const Event* p0 = head ? nullptr : &ev[open ? k - 1 : k];
            const Event* p1 = tail ? nullptr : &ev[open ? k : (k + 1) % m];
            const std::uint32_t i0 = head ? 0 : p0->index, i1 = tail ? n - 1 : p1->index;
            std::uint32_t edges = open ? i1 - i0 : (i1 + n - i0) % n;
            if (!open && edges == 0 && k + 1 == m) edges = n;
            segs.push_back({l, i0, edges});
            // Rays: a's outgoing is ray 0, incoming ray 2; b's outgoing is 1 (R→L) or 3 (L→R).
            auto rays = [&](const Event& e, bool outgoing) {
                const Crossing& c = ar.crossings[e.crossing];
                if (e.isA) return outgoing ? 0 : 2;
                return c.bRightToLeft == outgoing ? 1 : 3;
            };
            // Sides: left of an outgoing ray is the quadrant after it, of an incoming one the one before.
            Segment& s = segs.back();
            s.boundaryStart = head;
            s.boundaryEnd = tail;
            if (p0) {
                Crossing& cs = ar.crossings[p0->crossing];
                const int ro = rays(*p0, true);
                cs.segment[std::size_t(ro)] = base + k;
                cs.outgoing[std::size_t(ro)] = true;
                s.left = regionOf(cs.face[std::size_t(ro)]);
                s.right = regionOf(cs.face[std::size_t((ro + 3) % 4)]);
            }
            if (p1) {
                Crossing& ce = ar.crossings[p1->crossing];
                const int ri = rays(*p1, false);
                ce.segment[std::size_t(ri)] = base + k;
                ce.outgoing[std::size_t(ri)] = false;
                const std::uint32_t left = regionOf(ce.face[std::size_t((ri + 3) % 4)]), right = regionOf(ce.face[std::size_t(ri)]);
                if (!p0) s.left = left, s.right = right;
                else if (left != s.left || right != s.right)
                    fail("segment " + std::to_string(base + k) + " of loop " + std::to_string(l) +
                         " has different regions on its sides at its two ends");
            }
            const auto& vs = loops[l].vertices;
            for (std::uint32_t t = 0; t < edges; ++t) {
                const std::uint32_t u = vs[(i0 + t) % n].cell, w = vs[(i0 + t + 1) % n].cell;
                const auto [el, er] = ar.sides(ar.passOf[l][(i0 + t) % n], u, w);
                if (regionOf(el) != s.left || regionOf(er) != s.right) {
                    fail("segment " + std::to_string(base + k) + " of loop " + std::to_string(l) +
                         " changes regions along edge " + std::to_string(u) + "-" + std::to_string(w));
                    break;
                }
            }
        }
    }
    // (D1): passes that cross on M must not meet on M2 (transversal by the sector constraint).
    for (const Crossing& c : ar.crossings) {
        const LoopVertex& va = loops[ar.passes[c.a].loop].vertices[ar.passes[c.a].index];
        const LoopVertex& vb = loops[ar.passes[c.b].loop].vertices[ar.passes[c.b].index];
        if (va.m2Vertex != kNoIndex && va.m2Vertex == vb.m2Vertex) {
            d1 = false;
            fail("(D1) loops " + std::to_string(ar.passes[c.a].loop) + " and " + std::to_string(ar.passes[c.b].loop) +
                 " cross on M2 at vertex " + std::to_string(c.cell));
        }
    }
    val.d1Transversal = d1;
    val.d2NoTripleCrossing = true; // the arrangement would have failed above

    // === Rotation system: at quadrant q_k (between rays k and k+1, node of the region there)
    // the half-arc of ray k+1 is followed, counter-clockwise round the node, by that of ray k.
    const std::size_t nh = segs.size() * 2;
    std::vector<std::uint32_t> next(nh, kNoIndex);
    std::vector<char> isValue(nh, 0);
    auto half = [&](const Crossing& c, int ray, bool quadrantAfter) {
        const bool left = c.outgoing[std::size_t(ray)] == quadrantAfter;
        return 2 * c.segment[std::size_t(ray)] + (left ? 0u : 1u);
    };
    bool consistent = val.failure.empty();
    for (const Crossing& c : ar.crossings) {
        if (!consistent) break;
        for (int k = 0; k < 4; ++k)
            if (c.segment[std::size_t(k)] == kNoIndex) consistent = false;
        for (int k = 0; k < 4 && consistent; ++k) {
            const std::uint32_t h1 = half(c, (k + 1) % 4, false), h0 = half(c, k, true);
            if (next[h1] != kNoIndex || isValue[h0]) {
                consistent = false;
                fail("rotation system: half-arc used twice at crossing vertex " + std::to_string(c.cell));
            }
            next[h1] = h0;
            isValue[h0] = 1;
        }
    }
    if (!consistent) {
        fail("the crossings do not form a consistent arrangement");
        val.d3Valence = d3;
        return out;
    }
    auto nodeOfHalf = [&](std::uint32_t h) { return h % 2 == 0 ? segs[h / 2].left : segs[h / 2].right; };

    // === Boundary nodes: round a region on the surface boundary the crossings link the
    // half-arcs into a chain from one curve end to the next; the hole beyond the boundary closes
    // it. A region with more chains touches the boundary in more than one segment.
    const std::size_t nr = reg.count;
    std::vector<char> closing(nh, 0);
    {
        std::vector<int> chains(nr, 0);
        for (std::uint32_t h = 0; h < nh; ++h) {
            if (isValue[h]) continue;
            std::uint32_t x = h;
            for (std::size_t steps = 0; next[x] != kNoIndex && steps < nh; ++steps) x = next[x];
            if (next[x] != kNoIndex) continue;
            next[x] = h;
            isValue[h] = 1;
            closing[x] = 1;
            ++chains[nodeOfHalf(h)];
        }
        for (std::uint32_t r = 0; r < nr; ++r)
            if (chains[r] > 1) {
                d4 = false;
                fail("(D4) region " + std::to_string(r) + " touches the surface boundary in " + std::to_string(chains[r]) +
                     " segments");
            }
    }

    // === Nodes (one per region) with representative vertex and rotation.
    out.nodes.resize(nr);
    {
        // Free vertices, farthest (in edges) from any loop, represent regions without singularity.
        const std::size_t nv = domain.cellCount();
        std::vector<std::uint32_t> depth(nv, kNoIndex);
        std::deque<std::uint32_t> q;
        for (std::uint32_t v = 0; v < nv; ++v)
            if (!ar.atCell[v].empty()) depth[v] = 0, q.push_back(v);
        while (!q.empty()) {
            const std::uint32_t v = q.front();
            q.pop_front();
            for (std::uint32_t w : ar.mesh.ring[v])
                if (depth[w] == kNoIndex) depth[w] = depth[v] + 1, q.push_back(w);
        }
        // A region on the surface boundary is represented on it (its node is a boundary node).
        std::vector<std::uint32_t> best(nr, kNoIndex);
        for (std::uint32_t v = 0; v < nv; ++v) {
            if (ar.atCell[v].size() || ar.mesh.ringFace[v].empty()) continue;
            const std::uint32_t r = regionOf(ar.mesh.ringFace[v][0]);
            if (reg.boundarySegmentCount[r] > 0 && !ar.mesh.onBoundary[v]) continue;
            if (best[r] == kNoIndex || depth[v] > depth[best[r]]) best[r] = v;
        }
        for (std::uint32_t r = 0; r < nr; ++r) {
            LayoutNode& node = out.nodes[r];
            node.region = r;
            node.boundary = reg.boundarySegmentCount[r] > 0;
            node.singularities = reg.singularities[r];
            node.cell = node.singularities.empty() || node.boundary ? best[r] : singularities[node.singularities[0]].cell;
            int q4 = 0;
            for (std::uint32_t s : node.singularities) q4 += singularities[s].indexQuarters;
            node.expectedValence = 4 - q4;
            if (node.boundary) out.boundarySingularities += int(node.singularities.size());
            else if (node.singularities.size() > 1) out.mergedSingularities += int(node.singularities.size()) - 1;
        }
        for (std::uint32_t f = 0; f < domain.sampleCount(); ++f) {
            LayoutNode& node = out.nodes[regionOf(f)];
            if (node.sample == kNoIndex) node.sample = f;
        }
        for (LayoutNode& node : out.nodes) {
            if (node.cell != kNoIndex) node.sample = ar.mesh.ringFace[node.cell][0];
            if (node.cell != kNoIndex) node.position = domain.cell(node.cell).position;
            else if (node.sample != kNoIndex) node.position = domain.frame(node.sample).origin;
        }
        const std::size_t nf = domain.sampleCount(), ns = ar.stripEdge.size();
        for (std::size_t e = nf; e < ar.elementRegion.size(); ++e) {
            LayoutNode& node = out.nodes[ar.elementRegion[e]];
            if (node.sample != kNoIndex) continue;
            if (e >= nf + ns) {
                node.position = domain.cell(ar.pieceCell[e - nf - ns]).position;
                continue;
            }
            const std::uint64_t k = ar.stripEdge[e - nf];
            const Vec3 &a = domain.cell(std::uint32_t(k >> 32)).position, &b = domain.cell(std::uint32_t(k & 0xffffffffu)).position;
            node.position = {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
        }
    }
    std::vector<char> seen(nh, 0);
    std::vector<int> cycles(nr, 0);
    for (std::uint32_t h = 0; h < nh; ++h) {
        if (seen[h]) continue;
        const std::uint32_t r = nodeOfHalf(h);
        ++cycles[r];
        for (std::uint32_t x = h; !seen[x]; x = next[x]) {
            seen[x] = 1;
            if (nodeOfHalf(x) != r) fail("rotation system: a cycle leaves its node");
            if (cycles[r] == 1) out.nodes[r].rotation.push_back(x);
        }
    }
    for (std::uint32_t r = 0; r < nr; ++r) {
        LayoutNode& node = out.nodes[r];
        node.valence = int(node.rotation.size());
        if (node.boundary) node.expectedValence = node.valence; // Theorem 5.1.1 is for inner regions
        if (cycles[r] == 0) {
            d3 = false;
            fail("(D3) node " + std::to_string(r) + " has no arc");
        } else if (cycles[r] > 1) {
            d4 = false;
            fail("(D4) region " + std::to_string(r) + " has " + std::to_string(cycles[r]) +
                 " boundary cycles (not a disc)");
        }
        if (reg.euler[r] != 1 && d4 && cycles[r] == 1) {
            // One boundary cycle but a handle inside, or more than one piece glued at a vertex.
            d4 = false;
            fail("(D4) region " + std::to_string(r) + " has Euler characteristic " + std::to_string(reg.euler[r]));
        }
        (node.boundary ? out.boundaryValenceHistogram : out.valenceHistogram)[std::size_t(std::min(node.valence, 7))]++;
        if (node.valence != node.expectedValence) ++val.valenceMismatches;
    }

    // === Arcs and patches.
    out.arcs.resize(segs.size());
    for (std::uint32_t s = 0; s < segs.size(); ++s) {
        out.arcs[s].nodes = {segs[s].left, segs[s].right};
        out.arcs[s].loop = segs[s].loop;
        out.arcs[s].boundary = segs[s].boundaryStart || segs[s].boundaryEnd;
    }
    for (const Crossing& c : ar.crossings) {
        LayoutPatch p;
        p.cell = c.cell;
        p.loops = {ar.passes[c.a].loop, ar.passes[c.b].loop};
        for (int k = 0; k < 4; ++k) {
            p.corners[std::size_t(k)] = regionOf(c.face[std::size_t(k)]);
            p.arcs[std::size_t(k)] = c.segment[std::size_t((k + 1) % 4)];
            // The quadrant after an outgoing ray is on the loop's left (the arc's nodes[0]).
            p.forward[std::size_t(k)] = !c.outgoing[std::size_t((k + 1) % 4)];
        }
        out.patches.push_back(p);
    }
    // Faces of the rotation system (orbits of next ∘ opposite) must be the patches, 4 sides each.
    // On a surface with boundary the faces through the holes' closing links are the holes, one
    // per boundary loop.
    std::fill(seen.begin(), seen.end(), 0);
    std::size_t faces = 0, holes = 0;
    bool quads = true;
    for (std::uint32_t h = 0; h < nh; ++h) {
        if (seen[h]) continue;
        int len = 0;
        bool hole = false;
        for (std::uint32_t x = h; !seen[x]; x = next[x ^ 1u]) seen[x] = 1, ++len, hole = hole || closing[x ^ 1u];
        if (hole) {
            ++holes;
            continue;
        }
        ++faces;
        quads = quads && len == 4;
    }
    val.allPatchesQuads = quads && faces == out.patches.size();
    if (!val.allPatchesQuads) fail("the rotation system has faces that are not 4-sided patches");
    if (holes != domain.boundaryLoops()) {
        d4 = false;
        fail("the layout has " + std::to_string(holes) + " holes but the surface " + std::to_string(domain.boundaryLoops()) +
             " boundary loops");
    }
    val.euler = long(out.nodes.size()) - long(out.arcs.size()) + long(out.patches.size());
    if (val.euler != val.expectedEuler) {
        d4 = false;
        fail("(D4) |N| - |A| + |P| = " + std::to_string(val.euler) + " but the surface has Euler characteristic " +
             std::to_string(val.expectedEuler));
    }
    val.d3Valence = d3;
    val.d4Discs = d4;

    // === Face chains γ(a): breadth-first within the arc's two regions, crossing the segment once.
    auto chain = [&](std::uint32_t from, std::uint32_t to, std::uint32_t region) {
        std::vector<std::uint32_t> path;
        if (from == kNoIndex || to == kNoIndex) return path;
        std::unordered_map<std::uint32_t, std::uint32_t> parent{{from, from}};
        std::deque<std::uint32_t> q{from};
        while (!q.empty() && !parent.count(to)) {
            const std::uint32_t f = q.front();
            q.pop_front();
            auto visit = [&](std::uint32_t g) {
                if (g != kNoIndex && regionOf(g) == region && parent.emplace(g, f).second) q.push_back(g);
            };
            for (int k = 0; k < 3; ++k) {
                const std::uint32_t a = ar.mesh.tri[f][k], b = ar.mesh.tri[f][(k + 1) % 3];
                if (!ar.isLoopEdge(a, b)) visit(ar.mesh.left(b, a));
            }
            for (std::uint32_t g : ar.extra[f]) visit(g);
        }
        if (!parent.count(to)) return path;
        for (std::uint32_t f = to; f != from; f = parent[f]) path.push_back(f);
        path.push_back(from);
        std::reverse(path.begin(), path.end());
        return path;
    };
    for (std::uint32_t s = 0; s < segs.size(); ++s) {
        const Segment& sg = segs[s];
        if (sg.edges == 0) continue; // both ends at one vertex: no edge to cross
        const auto& vs = loops[sg.loop].vertices;
        const std::size_t n = vs.size();
        // The edge nearest the middle that no other loop runs along.
        std::uint32_t mid = kNoIndex;
        for (std::uint32_t off = 0; off < sg.edges && mid == kNoIndex; ++off)
            for (std::uint32_t t : {sg.edges / 2 + off, sg.edges / 2 - off}) {
                if (t >= sg.edges || mid != kNoIndex) continue;
                const std::uint32_t i = (sg.first + t) % std::uint32_t(n);
                const std::uint32_t a = vs[i].cell, b = vs[(i + 1) % n].cell;
                if (ar.edgeStrands.at(key(std::min(a, b), std::max(a, b))).size() == 1) mid = i;
            }
        if (mid == kNoIndex) continue;
        const std::uint32_t u = vs[mid].cell, w = vs[(mid + 1) % n].cell;
        std::vector<std::uint32_t> a = chain(out.nodes[sg.left].sample, ar.mesh.left(u, w), sg.left);
        const std::vector<std::uint32_t> b = chain(ar.mesh.left(w, u), out.nodes[sg.right].sample, sg.right);
        if (a.empty() || b.empty()) continue;
        a.insert(a.end(), b.begin(), b.end());
        out.arcs[s].faceChain = std::move(a);
    }

    val.valid = val.failure.empty() && d1 && d3 && d4 && val.allPatchesQuads;
    return out;
}

} // namespace quadcrust::layout
