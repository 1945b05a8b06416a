// SPDX-License-Identifier: MPL-2.0
/// @file morphology.cpp
/// @brief Dilation with OpenVDB, the parity-sub-field topology-preserving erosion on the bit
/// masks of OpenVDB leaf nodes, and its tiled variant with taint tracking (see morphology.h).
#include "voxel/morphology.h"

#include "io/errors.h"
#include "io/progress.h"
#include "voxel/detail/crust_impl.h"
#include "voxel/simple_point.h"

#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace quadcrust::voxel {

namespace {

using openvdb::BoolTree;
using openvdb::MaskTree;
using MaskLeaf = MaskTree::LeafNodeType;
using BoolLeaf = BoolTree::LeafNodeType;
using LeafMask = MaskLeaf::NodeMaskType; // 512 bits: word x, bit (y << 3 | z)

double secondsSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct CoordHash {
    std::size_t operator()(const openvdb::Coord& c) const
    {
        return std::size_t(c.x()) * 73856093u ^ std::size_t(c.y()) * 19349663u ^
               std::size_t(c.z()) * 83492791u;
    }
};

constexpr std::uint32_t kN26 = ((1u << 27) - 1) & ~(1u << kCenterBit);

// Bits (y << 3 | z) of one leaf word with y mod 2 = py and z mod 2 = pz.
constexpr std::uint64_t parityWordMask(int py, int pz)
{
    std::uint64_t m = 0;
    for (int y = 0; y < 8; ++y)
        for (int z = 0; z < 8; ++z)
            if (y % 2 == py && z % 2 == pz) m |= std::uint64_t(1) << (y * 8 + z);
    return m;
}

CellBox grow(const CellBox& b, std::int32_t m)
{
    return {{b.lo[0] - m, b.lo[1] - m, b.lo[2] - m}, {b.hi[0] + m, b.hi[1] + m, b.hi[2] + m}};
}

bool containsBox(const CellBox& outer, const CellBox& inner)
{
    for (int a = 0; a < 3; ++a)
        if (inner.lo[a] < outer.lo[a] || inner.hi[a] > outer.hi[a]) return false;
    return true;
}

// The 8³ block at @p o, grown by @p pad cells, lies inside / outside @p box.
bool blockInside(const openvdb::Coord& o, const CellBox& box, int pad)
{
    for (int a = 0; a < 3; ++a)
        if (o[a] - pad < box.lo[a] || o[a] + 7 + pad > box.hi[a]) return false;
    return true;
}
bool blockOutside(const openvdb::Coord& o, const CellBox& box)
{
    for (int a = 0; a < 3; ++a)
        if (o[a] + 7 < box.lo[a] || o[a] > box.hi[a]) return true;
    return false;
}

// Keeps only the bits of block @p o that lie in @p box.
void clipWords(std::uint64_t (&w)[8], const openvdb::Coord& o, const CellBox& box)
{
    const int z0 = std::max(0, box.lo[2] - o[2]), z1 = std::min(7, box.hi[2] - o[2]);
    const std::uint64_t zRow = z0 > z1 ? 0 : ((std::uint64_t(2) << z1) - (std::uint64_t(1) << z0));
    for (int x = 0; x < 8; ++x) {
        if (o[0] + x < box.lo[0] || o[0] + x > box.hi[0]) {
            w[x] = 0;
            continue;
        }
        std::uint64_t m = 0;
        for (int y = 0; y < 8; ++y)
            if (o[1] + y >= box.lo[1] && o[1] + y <= box.hi[1]) m |= zRow << (8 * y);
        w[x] &= m;
    }
}

// The erosion works on the foreground mask (solid ∪ bridge) leaf by leaf. Leaves are never
// added or deleted while it runs, so leaf indices and neighbour tables stay valid.
// With a domain box (tiles), the cells of @p unknown (the bridge candidates of the one-cell
// ring around the domain) start tainted and taint propagates (morphology.h).
class Eroder {
public:
    // @p watch (with a domain): stop as soon as a tainted cell enters this box.
    Eroder(MaskTree& fg, const BoolTree& state, const CellBox* domain, const MaskTree* unknown = nullptr,
           const CellBox* watch = nullptr)
        : mHasDomain(domain != nullptr), mHasWatch(domain && watch)
    {
        if (mHasWatch) mWatch = *watch;
        fg.getNodes(mLeaves);
        const std::size_t n = mLeaves.size();
        std::unordered_map<openvdb::Coord, std::int32_t, CoordHash> id;
        id.reserve(n * 2);
        for (std::size_t i = 0; i < n; ++i) id.emplace(mLeaves[i]->origin(), std::int32_t(i));
        mNeighbours.resize(n);
        mSolid.resize(n);
        mRemove.resize(n);
        mPending.assign(n, 0);
        if (mHasDomain) {
            mTaint.resize(n);
            mNewTaint.resize(n);
        }
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const tbb::blocked_range<std::size_t>& r) {
            for (std::size_t i = r.begin(); i < r.end(); ++i) {
                const openvdb::Coord o = mLeaves[i]->origin();
                for (int dx = -1; dx <= 1; ++dx)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dz = -1; dz <= 1; ++dz) {
                            const auto it = id.find(o.offsetBy(8 * dx, 8 * dy, 8 * dz));
                            mNeighbours[i][neighbourBit(dx, dy, dz)] = it == id.end() ? -1 : it->second;
                        }
                // Solid cells: active with value true in the state grid.
                LeafMask solid;
                if (const BoolLeaf* s = state.probeConstLeaf(o))
                    for (unsigned w = 0; w < 8; ++w) solid.template getWord<std::uint64_t>(w) = detail::solidWord(*s, w);
                mSolid[i] = solid;
                LeafMask cand = mLeaves[i]->getValueMask();
                cand -= solid;
                if (!cand.isOff()) mPending[i] = 0xFF;
                if (mHasDomain && unknown)
                    if (const MaskLeaf* u = unknown->probeConstLeaf(o)) mTaint[i] = u->getValueMask();
            }
        });
    }

    ErodeStats run(quadcrust::detail::ProgressPhase* phase)
    {
        ErodeStats st;
        std::vector<std::uint32_t> list;
        for (;;) {
            ++st.rounds;
            std::uint64_t changedThisRound = 0, removedThisRound = 0;
            for (int q = 0; q < 8; ++q) {
                list.clear();
                for (std::size_t i = 0; i < mLeaves.size(); ++i)
                    if (mPending[i] >> q & 1) list.push_back(std::uint32_t(i));
                if (list.empty()) continue;
                using Counts = std::array<std::uint64_t, 3>; // removed, tested, newly tainted
                const Counts counts = tbb::parallel_reduce(
                    tbb::blocked_range<std::size_t>(0, list.size(), 8), Counts{0, 0, 0},
                    [&](const tbb::blocked_range<std::size_t>& r, Counts acc) {
                        for (std::size_t k = r.begin(); k < r.end(); ++k) {
                            const Counts c = evaluate(list[k], q);
                            for (int j = 0; j < 3; ++j) acc[j] += c[j];
                        }
                        return acc;
                    },
                    [](Counts a, const Counts& b) {
                        for (int j = 0; j < 3; ++j) a[j] += b[j];
                        return a;
                    });
                st.simpleTests += counts[1];
                if (counts[0] == 0 && counts[2] == 0) continue;
                removedThisRound += counts[0];
                changedThisRound += counts[0] + counts[2];
                // === Apply removals and taint, then wake the neighbourhood for the other
                // classes. A class-q change cannot affect another class-q decision (none is in
                // another's 26-neighbourhood), so class q itself stays asleep.
                tbb::parallel_for(tbb::blocked_range<std::size_t>(0, list.size(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
                    for (std::size_t k = r.begin(); k < r.end(); ++k) {
                        const std::uint32_t i = list[k];
                        mLeaves[i]->getValueMask() -= mRemove[i];
                        if (mHasDomain) mTaint[i] |= mNewTaint[i];
                    }
                });
                const std::uint8_t wake = std::uint8_t(0xFF & ~(1u << q));
                for (std::uint32_t i : list) {
                    const bool changed = !mRemove[i].isOff() || (mHasDomain && !mNewTaint[i].isOff());
                    if (!changed) continue;
                    if (mHasWatch && !mNewTaint[i].isOff() && !blockOutside(mLeaves[i]->origin(), mWatch) &&
                        maskMeets(mNewTaint[i], mLeaves[i]->origin(), mWatch))
                        mContaminated = true;
                    for (std::int32_t nb : mNeighbours[i])
                        if (nb >= 0) mPending[nb] |= wake;
                    mRemove[i].setOff();
                    if (mHasDomain) mNewTaint[i].setOff();
                }
            }
            st.removed += removedThisRound;
            if (phase) phase->update(st.removed);
            if (changedThisRound == 0 || mContaminated) break;
        }
        return st;
    }

    // True if a tainted cell lies in @p box.
    bool taintedIn(const CellBox& box) const
    {
        if (mContaminated) return true;
        for (std::size_t i = 0; i < mLeaves.size(); ++i)
            if (!blockOutside(mLeaves[i]->origin(), box) && maskMeets(mTaint[i], mLeaves[i]->origin(), box)) return true;
        return false;
    }

private:
    static bool maskMeets(const LeafMask& m, const openvdb::Coord& o, const CellBox& box)
    {
        std::uint64_t w[8];
        for (unsigned k = 0; k < 8; ++k) w[k] = m.template getWord<std::uint64_t>(k);
        clipWords(w, o, box);
        for (unsigned k = 0; k < 8; ++k)
            if (w[k]) return true;
        return false;
    }

    // Padded 10×10 rows of 10 bits: row (x+1)*10 + (y+1), bit z+1, for x, y, z in [-1, 8];
    // @p word(id, x) gives word x of leaf id.
    template <typename WordOf>
    void buildRows(const std::array<std::int32_t, 27>& nbs, const WordOf& word, std::uint16_t* rows) const
    {
        for (int x = -1; x <= 8; ++x) {
            const int lx = x & 7, nx = x < 0 ? 0 : (x > 7 ? 2 : 1);
            for (int y = -1; y <= 8; ++y) {
                const int ly = y & 7, ny = y < 0 ? 0 : (y > 7 ? 2 : 1);
                const int base = nx * 9 + ny * 3;
                auto byte = [&](int k) -> unsigned {
                    const std::int32_t id = nbs[base + k];
                    return id < 0 ? 0u : unsigned(word(id, lx) >> (8 * ly)) & 0xFFu;
                };
                rows[(x + 1) * 10 + (y + 1)] = std::uint16_t((byte(0) >> 7 & 1u) | byte(1) << 1 | (byte(2) & 1u) << 9);
            }
        }
    }

    // True if the simple-point decision is the same whatever the @p unknown neighbours are
    // (tainted cells and cells outside the domain: present or absent in the untiled run).
    // Up to 6 unknowns are enumerated; beyond that the decision counts as uncertain.
    static bool decisionCertain(std::uint32_t n27, std::uint32_t unknown)
    {
        if (__builtin_popcount(unknown) > 6) return false;
        const std::uint32_t known = n27 & ~unknown;
        const bool d = isSimple26_6(known | unknown);
        for (std::uint32_t sub = 0;; sub = (sub - unknown) & unknown) {
            if (isSimple26_6(known | sub) != d) return false;
            if (sub == unknown) return true;
        }
    }

    static std::uint32_t gather(const std::uint16_t* rows, int x, int y, int z)
    {
        std::uint32_t n27 = 0;
        for (int dx = 0; dx < 3; ++dx)
            for (int dy = 0; dy < 3; ++dy)
                n27 |= std::uint32_t((rows[(x + dx) * 10 + (y + dy)] >> z) & 7u) << (dx * 9 + dy * 3);
        return n27;
    }

    // Evaluates class @p q in leaf @p i against the current masks; fills mRemove[i] (and
    // mNewTaint[i]). Returns {removed, tested, newly tainted}.
    std::array<std::uint64_t, 3> evaluate(std::uint32_t i, int q)
    {
        mPending[i] &= std::uint8_t(~(1u << q));
        const int px = q & 1, py = (q >> 1) & 1, pz = (q >> 2) & 1;
        const std::uint64_t parity = parityWordMask(py, pz);
        const auto& nbs = mNeighbours[i];
        const LeafMask& fg = mLeaves[i]->getValueMask();
        const LeafMask& solid = mSolid[i];

        std::uint16_t rows[100], taint[100];
        buildRows(nbs, [this](std::int32_t id, int x) { return mLeaves[id]->getValueMask().template getWord<std::uint64_t>(x); }, rows);
        if (mHasDomain) {
            buildRows(nbs, [this](std::int32_t id, int x) { return mTaint[id].template getWord<std::uint64_t>(x); }, taint);
        }

        std::uint64_t removed = 0, tested = 0, tainted = 0;
        LeafMask& remove = mRemove[i];
        for (int x = px; x < 8; x += 2) {
            std::uint64_t bits = fg.template getWord<std::uint64_t>(x) & ~solid.template getWord<std::uint64_t>(x) & parity;
            while (bits) {
                const int b = __builtin_ctzll(bits);
                bits &= bits - 1;
                const int y = b >> 3, z = b & 7;
                const openvdb::Index off = openvdb::Index(x << 6 | b);
                ++tested;
                const std::uint32_t n27 = gather(rows, x, y, z);
                if (mHasDomain && !mTaint[i].isOn(off)) {
                    const std::uint32_t unknown = gather(taint, x, y, z) & kN26;
                    if (unknown && !decisionCertain(n27, unknown)) {
                        mNewTaint[i].setOn(off);
                        ++tainted;
                    }
                }
                if (isSimple26_6(n27)) {
                    remove.setOn(off);
                    ++removed;
                }
            }
        }
        return {removed, tested, tainted};
    }

    bool mHasDomain, mHasWatch;
    bool mContaminated = false;
    CellBox mWatch;
    std::vector<MaskLeaf*> mLeaves;
    std::vector<std::array<std::int32_t, 27>> mNeighbours; // by neighbourBit(dx, dy, dz)
    std::vector<LeafMask> mSolid;
    std::vector<LeafMask> mRemove;
    std::vector<LeafMask> mTaint, mNewTaint;
    std::vector<std::uint8_t> mPending;  // bit q: class q may have changed
};

// === Tiles

struct TileOutcome {
    std::vector<CellCoord> bridges;
    std::uint64_t peakCells = 0;
    int retries = 0;
    double dilateSeconds = 0, erodeSeconds = 0;
};

// Dilates and erodes the cells of @p interior exactly as the untiled run would (morphology.h).
TileOutcome closeTile(const BoolTree& state, const std::vector<const BoolLeaf*>& stateLeaves,
                      const CellBox& interior, int gamma, const CellBox& world)
{
    TileOutcome out;
    // Start at the thesis' half overlap 2γ + δ with δ = 2 and let the taint test decide; the
    // test is exact, so a small start costs only the occasional retry.
    std::int32_t margin = 2 * gamma + 2;
    for (;;) {
        const CellBox domain = grow(interior, margin);
        const CellBox ring = grow(domain, 1);     // the 26-neighbourhoods of the domain's cells
        const CellBox source = grow(ring, gamma); // every cell whose dilation reaches the ring
        const bool whole = containsBox(domain, world);

        auto t0 = std::chrono::steady_clock::now();
        MaskTree fg(false);
        {
            openvdb::tree::ValueAccessor<MaskTree> acc(fg);
            for (const BoolLeaf* leaf : stateLeaves) {
                const openvdb::Coord o = leaf->origin();
                if (blockOutside(o, source)) continue;
                std::uint64_t w[8];
                for (unsigned k = 0; k < 8; ++k) w[k] = leaf->getValueMask().template getWord<std::uint64_t>(k);
                clipWords(w, o, source);
                std::uint64_t any = 0;
                for (unsigned k = 0; k < 8; ++k) any |= w[k];
                if (!any) continue;
                auto& mask = acc.touchLeaf(o)->getValueMask();
                for (unsigned k = 0; k < 8; ++k) mask.template getWord<std::uint64_t>(k) = w[k];
            }
        }
        if (fg.empty()) return out;
        openvdb::tools::dilateActiveValues(fg, gamma, openvdb::tools::NN_FACE, openvdb::tools::IGNORE_TILES);
        fg.voxelizeActiveTiles();
        // Keep the domain, and of the ring around it what is certain in the untiled run: its
        // solid cells are present, cells the dilation missed are absent. Its bridge candidates
        // are unknown (the untiled erosion may or may not have removed them): they leave the
        // mask and start out tainted.
        MaskTree unknown(false);
        {
            std::vector<MaskLeaf*> leaves;
            fg.getNodes(leaves);
            openvdb::tree::ValueAccessor<MaskTree> uacc(unknown);
            for (MaskLeaf* leaf : leaves) {
                const openvdb::Coord o = leaf->origin();
                if (blockInside(o, domain, 0)) continue;
                auto& mask = leaf->getValueMask();
                std::uint64_t in[8], nearby[8], solid[8] = {};
                for (unsigned k = 0; k < 8; ++k) in[k] = nearby[k] = mask.template getWord<std::uint64_t>(k);
                clipWords(in, o, domain);
                clipWords(nearby, o, ring);
                if (const BoolLeaf* st = state.probeConstLeaf(o))
                    for (unsigned k = 0; k < 8; ++k) solid[k] = detail::solidWord(*st, k);
                MaskLeaf* unknownLeaf = nullptr;
                for (unsigned k = 0; k < 8; ++k) {
                    const std::uint64_t ringCells = nearby[k] & ~in[k];
                    mask.template getWord<std::uint64_t>(k) = in[k] | (ringCells & solid[k]);
                    if (const std::uint64_t u = ringCells & ~solid[k]) {
                        if (!unknownLeaf) unknownLeaf = uacc.touchLeaf(o);
                        unknownLeaf->getValueMask().template getWord<std::uint64_t>(k) = u;
                    }
                }
            }
        }
        openvdb::tools::pruneInactive(fg);
        // The eroder reads taint through fg's leaves: give every unknown block one.
        for (auto u = unknown.cbeginLeaf(); u; ++u) fg.touchLeaf(u->origin());
        out.peakCells = std::max<std::uint64_t>(out.peakCells, fg.activeVoxelCount());
        out.dilateSeconds += secondsSince(t0);

        t0 = std::chrono::steady_clock::now();
        Eroder eroder(fg, state, whole ? nullptr : &domain, &unknown, &interior);
        eroder.run(nullptr);
        out.erodeSeconds += secondsSince(t0);
        if (!whole && eroder.taintedIn(interior)) {
            ++out.retries;
            margin *= 2;
            continue;
        }

        // === Bridge cells of the interior
        for (auto leaf = fg.cbeginLeaf(); leaf; ++leaf) {
            const openvdb::Coord o = leaf->origin();
            if (blockOutside(o, interior)) continue;
            const BoolLeaf* s = state.probeConstLeaf(o);
            std::uint64_t w[8];
            for (unsigned k = 0; k < 8; ++k)
                w[k] = leaf->getValueMask().template getWord<std::uint64_t>(k) & ~(s ? detail::solidWord(*s, k) : 0);
            clipWords(w, o, interior);
            for (unsigned k = 0; k < 8; ++k)
                for (std::uint64_t bits = w[k]; bits; bits &= bits - 1) {
                    const int b = __builtin_ctzll(bits);
                    out.bridges.push_back({o[0] + int(k), o[1] + (b >> 3), o[2] + (b & 7)});
                }
        }
        return out;
    }
}

CloseGapsResult closeGapsTiled(Crust& crust, int gamma, std::int64_t tileSize, ProgressSink* progress)
{
    CloseGapsResult res;
    auto& impl = crust.impl();
    BoolTree& state = impl.state->tree();
    if (gamma <= 0 || state.activeVoxelCount() == 0) return res;
    const CellBox world = grow(crust.bounds(), gamma); // the dilated set lies inside
    std::vector<const BoolLeaf*> stateLeaves;
    state.getNodes(stateLeaves);

    std::vector<CellBox> tiles;
    const std::int64_t T = tileSize;
    for (std::int64_t x = world.lo[0]; x <= world.hi[0]; x += T)
        for (std::int64_t y = world.lo[1]; y <= world.hi[1]; y += T)
            for (std::int64_t z = world.lo[2]; z <= world.hi[2]; z += T)
                tiles.push_back({{std::int32_t(x), std::int32_t(y), std::int32_t(z)},
                                 {std::int32_t(std::min<std::int64_t>(x + T - 1, world.hi[0])),
                                  std::int32_t(std::min<std::int64_t>(y + T - 1, world.hi[1])),
                                  std::int32_t(std::min<std::int64_t>(z + T - 1, world.hi[2]))}});
    quadcrust::detail::ProgressPhase phase(progress, "tiles", tiles.size());
    std::atomic<std::uint64_t> done{0};
    std::uint64_t reported = 0;
    std::mutex progressMutex;
    std::vector<TileOutcome> outcomes(tiles.size());
    tbb::parallel_for(std::size_t(0), tiles.size(), [&](std::size_t t) {
        outcomes[t] = closeTile(state, stateLeaves, tiles[t], gamma, world);
        ++done;
        if (progressMutex.try_lock()) {
            const std::uint64_t d = done.load();
            if (d > reported) phase.update(reported = d);
            progressMutex.unlock();
        }
    });

    // === Stitch: tile interiors are disjoint, so the union does not depend on the order.
    res.dilatedCells = 0;
    {
        openvdb::tree::ValueAccessor<BoolTree> acc(state);
        for (const TileOutcome& o : outcomes) {
            for (const CellCoord& c : o.bridges) acc.setActiveState(detail::toVdb(c), true);
            res.tileRetries += o.retries;
            res.peakTileCells = std::max(res.peakTileCells, o.peakCells);
            res.dilateSeconds += o.dilateSeconds;
            res.erodeSeconds += o.erodeSeconds;
        }
    }
    res.tiles = int(tiles.size());
    impl.bridgeCount = state.activeVoxelCount() - impl.solid.size();
    return res;
}

} // namespace

int gammaForWidth(double width, double voxelSize)
{
    if (!std::isfinite(width) || width < 0)
        throw InputError("", "gap width must be finite and >= 0, got " + std::to_string(width));
    if (!(voxelSize > 0) || !std::isfinite(voxelSize))
        throw InputError("", "voxel size must be positive and finite");
    if (width == 0) return 0;
    // The 1e-9 keeps W = k·2λ/√3 at k steps despite rounding.
    const double steps = std::ceil(width / (2 * voxelSize / std::sqrt(3.0)) - 1e-9);
    if (steps > double(kMaxGridDim))
        throw InputError("", "gap width " + std::to_string(width) + " needs " + std::to_string(steps) +
                                 " dilation steps; the grid has at most " + std::to_string(kMaxGridDim) +
                                 " cells per axis");
    return std::max(1, int(steps));
}

std::uint64_t dilate(Crust& crust, int gamma, ProgressSink* progress)
{
    if (gamma <= 0) return 0;
    quadcrust::detail::ProgressPhase phase(progress, "dilate", std::uint64_t(gamma));
    auto& impl = crust.impl();
    BoolTree& state = impl.state->tree();
    MaskTree fg(state, false, openvdb::TopologyCopy());
    openvdb::tools::dilateActiveValues(fg, gamma, openvdb::tools::NN_FACE, openvdb::tools::IGNORE_TILES);
    fg.voxelizeActiveTiles();
    const std::uint64_t before = state.activeVoxelCount();
    // New cells become active with the background value false: bridge cells.
    state.topologyUnion(fg);
    state.voxelizeActiveTiles();
    const std::uint64_t added = state.activeVoxelCount() - before;
    impl.bridgeCount += added;
    phase.update(std::uint64_t(gamma));
    return added;
}

ErodeStats erodeBridges(Crust& crust, ProgressSink* progress)
{
    auto& impl = crust.impl();
    BoolTree& state = impl.state->tree();
    if (impl.bridgeCount == 0) return {};
    quadcrust::detail::ProgressPhase phase(progress, "erode", impl.bridgeCount);
    MaskTree fg(state, false, openvdb::TopologyCopy());
    fg.voxelizeActiveTiles();
    ErodeStats st;
    {
        Eroder eroder(fg, state, nullptr);
        st = eroder.run(&phase);
    }
    // === Write back: the state's active cells are the eroded mask (solid cells never left it;
    // bridge cells keep their value false).
    openvdb::tree::LeafManager<BoolTree> leaves(state);
    leaves.foreach([&fg](BoolLeaf& leaf, std::size_t) {
        if (const MaskLeaf* m = fg.probeConstLeaf(leaf.origin())) leaf.getValueMask() = m->getValueMask();
    });
    openvdb::tools::pruneInactive(state);
    impl.bridgeCount -= st.removed;
    return st;
}

CloseGapsResult closeGaps(Crust& crust, const CloseGapsOptions& opts)
{
    const int gamma = gammaForWidth(opts.width, crust.grid().voxelSize);
    const auto& dims = crust.grid().dims;
    const std::int64_t maxDim = std::max({dims[0], dims[1], dims[2]});
    if (gamma > maxDim)
        throw InputError("", "gap width " + std::to_string(opts.width) + " needs " + std::to_string(gamma) +
                                 " dilation steps, more than the grid's " + std::to_string(maxDim) + " cells per axis");
    if (opts.tileSize < 0) throw InputError("", "tile size must be >= 0, got " + std::to_string(opts.tileSize));

    CloseGapsResult res;
    if (opts.tileSize > 0 && gamma > 0) {
        res = closeGapsTiled(crust, gamma, opts.tileSize, opts.progress);
    } else {
        auto t0 = std::chrono::steady_clock::now();
        dilate(crust, gamma, opts.progress);
        res.dilatedCells = crust.cellCount();
        res.dilateSeconds = secondsSince(t0);
        t0 = std::chrono::steady_clock::now();
        res.erosion = erodeBridges(crust, opts.progress);
        res.erodeSeconds = secondsSince(t0);
        res.peakTileCells = res.dilatedCells;
    }
    res.width = opts.width;
    res.gamma = gamma;
    res.bridgeCells = crust.bridgeCount();
    return res;
}

} // namespace quadcrust::voxel
