// SPDX-License-Identifier: MPL-2.0
/// @file separation.cpp
/// @brief Separation indicators of thesis 5.2.2: shortest paths between singularities, the
/// classes of the adapted greedy homotopy basis [EW05] (heuristic II), and heuristic I
/// (crossing parity, then the number of M4 pre-images crossed).
#include "layout/separation.h"

#include "geodesy/surface_mesh.h"
#include "io/errors.h"
#include "io/raw_geometry.h"
#include "layout/detail/vec.h"
#include "layout/triangle_mesh_domain.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <set>
#include <string>
#include <tuple>

namespace quadcrust::layout {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A shortest-path tree over the mesh edges from one singularity; other singularities are
/// leaves (a path may end at one, not pass it). Written here rather than with
/// geodesy::edgeDijkstra, which has no such sinks and returns no tree edges.
struct PathTree {
    std::uint32_t root = kNoIndex;
    std::vector<double> dist;
    std::vector<std::uint32_t> pred, predEdge;
    std::vector<std::uint64_t> prefix; ///< per vertex: Z/2 homology words of the tree path from the root
};

/// A set of Z/2 vectors in row-echelon form, to test the independence of homology classes
/// (Gaussian elimination over GF(2) on 64-bit words; Eigen has no finite-field arithmetic).
class Z2Basis {
public:
    explicit Z2Basis(std::size_t words) : mWords(words) {}
    std::size_t rank() const { return mPivot.size(); }
    /// Adds @p v (words) if it is independent of the rows so far.
    bool insert(std::vector<std::uint64_t> v)
    {
        for (std::size_t r = 0; r < mPivot.size(); ++r)
            if (v[mPivot[r] / 64] >> (mPivot[r] % 64) & 1)
                for (std::size_t w = 0; w < mWords; ++w) v[w] ^= mRows[r * mWords + w];
        for (std::size_t w = 0; w < mWords; ++w)
            if (v[w]) {
                mPivot.push_back(w * 64 + std::size_t(__builtin_ctzll(v[w])));
                mRows.insert(mRows.end(), v.begin(), v.end());
                return true;
            }
        return false;
    }

private:
    std::size_t mWords;
    std::vector<std::size_t> mPivot;
    std::vector<std::uint64_t> mRows;
};

} // namespace

LoopCells::LoopCells(const DualLoop& loop, std::size_t cellCount)
    : mLoop(&loop), mFirst(cellCount, kNoIndex), mNext(loop.vertices.size(), kNoIndex)
{
    for (std::size_t i = loop.vertices.size(); i-- > 0;) {
        const std::uint32_t c = loop.vertices[i].cell;
        mNext[i] = mFirst[c];
        mFirst[c] = std::uint32_t(i);
    }
}

struct SeparationIndicators::Impl {
    const TriangleMeshDomain* domain = nullptr;
    std::unique_ptr<geodesy::SurfaceMesh> mesh; // base mesh: vertex = cell, face = sample
    std::vector<SeparationIndicator> indicators;
    bool complete = true;
    std::size_t genus = 0;
    std::size_t words = 1;              ///< 64-bit words per homology vector (2g bits)
    std::vector<std::uint64_t> cocycle; ///< per edge (words each): the cocycles it belongs to
    std::vector<std::uint32_t> component; ///< per vertex
    std::vector<std::size_t> componentRank; ///< 2g of each component
    std::vector<double> edgeLength;
    std::vector<char> singular;

    /// Side of neighbour y of path vertex path[p] (+1 left, −1 right, 0 undefined or at an end).
    int side(const std::vector<std::uint32_t>& path, std::size_t p, std::uint32_t y) const
    {
        if (p == 0 || p + 1 >= path.size()) return 0;
        return detail::sideOfCurve(*mesh, path[p], path[p - 1], path[p + 1], y);
    }

    /// A triangle (sample) containing the mesh edge u–w.
    std::uint32_t edgeSample(std::uint32_t u, std::uint32_t w) const
    {
        const std::uint32_t s = mesh->findSlot(u, w);
        if (s == geodesy::kNone) return kNoIndex;
        const std::uint32_t e = mesh->slotEdge(s);
        return mesh->edgeFace(mesh->edgeFaceBegin(e));
    }

    std::uint32_t edgeOf(std::uint32_t u, std::uint32_t w) const
    {
        const std::uint32_t s = mesh->findSlot(u, w);
        return s == geodesy::kNone ? kNoIndex : mesh->slotEdge(s);
    }
    const std::uint64_t* mask(std::uint32_t e) const { return &cocycle[std::size_t(e) * words]; }

    void treeCotree();
    PathTree shortestPathTree(std::uint32_t root) const;
    void homotopyPaths(const PathTree& ta, const PathTree& tb, const std::vector<std::uint32_t>& p0,
                       std::vector<SeparationIndicator>& out) const;
    void selfPairPaths(const PathTree& ta, std::vector<SeparationIndicator>& out) const;
    std::vector<std::uint32_t> clean(std::vector<std::uint32_t> path) const;
};

// === Tree–cotree decomposition (Eppstein's, as [EW05] uses it): a primal spanning tree T0, a
// dual spanning tree C0 of the faces over edges not in T0, and the 2g edges in neither. The dual
// cycle of each leftover edge (it plus the C0 path between its faces) is a cocycle; the 2g of
// them form a basis of H^1(M; Z/2), so a closed path bounds iff it crosses each an even number
// of times.
void SeparationIndicators::Impl::treeCotree()
{
    const geodesy::SurfaceMesh& m = *mesh;
    const std::size_t nv = m.vertexCount(), nf = m.faceCount(), ne = m.edgeCount();
    std::vector<char> primal(ne, 0);
    component.assign(nv, kNoIndex);
    std::uint32_t nc = 0;
    for (std::uint32_t r = 0; r < nv; ++r) {
        if (component[r] != kNoIndex) continue;
        std::queue<std::uint32_t> q;
        component[r] = nc;
        q.push(r);
        while (!q.empty()) {
            const std::uint32_t u = q.front();
            q.pop();
            for (std::uint32_t s = m.slotBegin(u); s < m.slotEnd(u); ++s) {
                const std::uint32_t w = m.slotTarget(s);
                if (component[w] != kNoIndex) continue;
                component[w] = nc;
                primal[m.slotEdge(s)] = 1;
                q.push(w);
            }
        }
        ++nc;
    }
    std::vector<std::uint32_t> parent(nf, kNoIndex), parentEdge(nf, kNoIndex), depth(nf, 0);
    std::vector<char> dual(ne, 0);
    for (std::uint32_t r = 0; r < nf; ++r) {
        if (parent[r] != kNoIndex) continue;
        parent[r] = r;
        std::queue<std::uint32_t> q;
        q.push(r);
        while (!q.empty()) {
            const std::uint32_t f = q.front();
            q.pop();
            for (std::uint32_t e : m.faceEdges(f)) {
                if (primal[e] || m.edgeFaceEnd(e) - m.edgeFaceBegin(e) != 2) continue;
                const std::uint32_t g0 = m.edgeFace(m.edgeFaceBegin(e)), g1 = m.edgeFace(m.edgeFaceBegin(e) + 1);
                const std::uint32_t g = g0 == f ? g1 : g0;
                if (parent[g] != kNoIndex) continue;
                parent[g] = f;
                parentEdge[g] = e;
                depth[g] = depth[f] + 1;
                dual[e] = 1;
                q.push(g);
            }
        }
    }
    std::vector<std::uint32_t> leftover;
    for (std::uint32_t e = 0; e < ne; ++e)
        if (!primal[e] && !dual[e] && m.edgeFaceEnd(e) - m.edgeFaceBegin(e) == 2) leftover.push_back(e);
    const std::size_t rank = leftover.size();
    genus = rank / 2;
    words = std::max<std::size_t>(1, (rank + 63) / 64);
    cocycle.assign(ne * words, 0);
    componentRank.assign(nc, 0);
    for (std::size_t k = 0; k < rank; ++k) {
        const std::uint32_t e = leftover[k];
        ++componentRank[component[m.edge(e)[0]]];
        auto mark = [&](std::uint32_t edge) { cocycle[std::size_t(edge) * words + k / 64] ^= std::uint64_t(1) << (k % 64); };
        mark(e);
        std::uint32_t x = m.edgeFace(m.edgeFaceBegin(e)), y = m.edgeFace(m.edgeFaceBegin(e) + 1);
        while (x != y) {
            if (depth[x] >= depth[y]) mark(parentEdge[x]), x = parent[x];
            else mark(parentEdge[y]), y = parent[y];
        }
    }
}

PathTree SeparationIndicators::Impl::shortestPathTree(std::uint32_t root) const
{
    const geodesy::SurfaceMesh& m = *mesh;
    const std::size_t nv = m.vertexCount();
    PathTree t;
    t.root = root;
    t.dist.assign(nv, kInf);
    t.pred.assign(nv, kNoIndex);
    t.predEdge.assign(nv, kNoIndex);
    t.prefix.assign(nv * words, 0);
    std::vector<std::uint32_t> order;
    using Item = std::pair<double, std::uint32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
    t.dist[root] = 0;
    heap.push({0.0, root});
    while (!heap.empty()) {
        const auto [du, u] = heap.top();
        heap.pop();
        if (du > t.dist[u]) continue;
        order.push_back(u);
        if (u != root && singular[u]) continue; // a path may end at a singularity, not pass it
        for (std::uint32_t s = m.slotBegin(u); s < m.slotEnd(u); ++s) {
            const std::uint32_t w = m.slotTarget(s);
            const double dw = du + edgeLength[m.slotEdge(s)];
            if (dw < t.dist[w]) {
                t.dist[w] = dw;
                t.pred[w] = u;
                t.predEdge[w] = m.slotEdge(s);
                heap.push({dw, w});
            }
        }
    }
    for (std::uint32_t v : order) {
        if (v == root) continue;
        const std::uint64_t* q = &t.prefix[std::size_t(t.pred[v]) * words];
        const std::uint64_t* e = mask(t.predEdge[v]);
        for (std::size_t w = 0; w < words; ++w) t.prefix[std::size_t(v) * words + w] = q[w] ^ e[w];
    }
    return t;
}

/// Free reduction (x y x → x: the same class) and, where the path passes a singularity, a step
/// around it through its 1-ring (the shorter way; the same class on the surface).
std::vector<std::uint32_t> SeparationIndicators::Impl::clean(std::vector<std::uint32_t> path) const
{
    auto reduce = [](const std::vector<std::uint32_t>& in) {
        std::vector<std::uint32_t> out;
        for (std::uint32_t x : in) {
            if (out.size() >= 2 && out[out.size() - 2] == x) out.pop_back();
            else out.push_back(x);
        }
        return out;
    };
    path = reduce(path);
    const geodesy::SurfaceMesh& m = *mesh;
    for (std::size_t p = 1; p + 1 < path.size(); ++p) {
        const std::uint32_t s = path[p];
        if (!singular[s]) continue;
        // Ring order around s from its faces: in triangle (s, x, z), z follows x counter-clockwise.
        std::vector<std::pair<std::uint32_t, std::uint32_t>> ccw;
        for (std::uint32_t i = m.vertexFaceBegin(s); i < m.vertexFaceEnd(s); ++i) {
            const auto& t = m.triangle(m.vertexFace(i));
            for (int k = 0; k < 3; ++k)
                if (t[std::size_t(k)] == s) ccw.push_back({t[std::size_t((k + 1) % 3)], t[std::size_t((k + 2) % 3)]});
        }
        auto walk = [&](bool forward) {
            std::vector<std::uint32_t> between;
            std::uint32_t x = path[p - 1];
            for (std::size_t step = 0; step <= ccw.size(); ++step) {
                std::uint32_t nx = kNoIndex;
                for (const auto& [from, to] : ccw)
                    if (forward ? from == x : to == x) nx = forward ? to : from;
                if (nx == kNoIndex) return std::vector<std::uint32_t>{kNoIndex};
                if (nx == path[p + 1]) return between;
                if (singular[nx]) return std::vector<std::uint32_t>{kNoIndex};
                between.push_back(nx);
                x = nx;
            }
            return std::vector<std::uint32_t>{kNoIndex};
        };
        std::vector<std::uint32_t> f = walk(true), r = walk(false);
        const bool fOk = f.empty() || f[0] != kNoIndex, rOk = r.empty() || r[0] != kNoIndex;
        if (!fOk && !rOk) continue; // left as is; the caller drops the path
        const std::vector<std::uint32_t>& best = !rOk || (fOk && f.size() <= r.size()) ? f : r;
        path.erase(path.begin() + long(p));
        path.insert(path.begin() + long(p), best.begin(), best.end());
        p = p + best.size() - 1; // then on to the vertex after the detour
    }
    return reduce(path);
}

// === The 2g classes of pair (a, b) besides p0 (see the header): the tree T of the pair, rooted
// at a, hangs each vertex on the tree of the nearer singularity; p0 (a path of a's tree) is in T.
// T(v, b) runs up T to the first vertex of p0, then along p0.
void SeparationIndicators::Impl::homotopyPaths(const PathTree& ta, const PathTree& tb,
                                               const std::vector<std::uint32_t>& p0,
                                               std::vector<SeparationIndicator>& out) const
{
    const geodesy::SurfaceMesh& m = *mesh;
    const std::uint32_t a = ta.root, b = tb.root;
    const std::size_t rank = componentRank[component[a]];
    if (rank == 0 || p0.size() < 2) return;
    const std::size_t nv = m.vertexCount();
    std::vector<std::uint32_t> posP0(nv, kNoIndex);
    for (std::size_t k = 0; k < p0.size(); ++k) posP0[p0[k]] = std::uint32_t(k);
    // Parent toward a: a's tree on a's side and on p0, b's tree on b's side. Along a parent chain
    // min(d_a, d_b) falls until p0, then the chain follows p0: no cycles, even where rounding
    // makes a near tie fall on the other side.
    std::vector<std::uint32_t> parV(nv), parE(nv);
    for (std::uint32_t v = 0; v < nv; ++v) {
        const bool sideA = ta.dist[v] <= tb.dist[v] || posP0[v] != kNoIndex;
        parV[v] = sideA ? ta.pred[v] : tb.pred[v];
        parE[v] = sideA ? ta.predEdge[v] : tb.predEdge[v];
    }
    auto parent = [&](std::uint32_t v) { return std::make_pair(parV[v], parE[v]); };
    std::vector<double> la(nv, kInf);                 // |T(a, v)|
    std::vector<std::uint32_t> attach(nv, kNoIndex);  // first p0 vertex up the chain
    std::vector<std::uint64_t> hom(nv * words, 0);    // Z/2 class of T(a, v)
    std::vector<char> dead(nv, 0); // no chain to a (reached only through a singularity)
    std::vector<std::uint32_t> stack;
    la[a] = 0;
    attach[a] = a;
    for (std::uint32_t v0 = 0; v0 < nv; ++v0) {
        if (la[v0] != kInf || dead[v0]) continue;
        bool reached = true;
        for (std::uint32_t v = v0; la[v] == kInf; v = parent(v).first) {
            stack.push_back(v);
            if (dead[v] || !std::isfinite(ta.dist[v]) || !std::isfinite(tb.dist[v]) || parent(v).first == kNoIndex) {
                reached = false;
                break;
            }
        }
        if (!reached) {
            for (std::uint32_t v : stack) dead[v] = 1;
            stack.clear();
        }
        while (!stack.empty()) {
            const std::uint32_t v = stack.back();
            stack.pop_back();
            const auto [u, e] = parent(v);
            la[v] = la[u] + edgeLength[e];
            attach[v] = posP0[v] != kNoIndex ? v : attach[u];
            for (std::size_t w = 0; w < words; ++w) hom[v * words + w] = hom[u * words + w] ^ mask(e)[w];
        }
    }
    const double total = la[b];
    auto lb = [&](std::uint32_t v) { return la[v] - 2 * la[attach[v]] + total; }; // |T(v, b)|

    // === Candidate edges: outside T, ends not at other singularities, class of the cycle ≠ 0.
    struct Cand {
        double length;
        std::uint32_t edge;
        bool reversed;
    };
    std::vector<Cand> cand;
    for (std::uint32_t e = 0; e < m.edgeCount(); ++e) {
        const std::uint32_t u = m.edge(e)[0], v = m.edge(e)[1];
        if (la[u] == kInf || la[v] == kInf) continue;
        if ((singular[u] && u != a && u != b) || (singular[v] && v != a && v != b)) continue;
        if (parent(u).second == e || parent(v).second == e) continue;
        bool zero = true;
        for (std::size_t w = 0; w < words && zero; ++w) zero = (hom[u * words + w] ^ hom[v * words + w] ^ mask(e)[w]) == 0;
        if (zero) continue;
        // The orientation u → v is a path a … u v … b; it must not run into a or out of b.
        const double fwd = v == a || u == b ? kInf : la[u] + edgeLength[e] + lb(v);
        const double bwd = u == a || v == b ? kInf : la[v] + edgeLength[e] + lb(u);
        if (!std::isfinite(std::min(fwd, bwd))) continue;
        cand.push_back({std::min(fwd, bwd), e, bwd < fwd});
    }
    // === Greedy (the matroid dual of the maximum spanning cotree): shortest first, kept while
    // the classes stay independent. A heap, since only the first few are usually needed.
    auto later = [](const Cand& x, const Cand& y) { return std::tie(x.length, x.edge) > std::tie(y.length, y.edge); };
    std::make_heap(cand.begin(), cand.end(), later);
    Z2Basis basis(words);
    std::uint32_t k = 0;
    while (!cand.empty() && basis.rank() < rank) {
        std::pop_heap(cand.begin(), cand.end(), later);
        const Cand c = cand.back();
        cand.pop_back();
        const std::uint32_t u0 = m.edge(c.edge)[0], v0 = m.edge(c.edge)[1];
        std::vector<std::uint64_t> h(words);
        for (std::size_t w = 0; w < words; ++w) h[w] = hom[u0 * words + w] ^ hom[v0 * words + w] ^ mask(c.edge)[w];
        if (!basis.insert(std::move(h))) continue;
        const std::uint32_t u = c.reversed ? v0 : u0, v = c.reversed ? u0 : v0;
        std::vector<std::uint32_t> path;
        for (std::uint32_t x = u; x != a; x = parent(x).first) path.push_back(x);
        path.push_back(a);
        std::reverse(path.begin(), path.end());
        for (std::uint32_t x = v; x != attach[v]; x = parent(x).first) path.push_back(x);
        path.insert(path.end(), p0.begin() + posP0[attach[v]], p0.end());
        SeparationIndicator si;
        si.a = a;
        si.b = b;
        si.cells = clean(std::move(path));
        si.homotopyClass = ++k;
        bool ok = si.cells.size() >= 2 && si.cells.front() == a && si.cells.back() == b;
        for (std::size_t p = 1; ok && p + 1 < si.cells.size(); ++p) ok = !singular[si.cells[p]];
        if (ok) out.push_back(std::move(si));
    }
}

// === [EW05] itself for the self-pairs of a: T is a's shortest-path tree, the cycle of edge u–v
// is T(a, u) · uv · T(v, a), of length d(u) + |uv| + d(v).
void SeparationIndicators::Impl::selfPairPaths(const PathTree& ta, std::vector<SeparationIndicator>& out) const
{
    const geodesy::SurfaceMesh& m = *mesh;
    const std::uint32_t a = ta.root;
    const std::size_t rank = componentRank[component[a]];
    if (rank == 0) return;
    std::vector<std::pair<double, std::uint32_t>> cand;
    for (std::uint32_t e = 0; e < m.edgeCount(); ++e) {
        const std::uint32_t u = m.edge(e)[0], v = m.edge(e)[1];
        if (!std::isfinite(ta.dist[u]) || !std::isfinite(ta.dist[v])) continue;
        if ((singular[u] && u != a) || (singular[v] && v != a)) continue;
        if (ta.predEdge[u] == e || ta.predEdge[v] == e) continue;
        bool zero = true;
        for (std::size_t w = 0; w < words && zero; ++w)
            zero = (ta.prefix[u * words + w] ^ ta.prefix[v * words + w] ^ mask(e)[w]) == 0;
        if (!zero) cand.push_back({ta.dist[u] + edgeLength[e] + ta.dist[v], e});
    }
    std::make_heap(cand.begin(), cand.end(), std::greater<>());
    Z2Basis basis(words);
    std::uint32_t k = 0;
    while (!cand.empty() && basis.rank() < rank) {
        std::pop_heap(cand.begin(), cand.end(), std::greater<>());
        const std::uint32_t e = cand.back().second;
        cand.pop_back();
        const std::uint32_t u = m.edge(e)[0], v = m.edge(e)[1];
        std::vector<std::uint64_t> h(words);
        for (std::size_t w = 0; w < words; ++w) h[w] = ta.prefix[u * words + w] ^ ta.prefix[v * words + w] ^ mask(e)[w];
        if (!basis.insert(std::move(h))) continue;
        std::vector<std::uint32_t> path;
        for (std::uint32_t x = u; x != a; x = ta.pred[x]) path.push_back(x);
        path.push_back(a);
        std::reverse(path.begin(), path.end());
        for (std::uint32_t x = v; x != a; x = ta.pred[x]) path.push_back(x);
        path.push_back(a);
        SeparationIndicator si;
        si.a = si.b = a;
        si.cells = clean(std::move(path));
        si.homotopyClass = ++k;
        bool ok = si.cells.size() >= 3 && si.cells.front() == a && si.cells.back() == a;
        for (std::size_t p = 1; ok && p + 1 < si.cells.size(); ++p) ok = !singular[si.cells[p]];
        if (ok) out.push_back(std::move(si));
    }
}

SeparationIndicators::SeparationIndicators(const TriangleMeshDomain& d, const std::vector<Singularity>& nodes,
                                           const SeparationOptions& opts)
    : mImpl(std::make_unique<Impl>())
{
    Impl& m = *mImpl;
    m.domain = &d;
    io::RawGeometry g;
    for (std::uint32_t c = 0; c < d.cellCount(); ++c) g.positions.push_back(d.cell(c).position);
    for (std::uint32_t s = 0; s < d.sampleCount(); ++s) {
        const auto c = d.sampleCells(s);
        g.addTriangle(c[0], c[1], c[2]);
    }
    g.fileFaces = g.faceCount();
    m.mesh = std::make_unique<geodesy::SurfaceMesh>(g);
    const geodesy::SurfaceMesh& mesh = *m.mesh;
    m.edgeLength.resize(mesh.edgeCount());
    for (std::uint32_t e = 0; e < mesh.edgeCount(); ++e)
        m.edgeLength[e] = detail::norm(detail::sub(mesh.position(mesh.edge(e)[1]), mesh.position(mesh.edge(e)[0])));
    m.singular.assign(mesh.vertexCount(), 0);
    for (const Singularity& s : nodes) m.singular[s.cell] = 1;
    m.treeCotree();
    const bool homotopy = opts.homotopyBasis && m.genus > 0;
    m.complete = m.genus == 0 || (homotopy && opts.selfPairs);

    // === One shortest-path tree per singularity.
    const std::size_t n = nodes.size();
    const std::uint64_t treeBytes =
        std::uint64_t(n) * mesh.vertexCount() * (sizeof(double) + 2 * sizeof(std::uint32_t) + m.words * sizeof(std::uint64_t));
    auto refuse = [&](std::uint64_t needed, const std::string& what) {
        throw MemoryBudgetError("separation indicators: " + what + " need about " + std::to_string(needed >> 20) +
                                    " MiB",
                                needed);
    };
    if (opts.memoryBudget && treeBytes > opts.memoryBudget)
        refuse(treeBytes, "the shortest-path trees of " + std::to_string(n) + " singularities");
    std::vector<PathTree> trees(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) { trees[i] = m.shortestPathTree(nodes[i].cell); });

    // === Per pair: the shortest path, then the homotopy classes; pairs in parallel, each into
    // its own slot, concatenated in pair order (the result does not depend on the thread count).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (std::uint32_t i = 0; i < n; ++i)
        for (std::uint32_t j = i + 1; j < n; ++j)
            if (std::isfinite(trees[i].dist[nodes[j].cell]) && nodes[i].cell != nodes[j].cell) pairs.push_back({i, j});
    if (opts.memoryBudget) {
        // The paths as the greedy driver holds them: 4 bytes per vertex here and 4 in its
        // per-vertex index, about 200 bytes per path in both; a class beyond the shortest path
        // measured on average kClassLength times as long as that (winding round a handle).
        constexpr double kClassLength = 2.5; // 2.0–2.3 on bob_small, fertility, casting
        constexpr std::uint64_t kPerPath = 200, kPerVertex = 8;
        double vertices = 0;
        for (const auto& [i, j] : pairs)
            for (std::uint32_t v = nodes[j].cell; v != kNoIndex; v = trees[i].pred[v]) vertices += 1;
        const double classes = homotopy ? double(2 * m.genus) : 0;
        vertices *= 1 + classes * kClassLength;
        const double paths = double(pairs.size()) * (1 + classes) + (homotopy && opts.selfPairs ? double(n) * classes : 0);
        const std::uint64_t bytes = treeBytes + std::uint64_t(vertices * kPerVertex + paths * kPerPath);
        if (bytes > opts.memoryBudget)
            refuse(bytes, std::to_string(std::uint64_t(paths)) + " paths between " + std::to_string(n) + " singularities");
    }
    std::vector<std::vector<SeparationIndicator>> perPair(pairs.size() + (homotopy && opts.selfPairs ? n : 0));
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, perPair.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t k = r.begin(); k != r.end(); ++k) {
            if (k >= pairs.size()) {
                m.selfPairPaths(trees[k - pairs.size()], perPair[k]);
                continue;
            }
            const PathTree& ta = trees[pairs[k].first];
            const std::uint32_t b = nodes[pairs[k].second].cell;
            SeparationIndicator si;
            si.a = ta.root;
            si.b = b;
            for (std::uint32_t v = b; v != kNoIndex; v = ta.pred[v]) si.cells.push_back(v);
            std::reverse(si.cells.begin(), si.cells.end());
            if (homotopy) m.homotopyPaths(ta, trees[pairs[k].second], si.cells, perPair[k]);
            perPair[k].insert(perPair[k].begin(), std::move(si));
        }
    });
    for (auto& v : perPair)
        for (auto& si : v) m.indicators.push_back(std::move(si));
}

SeparationIndicators::~SeparationIndicators() = default;

const std::vector<SeparationIndicator>& SeparationIndicators::indicators() const { return mImpl->indicators; }
bool SeparationIndicators::complete() const { return mImpl->complete; }
std::size_t SeparationIndicators::genus() const { return mImpl->genus; }

std::vector<std::uint64_t> SeparationIndicators::homology(const std::vector<std::uint32_t>& path) const
{
    const Impl& m = *mImpl;
    std::vector<std::uint64_t> h(m.words, 0);
    for (std::size_t i = 0; i < path.size(); ++i) {
        const std::uint32_t u = path[i], w = path[(i + 1) % path.size()];
        if (u == w) continue;
        const std::uint32_t e = m.edgeOf(u, w);
        if (e == kNoIndex)
            throw InputError("", "separation homology: path vertices " + std::to_string(u) + " and " +
                                     std::to_string(w) + " are not joined by a mesh edge");
        for (std::size_t k = 0; k < m.words; ++k) h[k] ^= m.mask(e)[k];
    }
    return h;
}

CutEstimate SeparationIndicators::estimateCut(const DualLoopBuilder& builder, const DualLoop& loop, std::size_t i) const
{
    return estimateCut(builder, loop, mImpl->indicators.at(i));
}

CutEstimate SeparationIndicators::estimateCut(const DualLoopBuilder& builder, const DualLoop& loop,
                                              const SeparationIndicator& si) const
{
    return estimateCut(builder, LoopCells(loop, mImpl->mesh->vertexCount()), si);
}

bool SeparationIndicators::touches(const LoopCells& lc, const SeparationIndicator& si) const
{
    for (std::size_t p = 1; p + 1 < si.cells.size(); ++p)
        if (lc.first(si.cells[p]) != kNoIndex) return true;
    return false;
}

CutEstimate SeparationIndicators::estimateCut(const DualLoopBuilder& builder, const LoopCells& lc,
                                              const SeparationIndicator& si) const
{
    const Impl& m = *mImpl;
    CutEstimate out;
    const DualLoop& loop = lc.loop();
    const std::vector<std::uint32_t>& path = si.cells;
    const std::size_t nb = loop.vertices.size(), np = path.size();
    if (np < 3 || nb < 3 || !touches(lc, si)) return out;
    auto cellAt = [&](std::size_t i) { return loop.vertices[i % nb].cell; };

    // === Lifts of the path to M4 (pre-image j: the M4 vertex at each position up to upTo).
    // By position, since a path may pass a vertex twice.
    std::vector<std::array<std::uint32_t, 4>> lift;
    auto liftPath = [&](std::size_t upTo) {
        lift.assign(np, {kNoIndex, kNoIndex, kNoIndex, kNoIndex});
        const std::uint32_t t0 = m.edgeSample(path[0], path[1]);
        if (t0 == kNoIndex) return;
        std::array<std::uint32_t, 4> v;
        for (int j = 0; j < 4; ++j) v[std::size_t(j)] = builder.m4Vertex(path[1], t0, j);
        for (std::size_t p = 1; p + 1 < np && p <= upTo; ++p) {
            lift[p] = v;
            // Step along edge path[p] → path[p+1] inside a triangle holding both: the sheet
            // that holds lift j at path[p] holds it at path[p+1].
            const std::uint32_t t = m.edgeSample(path[p], path[p + 1]);
            std::array<std::uint32_t, 4> here{kNoIndex, kNoIndex, kNoIndex, kNoIndex}, next = here;
            for (int sheet = 0; sheet < 4 && t != kNoIndex; ++sheet) {
                here[std::size_t(sheet)] = builder.m4Vertex(path[p], t, sheet);
                next[std::size_t(sheet)] = builder.m4Vertex(path[p + 1], t, sheet);
            }
            for (std::uint32_t& x : v) {
                std::uint32_t moved = kNoIndex;
                for (int sheet = 0; sheet < 4; ++sheet)
                    if (x != kNoIndex && here[std::size_t(sheet)] == x) moved = next[std::size_t(sheet)];
                x = moved;
            }
        }
    };

    // === Contacts: maximal runs where the loop follows the path (either way along it) from
    // loop index i, path position p. A contact is a transversal crossing if the loop enters and
    // leaves it on different sides.
    // Pre-images count only at loop vertices with one crossing: where the path passes one spot
    // twice (a stem out to a handle and back), the loop crosses both strands at once, on two
    // sheets, without travelling around anything in between (the rationale of the heuristic).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> crossings; // loop index, path position
    for (std::size_t p = 1; p + 1 < np; ++p) {
        for (std::uint32_t i = lc.first(path[p]); i != kNoIndex; i = lc.next(i)) {
            if (loop.open && (i == 0 || i + 1 == nb)) continue; // a curve ending on the path does not cross it
            const std::uint32_t prev = cellAt(i + nb - 1), next = cellAt(i + 1);
            if (prev == path[p - 1] || prev == path[p + 1]) continue; // inside a contact started earlier
            const long dir = next == path[p + 1] ? 1 : next == path[p - 1] ? -1 : 0;
            std::size_t len = 0;
            long q = long(p);
            while (dir != 0 && len + 1 < nb) {
                const long nq = q + dir;
                if (nq < 0 || nq >= long(np) || (loop.open && i + len + 2 >= nb) ||
                    cellAt(i + len + 1) != path[std::size_t(nq)])
                    break;
                q = nq;
                ++len;
            }
            if (len + 1 >= nb) continue; // the loop runs along the path all the way
            const int in = m.side(path, p, prev);
            const int outSide = m.side(path, std::size_t(q), cellAt(i + len + 1));
            if (in == 0 || outSide == 0 || in == outSide) continue;
            ++out.crossings;
            crossings.push_back({i, std::uint32_t(p)});
        }
    }
    // === Pre-images, only where they decide: an even number of crossings, two or more alone.
    std::sort(crossings.begin(), crossings.end());
    std::vector<std::uint32_t> alone;
    for (std::size_t k = 0; k < crossings.size(); ++k)
        if ((k == 0 || crossings[k - 1].first != crossings[k].first) &&
            (k + 1 == crossings.size() || crossings[k + 1].first != crossings[k].first))
            alone.push_back(std::uint32_t(k));
    std::set<int> crossed;
    if (out.crossings % 2 == 0 && alone.size() >= 2) {
        std::size_t upTo = 0;
        for (std::uint32_t k : alone) upTo = std::max<std::size_t>(upTo, crossings[k].second);
        liftPath(upTo);
        for (std::uint32_t k : alone)
            for (int j = 0; j < 4; ++j)
                if (lift[crossings[k].second][std::size_t(j)] == loop.vertices[crossings[k].first].m4Vertex) crossed.insert(j);
    }
    out.preimagesCrossed = int(crossed.size());
    out.cut = out.crossings % 2 == 1 || (out.crossings >= 2 && out.preimagesCrossed > 1);
    return out;
}

DualLoop SeparationIndicators::candidate(const DualLoopBuilder& builder, std::size_t i) const
{
    const Impl& m = *mImpl;
    const SeparationIndicator& si = m.indicators.at(i);
    const std::vector<std::uint32_t>& path = si.cells;
    if (path.size() < 3) return {};
    // === Starts: two pre-images of every inner vertex.
    std::vector<std::uint32_t> starts;
    for (std::size_t p = 1; p + 1 < path.size(); ++p) {
        const std::uint32_t t = m.edgeSample(path[p], path[p + 1]);
        if (t == kNoIndex) continue;
        for (int sheet : {0, 1}) {
            const std::uint32_t v = builder.m4Vertex(path[p], t, sheet);
            if (v != kNoIndex && !builder.isBranchPoint(v)) starts.push_back(v);
        }
    }
    std::vector<DualLoop> loops(starts.size());
    tbb::parallel_for(std::size_t(0), starts.size(), [&](std::size_t k) {
        DualLoop l = builder.build(starts[k]);
        if (l.found && estimateCut(builder, l, si).cut) loops[k] = std::move(l);
    });
    std::size_t best = loops.size();
    for (std::size_t k = 0; k < loops.size(); ++k)
        if (loops[k].found && (best == loops.size() || loops[k].cost < loops[best].cost)) best = k;
    return best == loops.size() ? DualLoop{} : loops[best];
}

} // namespace quadcrust::layout
