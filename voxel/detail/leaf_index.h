// SPDX-License-Identifier: MPL-2.0
/// @file leaf_index.h
/// @brief Dense numbering of a sparse cell set by 8³ blocks: per block a 512-bit mask and the
/// dense index of its first cell, found through an open-addressing map keyed by the block
/// origin. A dense index is then base + popcount of the mask below the cell — about 1 byte
/// per cell, where an OpenVDB Int32 index grid costs 2 KB per block.
#pragma once

#include "voxel/grid_spec.h"

#include <array>
#include <cstdint>
#include <vector>

namespace quadcrust::voxel::detail {

/// @brief Bit of cell (x, y, z) inside its 8³ block, matching OpenVDB's leaf offset order:
/// word (x & 7), bit ((y & 7) << 3 | (z & 7)).
inline unsigned blockOffset(const CellCoord& c)
{
    return unsigned(c[0] & 7) << 6 | unsigned(c[1] & 7) << 3 | unsigned(c[2] & 7);
}

/// @brief One 8³ block of a numbered cell set.
struct Block {
    std::uint64_t words[8]; ///< cell bits, OpenVDB leaf layout
    std::uint32_t base;     ///< dense index of the block's first cell
};

/// @brief Blocks of a numbered cell set and the map from block origin to block.
class BlockIndex {
public:
    static constexpr std::uint32_t kMissing = 0xFFFFFFFFu;

    /// @brief Adds a block (call in dense order; bases must be increasing).
    void add(const CellCoord& origin, const std::uint64_t (&words)[8], std::uint32_t base)
    {
        Block b;
        for (int i = 0; i < 8; ++i) b.words[i] = words[i];
        b.base = base;
        mOrigins.push_back(origin);
        mBlocks.push_back(b);
    }
    /// @brief Builds the hash table; call once after the last add().
    void finish()
    {
        std::size_t cap = 16;
        while (cap < 2 * mBlocks.size()) cap <<= 1;
        mMask = cap - 1;
        mKeys.assign(cap, kEmpty);
        mSlots.assign(cap, kMissing);
        for (std::size_t i = 0; i < mOrigins.size(); ++i) {
            const std::uint64_t k = key(mOrigins[i]);
            std::size_t h = hash(k) & mMask;
            while (mKeys[h] != kEmpty) h = (h + 1) & mMask;
            mKeys[h] = k;
            mSlots[h] = std::uint32_t(i);
        }
    }
    /// @brief Block number holding cell @p c, or kMissing.
    std::uint32_t findBlock(const CellCoord& c) const
    {
        if (mKeys.empty()) return kMissing;
        const std::uint64_t k = key(c);
        for (std::size_t h = hash(k) & mMask;; h = (h + 1) & mMask) {
            if (mKeys[h] == k) return mSlots[h];
            if (mKeys[h] == kEmpty) return kMissing;
        }
    }
    /// @brief Dense index of cell @p c, or -1 if it is not in the set.
    std::int64_t find(const CellCoord& c) const
    {
        const std::uint32_t b = findBlock(c);
        return b == kMissing ? -1 : indexIn(mBlocks[b], blockOffset(c));
    }
    /// @brief Dense index of offset @p n in block @p b, or -1 if its bit is clear.
    static std::int64_t indexIn(const Block& b, unsigned n)
    {
        const unsigned w = n >> 6, bit = n & 63;
        if (!(b.words[w] >> bit & 1)) return -1;
        std::uint64_t count = b.base;
        for (unsigned i = 0; i < w; ++i) count += std::uint64_t(__builtin_popcountll(b.words[i]));
        return std::int64_t(count + std::uint64_t(__builtin_popcountll(b.words[w] & ((std::uint64_t(1) << bit) - 1))));
    }
    const Block& block(std::uint32_t b) const { return mBlocks[b]; }
    const CellCoord& origin(std::uint32_t b) const { return mOrigins[b]; }
    std::size_t blockCount() const { return mBlocks.size(); }
    void clear() { *this = BlockIndex(); }

private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
    // Block coordinates (cell >> 3) biased into 21 bits each; cells lie within ±2^20.
    static std::uint64_t key(const CellCoord& c)
    {
        auto part = [](std::int32_t v) { return std::uint64_t(std::uint32_t((v >> 3) + (1 << 20)) & 0x1FFFFFu); };
        return part(c[0]) << 42 | part(c[1]) << 21 | part(c[2]);
    }
    static std::size_t hash(std::uint64_t k)
    {
        k ^= k >> 31;
        k *= 0x7fb5d329728ea185ull;
        k ^= k >> 27;
        k *= 0x81dadef4bc2dd44dull;
        return std::size_t(k ^ (k >> 33));
    }
    std::vector<CellCoord> mOrigins;
    std::vector<Block> mBlocks;
    std::vector<std::uint64_t> mKeys;
    std::vector<std::uint32_t> mSlots;
    std::size_t mMask = 0;
};

} // namespace quadcrust::voxel::detail
