// SPDX-License-Identifier: MPL-2.0
/// @file crust.cpp
/// @brief Parallel exact rasterisation of RawGeometry into the crust's OpenVDB state grid and
/// the per-cell CSR records (thesis 10.2.1, 10.5.1).
#include "voxel/detail/crust_impl.h"

#include "io/errors.h"
#include "io/progress.h"
#include "io/raw_geometry.h"
#include "voxel/triangle_box.h"

#include <openvdb/tree/ValueAccessor.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <string>

namespace quadcrust::voxel {

namespace detail {

openvdb::math::Transform::Ptr crustTransform(const GridSpec& grid)
{
    auto xf = openvdb::math::Transform::createLinearTransform(grid.voxelSize);
    xf->postTranslate(openvdb::Vec3d(grid.origin[0] + 0.5 * grid.voxelSize,
                                     grid.origin[1] + 0.5 * grid.voxelSize,
                                     grid.origin[2] + 0.5 * grid.voxelSize));
    return xf;
}

void ensureOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

} // namespace detail

namespace {

using openvdb::BoolTree;
using openvdb::MaskTree;
using BoolLeaf = BoolTree::LeafNodeType;
constexpr std::size_t kNone = std::numeric_limits<std::size_t>::max();

// Progress from many threads: the counter is atomic, the sink is called by whichever thread
// gets the lock, with the latest total so that reports stay monotone.
class SharedProgress {
public:
    explicit SharedProgress(quadcrust::detail::ProgressPhase& phase) : mPhase(phase) {}
    void add(std::uint64_t n)
    {
        mDone += n;
        if (mMutex.try_lock()) {
            const std::uint64_t d = mDone.load();
            if (d > mReported) mPhase.update(mReported = d);
            mMutex.unlock();
        }
    }

private:
    quadcrust::detail::ProgressPhase& mPhase;
    std::atomic<std::uint64_t> mDone{0};
    std::uint64_t mReported = 0;
    std::mutex mMutex;
};

// (cell, face) pairs in fixed-size chunks: no reallocation copies, 12 bytes per pair. Fresh
// memory is expensive (page faults), so the records are built from as little as possible.
struct PairChunk {
    static constexpr std::size_t kSize = 1 << 14;
    std::uint64_t key[kSize]; // packed cell, later the dense solid index
    std::uint32_t face[kSize];
    std::size_t n = 0;
};

inline std::uint64_t packCell(const CellCoord& c) // 0 <= c < 2^21 (inside the grid)
{
    return std::uint64_t(std::uint32_t(c[0])) << 42 | std::uint64_t(std::uint32_t(c[1])) << 21 |
           std::uint64_t(std::uint32_t(c[2]));
}
inline CellCoord unpackCell(std::uint64_t k)
{
    return {std::int32_t(k >> 42), std::int32_t((k >> 21) & 0x1FFFFF), std::int32_t(k & 0x1FFFFF)};
}

// Thread-local rasterisation target: a mask tree (one bit per cell) and face records.
struct LocalRaster {
    MaskTree tree;
    openvdb::tree::ValueAccessor<MaskTree> acc{tree};
    std::vector<CellCoord> cells;
    std::vector<std::unique_ptr<PairChunk>> pairs;
    void addPair(const CellCoord& c, std::uint32_t f)
    {
        if (pairs.empty() || pairs.back()->n == PairChunk::kSize) pairs.push_back(std::make_unique<PairChunk>());
        PairChunk& ch = *pairs.back();
        ch.key[ch.n] = packCell(c);
        ch.face[ch.n++] = f;
    }
};

template <typename Pred>
std::size_t firstFailing(std::size_t n, const Pred& bad)
{
    return tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, n, 4096), kNone,
        [&](const tbb::blocked_range<std::size_t>& r, std::size_t best) {
            for (std::size_t i = r.begin(); i < r.end() && i < best; ++i)
                if (bad(i)) return i;
            return best;
        },
        [](std::size_t a, std::size_t b) { return std::min(a, b); });
}

void validateGrid(const GridSpec& g, const std::string& file)
{
    if (!(g.voxelSize > 0) || !std::isfinite(g.voxelSize))
        throw InputError(file, "grid voxel size must be positive and finite");
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(g.origin[a])) throw InputError(file, "grid origin is not finite");
        if (g.dims[a] < 1 || g.dims[a] > kMaxGridDim)
            throw InputError(file, "grid has " + std::to_string(g.dims[a]) +
                                       " cells along an axis; allowed: 1 to " +
                                       std::to_string(kMaxGridDim));
    }
}

void validateFaces(const io::RawGeometry& geom)
{
    const std::string& file = geom.sourcePath;
    const auto& off = geom.faceOffsets;
    if (off.empty() || off[0] != 0) throw InputError(file, "face offsets must start at 0");
    for (std::size_t f = 0; f + 1 < off.size(); ++f)
        if (off[f + 1] < off[f])
            throw InputError(file, "face " + std::to_string(f) + ": offsets decrease");
    if (off.back() != geom.faceIndices.size())
        throw InputError(file, "face offsets end at " + std::to_string(off.back()) + " but there are " +
                                   std::to_string(geom.faceIndices.size()) + " face indices");
    const std::size_t nV = geom.positions.size();
    const std::size_t bad = firstFailing(geom.faceCount(), [&](std::size_t f) {
        const std::uint32_t* p = geom.faceBegin(f);
        for (std::uint32_t k = 0; k < geom.faceDegree(f); ++k)
            if (p[k] >= nV) return true;
        return false;
    });
    if (bad != kNone) {
        const std::uint32_t* p = geom.faceBegin(bad);
        std::uint32_t k = 0;
        while (p[k] < nV) ++k;
        throw InputError(file, "face " + std::to_string(bad) + ": vertex index " + std::to_string(p[k]) +
                                   " out of range [0, " + std::to_string(nV) + ")");
    }
}

// Exclusive prefix sum of per-row counts (offsets.back() must be 0 on entry).
void prefixOffsets(std::vector<std::uint32_t>& offsets, const std::string& file)
{
    std::uint64_t sum = 0;
    for (auto& o : offsets) {
        const std::uint64_t c = o;
        o = std::uint32_t(sum);
        sum += c;
        if (sum > std::numeric_limits<std::uint32_t>::max())
            throw InputError(file, "more than 2^32 cell records; use a lower resolution");
    }
}

} // namespace

// === Crust basics

Crust::Crust() : mImpl(std::make_unique<Impl>())
{
    detail::ensureOpenVdb();
    mImpl->state = openvdb::BoolGrid::create(false);
    mImpl->state->setName("state");
}
Crust::~Crust() = default;
Crust::Crust(Crust&&) noexcept = default;
Crust& Crust::operator=(Crust&&) noexcept = default;

Crust Crust::clone() const
{
    Crust c;
    *c.mImpl = *mImpl;
    c.mImpl->state = mImpl->state->deepCopy();
    return c;
}

const GridSpec& Crust::grid() const { return mImpl->grid; }
std::uint64_t Crust::solidCount() const { return mImpl->solid.size(); }
std::uint64_t Crust::bridgeCount() const { return mImpl->bridgeCount; }
std::uint64_t Crust::cellCount() const { return solidCount() + bridgeCount(); }

CellState Crust::state(const CellCoord& c) const
{
    bool value = false;
    if (!mImpl->state->tree().probeValue(detail::toVdb(c), value)) return CellState::Empty;
    return value ? CellState::Solid : CellState::Bridge;
}

CellBox Crust::bounds() const
{
    CellBox box;
    if (mImpl->state->tree().activeVoxelCount() == 0) return box;
    const openvdb::CoordBBox bb = mImpl->state->evalActiveVoxelBoundingBox();
    box.lo = detail::fromVdb(bb.min());
    box.hi = detail::fromVdb(bb.max());
    return box;
}

namespace {
// which: 0 = all, 1 = solid, 2 = bridge.
std::vector<CellCoord> collectCells(const BoolTree& tree, int which)
{
    std::vector<CellCoord> out;
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf)
        for (auto it = leaf->cbeginValueOn(); it; ++it)
            if (which == 0 || (which == 1) == *it) out.push_back(detail::fromVdb(it.getCoord()));
    return out;
}
} // namespace

std::vector<CellCoord> Crust::cells() const { return collectCells(mImpl->state->tree(), 0); }
std::vector<CellCoord> Crust::bridgeCells() const { return collectCells(mImpl->state->tree(), 2); }

const std::vector<CellCoord>& Crust::solidCells() const { return mImpl->solid; }

std::int64_t Crust::solidIndex(const CellCoord& c) const { return mImpl->solidIndex.find(c); }

bool Crust::hasFaceRecords() const { return !mImpl->faces.offsets.empty(); }
bool Crust::hasVertexRecords() const { return !mImpl->vertices.offsets.empty(); }
ConstSpan<std::uint32_t> Crust::facesInCell(std::size_t i) const { return mImpl->faces.row(i); }
ConstSpan<std::uint32_t> Crust::verticesInCell(std::size_t i) const
{
    return mImpl->vertices.row(i);
}

namespace detail {

void rebuildSolidIndex(Crust::Impl& impl)
{
    // === Dense solid index in tree order: per leaf the base index and the solid bits
    std::vector<const BoolLeaf*> leaves;
    impl.state->tree().getNodes(leaves);
    std::vector<std::uint64_t> base(leaves.size() + 1, 0);
    for (std::size_t i = 0; i < leaves.size(); ++i) {
        std::uint64_t count = 0;
        for (unsigned w = 0; w < 8; ++w) count += std::uint64_t(__builtin_popcountll(solidWord(*leaves[i], w)));
        base[i + 1] = base[i] + count;
    }
    if (base.back() > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
        throw InputError("", "more than 2^31 crust cells; use a lower resolution");
    impl.solid.resize(base.back());
    impl.solidIndex.clear();
    for (std::size_t i = 0; i < leaves.size(); ++i) {
        std::uint64_t words[8];
        for (unsigned w = 0; w < 8; ++w) words[w] = solidWord(*leaves[i], w);
        impl.solidIndex.add(fromVdb(leaves[i]->origin()), words, std::uint32_t(base[i]));
    }
    impl.solidIndex.finish();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            std::size_t rank = base[i];
            for (auto it = leaves[i]->cbeginValueOn(); it; ++it)
                if (*it) impl.solid[rank++] = fromVdb(it.getCoord());
        }
    });
    impl.bridgeCount = impl.state->tree().activeVoxelCount() - impl.solid.size();
}

} // namespace detail

// === Rasterisation

Crust Crust::rasterize(const io::RawGeometry& geom, const GridSpec& grid, const CrustOptions& opts)
{
    const std::string& file = geom.sourcePath;
    validateGrid(grid, file);
    const std::size_t nV = geom.positions.size();
    if (nV == 0) throw InputError(file, "geometry has no vertices");
    if (nV > std::numeric_limits<std::uint32_t>::max())
        throw InputError(file, "more than 2^32 vertices");
    validateFaces(geom);
    const std::size_t nF = geom.faceCount();

    // === Fixed-point grid coordinates (the only rounding, see triangle_box.h)
    std::vector<FixedPoint> fx(nV);
    const std::size_t badV = firstFailing(nV, [&](std::size_t v) { return !toFixed(grid, geom.positions[v], fx[v]); });
    if (badV != kNone) {
        const auto& p = geom.positions[badV];
        const bool finite = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
        throw InputError(file, "vertex " + std::to_string(badV) +
                                   (finite ? " lies more than 2^20 voxels from the grid"
                                           : " has a non-finite coordinate"));
    }

    CellBox domain = grid.cellBox();
    if (opts.clip) {
        for (int a = 0; a < 3; ++a) {
            domain.lo[a] = std::max(domain.lo[a], opts.clip->lo[a]);
            domain.hi[a] = std::min(domain.hi[a], opts.clip->hi[a]);
        }
    }

    // Which positions are points: all of them for a point set, unreferenced ones on request.
    std::vector<std::uint8_t> isPoint;
    if (nF == 0) {
        isPoint.assign(nV, 1);
    } else if (opts.looseVertices) {
        isPoint.assign(nV, 1);
        for (std::uint32_t v : geom.faceIndices) isPoint[v] = 0;
    }

    Crust crust;
    Impl& impl = *crust.mImpl;
    impl.grid = grid;
    impl.state->setTransform(detail::crustTransform(grid));
    if (domain.empty()) {
        if (opts.recordFaces) impl.faces.offsets.assign(1, 0);
        if (opts.recordVertices) impl.vertices.offsets.assign(1, 0);
        return crust;
    }

    // === Elements into thread-local mask trees
    quadcrust::detail::ProgressPhase phase(opts.progress, "rasterise", nF + (isPoint.empty() ? 0 : nV));
    SharedProgress progress(phase);
    tbb::enumerable_thread_specific<std::unique_ptr<LocalRaster>> locals;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nF, 256), [&](const tbb::blocked_range<std::size_t>& r) {
        auto& lp = locals.local();
        if (!lp) lp = std::make_unique<LocalRaster>();
        LocalRaster& L = *lp;
        for (std::size_t f = r.begin(); f < r.end(); ++f) {
            const std::uint32_t d = geom.faceDegree(f);
            if (d == 0) continue;
            const std::uint32_t* idx = geom.faceBegin(f);
            L.cells.clear();
            if (d <= 3) {
                // d = 1: point (a, a, a); d = 2: segment (a, b, b); d = 3: triangle.
                appendTriangleCells(fx[idx[0]], fx[idx[d > 1 ? 1 : 0]], fx[idx[d - 1]], domain, L.cells);
            } else {
                for (std::uint32_t i = 1; i + 1 < d; ++i)
                    appendTriangleCells(fx[idx[0]], fx[idx[i]], fx[idx[i + 1]], domain, L.cells);
                std::sort(L.cells.begin(), L.cells.end());
                L.cells.erase(std::unique(L.cells.begin(), L.cells.end()), L.cells.end());
            }
            for (const CellCoord& c : L.cells) {
                L.acc.setValueOn(detail::toVdb(c));
                if (opts.recordFaces) L.addPair(c, std::uint32_t(f));
            }
        }
        progress.add(r.size());
    });
    if (!isPoint.empty()) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nV, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
            auto& lp = locals.local();
            if (!lp) lp = std::make_unique<LocalRaster>();
            for (std::size_t v = r.begin(); v < r.end(); ++v) {
                if (!isPoint[v]) continue;
                const CellCoord c = cellContaining(fx[v]);
                if (domain.contains(c)) lp->acc.setValueOn(detail::toVdb(c));
            }
            progress.add(r.size());
        });
    }
    std::vector<FixedPoint> fxKeep;
    if (opts.recordVertices) fxKeep.swap(fx);
    std::vector<FixedPoint>().swap(fx);

    // === Union: a set operation, so the tree does not depend on how work was split
    MaskTree merged;
    for (auto& lp : locals)
        if (lp) {
            merged.topologyUnion(lp->tree);
            lp->tree.clear();
        }
    impl.state->setTree(std::make_shared<BoolTree>(merged, false, true, openvdb::TopologyCopy()));
    merged.clear();

    detail::rebuildSolidIndex(impl);
    const std::size_t nSolid = impl.solid.size();

    // === Face records: row counts, offsets, parallel fill, rows sorted (deterministic)
    if (opts.recordFaces) {
        std::vector<PairChunk*> chunks;
        for (auto& lp : locals)
            if (lp)
                for (auto& ch : lp->pairs) chunks.push_back(ch.get());
        std::unique_ptr<std::atomic<std::uint32_t>[]> counts(new std::atomic<std::uint32_t>[nSolid]);
        tbb::parallel_for(std::size_t(0), nSolid, [&](std::size_t i) { counts[i].store(0, std::memory_order_relaxed); });
        tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t k) {
            PairChunk& ch = *chunks[k];
            for (std::size_t i = 0; i < ch.n; ++i) {
                const std::int64_t row = impl.solidIndex.find(unpackCell(ch.key[i]));
                ch.key[i] = std::uint64_t(row);
                counts[row].fetch_add(1, std::memory_order_relaxed);
            }
        });
        auto& offsets = impl.faces.offsets;
        offsets.resize(nSolid + 1);
        for (std::size_t i = 0; i < nSolid; ++i) offsets[i] = counts[i].load(std::memory_order_relaxed);
        offsets[nSolid] = 0;
        prefixOffsets(offsets, file);
        impl.faces.items.resize(offsets[nSolid]);
        tbb::parallel_for(std::size_t(0), nSolid, [&](std::size_t i) { counts[i].store(offsets[i], std::memory_order_relaxed); });
        tbb::parallel_for(std::size_t(0), chunks.size(), [&](std::size_t k) {
            const PairChunk& ch = *chunks[k];
            for (std::size_t i = 0; i < ch.n; ++i)
                impl.faces.items[counts[ch.key[i]].fetch_add(1, std::memory_order_relaxed)] = ch.face[i];
        });
        for (auto& lp : locals)
            if (lp) lp->pairs.clear();
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nSolid, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i)
                std::sort(impl.faces.items.begin() + offsets[i], impl.faces.items.begin() + offsets[i + 1]);
        });
    }

    // === Vertex records: each vertex in its half-open cell; filled in vertex order (ascending)
    if (opts.recordVertices) {
        std::vector<std::int32_t> rowOf(nV);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nV, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t v = r.begin(); v < r.end(); ++v)
                rowOf[v] = std::int32_t(impl.solidIndex.find(cellContaining(fxKeep[v])));
        });
        auto& offsets = impl.vertices.offsets;
        offsets.assign(nSolid + 1, 0);
        for (std::int32_t row : rowOf)
            if (row >= 0) ++offsets[row];
        prefixOffsets(offsets, file);
        std::vector<std::uint32_t> cursor(offsets.begin(), offsets.end() - 1);
        impl.vertices.items.resize(offsets[nSolid]);
        for (std::size_t v = 0; v < nV; ++v)
            if (rowOf[v] >= 0) impl.vertices.items[cursor[rowOf[v]]++] = std::uint32_t(v);
    }
    return crust;
}

} // namespace quadcrust::voxel
