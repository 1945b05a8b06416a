// SPDX-License-Identifier: MPL-2.0
/// @file crust_distance.cpp
/// @brief Fast Marching on crust nodes with the circular update (thesis 10.3.1) and trilinear
/// interpolation back to the input (10.3.3).
#include "geodesy/crust_distance.h"

#include "geodesy/detail/closest_point.h"
#include "geodesy/detail/crust_kernel.h"
#include "geodesy/detail/point_planes.h"
#include "geodesy/detail/stvd_core.h"
#include "io/errors.h"
#include "io/progress.h"
#include "io/raw_geometry.h"
#include "voxel/crust.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/triangle_box.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

namespace quadcrust::geodesy {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using NodeId = voxel::NodeComplex::NodeId;

Vec3 toVec(const std::array<float, 3>& v) { return {double(v[0]), double(v[1]), double(v[2])}; }
using detail::pointText;

/// @brief The Fast Marching front: tentative nodes keyed by (distance, node id), smallest first,
/// with decrease-key.
///
/// Hand-written because std::priority_queue has no decrease-key: its lazy deletion keeps every
/// superseded entry, so the heap grows by about one entry per improvement and each pop walks
/// it. Here each node has at most one entry, and four children per node (one 64-byte cache
/// line of entries) halve the levels a pop descends. The order is the lexicographic one of
/// the std::pair entries it replaces, so nodes are finalised in the same sequence and every
/// value is bit-identical.
class FrontQueue {
public:
    struct Entry {
        double dist;
        NodeId node;
    };

    explicit FrontQueue(std::size_t nodeCount) : mSlot(nodeCount, kAbsent) {}

    bool empty() const { return mHeap.empty(); }

    /// Inserts @p n, or lowers its key if queued (@p dist must not exceed the queued one).
    void push(NodeId n, double dist)
    {
        std::uint32_t i = mSlot[n];
        if (i == kAbsent) {
            i = std::uint32_t(mHeap.size());
            mHeap.push_back({dist, n});
        } else {
            assert(!(dist > mHeap[i].dist));
            mHeap[i].dist = dist;
        }
        siftUp(i);
    }

    Entry pop()
    {
        const Entry top = mHeap.front();
        mSlot[top.node] = kAbsent;
        const Entry last = mHeap.back();
        mHeap.pop_back();
        if (!mHeap.empty()) siftDown(last);
        return top;
    }

private:
    static constexpr std::uint32_t kAbsent = 0xFFFFFFFFu;

    static bool before(const Entry& a, const Entry& b)
    {
        return a.dist < b.dist || (!(b.dist < a.dist) && a.node < b.node);
    }
    void place(std::size_t i, const Entry& e)
    {
        mHeap[i] = e;
        mSlot[e.node] = std::uint32_t(i);
    }
    void siftUp(std::size_t i)
    {
        const Entry e = mHeap[i];
        while (i > 0) {
            const std::size_t parent = (i - 1) / 4;
            if (!before(e, mHeap[parent])) break;
            place(i, mHeap[parent]);
            i = parent;
        }
        place(i, e);
    }
    /// Moves @p e down from the (vacated) root to its place.
    void siftDown(const Entry& e)
    {
        const std::size_t n = mHeap.size();
        std::size_t i = 0;
        for (;;) {
            const std::size_t first = 4 * i + 1;
            if (first >= n) break;
            const std::size_t end = std::min(first + 4, n);
            std::size_t c = first;
            for (std::size_t k = first + 1; k < end; ++k)
                if (before(mHeap[k], mHeap[c])) c = k;
            if (!before(mHeap[c], e)) break;
            place(i, mHeap[c]);
            i = c;
        }
        place(i, e);
    }

    std::vector<Entry> mHeap;
    std::vector<std::uint32_t> mSlot; ///< per node: its index in mHeap, or kAbsent
};

/// @brief The StvdCore graph adaptor of the crust (3D STVD, 9.6.2): nodes with their
/// 6-neighbours, edges as 3D vectors between the node positions, measured with the Euclidean
/// norm. A node's link is its predecessor itself.
class CrustStvdGraph {
public:
    using Node = NodeId;
    struct Step {
        NodeId from, to;
    };
    using Link = NodeId;
    static constexpr Link kNoLink = voxel::NodeComplex::kNoNode;

    CrustStvdGraph(const voxel::NodeComplex& nodes, const std::vector<Vec3>& position)
        : mNodes(nodes), mPosition(position)
    {
    }

    template <class F>
    void forEachStep(Node v, F&& f) const
    {
        for (int dir = 0; dir < 6; ++dir) {
            const NodeId m = mNodes.neighbor(v, dir);
            if (m != voxel::NodeComplex::kNoNode) f(m, Step{v, m});
        }
    }
    double stepLength(const Step& s) const { return norm(mPosition[s.to] - mPosition[s.from]); }
    Link link(const Step& s) const { return s.from; }
    Node linkOrigin(Link l) const { return l; }

    /// @brief Volumetric chains skip the unfolding (9.6.2): the edge vectors already share ℝ³,
    /// so their sum telescopes to the chord from the chain's first node to its end, taken as
    /// one difference of positions rather than summed edge by edge (one rounding, not k).
    class Chain {
    public:
        explicit Chain(const std::vector<Vec3>& position) : mPosition(position) {}
        void start(const Step& s) { mEnd = &mPosition[s.to]; }
        void extend(Link l) { mFirst = l; }
        double measure() const { return norm(*mEnd - mPosition[mFirst]); }

    private:
        const std::vector<Vec3>& mPosition;
        const Vec3* mEnd = nullptr;
        NodeId mFirst = voxel::NodeComplex::kNoNode;
    };
    Chain chain(int) const { return Chain(mPosition); }

private:
    const voxel::NodeComplex& mNodes;
    const std::vector<Vec3>& mPosition;
};

} // namespace

// === Update rules

namespace detail {

// Out of line for callers outside geodesy/; the kernel inlines the same functions.
double circularUpdate2(const Vec3& a, double da, const Vec3& b, double db, const Vec3& n)
{
    return lateration2(a, da, b, db, n);
}

double circularUpdate3(const Vec3& a, double da, const Vec3& b, double db, const Vec3& c,
                       double dc, const Vec3& n)
{
    return trilateration3(a, da, b, db, c, dc, n);
}

} // namespace detail

// === Solver state

struct CrustDistanceSolver::Impl {
    const io::RawGeometry& geom;
    const voxel::Crust& crust;
    const voxel::NodeComplex& nodes;
    const voxel::NodeNormals* normals;
    CrustDistanceOptions opts;
    std::vector<Vec3> position;
    std::uint64_t projected = 0;

    Impl(const io::RawGeometry& g, const voxel::Crust& c, const voxel::NodeComplex& n,
         const voxel::NodeNormals* nn, const CrustDistanceOptions& o)
        : geom(g), crust(c), nodes(n), normals(nn), opts(o)
    {
    }

    bool hasNormal(NodeId n) const { return normals && normals->normals.size() == nodes.size() && normals->has(n); }
    Vec3 normal(NodeId n) const { return toVec(normals->normals[n]); }

    void placeNodes();
    void initSources(const CrustSources& src, std::vector<double>& dist, std::uint64_t& count) const;
    /// Per-solve state of the polar map (10.3.2).
    struct Polar {
        Vec3 ns, a, b;                            ///< source frame
        std::vector<std::array<double, 2>> uv;    ///< map vector per node
        std::vector<std::array<float, 3>> normal; ///< node normals, inherited where missing
    };
    void propagate(std::vector<double>& dist, CrustDistanceField& out, Polar* polar = nullptr) const;
    void updatePolar(Polar& polar, const std::vector<double>& dist, const std::vector<std::uint8_t>& final,
                     NodeId m) const;
};

void CrustDistanceSolver::Impl::placeNodes()
{
    const std::size_t N = nodes.size();
    position.resize(N);
    const bool pointSet = geom.faceCount() == 0;
    const bool project = opts.placement == NodePlacement::Projected;
    if (pointSet) {
        for (std::size_t n = 0; n < N; ++n) position[n] = nodes.position(NodeId(n));
        // Point sets: the plane of the k nearest points. The points of the 8 incident cells are
        // too few in sparse clouds (a crust of bridge cells between them), and paths over the
        // lattice corners of a one-cell bridge sheet run up to √3 too long.
        if (project) projected = detail::projectOntoPointPlanes(geom.positions, position, opts.pointNeighbours, kInf);
        return;
    }
    const bool useFaces = project && crust.hasFaceRecords();
    std::vector<std::uint8_t> moved(N, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, N, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<std::uint32_t> items;
        for (std::size_t n = r.begin(); n != r.end(); ++n) {
            const Vec3 x = nodes.position(NodeId(n));
            position[n] = x;
            if (!useFaces) continue;
            // The closest point on the faces recorded in the node's 8 incident cells
            // cell(n) + δ, δ ∈ {0,1}³.
            items.clear();
            const voxel::CellCoord base = nodes.cell(NodeId(n));
            for (int b = 0; b < 8; ++b) {
                const voxel::CellCoord c{base[0] + (b & 1), base[1] + (b >> 1 & 1), base[2] + (b >> 2 & 1)};
                const std::int64_t si = crust.solidIndex(c);
                if (si < 0) continue;
                const auto span = crust.facesInCell(std::size_t(si));
                items.insert(items.end(), span.begin(), span.end());
            }
            if (items.empty()) continue;
            std::sort(items.begin(), items.end());
            items.erase(std::unique(items.begin(), items.end()), items.end());
            moved[n] = detail::projectOntoFaces(geom, items, x, position[n]);
        }
    });
    for (std::uint8_t m : moved) projected += m;
}

void CrustDistanceSolver::Impl::initSources(const CrustSources& src, std::vector<double>& dist,
                                            std::uint64_t& count) const
{
    auto contains = [&](const voxel::CellCoord& c) { return crust.contains(c); };
    // Distance from node n to an element given by its closest-point function.
    auto seed = [&](const std::vector<voxel::CellCoord>& touched, auto closest) {
        for (const voxel::CellCoord& c : touched) {
            if (!crust.contains(c)) continue;
            for (NodeId n : nodes.cellNodes(c)) {
                if (n == voxel::NodeComplex::kNoNode) continue;
                const Vec3& p = position[n];
                const bool useNormal = opts.tangentPlaneInit && hasNormal(n);
                const Vec3 nn = useNormal ? normal(n) : Vec3{};
                const double d = detail::seedValue(p, closest(p), useNormal ? &nn : nullptr);
                if (d < dist[n]) {
                    if (dist[n] == kInf) ++count;
                    dist[n] = d;
                }
            }
        }
    };
    detail::forEachSource(src, geom, nodes.grid(), crust.bounds(), opts.snapRadiusVoxels, contains, seed);
}

void CrustDistanceSolver::Impl::updatePolar(Polar& polar, const std::vector<double>& dist,
                                            const std::vector<std::uint8_t>& final, NodeId m) const
{
    // n_min: the finalised neighbour with the smallest distance (ties: lowest direction).
    NodeId nmin = voxel::NodeComplex::kNoNode;
    for (int e = 0; e < 6; ++e) {
        const NodeId q = nodes.neighbor(m, e);
        if (q == voxel::NodeComplex::kNoNode || !final[q]) continue;
        if (nmin == voxel::NodeComplex::kNoNode || dist[q] < dist[nmin]) nmin = q;
    }
    if (nmin == voxel::NodeComplex::kNoNode) return;
    // Normals oriented along the front: each node's agrees with the node it was reached from
    // (nodes without one inherit it), so the hinge below may turn by up to 180° (a cylinder
    // seen from its far side) without sign ambiguity.
    Vec3 nq = toVec(polar.normal[nmin]);
    if (dot(nq, nq) == 0) nq = polar.ns;
    Vec3 nm = hasNormal(m) ? normal(m) : nq;
    if (dot(nm, nq) < 0) nm = -1.0 * nm;
    polar.normal[m] = {float(nm[0]), float(nm[1]), float(nm[2])};
    // P: project the step into T_nmin; R: hinge T_nmin onto T_s about nq × ns (Rodrigues).
    const Vec3 step = position[m] - position[nmin];
    const Vec3 v = step - dot(step, nq) * nq;
    const Vec3 k = cross(nq, polar.ns);
    const double s = norm(k), c = dot(nq, polar.ns);
    Vec3 rv = v;
    if (s > 1e-12) {
        const Vec3 u = (1.0 / s) * k;
        rv = c * v + s * cross(u, v) + (1 - c) * dot(u, v) * u;
    }
    // T: coordinates in the source frame.
    polar.uv[m] = {polar.uv[nmin][0] + dot(rv, polar.a), polar.uv[nmin][1] + dot(rv, polar.b)};
}

void CrustDistanceSolver::Impl::propagate(std::vector<double>& dist, CrustDistanceField& out, Polar* polar) const
{
    const std::size_t N = nodes.size();
    const double h = nodes.grid().voxelSize;
    std::vector<std::uint8_t> final(N, 0);
    FrontQueue heap(N);
    for (std::size_t n = 0; n < N; ++n)
        if (dist[n] < kInf) heap.push(NodeId(n), dist[n]);
    std::uint64_t updates = 0, finalised = 0;
    quadcrust::detail::ProgressPhase phase(opts.progress, "fast marching", N);
    // STVD: the shared core (detail::StvdCore) on the node graph, with its predecessor tree.
    const CrustStvdGraph stvdGraph(nodes, position);
    std::optional<detail::StvdCore<CrustStvdGraph>> stvd;
    if (opts.update == CrustUpdate::Stvd) stvd.emplace(stvdGraph, N, opts.k);
    auto isFinal = [&](NodeId n) { return final[n] != 0; };
    auto value = [&](NodeId n) { return dist[n]; };
    auto offer = [&](NodeId m, double best, NodeId) {
        ++updates;
        if (!(best < dist[m])) return false;
        dist[m] = best;
        heap.push(m, best);
        if (polar) updatePolar(*polar, dist, final, m);
        return true;
    };

    while (!heap.empty()) {
        const auto [d, p] = heap.pop();
        final[p] = 1;
        if ((++finalised & 0xFFFF) == 0) phase.update(finalised);
        if (stvd) {
            stvd->relax(p, d, isFinal, value, offer);
            continue;
        }
        const Vec3& pp = position[p];
        for (int dir = 0; dir < 6; ++dir) {
            const NodeId m = nodes.neighbor(p, dir);
            if (m == voxel::NodeComplex::kNoNode || final[m]) continue;
            const double best = detail::relaxNode(opts.update, pp, d, dir ^ 1, position[m], dist[m], h,
                                                  [&](int e, const Vec3*& pos, double& v) {
                                                      const NodeId q = nodes.neighbor(m, e);
                                                      if (q == voxel::NodeComplex::kNoNode || !final[q]) return false;
                                                      pos = &position[q];
                                                      v = dist[q];
                                                      return true;
                                                  });
            offer(m, best, p);
        }
    }
    out.updates = updates;
}

// === Public interface

CrustDistanceSolver::CrustDistanceSolver(const io::RawGeometry& geom, const voxel::Crust& crust,
                                         const voxel::NodeComplex& nodes,
                                         const voxel::NodeNormals* normals,
                                         const CrustDistanceOptions& opts)
    : mImpl(std::make_unique<Impl>(geom, crust, nodes, normals, opts))
{
    if (opts.update == CrustUpdate::Stvd && opts.k < 1)
        throw InputError(geom.sourcePath, "STVD depth k must be >= 1, got " + std::to_string(opts.k));
    if (opts.update == CrustUpdate::FirstOrder) mImpl->opts.placement = NodePlacement::Lattice;
    mImpl->placeNodes();
}

CrustDistanceSolver::~CrustDistanceSolver() = default;
CrustDistanceSolver::CrustDistanceSolver(CrustDistanceSolver&&) noexcept = default;

CrustDistanceField CrustDistanceSolver::solve(const CrustSources& sources) const
{
    if (sources.empty()) throw InputError(mImpl->geom.sourcePath, "no distance sources given");
    CrustDistanceField out;
    out.node.assign(mImpl->nodes.size(), kInf);
    mImpl->initSources(sources, out.node, out.sourceNodes);
    mImpl->propagate(out.node, out);
    for (double d : out.node)
        if (d < kInf) {
            ++out.reachedNodes;
            out.maxDistance = std::max(out.maxDistance, d);
        }
    return out;
}

CrustPolarField CrustDistanceSolver::solvePolar(const Vec3& source, const PolarOptions& po) const
{
    const Impl& im = *mImpl;
    CrustPolarField out;
    out.node.assign(im.nodes.size(), kInf);
    CrustSources src;
    src.points = {source};
    im.initSources(src, out.node, out.sourceNodes);
    // Source normal: given, or that of the nearest seeded node with one.
    Vec3 ns = po.normal;
    if (!(norm(ns) > 0)) {
        double best = kInf;
        for (std::size_t n = 0; n < im.nodes.size(); ++n)
            if (out.node[n] < best && im.hasNormal(NodeId(n))) best = out.node[n], ns = im.normal(NodeId(n));
        if (!(best < kInf))
            throw InputError(im.geom.sourcePath, "no surface normal near the source " + pointText(source) +
                                                     " (give the normal explicitly)");
    }
    ns = normalized(ns);
    Vec3 a = po.axis - dot(po.axis, ns) * ns;
    if (!(norm(a) > 1e-9 * (norm(po.axis) + 1e-300))) {
        // Automatic: the coordinate axis most orthogonal to the normal.
        int axis = 0;
        for (int c = 1; c < 3; ++c)
            if (std::abs(ns[c]) < std::abs(ns[axis])) axis = c;
        Vec3 e{0, 0, 0};
        e[axis] = 1;
        a = e - dot(e, ns) * ns;
    }
    a = normalized(a);
    Impl::Polar polar;
    polar.ns = ns;
    polar.a = a;
    polar.b = cross(ns, a);
    polar.uv.assign(im.nodes.size(), {0.0, 0.0});
    polar.normal.assign(im.nodes.size(), {0.f, 0.f, 0.f});
    for (std::size_t n = 0; n < im.nodes.size(); ++n)
        if (out.node[n] < kInf) {
            const Vec3 v = im.position[n] - source;
            polar.uv[n] = {dot(v, polar.a), dot(v, polar.b)};
            Vec3 nn = im.hasNormal(NodeId(n)) ? im.normal(NodeId(n)) : ns;
            if (dot(nn, ns) < 0) nn = -1.0 * nn;
            polar.normal[n] = {float(nn[0]), float(nn[1]), float(nn[2])};
        }
    im.propagate(out.node, out, &polar);
    // (u, v) at the nodes from the accurate distance and the propagated angle (10.3.3).
    out.uv.assign(im.nodes.size(), {std::nan(""), std::nan("")});
    for (std::size_t n = 0; n < im.nodes.size(); ++n) {
        const double d = out.node[n];
        if (!(d < kInf)) continue;
        ++out.reachedNodes;
        out.maxDistance = std::max(out.maxDistance, d);
        const double theta = std::atan2(polar.uv[n][1], polar.uv[n][0]);
        out.uv[n] = {d * std::cos(theta), d * std::sin(theta)};
    }
    out.source = source;
    out.normal = ns;
    out.axis = polar.a;
    out.binormal = polar.b;
    return out;
}

std::vector<double> CrustDistanceSolver::interpolate(const std::vector<double>& values,
                                                     const std::vector<Vec3>& points) const
{
    const voxel::GridSpec& grid = mImpl->nodes.grid();
    std::vector<double> out(points.size(), kInf);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Vec3& p = points[i];
            double g[3];
            voxel::CellCoord c;
            bool ok = true;
            for (int a = 0; a < 3; ++a) {
                g[a] = (p[a] - grid.origin[a]) / grid.voxelSize;
                if (!std::isfinite(g[a]) || std::abs(g[a]) > 1e9) ok = false;
            }
            if (!ok) continue;
            for (int a = 0; a < 3; ++a) {
                c[a] = std::int32_t(std::floor(g[a]));
                g[a] -= c[a];
            }
            const auto stencil = mImpl->nodes.cellNodes(c);
            double sum = 0, wsum = 0, plain = 0;
            int finite = 0;
            for (int b = 0; b < 8; ++b) {
                const NodeId n = stencil[b];
                if (n == voxel::NodeComplex::kNoNode || !(values[n] < kInf)) continue;
                const double w = (b & 1 ? g[0] : 1 - g[0]) * (b & 2 ? g[1] : 1 - g[1]) * (b & 4 ? g[2] : 1 - g[2]);
                sum += w * values[n];
                wsum += w;
                plain += values[n];
                ++finite;
            }
            // Weights vanish when the point sits on the face of the stencil opposite its
            // only reached nodes; the plain mean of those nodes is then the continuous limit.
            if (wsum > 1e-9) out[i] = sum / wsum;
            else if (finite > 0) out[i] = plain / finite;
        }
    });
    return out;
}

std::vector<double> CrustDistanceSolver::atVertices(const std::vector<double>& values) const
{
    return interpolate(values, mImpl->geom.positions);
}

const std::vector<Vec3>& CrustDistanceSolver::nodePositions() const { return mImpl->position; }
std::uint64_t CrustDistanceSolver::projectedNodes() const { return mImpl->projected; }
const voxel::NodeComplex& CrustDistanceSolver::nodes() const { return mImpl->nodes; }

} // namespace quadcrust::geodesy
