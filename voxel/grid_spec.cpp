// SPDX-License-Identifier: MPL-2.0
/// @file grid_spec.cpp
/// @brief Grid placement from resolution or voxel size; bounding boxes of raw geometry.
#include "voxel/grid_spec.h"

#include "io/errors.h"
#include "io/raw_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace quadcrust::voxel {

double BoundingBox::diagonal() const
{
    const double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return std::sqrt(dx * dx + dy * dy + dz * dz);
}

double BoundingBox::longestSide() const
{
    return std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
}

BoundingBox boundingBox(const io::RawGeometry& geom)
{
    if (geom.positions.empty()) throw InputError(geom.sourcePath, "geometry has no vertices");
    BoundingBox box;
    box.lo = box.hi = geom.positions[0];
    for (std::size_t v = 0; v < geom.positions.size(); ++v) {
        const auto& p = geom.positions[v];
        for (int a = 0; a < 3; ++a) {
            if (!std::isfinite(p[a]))
                throw InputError(geom.sourcePath,
                                 "vertex " + std::to_string(v) + " has a non-finite coordinate");
            box.lo[a] = std::min(box.lo[a], p[a]);
            box.hi[a] = std::max(box.hi[a], p[a]);
        }
    }
    return box;
}

GridSpec gridForVoxelSize(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                          double voxelSize)
{
    if (!(voxelSize > 0) || !std::isfinite(voxelSize))
        throw InputError("", "voxel size must be positive and finite, got " + std::to_string(voxelSize));
    // OpenVDB transforms refuse a scale whose cube is below 3e-15 (math::ScaleMap), so a smaller
    // voxel would fail later as an ArithmeticError (exit 1) instead of a clear input error.
    if (voxelSize * voxelSize * voxelSize < 3.0e-15 * (1 + 1e-9)) {
        char msg[160];
        std::snprintf(msg, sizeof msg, "voxel size %.3g model units is below the smallest an OpenVDB grid stores "
                      "(1.45e-05): scale the model up or lower --resolution", voxelSize);
        throw InputError("", msg);
    }
    GridSpec g;
    g.voxelSize = voxelSize;
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(lo[a]) || !std::isfinite(hi[a]) || hi[a] < lo[a])
            throw InputError("", "bounding box is empty or not finite");
        // A side that is an exact multiple of λ up to rounding (the usual case for
        // gridForResolution) must not get an extra cell; 1e-7 voxel is below the fixed-point
        // quantum of rasterisation, so the geometry still fits.
        const double cells = std::max(0.0, std::ceil((hi[a] - lo[a]) / voxelSize - 1e-7)) + 2;
        if (!(cells <= double(kMaxGridDim)))
            throw InputError("", "voxel size " + std::to_string(voxelSize) + " needs " +
                                     std::to_string(cells) + " cells along an axis, more than " +
                                     std::to_string(kMaxGridDim));
        g.origin[a] = lo[a] - voxelSize;
        g.dims[a] = static_cast<std::int64_t>(cells);
    }
    return g;
}

GridSpec gridForResolution(const std::array<double, 3>& lo, const std::array<double, 3>& hi,
                           std::int64_t resolution)
{
    if (resolution < 1 || resolution > kMaxGridDim - 2)
        throw InputError("", "resolution must be in [1, " + std::to_string(kMaxGridDim - 2) +
                                 "], got " + std::to_string(resolution));
    double longest = 0;
    for (int a = 0; a < 3; ++a) longest = std::max(longest, hi[a] - lo[a]);
    if (!(longest > 0) || !std::isfinite(longest))
        throw InputError("", "bounding box has no extent; give --voxel-size instead");
    return gridForVoxelSize(lo, hi, longest / static_cast<double>(resolution));
}

} // namespace quadcrust::voxel
