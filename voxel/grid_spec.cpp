// SPDX-License-Identifier: MPL-2.0
/// @file grid_spec.cpp
/// @brief Grid placement from resolution or voxel size.
#include "voxel/grid_spec.h"

#include "io/errors.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace quadcrust::voxel {

GridSpec gridForVoxelSize(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                          double voxelSize)
{
    if (!(voxelSize > 0) || !std::isfinite(voxelSize))
        throw InputError("", "voxel size must be positive and finite, got " + std::to_string(voxelSize));
    GridSpec g;
    g.voxelSize = voxelSize;
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]) || hi[a] < lo[a])
            throw InputError("", "bounding box is empty or not finite");
        g.origin[a] = lo[a] - voxelSize;
        g.dims[a] = static_cast<std::int64_t>(std::ceil((hi[a] - lo[a]) / voxelSize)) + 2;
    }
    return g;
}

GridSpec gridForResolution(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                           std::int64_t resolution)
{
    if (resolution < 1)
        throw InputError("", "resolution must be at least 1, got " + std::to_string(resolution));
    double longest = 0;
    for (int a = 0; a < 3; ++a) longest = std::max(longest, hi[a] - lo[a]);
    if (!(longest > 0) || !std::isfinite(longest))
        throw InputError("", "bounding box has no extent; give --voxel-size instead");
    return gridForVoxelSize(lo, hi, longest / static_cast<double>(resolution));
}

} // namespace quadcrust::voxel
