// SPDX-License-Identifier: MPL-2.0
/// @file grid_spec.h
/// @brief The uniform grid a crust is built on: voxel size λ from a resolution or given directly
/// (thesis 10.2: the crust is the set of cells of a uniform grid meeting the input).
#pragma once

#include <array>
#include <cstdint>

namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::voxel {

/// @brief Integer coordinates (i, j, k) of a cell; see GridSpec for the cube it covers.
using CellCoord = std::array<std::int32_t, 3>;

/// @brief An axis-aligned box of cells, bounds inclusive: lo[a] <= c[a] <= hi[a].
struct CellBox {
    CellCoord lo{0, 0, 0};
    CellCoord hi{-1, -1, -1};
    bool empty() const { return hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]; }
    bool contains(const CellCoord& c) const
    {
        return c[0] >= lo[0] && c[0] <= hi[0] && c[1] >= lo[1] && c[1] <= hi[1] && c[2] >= lo[2] &&
               c[2] <= hi[2];
    }
};

/// @brief Largest number of cells along one axis that a grid may have. Rasterisation works in
/// fixed point (2^20 steps per voxel, see triangle_box.h) and needs grid coordinates below 2^20.
inline constexpr std::int64_t kMaxGridDim = std::int64_t(1) << 19;

/// @brief Uniform grid placement: cell (i, j, k) covers [origin + λ·(i,j,k), origin + λ·(i+1,j+1,k+1)].
/// Rasterisation only creates cells with 0 <= c[a] < dims[a]; morphology may add bridge cells
/// next to that box.
struct GridSpec {
    std::array<double, 3> origin{0, 0, 0}; ///< model units
    double voxelSize = 1;                   ///< λ, model units
    std::array<std::int64_t, 3> dims{0, 0, 0}; ///< cells per axis covering the bounding box

    /// @brief The box of all cells [0, dims).
    CellBox cellBox() const
    {
        return {{0, 0, 0},
                {std::int32_t(dims[0] - 1), std::int32_t(dims[1] - 1), std::int32_t(dims[2] - 1)}};
    }
    /// @brief Model-space position of the lower corner of cell @p c (upper corner: c + 1).
    std::array<double, 3> corner(const CellCoord& c) const
    {
        return {origin[0] + voxelSize * c[0], origin[1] + voxelSize * c[1],
                origin[2] + voxelSize * c[2]};
    }
    /// @brief Model-space centre of cell @p c.
    std::array<double, 3> center(const CellCoord& c) const
    {
        return {origin[0] + voxelSize * (c[0] + 0.5), origin[1] + voxelSize * (c[1] + 0.5),
                origin[2] + voxelSize * (c[2] + 0.5)};
    }
};

/// @brief Axis-aligned bounding box of a geometry's positions (all of them, referenced or not).
struct BoundingBox {
    std::array<double, 3> lo{0, 0, 0};
    std::array<double, 3> hi{0, 0, 0};
    /// @brief Length of the diagonal (model units).
    double diagonal() const;
    /// @brief Length of the longest side (model units).
    double longestSide() const;
};

/// @brief Bounding box of @p geom.
/// @throw InputError (file = geom.sourcePath) if there are no positions or one is NaN/inf
/// ("vertex 12 has a non-finite coordinate").
BoundingBox boundingBox(const io::RawGeometry& geom);

/// @brief Grid with @p resolution cells along the longest side of the box [@p lo, @p hi].
/// The box is padded by one cell on every side so that morphology near the boundary has room.
/// @throw InputError if resolution < 1 or > kMaxGridDim - 2, or the box is empty or not finite.
GridSpec gridForResolution(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                           std::int64_t resolution);

/// @brief Grid with voxel size @p voxelSize (model units) over the box, padded by one cell.
/// @throw InputError if voxelSize is not positive and finite, or the grid would need more than
/// kMaxGridDim cells along an axis.
GridSpec gridForVoxelSize(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                          double voxelSize);

} // namespace quadcrust::voxel
