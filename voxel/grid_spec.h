// SPDX-License-Identifier: MPL-2.0
/// @file grid_spec.h
/// @brief The uniform grid a crust is built on: voxel size λ from a resolution or given directly
/// (thesis 10.2: the crust is the set of cells of a uniform grid meeting the input).
#pragma once

#include <array>
#include <cstdint>

namespace quadcrust::voxel {

/// @brief Uniform grid placement: cell (i, j, k) covers [origin + λ·(i,j,k), origin + λ·(i+1,j+1,k+1)].
struct GridSpec {
    std::array<double, 3> origin{0, 0, 0}; ///< model units
    double voxelSize = 1;                   ///< λ, model units
    std::array<std::int64_t, 3> dims{0, 0, 0}; ///< cells per axis covering the bounding box
};

/// @brief Grid with @p resolution cells along the longest side of the box [@p lo, @p hi].
/// The box is padded by one cell on every side so that morphology near the boundary has room.
/// @throw InputError if resolution < 1 or the box is empty or not finite.
GridSpec gridForResolution(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                           std::int64_t resolution);

/// @brief Grid with voxel size @p voxelSize (model units) over the box, padded by one cell.
/// @throw InputError if voxelSize is not positive and finite.
GridSpec gridForVoxelSize(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                          double voxelSize);

} // namespace quadcrust::voxel
