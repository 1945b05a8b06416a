// SPDX-License-Identifier: MPL-2.0
/// @file crust_impl.h
/// @brief The OpenVDB side of voxel::Crust. Include only from voxel/*.cpp: OpenVDB headers are
/// slow to compile and must not leak into public headers.
#pragma once

#include "voxel/crust.h"
#include "voxel/detail/leaf_index.h"

#include <openvdb/openvdb.h>

#include <cstdint>
#include <vector>

namespace quadcrust::voxel {

namespace detail {

/// @brief Compressed rows: row r is items[offsets[r] .. offsets[r+1]).
struct Csr {
    std::vector<std::uint32_t> offsets; ///< rows + 1 entries, or empty when not built
    std::vector<std::uint32_t> items;
    ConstSpan<std::uint32_t> row(std::size_t r) const
    {
        if (offsets.empty()) return {};
        return {items.data() + offsets[r], items.data() + offsets[r + 1]};
    }
};

inline openvdb::Coord toVdb(const CellCoord& c) { return openvdb::Coord(c[0], c[1], c[2]); }
inline CellCoord fromVdb(const openvdb::Coord& c) { return {c.x(), c.y(), c.z()}; }

/// @brief The transform shared by every crust grid: index (i,j,k) -> centre of cell (i,j,k).
openvdb::math::Transform::Ptr crustTransform(const GridSpec& grid);

/// @brief Calls openvdb::initialize() once per process.
void ensureOpenVdb();

/// @brief Solid bits of a state leaf: active and value true.
inline std::uint64_t solidWord(const openvdb::BoolTree::LeafNodeType& leaf, unsigned w)
{
    return leaf.getValueMask().template getWord<std::uint64_t>(w) & leaf.buffer().data()[w];
}

} // namespace detail

namespace detail {
/// @brief Rebuilds solid cells, dense index and bridge count from the state grid (records are
/// left alone). @throw InputError for more than 2^31 solid cells.
void rebuildSolidIndex(Crust::Impl& impl);
} // namespace detail

struct Crust::Impl {
    GridSpec grid;
    /// The state grid: inactive = empty; active with value true = solid, false = bridge.
    openvdb::BoolGrid::Ptr state;
    std::vector<CellCoord> solid;  ///< solid cells in dense order
    detail::BlockIndex solidIndex; ///< cell -> dense solid index
    detail::Csr faces;             ///< solid index -> face ids
    detail::Csr vertices;          ///< solid index -> vertex ids
    std::uint64_t bridgeCount = 0;
};

} // namespace quadcrust::voxel
