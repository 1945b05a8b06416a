// SPDX-License-Identifier: MPL-2.0
/// @file normals.cpp
/// @brief Node normals: gathering incident normals, sign-invariant averaging with the cone test
/// of 10.2.1, PCA for bare point sets, and orientation by propagation (see normals.h).
#include "voxel/normals.h"

#include "io/raw_geometry.h"
#include "voxel/crust.h"
#include "voxel/node_complex.h"

#include <Eigen/Eigenvalues> // PCA of point neighbourhoods
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

namespace quadcrust::voxel {

namespace {

using Vec = std::array<double, 3>;

double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

bool normalize(Vec& v)
{
    const double n = std::sqrt(dot(v, v));
    if (!(n > 0) || !std::isfinite(n)) return false;
    for (double& c : v) c /= n;
    return true;
}

// Newell's normal: robust for non-planar and nearly degenerate polygons.
Vec faceNormal(const io::RawGeometry& g, std::size_t f)
{
    Vec n{0, 0, 0};
    const std::uint32_t d = g.faceDegree(f);
    const std::uint32_t* idx = g.faceBegin(f);
    for (std::uint32_t i = 0; i < d; ++i) {
        const auto& p = g.positions[idx[i]];
        const auto& q = g.positions[idx[(i + 1) % d]];
        n[0] += (p[1] - q[1]) * (p[2] + q[2]);
        n[1] += (p[2] - q[2]) * (p[0] + q[0]);
        n[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    if (!normalize(n)) return {0, 0, 0};
    return n;
}

// Per-thread buffers of combine() and alignSigns().
struct CombineScratch {
    std::vector<double> gram, sign, link;
    std::vector<std::size_t> parent, rest;
};

// Sign-invariant alignment: starting from the most central normal (largest Σ_j |n_i · n_j|),
// grow a maximum spanning tree on |n_i · n_j| (Prim) and flip each normal to agree with the
// tree neighbour it is attached by. Normals at right angles (box edges) are attached last and
// never flipped against each other; a consistently oriented set is left unchanged.
//
// @p G(i, j) is the dot product of the input-signed normals i and j; scratch.sign receives ±1
// per normal. Negation is exact in floating point, so s_i s_j G(i, j) equals the dot product
// of the flipped normals bit for bit, and G(i, j) == G(j, i): callers may take G from a Gram
// matrix (k²/2 products instead of about 3k²) or compute it on the fly, with the same result.
template <typename Dot>
void alignSigns(std::size_t k, const Dot& G, CombineScratch& scratch)
{
    std::vector<double>& sign = scratch.sign;
    sign.assign(k, 1.0);
    std::size_t root = 0;
    double bestScore = -1;
    for (std::size_t i = 0; i < k; ++i) {
        double score = 0;
        for (std::size_t m = 0; m < k; ++m) score += std::fabs(G(i, m));
        if (score > bestScore) {
            bestScore = score;
            root = i;
        }
    }
    // Prim over the normals not yet attached, kept in increasing index order so that the first
    // maximum found is the one a scan over all indices finds (same tree, half the work).
    std::vector<double>& link = scratch.link; // best |dot| to the tree
    std::vector<std::size_t>& parent = scratch.parent;
    std::vector<std::size_t>& rest = scratch.rest;
    link.assign(k, -1);
    parent.assign(k, root);
    rest.clear();
    for (std::size_t i = 0; i < k; ++i)
        if (i != root) {
            link[i] = std::fabs(G(root, i));
            rest.push_back(i);
        }
    while (!rest.empty()) {
        std::size_t at = 0;
        for (std::size_t q = 1; q < rest.size(); ++q)
            if (link[rest[q]] > link[rest[at]]) at = q;
        const std::size_t j = rest[at];
        rest.erase(rest.begin() + std::ptrdiff_t(at));
        if (sign[parent[j]] * G(j, parent[j]) < -1e-9) sign[j] = -1.0;
        for (const std::size_t i : rest) {
            const double d = std::fabs(G(j, i));
            if (d > link[i]) {
                link[i] = d;
                parent[i] = j;
            }
        }
    }
}

struct NodeResult {
    Vec normal{0, 0, 0};
    double vote = 0; // agreement with the input signs (Σ n_i · normal)
    enum { Empty, Incoherent, Stored } status = Empty;
};

// Up to this many incident normals the Gram matrix (at most 128 KB) is precomputed; beyond,
// dot products are computed on the fly so that memory stays linear (fan hubs of CAD soups
// collect thousands of faces).
constexpr std::size_t kGramMax = 128;

// Average and cone test of one node's incident normals (10.2.1).
NodeResult combine(std::vector<Vec>& ns, NormalOrientation orientation, double minDot, CombineScratch& scratch)
{
    NodeResult r;
    if (ns.empty()) return r;
    Vec inputSum{0, 0, 0};
    for (const Vec& n : ns)
        for (int c = 0; c < 3; ++c) inputSum[c] += n[c];
    const std::size_t k = ns.size();
    const bool useGram = k <= kGramMax;
    std::vector<double>& gram = scratch.gram;
    if (useGram) {
        gram.resize(k * k);
        for (std::size_t i = 0; i < k; ++i)
            for (std::size_t j = i; j < k; ++j) gram[i * k + j] = gram[j * k + i] = dot(ns[i], ns[j]);
    }
    // Dot products of the input-signed normals (ns is flipped only after alignSigns).
    auto G = [&](std::size_t i, std::size_t j) { return useGram ? gram[i * k + j] : dot(ns[i], ns[j]); };
    std::vector<double>& sign = scratch.sign;
    if (orientation == NormalOrientation::Propagate) alignSigns(k, G, scratch);
    else sign.assign(k, 1.0);
    for (std::size_t i = 0; i < k; ++i)
        for (std::size_t j = i + 1; j < k; ++j)
            if (sign[i] * sign[j] * G(i, j) <= minDot) {
                r.status = NodeResult::Incoherent;
                return r;
            }
    for (std::size_t i = 0; i < k; ++i)
        if (sign[i] < 0)
            for (double& c : ns[i]) c = -c;
    Vec sum{0, 0, 0};
    for (const Vec& n : ns)
        for (int c = 0; c < 3; ++c) sum[c] += n[c];
    if (!normalize(sum)) {
        r.status = NodeResult::Incoherent;
        return r;
    }
    r.normal = sum;
    r.vote = dot(inputSum, sum);
    r.status = NodeResult::Stored;
    return r;
}

// PCA normal of the points in the cells within @p radius of the node's corner;
// @p pointsIn(c, visit) calls visit(v) for the points of solid cell c, ascending.
template <typename PointsIn>
NodeResult pcaNormalOf(const io::RawGeometry& g, const PointsIn& pointsIn, const CellCoord& nodeCell, int radius,
                       int minPoints)
{
    NodeResult r;
    // The node sits at corner nodeCell + 1; the cells within `radius` of it along each axis
    // are nodeCell + 1 - radius .. nodeCell + radius.
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> pts;
    for (int dx = 1 - radius; dx <= radius; ++dx)
        for (int dy = 1 - radius; dy <= radius; ++dy)
            for (int dz = 1 - radius; dz <= radius; ++dz) {
                pointsIn(CellCoord{nodeCell[0] + dx, nodeCell[1] + dy, nodeCell[2] + dz}, [&](std::uint32_t v) {
                    const auto& p = g.positions[v];
                    pts.emplace_back(p[0], p[1], p[2]);
                    mean += pts.back();
                });
            }
    if (int(pts.size()) < minPoints) return r;
    mean /= double(pts.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    const Eigen::Vector3d ev = es.eigenvalues();
    if (!(ev[1] > 1e-12 * ev.sum())) { // collinear or coincident points: no plane
        r.status = NodeResult::Incoherent;
        return r;
    }
    const Eigen::Vector3d n = es.eigenvectors().col(0);
    r.normal = {n[0], n[1], n[2]};
    r.status = NodeResult::Stored;
    return r;
}

NodeResult pcaNormal(const io::RawGeometry& g, const Crust& crust, const CellCoord& nodeCell, int radius, int minPoints)
{
    auto pointsIn = [&](const CellCoord& c, const auto& visit) {
        const std::int64_t si = crust.solidIndex(c);
        if (si < 0) return;
        for (std::uint32_t v : crust.verticesInCell(std::size_t(si))) visit(v);
    };
    return pcaNormalOf(g, pointsIn, nodeCell, radius, minPoints);
}

// Normals of the points @p ids (ascending, distinct) from the input normals.
void pointNormals(const io::RawGeometry& g, const std::vector<std::uint32_t>& ids, std::vector<Vec>& ns)
{
    for (std::uint32_t id : ids) {
        const auto& vn = g.normals[id];
        Vec v{vn[0], vn[1], vn[2]};
        if (!normalize(v)) continue;
        if (v[0] != 0 || v[1] != 0 || v[2] != 0) ns.push_back(v);
    }
}

std::array<float, 3> stored(const NodeResult& r)
{
    if (r.status != NodeResult::Stored) return {0, 0, 0};
    return {float(r.normal[0]), float(r.normal[1]), float(r.normal[2])};
}

} // namespace

std::array<float, 3> pointNodeNormal(const io::RawGeometry& geom, const CellCoord& nodeCell,
                                     const std::function<std::vector<std::uint32_t>(const CellCoord&)>& pointsInCell,
                                     const NodeNormalOptions& opts)
{
    if (!geom.hasNormals()) {
        auto pointsIn = [&](const CellCoord& c, const auto& visit) {
            for (std::uint32_t v : pointsInCell(c)) visit(v);
        };
        return stored(pcaNormalOf(geom, pointsIn, nodeCell, opts.pcaRadius, opts.pcaMinPoints));
    }
    std::vector<std::uint32_t> ids;
    for (int d = 0; d < 8; ++d) {
        const std::vector<std::uint32_t> row =
            pointsInCell({nodeCell[0] + (d & 1), nodeCell[1] + (d >> 1 & 1), nodeCell[2] + (d >> 2 & 1)});
        ids.insert(ids.end(), row.begin(), row.end());
    }
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    std::vector<Vec> ns;
    pointNormals(geom, ids, ns);
    CombineScratch scratch;
    return stored(combine(ns, opts.orientation, std::cos(opts.maxPairAngle), scratch));
}

std::array<float, 3> faceNodeNormal(const io::RawGeometry& geom, const std::vector<std::uint32_t>& faces,
                                    const NodeNormalOptions& opts)
{
    std::vector<Vec> ns;
    for (std::uint32_t f : faces) {
        const Vec v = faceNormal(geom, f);
        if (v[0] != 0 || v[1] != 0 || v[2] != 0) ns.push_back(v);
    }
    CombineScratch scratch;
    return stored(combine(ns, opts.orientation, std::cos(opts.maxPairAngle), scratch));
}

NodeNormals computeNodeNormals(const io::RawGeometry& geom, const Crust& crust, const NodeComplex& nodes,
                               const NodeNormalOptions& opts)
{
    NodeNormals out;
    const std::size_t n = nodes.size();
    out.normals.assign(n, {0, 0, 0});
    const bool useFaces = geom.faceCount() > 0 && crust.hasFaceRecords();
    const bool useVertexNormals = !useFaces && geom.hasNormals() && crust.hasVertexRecords();
    const bool usePca = !useFaces && !useVertexNormals && crust.hasVertexRecords();
    out.source = useFaces ? "faces" : useVertexNormals ? "vertex normals" : usePca ? "pca" : "";
    if (!useFaces && !useVertexNormals && !usePca) {
        out.empty = n;
        return out;
    }
    std::vector<Vec> faceN;
    if (useFaces) {
        faceN.resize(geom.faceCount());
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faceN.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t f = r.begin(); f < r.end(); ++f) faceN[f] = faceNormal(geom, f);
        });
    }
    const double minDot = std::cos(opts.maxPairAngle);

    // === Per node: incident normals, average, cone test
    std::vector<NodeResult> res(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 512), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<std::uint32_t> ids;
        std::vector<Vec> ns;
        CombineScratch scratch;
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const CellCoord c = nodes.cell(NodeComplex::NodeId(i));
            if (usePca) {
                res[i] = pcaNormal(geom, crust, c, opts.pcaRadius, opts.pcaMinPoints);
                continue;
            }
            // The 8 cells incident to the node's corner c + 1: c + {0,1}³.
            ids.clear();
            for (int d = 0; d < 8; ++d) {
                const std::int64_t si = crust.solidIndex({c[0] + (d & 1), c[1] + (d >> 1 & 1), c[2] + (d >> 2 & 1)});
                if (si < 0) continue;
                const auto row = useFaces ? crust.facesInCell(std::size_t(si)) : crust.verticesInCell(std::size_t(si));
                ids.insert(ids.end(), row.begin(), row.end());
            }
            std::sort(ids.begin(), ids.end());
            ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
            ns.clear();
            if (useFaces) {
                for (std::uint32_t id : ids)
                    if (faceN[id][0] != 0 || faceN[id][1] != 0 || faceN[id][2] != 0) ns.push_back(faceN[id]);
            } else {
                pointNormals(geom, ids, ns);
            }
            res[i] = combine(ns, opts.orientation, minDot, scratch);
        }
    });

    // === Orientation by propagation over the node graph (Hoppe et al. 1992): a maximum
    // spanning tree on |n_a · n_b| grown by Prim from the lowest unvisited node id, so that flat
    // regions are traversed before creases are crossed. Ties break by node id: deterministic.
    if (opts.orientation == NormalOrientation::Propagate) {
        struct Arc {
            double weight;
            NodeComplex::NodeId to, from;
            bool operator<(const Arc& o) const // max-heap on weight, then smaller node id first
            {
                if (weight != o.weight) return weight < o.weight;
                if (to != o.to) return to > o.to;
                return from > o.from;
            }
        };
        std::vector<char> visited(n, 0);
        std::priority_queue<Arc> heap;
        std::vector<NodeComplex::NodeId> members;
        // Best arc pushed so far into each unvisited node. An arc that loses to it in the heap
        // order would only be popped after the node is visited (and skipped), so it is not
        // pushed: same tree, same flips, a fraction of the heap traffic.
        std::vector<double> bestWeight(n, -1.0);
        std::vector<NodeComplex::NodeId> bestFrom(n, NodeComplex::kNoNode);
        auto push = [&](NodeComplex::NodeId a) {
            for (NodeComplex::NodeId b : nodes.neighbors(a))
                if (b != NodeComplex::kNoNode && !visited[b] && res[b].status == NodeResult::Stored) {
                    const double w = std::fabs(dot(res[a].normal, res[b].normal));
                    if (w < bestWeight[b] || (w == bestWeight[b] && a > bestFrom[b])) continue;
                    bestWeight[b] = w;
                    bestFrom[b] = a;
                    heap.push({w, b, a});
                }
        };
        for (std::size_t s = 0; s < n; ++s) {
            if (res[s].status != NodeResult::Stored || visited[s]) continue;
            ++out.regions;
            members.assign(1, NodeComplex::NodeId(s));
            visited[s] = 1;
            double vote = res[s].vote;
            push(NodeComplex::NodeId(s));
            while (!heap.empty()) {
                const Arc e = heap.top();
                heap.pop();
                if (visited[e.to]) continue;
                visited[e.to] = 1;
                if (dot(res[e.from].normal, res[e.to].normal) < -1e-9) {
                    for (double& c : res[e.to].normal) c = -c;
                    res[e.to].vote = -res[e.to].vote;
                    ++out.flipped;
                }
                vote += res[e.to].vote;
                members.push_back(e.to);
                push(e.to);
            }
            if (vote < 0)
                for (NodeComplex::NodeId a : members)
                    for (double& c : res[a].normal) c = -c;
        }
    }

    for (std::size_t i = 0; i < n; ++i) {
        switch (res[i].status) {
        case NodeResult::Stored:
            out.normals[i] = {float(res[i].normal[0]), float(res[i].normal[1]), float(res[i].normal[2])};
            ++out.stored;
            break;
        case NodeResult::Incoherent: ++out.incoherent; break;
        case NodeResult::Empty: ++out.empty; break;
        }
    }
    return out;
}

} // namespace quadcrust::voxel
