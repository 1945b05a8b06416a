// SPDX-License-Identifier: MPL-2.0
/// @file node_complex.cpp
/// @brief Node set as the crust swept toward its lower corners, dense node ids by 8³ block
/// and the 6-neighbour table (thesis 10.5.1).
#include "voxel/node_complex.h"

#include "voxel/detail/crust_impl.h"

#include <openvdb/tree/ValueAccessor.h>
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <limits>
#include <memory>
#include <stdexcept>

namespace quadcrust::voxel {

namespace {

using openvdb::BoolTree;
using openvdb::MaskTree;

constexpr std::uint64_t kZ0 = 0x0101010101010101ull; // bits with z = 0
constexpr std::uint64_t kZ7 = 0x8080808080808080ull; // bits with z = 7

// The node cells: every crust cell c contributes c - δ, δ ∈ {0,1}³. Per 8³ leaf this is three
// one-sided shifts of the bit mask (z, y, x), spilling into the 7 lower neighbour leaves.
// Thread-local trees are merged by union, a set operation, so the split does not matter.
std::unique_ptr<MaskTree> nodeMask(const Crust& crust)
{
    const BoolTree& state = crust.impl().state->tree();
    std::vector<const BoolTree::LeafNodeType*> leaves;
    state.getNodes(leaves);
    struct Local {
        MaskTree tree;
        openvdb::tree::ValueAccessor<MaskTree> acc{tree};
    };
    tbb::enumerable_thread_specific<std::unique_ptr<Local>> locals;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const tbb::blocked_range<std::size_t>& r) {
        auto& lp = locals.local();
        if (!lp) lp = std::make_unique<Local>();
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
            const auto& vm = leaves[i]->getValueMask();
            std::uint64_t a[2][8], b[2][2][8];
            for (int w = 0; w < 8; ++w) {
                const std::uint64_t m = vm.template getWord<std::uint64_t>(w);
                a[0][w] = m | ((m >> 1) & ~kZ7); // z - 1 inside the leaf
                a[1][w] = (m & kZ0) << 7;        // z = 0 -> z = 7 of the leaf below in z
            }
            for (int dz = 0; dz < 2; ++dz)
                for (int w = 0; w < 8; ++w) {
                    b[0][dz][w] = a[dz][w] | (a[dz][w] >> 8); // y - 1 inside
                    b[1][dz][w] = (a[dz][w] & 0xFFull) << 56; // y = 0 -> y = 7 below in y
                }
            const openvdb::Coord o = leaves[i]->origin();
            for (int dy = 0; dy < 2; ++dy)
                for (int dz = 0; dz < 2; ++dz) {
                    const std::uint64_t* s = b[dy][dz];
                    std::uint64_t c0[8], c1[8] = {0, 0, 0, 0, 0, 0, 0, 0};
                    for (int w = 0; w < 7; ++w) c0[w] = s[w] | s[w + 1]; // x - 1 inside
                    c0[7] = s[7];
                    c1[7] = s[0]; // x = 0 -> x = 7 below in x
                    for (int dx = 0; dx < 2; ++dx) {
                        const std::uint64_t* c = dx ? c1 : c0;
                        std::uint64_t any = 0;
                        for (int w = 0; w < 8; ++w) any |= c[w];
                        if (!any) continue;
                        auto* leaf = lp->acc.touchLeaf(o.offsetBy(-8 * dx, -8 * dy, -8 * dz));
                        auto& mask = leaf->getValueMask();
                        for (int w = 0; w < 8; ++w) mask.template getWord<std::uint64_t>(w) |= c[w];
                    }
                }
        }
    });
    auto mask = std::make_unique<MaskTree>(false);
    for (auto& lp : locals)
        if (lp) {
            mask->topologyUnion(lp->tree);
            lp->tree.clear();
        }
    return mask;
}

} // namespace

struct NodeComplex::Impl {
    detail::BlockIndex index; ///< node cell -> node id
};

NodeComplex::~NodeComplex() = default;
NodeComplex::NodeComplex(NodeComplex&&) noexcept = default;
NodeComplex& NodeComplex::operator=(NodeComplex&&) noexcept = default;

NodeComplex::NodeComplex(const Crust& crust) : mImpl(std::make_unique<Impl>()), mGrid(crust.grid())
{
    // === Node cells and dense ids in tree order
    std::vector<std::uint64_t> base;
    {
        const auto mask = nodeMask(crust);
        std::vector<const MaskTree::LeafNodeType*> leaves;
        mask->getNodes(leaves);
        base.assign(leaves.size() + 1, 0);
        for (std::size_t i = 0; i < leaves.size(); ++i) base[i + 1] = base[i] + leaves[i]->onVoxelCount();
        if (base.back() > std::uint64_t(std::numeric_limits<std::int32_t>::max()))
            throw std::length_error("more than 2^31 crust nodes");
        for (std::size_t i = 0; i < leaves.size(); ++i) {
            std::uint64_t words[8];
            for (unsigned w = 0; w < 8; ++w) words[w] = leaves[i]->getValueMask().template getWord<std::uint64_t>(w);
            mImpl->index.add(detail::fromVdb(leaves[i]->origin()), words, std::uint32_t(base[i]));
        }
        mImpl->index.finish();
    }
    const detail::BlockIndex& index = mImpl->index;
    const std::size_t nBlocks = index.blockCount();
    mCells.resize(base.back());
    mNeighbors.resize(mCells.size());
    mArcs.assign(mCells.size(), 0);

    // === Per block: cells, neighbours (inside the block by offset, else in a face-neighbour
    // block), and the arc flags of the + directions
    const BoolTree& state = crust.impl().state->tree();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nBlocks, 8), [&](const tbb::blocked_range<std::size_t>& r) {
        openvdb::tree::ValueAccessor<const BoolTree> st(state);
        for (std::size_t bi = r.begin(); bi < r.end(); ++bi) {
            const detail::Block& blk = index.block(std::uint32_t(bi));
            const CellCoord o = index.origin(std::uint32_t(bi));
            const detail::Block* nb[6];
            for (int dir = 0; dir < 6; ++dir) {
                CellCoord q = o;
                q[dir >> 1] += (dir & 1) ? 8 : -8;
                const std::uint32_t id = index.findBlock(q);
                nb[dir] = id == detail::BlockIndex::kMissing ? nullptr : &index.block(id);
            }
            std::uint64_t n = blk.base;
            for (unsigned w = 0; w < 8; ++w) {
                std::uint64_t bits = blk.words[w];
                while (bits) {
                    const unsigned bit = unsigned(__builtin_ctzll(bits));
                    bits &= bits - 1;
                    const int local[3] = {int(w), int(bit >> 3), int(bit & 7)};
                    const CellCoord c{o[0] + local[0], o[1] + local[1], o[2] + local[2]};
                    mCells[n] = c;
                    std::uint8_t arcs = 0;
                    for (int dir = 0; dir < 6; ++dir) {
                        const int a = dir >> 1, s = (dir & 1) ? 1 : -1;
                        int l[3] = {local[0], local[1], local[2]};
                        l[a] += s;
                        const detail::Block* target = &blk;
                        if (l[a] < 0 || l[a] > 7) {
                            target = nb[dir];
                            l[a] &= 7;
                        }
                        const std::int64_t id =
                            target ? detail::BlockIndex::indexIn(*target, unsigned(l[0] << 6 | l[1] << 3 | l[2])) : -1;
                        mNeighbors[n][dir] = id < 0 ? kNoNode : NodeId(id);
                        if (id < 0 || s < 0) continue;
                        // Arc from corner c+1 to c+1+e_a: an edge of the 4 cells c + e_a + {0,1}
                        // along the other two axes.
                        const int b = (a + 1) % 3, e = (a + 2) % 3;
                        bool any = false;
                        for (int t = 0; t < 4 && !any; ++t) {
                            CellCoord k = c;
                            k[a] += 1;
                            k[b] += t & 1;
                            k[e] += t >> 1;
                            any = st.isValueOn(detail::toVdb(k));
                        }
                        if (any) arcs |= std::uint8_t(1u << dir);
                    }
                    mArcs[n] = arcs;
                    ++n;
                }
            }
        }
    });
    // The - direction of an arc is the + direction seen from the other end.
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mCells.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t n = r.begin(); n < r.end(); ++n)
            for (int a = 0; a < 3; ++a) {
                const NodeId m = mNeighbors[n][2 * a];
                if (m != kNoNode && (mArcs[m] >> (2 * a + 1) & 1)) mArcs[n] |= std::uint8_t(1u << (2 * a));
            }
    });
}

NodeComplex::NodeId NodeComplex::find(const CellCoord& cell) const
{
    const std::int64_t id = mImpl->index.find(cell);
    return id < 0 ? kNoNode : NodeId(id);
}

std::array<NodeComplex::NodeId, 8> NodeComplex::cellNodes(const CellCoord& c) const
{
    std::array<NodeId, 8> out;
    for (int b = 0; b < 8; ++b) out[b] = find({c[0] + (b & 1) - 1, c[1] + (b >> 1 & 1) - 1, c[2] + (b >> 2 & 1) - 1});
    return out;
}

std::uint64_t countNodes(const Crust& crust) { return nodeMask(crust)->activeVoxelCount(); }

} // namespace quadcrust::voxel
