// SPDX-License-Identifier: MPL-2.0
/// @file crust_sweep.cpp
/// @brief Sweeping Fast Marching (thesis 10.5.2): element index, bridge set, live 8³ blocks of
/// cells and nodes created by the front and released behind it, transposed interpolation.
#include "geodesy/crust_sweep.h"

#include "geodesy/detail/crust_kernel.h"
#include "geodesy/detail/point_planes.h"
#include "io/errors.h"
#include "io/progress.h"
#include "io/raw_geometry.h"
#include "voxel/crust.h"
#include "voxel/morphology.h"
#include "voxel/normals.h"
#include "voxel/triangle_box.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <queue>
#include <unordered_map>
#include <utility>

namespace quadcrust::geodesy {

namespace {

using voxel::CellBox;
using voxel::CellCoord;
using voxel::FixedPoint;
constexpr double kInf = std::numeric_limits<double>::infinity();

/// Cells per side of an index bucket: 2^5 = 32, a multiple of the 8³ blocks, so each block
/// lies in exactly one bucket.
constexpr int kBucketShift = 5;

/// A cell (or node cell) as one integer: 21 bits per axis, offset so that the cells just
/// below the grid (node cells, bridges next to the box) stay positive.
inline std::uint64_t keyOf(const CellCoord& c)
{
    constexpr std::int64_t off = std::int64_t(1) << 20;
    return std::uint64_t(c[0] + off) << 42 | std::uint64_t(c[1] + off) << 21 | std::uint64_t(c[2] + off);
}
inline CellCoord blockOf(const CellCoord& c) { return {c[0] & ~7, c[1] & ~7, c[2] & ~7}; }
inline unsigned localOf(const CellCoord& c) { return unsigned((c[0] & 7) << 6 | (c[1] & 7) << 3 | (c[2] & 7)); }
inline bool bit(const std::uint64_t* mask, unsigned i) { return mask[i >> 6] >> (i & 63) & 1; }
inline CellCoord offset(const CellCoord& c, int dx, int dy, int dz) { return {c[0] + dx, c[1] + dy, c[2] + dz}; }

CellBox intersect(const CellBox& a, const CellBox& b)
{
    CellBox r;
    for (int k = 0; k < 3; ++k) {
        r.lo[k] = std::max(a.lo[k], b.lo[k]);
        r.hi[k] = std::min(a.hi[k], b.hi[k]);
    }
    return r;
}

/// A fan triangle, segment (v1 == v2) or point (v0 == v1 == v2) of face `face`, as the
/// rasteriser splits faces (voxel/crust.h), with its closed cell bounds inside the grid.
struct Element {
    std::uint32_t v[3];
    std::uint32_t face;
    CellBox box;
};

struct Range {
    std::uint32_t begin = 0, end = 0;
};

/// Per-bucket lists as one sorted array of (bucket, item) pairs turned into CSR rows.
struct Buckets {
    std::unordered_map<std::uint64_t, Range> rows;
    std::vector<std::uint32_t> items;

    void build(std::vector<std::pair<std::uint64_t, std::uint32_t>>& pairs, const std::string& file)
    {
        tbb::parallel_sort(pairs.begin(), pairs.end());
        if (pairs.size() > std::numeric_limits<std::uint32_t>::max())
            throw InputError(file, "more than 2^32 index entries; use a lower resolution");
        items.resize(pairs.size());
        for (std::size_t i = 0; i < pairs.size(); ++i) {
            items[i] = pairs[i].second;
            Range& r = rows[pairs[i].first];
            if (i == 0 || pairs[i - 1].first != pairs[i].first) r.begin = std::uint32_t(i);
            r.end = std::uint32_t(i + 1);
        }
        std::vector<std::pair<std::uint64_t, std::uint32_t>>().swap(pairs);
    }
    Range row(std::uint64_t bucket) const
    {
        const auto it = rows.find(bucket);
        return it == rows.end() ? Range{} : it->second;
    }
    std::uint64_t bytes() const { return items.size() * 4 + rows.size() * 48; }
};

// === Live data of one solve
//
// Hand-written 8³ blocks in hash maps rather than OpenVDB trees: blocks come and go one at a
// time as the front moves, each with its own counters, and are freed at once; a tree would keep
// its internal nodes and need pruning passes to give the memory back.

/// Cell data of an 8³ block: states and the per-cell records the in-memory crust keeps.
struct CellBlock {
    std::uint64_t solid[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    std::uint64_t bridge[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    std::vector<std::uint32_t> faceOffsets, faceItems;   ///< CSR by local cell (meshes)
    std::vector<std::uint32_t> pointOffsets, pointItems; ///< CSR by local cell (point sets)
    std::uint32_t cells = 0;     ///< crust cells (solid + bridge)
    std::int64_t pending = 0;    ///< (crust cell, node) pairs whose node is not finalised
    std::uint64_t lastUse = 0;   ///< collection epoch of the last use
};

enum : std::uint8_t { kTentative = 0, kFinal = 1, kReleased = 2 };

struct SweepNode {
    Vec3 pos;
    double dist = kInf;
    std::uint8_t state = kTentative;
    std::uint8_t crust = 0; ///< bit δ: cell n + δ is in the crust
    std::uint8_t nbrs = 0;  ///< bit dir: the neighbour exists (set when finalised)
};

/// Node data of an 8³ block of node cells, in chunks of 32 so that references stay valid while
/// nodes are added and a block holds about as many nodes as the crust has there.
struct NodeBlock {
    static constexpr std::uint16_t kUnknown = 0xFFFF, kAbsent = 0xFFFE;
    std::uint16_t slot[512];
    std::vector<std::unique_ptr<SweepNode[]>> chunks;
    std::uint16_t count = 0; ///< nodes created
    std::uint32_t live = 0;  ///< created and not released
    NodeBlock() { std::fill(std::begin(slot), std::end(slot), kUnknown); }
    SweepNode& operator[](std::uint16_t s) { return chunks[s >> 5][s & 31]; }
    std::uint16_t add(const SweepNode& n)
    {
        if ((count & 31) == 0) chunks.push_back(std::make_unique<SweepNode[]>(32));
        chunks.back()[count & 31] = n;
        return count++;
    }
};

/// Query points of an 8³ block of cells: which cells hold some, and (local cell, query) pairs.
struct QueryBlock {
    std::uint64_t mask[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    std::vector<std::pair<std::uint16_t, std::uint32_t>> items; // sorted
};

struct QueryAccum {
    double g[3] = {0, 0, 0}; ///< position in its cell, voxel units
    double sum = 0, wsum = 0, plain = 0;
    std::uint32_t finite = 0;
};

} // namespace

// === Solver state

struct CrustSweepSolver::Impl {
    const io::RawGeometry& geom;
    voxel::GridSpec grid;
    CrustSweepOptions opts;
    CellBox domain;              ///< the grid's cells: rasterisation only creates these
    CellBox bounds;              ///< cells that may be in the crust (grid plus bridges)
    bool pointSet = false;
    bool project = false;
    std::vector<FixedPoint> fx;  ///< fixed-point grid coordinates per vertex
    std::vector<Element> elements;
    std::vector<std::uint32_t> points; ///< points of a point set, or loose vertices
    Buckets elementBuckets, pointBuckets;
    std::unordered_map<std::uint64_t, std::array<std::uint64_t, 8>> bridges; ///< by block
    std::uint64_t bridgeCount = 0;
    std::unique_ptr<detail::PointPlanes> planes;

    Impl(const io::RawGeometry& g, const voxel::GridSpec& gr, const CrustSweepOptions& o) : geom(g), grid(gr), opts(o) {}

    void buildIndex();
    void buildBridges();
    /// Rasterises block @p origin: the same cells and records Crust::rasterize() gives there.
    std::unique_ptr<CellBlock> rasterBlock(const CellCoord& origin) const;
};

void CrustSweepSolver::Impl::buildIndex()
{
    const std::string& file = geom.sourcePath;
    // Validation, with the rasteriser's messages: an empty clip box makes it check the grid,
    // the faces and the positions and return before rasterising anything.
    {
        voxel::CrustOptions co;
        co.clip = CellBox{};
        co.recordFaces = false;
        co.recordVertices = false;
        voxel::Crust::rasterize(geom, grid, co);
    }
    domain = grid.cellBox();
    const std::size_t nV = geom.positions.size(), nF = geom.faceCount();
    fx.resize(nV);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nV, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t v = r.begin(); v < r.end(); ++v) voxel::toFixed(grid, geom.positions[v], fx[v]);
    });
    pointSet = nF == 0;

    // === Elements: faces split as the rasteriser splits them
    for (std::size_t f = 0; f < nF; ++f) {
        const std::uint32_t d = geom.faceDegree(f);
        if (d == 0) continue;
        const std::uint32_t* idx = geom.faceBegin(f);
        auto add = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c) {
            const FixedPoint pts[3] = {fx[a], fx[b], fx[c]};
            const CellBox box = intersect(voxel::closedCellBounds(pts, 3), domain);
            if (!box.empty()) elements.push_back({{a, b, c}, std::uint32_t(f), box});
        };
        if (d <= 3) add(idx[0], idx[d > 1 ? 1 : 0], idx[d - 1]);
        else
            for (std::uint32_t i = 1; i + 1 < d; ++i) add(idx[0], idx[i], idx[i + 1]);
    }
    std::vector<std::uint8_t> isPoint(nV, 1);
    if (!pointSet)
        for (std::uint32_t v : geom.faceIndices) isPoint[v] = 0;
    for (std::size_t v = 0; v < nV; ++v)
        if (isPoint[v] && domain.contains(voxel::cellContaining(fx[v]))) points.push_back(std::uint32_t(v));

    // === Buckets: an element goes to every bucket its bounds meet whose closed cube its plane
    // passes through (a conservative test; the exact one runs per block)
    using Pairs = std::vector<std::pair<std::uint64_t, std::uint32_t>>;
    tbb::enumerable_thread_specific<Pairs> local;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, elements.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
        Pairs& out = local.local();
        for (std::size_t e = r.begin(); e < r.end(); ++e) {
            const Element& el = elements[e];
            const auto a = voxel::fixedToGrid(fx[el.v[0]]), b = voxel::fixedToGrid(fx[el.v[1]]),
                       c = voxel::fixedToGrid(fx[el.v[2]]);
            const Vec3 n = cross(b - a, c - a);
            const double n1 = std::fabs(n[0]) + std::fabs(n[1]) + std::fabs(n[2]);
            CellCoord lo, hi;
            for (int k = 0; k < 3; ++k) lo[k] = el.box.lo[k] >> kBucketShift, hi[k] = el.box.hi[k] >> kBucketShift;
            const double half = 0.5 * double(1 << kBucketShift);
            for (std::int32_t x = lo[0]; x <= hi[0]; ++x)
                for (std::int32_t y = lo[1]; y <= hi[1]; ++y)
                    for (std::int32_t z = lo[2]; z <= hi[2]; ++z) {
                        if (n1 > 0 && lo != hi) {
                            const Vec3 ctr{(x + 0.5) * 2 * half, (y + 0.5) * 2 * half, (z + 0.5) * 2 * half};
                            const double s = std::fabs(dot(n, ctr - a));
                            const double slack = 1e-9 * n1 * (norm(ctr) + norm(a) + 1);
                            if (s > half * n1 + slack) continue;
                        }
                        out.push_back({keyOf({x, y, z}), std::uint32_t(e)});
                    }
        }
    });
    Pairs pairs;
    for (Pairs& p : local) pairs.insert(pairs.end(), p.begin(), p.end()), Pairs().swap(p);
    elementBuckets.build(pairs, file);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const CellCoord c = voxel::cellContaining(fx[points[i]]);
        pairs.push_back({keyOf({c[0] >> kBucketShift, c[1] >> kBucketShift, c[2] >> kBucketShift}), std::uint32_t(i)});
    }
    pointBuckets.build(pairs, file);
}

void CrustSweepSolver::Impl::buildBridges()
{
    bounds = domain;
    if (opts.closeGaps == 0) return;
    // The existing morphology on a crust without records (the bool state tree and the dense
    // cell list: a few bytes per cell); only its bridge cells are kept.
    voxel::CrustOptions co;
    co.recordFaces = false;
    co.recordVertices = false;
    co.progress = opts.distance.progress;
    voxel::Crust crust = voxel::Crust::rasterize(geom, grid, co);
    try {
        voxel::CloseGapsOptions go;
        go.width = opts.closeGaps;
        go.tileSize = opts.tileSize;
        go.progress = opts.distance.progress;
        voxel::closeGaps(crust, go);
    } catch (const InputError& e) {
        throw InputError(geom.sourcePath, e.detail());
    }
    for (const CellCoord& c : crust.bridgeCells()) {
        auto& mask = bridges[keyOf(blockOf(c))];
        const unsigned l = localOf(c);
        mask[l >> 6] |= std::uint64_t(1) << (l & 63);
        for (int k = 0; k < 3; ++k) {
            bounds.lo[k] = std::min(bounds.lo[k], c[k]);
            bounds.hi[k] = std::max(bounds.hi[k], c[k]);
        }
        ++bridgeCount;
    }
}

std::unique_ptr<CellBlock> CrustSweepSolver::Impl::rasterBlock(const CellCoord& origin) const
{
    auto blk = std::make_unique<CellBlock>();
    const CellBox box{origin, offset(origin, 7, 7, 7)};
    const CellBox clip = intersect(box, domain);
    if (!clip.empty()) {
        const std::uint64_t bucket =
            keyOf({origin[0] >> kBucketShift, origin[1] >> kBucketShift, origin[2] >> kBucketShift});
        // === Faces: the exact cells of each element inside the block, as (cell, face) pairs
        std::vector<std::uint64_t> pairs;
        std::vector<CellCoord> cells;
        const Range er = elementBuckets.row(bucket);
        for (std::uint32_t i = er.begin; i < er.end; ++i) {
            const Element& el = elements[elementBuckets.items[i]];
            if (intersect(el.box, clip).empty()) continue;
            cells.clear();
            voxel::appendTriangleCells(fx[el.v[0]], fx[el.v[1]], fx[el.v[2]], clip, cells);
            for (const CellCoord& c : cells) pairs.push_back(std::uint64_t(localOf(c)) << 32 | el.face);
        }
        if (!pairs.empty()) {
            std::sort(pairs.begin(), pairs.end());
            pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
            blk->faceOffsets.assign(513, 0);
            blk->faceItems.resize(pairs.size());
            for (std::size_t i = 0; i < pairs.size(); ++i) {
                const unsigned l = unsigned(pairs[i] >> 32);
                blk->solid[l >> 6] |= std::uint64_t(1) << (l & 63);
                ++blk->faceOffsets[l + 1];
                blk->faceItems[i] = std::uint32_t(pairs[i]);
            }
            for (int l = 0; l < 512; ++l) blk->faceOffsets[l + 1] += blk->faceOffsets[l];
        }
        // === Points: the half-open cell that contains them; ascending within a cell
        pairs.clear();
        const Range pr = pointBuckets.row(bucket);
        for (std::uint32_t i = pr.begin; i < pr.end; ++i) {
            const std::uint32_t v = points[pointBuckets.items[i]];
            const CellCoord c = voxel::cellContaining(fx[v]);
            if (clip.contains(c)) pairs.push_back(std::uint64_t(localOf(c)) << 32 | v);
        }
        if (!pairs.empty()) {
            std::sort(pairs.begin(), pairs.end());
            blk->pointOffsets.assign(513, 0);
            blk->pointItems.resize(pairs.size());
            for (std::size_t i = 0; i < pairs.size(); ++i) {
                const unsigned l = unsigned(pairs[i] >> 32);
                blk->solid[l >> 6] |= std::uint64_t(1) << (l & 63);
                ++blk->pointOffsets[l + 1];
                blk->pointItems[i] = std::uint32_t(pairs[i]);
            }
            for (int l = 0; l < 512; ++l) blk->pointOffsets[l + 1] += blk->pointOffsets[l];
        }
    }
    const auto it = bridges.find(keyOf(origin));
    if (it != bridges.end())
        for (int w = 0; w < 8; ++w) blk->bridge[w] = it->second[w] & ~blk->solid[w];
    for (int w = 0; w < 8; ++w) blk->cells += unsigned(__builtin_popcountll(blk->solid[w] | blk->bridge[w]));
    blk->pending = 8 * std::int64_t(blk->cells);
    return blk;
}

// === One sweep

namespace {

/// The live state of one solve: cell blocks, node blocks, front, query accumulators.
class Sweep {
public:
    Sweep(const CrustSweepSolver::Impl& s, const std::vector<Vec3>& queries, CrustSweepField& out)
        : S(s), mOut(out), mQueries(queries.size())
    {
        groupQueries(queries);
    }

    void seed(const CrustSources& sources);
    void propagate();
    void finish();

private:
    const CrustSweepSolver::Impl& S;
    CrustSweepField& mOut;
    std::unordered_map<std::uint64_t, std::unique_ptr<CellBlock>> mCells;
    std::unordered_map<std::uint64_t, std::unique_ptr<NodeBlock>> mNodes;
    std::unordered_map<std::uint64_t, QueryBlock> mQueryBlocks;
    std::vector<QueryAccum> mQueries;
    using Entry = std::pair<double, std::uint64_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> mHeap;
    // Direct-mapped caches of the blocks looked up last (the role of OpenVDB's ValueAccessor:
    // most lookups stay within a few blocks around the node being finalised).
    template <typename T>
    struct BlockCache {
        static constexpr unsigned kSize = 64;
        std::uint64_t key[kSize];
        T* ptr[kSize];
        BlockCache() { clear(); }
        static unsigned slot(std::uint64_t k) { return unsigned(k >> 3 ^ k >> 24 ^ k >> 45) & (kSize - 1); }
        T* get(std::uint64_t k) const { return key[slot(k)] == k ? ptr[slot(k)] : nullptr; }
        void put(std::uint64_t k, T* p) { key[slot(k)] = k, ptr[slot(k)] = p; }
        void drop(std::uint64_t k)
        {
            if (key[slot(k)] == k) key[slot(k)] = ~std::uint64_t(0);
        }
        void clear() { std::fill(std::begin(key), std::end(key), ~std::uint64_t(0)); }
    };
    BlockCache<CellBlock> mCellCache;
    BlockCache<NodeBlock> mNodeCache;
    NodeBlock* nodeBlock(std::uint64_t key, bool create);
    std::uint64_t mLastQueryKey = ~std::uint64_t(0);
    const QueryBlock* mLastQuery = nullptr;
    std::uint64_t mEpoch = 1, mSinceCollect = 0;
    std::uint64_t mLiveCells = 0, mLiveNodes = 0;

    CellBlock& cellBlock(const CellCoord& c);
    /// The created node at node cell @p n, or null (not created yet, absent or released).
    SweepNode* find(const CellCoord& n);
    /// The node at @p n, created (placed) if needed; null if there is no node there.
    SweepNode* obtain(const CellCoord& n);
    void placeNode(const CellCoord& n, SweepNode& node);
    Vec3 seedNormal(const CellCoord& n, bool& has);
    void finalise(const CellCoord& p, SweepNode& node);
    /// A finalised node no update can read any more: all its neighbours are finalised.
    bool releasable(const CellCoord& q, const SweepNode& node);
    void release(const CellCoord& q);
    void scatter(const CellCoord& n, double value);
    void collect();
    void groupQueries(const std::vector<Vec3>& queries);
};

CellBlock& Sweep::cellBlock(const CellCoord& c)
{
    const std::uint64_t key = keyOf(blockOf(c));
    CellBlock* blk = mCellCache.get(key);
    if (!blk) {
        auto it = mCells.find(key);
        if (it == mCells.end()) {
            it = mCells.emplace(key, S.rasterBlock(blockOf(c))).first;
            ++mOut.blockBuilds;
            mLiveCells += it->second->cells;
            mOut.peakLiveCells = std::max(mOut.peakLiveCells, mLiveCells);
            mOut.peakLiveBlocks = std::max<std::uint64_t>(mOut.peakLiveBlocks, mCells.size());
        }
        blk = it->second.get();
        mCellCache.put(key, blk);
    }
    blk->lastUse = mEpoch;
    return *blk;
}

NodeBlock* Sweep::nodeBlock(std::uint64_t key, bool create)
{
    NodeBlock* blk = mNodeCache.get(key);
    if (blk) return blk;
    auto it = mNodes.find(key);
    if (it == mNodes.end()) {
        if (!create) return nullptr;
        it = mNodes.emplace(key, std::make_unique<NodeBlock>()).first;
    }
    mNodeCache.put(key, it->second.get());
    return it->second.get();
}

SweepNode* Sweep::find(const CellCoord& n)
{
    NodeBlock* blk = nodeBlock(keyOf(blockOf(n)), false);
    if (!blk) return nullptr;
    const std::uint16_t s = blk->slot[localOf(n)];
    return s >= NodeBlock::kAbsent ? nullptr : &(*blk)[s];
}

SweepNode* Sweep::obtain(const CellCoord& n)
{
    NodeBlock& blk = *nodeBlock(keyOf(blockOf(n)), true);
    std::uint16_t& s = blk.slot[localOf(n)];
    if (s == NodeBlock::kAbsent) return nullptr;
    if (s != NodeBlock::kUnknown) return &blk[s];
    SweepNode node;
    placeNode(n, node); // may look up cell blocks, never node blocks
    if (node.crust == 0) {
        s = NodeBlock::kAbsent;
        return nullptr;
    }
    s = blk.add(node);
    ++blk.live;
    mOut.peakLiveNodes = std::max(mOut.peakLiveNodes, ++mLiveNodes);
    return &blk[s];
}

void Sweep::placeNode(const CellCoord& n, SweepNode& node)
{
    // === The 8 incident cells n + δ (the node sits at their common corner n + 1)
    thread_local std::vector<std::uint32_t> faces;
    faces.clear();
    for (int b = 0; b < 8; ++b) {
        const CellCoord c = offset(n, b & 1, b >> 1 & 1, b >> 2 & 1);
        const CellBlock& blk = cellBlock(c);
        const unsigned l = localOf(c);
        if (bit(blk.solid, l)) {
            node.crust |= std::uint8_t(1u << b);
            if (!blk.faceOffsets.empty())
                faces.insert(faces.end(), blk.faceItems.begin() + blk.faceOffsets[l],
                             blk.faceItems.begin() + blk.faceOffsets[l + 1]);
        } else if (bit(blk.bridge, l)) {
            node.crust |= std::uint8_t(1u << b);
        }
    }
    if (node.crust == 0) return;
    // === Placement as CrustDistanceSolver: lattice corner, then projected onto the input
    node.pos = S.grid.corner(offset(n, 1, 1, 1));
    if (!S.project) return;
    if (S.pointSet) {
        if (S.planes && S.planes->project(node.pos, kInf)) ++mOut.projectedNodes;
        return;
    }
    std::sort(faces.begin(), faces.end());
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    const Vec3 x = node.pos;
    if (detail::projectOntoFaces(S.geom, faces, x, node.pos)) ++mOut.projectedNodes;
}

Vec3 Sweep::seedNormal(const CellCoord& n, bool& has)
{
    std::array<float, 3> v{0, 0, 0};
    if (!S.pointSet) {
        std::vector<std::uint32_t> faces;
        for (int b = 0; b < 8; ++b) {
            const CellCoord c = offset(n, b & 1, b >> 1 & 1, b >> 2 & 1);
            const CellBlock& blk = cellBlock(c);
            const unsigned l = localOf(c);
            if (bit(blk.solid, l) && !blk.faceOffsets.empty())
                faces.insert(faces.end(), blk.faceItems.begin() + blk.faceOffsets[l],
                             blk.faceItems.begin() + blk.faceOffsets[l + 1]);
        }
        std::sort(faces.begin(), faces.end());
        faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
        v = voxel::faceNodeNormal(S.geom, faces);
    } else {
        v = voxel::pointNodeNormal(S.geom, n, [&](const CellCoord& c) {
            const CellBlock& blk = cellBlock(c);
            const unsigned l = localOf(c);
            if (!bit(blk.solid, l) || blk.pointOffsets.empty()) return std::vector<std::uint32_t>{};
            return std::vector<std::uint32_t>(blk.pointItems.begin() + blk.pointOffsets[l],
                                              blk.pointItems.begin() + blk.pointOffsets[l + 1]);
        });
    }
    has = v[0] != 0 || v[1] != 0 || v[2] != 0;
    return {double(v[0]), double(v[1]), double(v[2])};
}

void Sweep::seed(const CrustSources& sources)
{
    auto contains = [&](const CellCoord& c) {
        const CellBlock& blk = cellBlock(c);
        const unsigned l = localOf(c);
        return bit(blk.solid, l) || bit(blk.bridge, l);
    };
    std::unordered_map<std::uint64_t, std::pair<bool, Vec3>> normals;
    std::vector<CellCoord> seeded;
    auto seed = [&](const std::vector<CellCoord>& touched, auto closest) {
        for (const CellCoord& c : touched) {
            if (!contains(c)) continue;
            for (int b = 0; b < 8; ++b) {
                const CellCoord n = offset(c, (b & 1) - 1, (b >> 1 & 1) - 1, (b >> 2 & 1) - 1);
                SweepNode* node = obtain(n);
                const Vec3 p = node->pos;
                const Vec3* nn = nullptr;
                if (S.opts.distance.tangentPlaneInit) {
                    auto it = normals.find(keyOf(n));
                    if (it == normals.end()) {
                        bool has = false;
                        const Vec3 v = seedNormal(n, has);
                        it = normals.emplace(keyOf(n), std::make_pair(has, v)).first;
                    }
                    if (it->second.first) nn = &it->second.second;
                }
                const double d = detail::seedValue(p, closest(p), nn);
                node = find(n);
                if (d < node->dist) {
                    if (node->dist == kInf) ++mOut.sourceNodes, seeded.push_back(n);
                    node->dist = d;
                }
            }
        }
    };
    detail::forEachSource(sources, S.geom, S.grid, S.bounds, S.opts.distance.snapRadiusVoxels, contains, seed);
    for (const CellCoord& n : seeded) mHeap.push({find(n)->dist, keyOf(n)});
}

void Sweep::groupQueries(const std::vector<Vec3>& queries)
{
    std::vector<std::pair<std::uint64_t, std::uint32_t>> byCell;
    for (std::size_t i = 0; i < queries.size(); ++i) {
        // The containing cell exactly as CrustDistanceSolver::interpolate() finds it.
        const Vec3& p = queries[i];
        double g[3];
        bool ok = true;
        for (int a = 0; a < 3; ++a) {
            g[a] = (p[a] - S.grid.origin[a]) / S.grid.voxelSize;
            if (!std::isfinite(g[a]) || std::abs(g[a]) > 1e9) ok = false;
        }
        if (!ok) continue;
        CellCoord c;
        for (int a = 0; a < 3; ++a) {
            c[a] = std::int32_t(std::floor(g[a]));
            mQueries[i].g[a] = g[a] - c[a];
        }
        // Cells farther than 2^20 from the grid have no nodes; their queries stay +inf.
        if (std::abs(std::int64_t(c[0])) >= (1 << 20) - 2 || std::abs(std::int64_t(c[1])) >= (1 << 20) - 2 ||
            std::abs(std::int64_t(c[2])) >= (1 << 20) - 2)
            continue;
        QueryBlock& qb = mQueryBlocks[keyOf(blockOf(c))];
        const unsigned l = localOf(c);
        qb.mask[l >> 6] |= std::uint64_t(1) << (l & 63);
        qb.items.push_back({std::uint16_t(l), std::uint32_t(i)});
    }
    for (auto& [k, qb] : mQueryBlocks) std::sort(qb.items.begin(), qb.items.end());
}

void Sweep::scatter(const CellCoord& n, double value)
{
    // Node n is corner b of cell n + 1 - b.
    for (int b = 0; b < 8; ++b) {
        const CellCoord c = offset(n, 1 - (b & 1), 1 - (b >> 1 & 1), 1 - (b >> 2 & 1));
        const std::uint64_t key = keyOf(blockOf(c));
        if (key != mLastQueryKey) {
            const auto it = mQueryBlocks.find(key);
            mLastQueryKey = key;
            mLastQuery = it == mQueryBlocks.end() ? nullptr : &it->second;
        }
        if (!mLastQuery) continue;
        const unsigned l = localOf(c);
        if (!bit(mLastQuery->mask, l)) continue;
        const auto& items = mLastQuery->items;
        auto q = std::lower_bound(items.begin(), items.end(), std::make_pair(std::uint16_t(l), std::uint32_t(0)));
        for (; q != items.end() && q->first == l; ++q) {
            QueryAccum& acc = mQueries[q->second];
            const double w = (b & 1 ? acc.g[0] : 1 - acc.g[0]) * (b & 2 ? acc.g[1] : 1 - acc.g[1]) *
                             (b & 4 ? acc.g[2] : 1 - acc.g[2]);
            acc.sum += w * value;
            acc.wsum += w;
            acc.plain += value;
            ++acc.finite;
        }
    }
}

void Sweep::finalise(const CellCoord& p, SweepNode& node)
{
    node.state = kFinal;
    ++mOut.reachedNodes;
    mOut.maxDistance = std::max(mOut.maxDistance, node.dist);
    if (!mQueryBlocks.empty()) scatter(p, node.dist);
    // Its crust cells have one node fewer to wait for.
    for (int b = 0; b < 8; ++b)
        if (node.crust >> b & 1) {
            const std::uint64_t key = keyOf(blockOf(offset(p, b & 1, b >> 1 & 1, b >> 2 & 1)));
            CellBlock* blk = mCellCache.get(key);
            if (!blk) {
                const auto it = mCells.find(key);
                if (it == mCells.end()) continue;
                blk = it->second.get();
                mCellCache.put(key, blk);
            }
            --blk->pending;
        }
}

bool Sweep::releasable(const CellCoord& q, const SweepNode& node)
{
    for (int dir = 0; dir < 6; ++dir) {
        if (!(node.nbrs >> dir & 1)) continue;
        CellCoord r = q;
        r[dir >> 1] += (dir & 1) ? 1 : -1;
        const SweepNode* m = find(r);
        // Not found: released already (every existing neighbour was created when q was finalised).
        if (m && m->state == kTentative) return false;
    }
    return true;
}

void Sweep::release(const CellCoord& q)
{
    const std::uint64_t key = keyOf(blockOf(q));
    NodeBlock& blk = *nodeBlock(key, false);
    blk[blk.slot[localOf(q)]].state = kReleased;
    --mLiveNodes;
    if (--blk.live == 0) {
        mNodeCache.drop(key);
        mNodes.erase(key);
    }
}

void Sweep::collect()
{
    // Cell blocks not used during the last epoch whose nodes are all finalised, or not used for
    // two epochs (rasterised again if the front comes back).
    for (auto it = mCells.begin(); it != mCells.end();) {
        const CellBlock& b = *it->second;
        if (b.lastUse < mEpoch && (b.pending <= 0 || b.lastUse + 2 <= mEpoch)) {
            mLiveCells -= b.cells;
            it = mCells.erase(it);
        } else {
            ++it;
        }
    }
    // Node blocks holding only absent cells (looked at, no node there).
    for (auto it = mNodes.begin(); it != mNodes.end();) {
        if (it->second->live == 0) it = mNodes.erase(it);
        else ++it;
    }
    mCellCache.clear();
    mNodeCache.clear();
    ++mEpoch;
    mSinceCollect = 0;
}

void Sweep::propagate()
{
    const CrustDistanceOptions& o = S.opts.distance;
    const double h = S.grid.voxelSize;
    quadcrust::detail::ProgressPhase phase(o.progress, "sweep", 0);
    std::uint64_t finalised = 0;
    while (!mHeap.empty()) {
        const auto [d, key] = mHeap.top();
        mHeap.pop();
        const CellCoord p{std::int32_t(std::int64_t(key >> 42) - (1 << 20)),
                          std::int32_t(std::int64_t(key >> 21 & 0x1FFFFF) - (1 << 20)),
                          std::int32_t(std::int64_t(key & 0x1FFFFF) - (1 << 20))};
        SweepNode* np = find(p);
        if (!np || np->state != kTentative || d > np->dist) continue;
        finalise(p, *np);
        if ((++finalised & 0xFFFF) == 0) phase.update(finalised);
        // === Neighbours: created (placed) on first sight; references stay valid (chunks)
        SweepNode* nbr[6];
        CellCoord mc[6];
        for (int dir = 0; dir < 6; ++dir) {
            mc[dir] = p;
            mc[dir][dir >> 1] += (dir & 1) ? 1 : -1;
            nbr[dir] = obtain(mc[dir]);
            if (nbr[dir]) np->nbrs |= std::uint8_t(1u << dir);
        }
        const Vec3 pp = np->pos;
        for (int dir = 0; dir < 6; ++dir) {
            SweepNode* m = nbr[dir];
            if (!m || m->state != kTentative) continue;
            ++mOut.updates;
            const CellCoord& cm = mc[dir];
            const double best = detail::relaxNode(o.update, pp, d, dir ^ 1, m->pos, m->dist, h,
                                                  [&](int e, const Vec3*& pos, double& value) {
                                                      CellCoord q = cm;
                                                      q[e >> 1] += (e & 1) ? 1 : -1;
                                                      const SweepNode* n = find(q);
                                                      if (!n || n->state != kFinal) return false;
                                                      pos = &n->pos;
                                                      value = n->dist;
                                                      return true;
                                                  });
            if (best < m->dist) {
                m->dist = best;
                mHeap.push({best, keyOf(cm)});
            }
        }
        // === Release p and its finalised neighbours once nothing can read them again (decided
        // first: releasing may free a node block the pointers point into)
        CellCoord done[7];
        int nd = 0;
        bool pDone = true;
        for (int dir = 0; dir < 6; ++dir) {
            if (!nbr[dir]) continue;
            if (nbr[dir]->state == kTentative) pDone = false;
            else if (nbr[dir]->state == kFinal && releasable(mc[dir], *nbr[dir])) done[nd++] = mc[dir];
        }
        if (pDone) done[nd++] = p;
        for (int i = 0; i < nd; ++i) release(done[i]);
        if (++mSinceCollect >= std::max<std::uint64_t>(4096, mCells.size())) collect();
    }
}

void Sweep::finish()
{
    mOut.values.assign(mQueries.size(), kInf);
    for (std::size_t i = 0; i < mQueries.size(); ++i) {
        const QueryAccum& a = mQueries[i];
        // As interpolate(): weights renormalised over the reached nodes, their plain mean when
        // the point sits on the stencil face opposite them.
        if (a.wsum > 1e-9) mOut.values[i] = a.sum / a.wsum;
        else if (a.finite > 0) mOut.values[i] = a.plain / a.finite;
    }
}

} // namespace

// === Public interface

CrustSweepSolver::CrustSweepSolver(const io::RawGeometry& geom, const voxel::GridSpec& grid,
                                   const CrustSweepOptions& opts)
    : mImpl(std::make_unique<Impl>(geom, grid, opts))
{
    Impl& im = *mImpl;
    if (opts.distance.update == CrustUpdate::Stvd)
        throw InputError(geom.sourcePath, "the sweeping solver does not support the STVD update (use fm)");
    if (opts.distance.update == CrustUpdate::FirstOrder) im.opts.distance.placement = NodePlacement::Lattice;
    im.project = im.opts.distance.placement == NodePlacement::Projected;
    im.buildIndex();
    im.buildBridges();
    if (im.pointSet && im.project)
        im.planes = std::make_unique<detail::PointPlanes>(geom.positions, im.opts.distance.pointNeighbours);
}

CrustSweepSolver::~CrustSweepSolver() = default;
CrustSweepSolver::CrustSweepSolver(CrustSweepSolver&&) noexcept = default;

CrustSweepField CrustSweepSolver::solve(const CrustSources& sources, const std::vector<Vec3>& queries) const
{
    if (sources.empty()) throw InputError(mImpl->geom.sourcePath, "no distance sources given");
    CrustSweepField out;
    Sweep sweep(*mImpl, queries, out);
    sweep.seed(sources);
    sweep.propagate();
    sweep.finish();
    return out;
}

CrustSweepField CrustSweepSolver::solveAtVertices(const CrustSources& sources) const
{
    return solve(sources, mImpl->geom.positions);
}

std::uint64_t CrustSweepSolver::bridgeCells() const { return mImpl->bridgeCount; }

std::uint64_t CrustSweepSolver::indexBytes() const
{
    const Impl& im = *mImpl;
    return im.fx.size() * sizeof(FixedPoint) + im.elements.size() * sizeof(Element) + im.points.size() * 4 +
           im.elementBuckets.bytes() + im.pointBuckets.bytes() + im.bridges.size() * 96;
}

const voxel::GridSpec& CrustSweepSolver::grid() const { return mImpl->grid; }

std::uint64_t estimateSweepMemory(const io::RawGeometry& geom, const voxel::GridSpec& grid,
                                  std::uint64_t bridgePhaseBytes)
{
    // === Index: fixed-point vertices, elements, and their bucket entries (bounds in buckets)
    std::uint64_t elements = 0, entries = 0;
    const double inv = 1.0 / (grid.voxelSize * double(1 << kBucketShift));
    for (std::size_t f = 0; f < geom.faceCount(); ++f) {
        const std::uint32_t d = geom.faceDegree(f);
        if (d == 0) continue;
        const std::uint32_t* idx = geom.faceBegin(f);
        const std::uint32_t fans = d <= 3 ? 1 : d - 2;
        double span[3];
        for (int a = 0; a < 3; ++a) {
            double lo = geom.positions[idx[0]][a], hi = lo;
            for (std::uint32_t k = 1; k < d; ++k) lo = std::min(lo, geom.positions[idx[k]][a]), hi = std::max(hi, geom.positions[idx[k]][a]);
            span[a] = (hi - lo) * inv + 2;
        }
        // A planar element meets about the buckets of its two largest spans, plus a layer.
        std::sort(span, span + 3);
        elements += fans;
        entries += fans * std::uint64_t(std::ceil(span[1] * span[2] * std::min(span[0], 3.0)));
    }
    const std::uint64_t index = geom.positions.size() * 28 + elements * (sizeof(Element) + 8) + entries * 20;
    // === Front: 8³ blocks of cells and nodes along a section of the crust, 8 per 8 cells of
    // the longest side (measured: 1424 blocks at 4096³ on a CAD soup, where this gives 4104),
    // each with its cell records, node slots and ~200 nodes with their heap entries
    const std::int64_t side = std::max({grid.dims[0], grid.dims[1], grid.dims[2]});
    const std::uint64_t frontBlocks = 8 * std::uint64_t(side / 8 + 1);
    const std::uint64_t front = frontBlocks * (3 * 1024 + 1024 + 200 * (sizeof(SweepNode) + 48));
    const std::uint64_t queries = geom.positions.size() * (sizeof(QueryAccum) + 12);
    return std::max(index + front + queries, bridgePhaseBytes);
}

} // namespace quadcrust::geodesy
