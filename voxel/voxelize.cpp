// SPDX-License-Identifier: MPL-2.0
/// @file voxelize.cpp
/// @brief The one-call crust pipeline (grid, rasterise, close gaps, count nodes).
#include "voxel/voxelize.h"

#include "io/errors.h"
#include "io/raw_geometry.h"
#include "voxel/node_complex.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace quadcrust::voxel {

namespace {
double secondsSince(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

GridSpec gridFor(const io::RawGeometry& geom, const VoxelizeOptions& opts)
{
    const BoundingBox box = boundingBox(geom);
    try {
        if (opts.voxelSize > 0) return gridForVoxelSize(box.lo, box.hi, opts.voxelSize);
        if (opts.voxelSize < 0 || !std::isfinite(opts.voxelSize))
            throw InputError("", "voxel size must be positive and finite");
        return gridForResolution(box.lo, box.hi, opts.resolution);
    } catch (const InputError& e) {
        throw InputError(geom.sourcePath, e.detail());
    }
}

double gapWidthFromPercent(const BoundingBox& box, double percent)
{
    if (!std::isfinite(percent) || percent < 0)
        throw InputError("", "gap width percentage must be finite and >= 0, got " + std::to_string(percent));
    return box.diagonal() * percent / 100.0;
}

double autoGapWidth(const io::RawGeometry& geom, double factor)
{
    const std::size_t n = geom.positions.size();
    if (n < 2) return 0;
    const BoundingBox box = boundingBox(geom);
    const double diag = box.diagonal();
    if (!(diag > 0)) return 0;
    // Cell size: the spacing of n points spread over a surface of extent diag.
    const double cell = diag / std::sqrt(double(n));
    auto cellOf = [&](const std::array<double, 3>& p) {
        std::array<std::int64_t, 3> c;
        for (int a = 0; a < 3; ++a) c[a] = std::int64_t(std::floor((p[a] - box.lo[a]) / cell));
        return c;
    };
    auto key = [](const std::array<std::int64_t, 3>& c) {
        return std::uint64_t(c[0]) << 42 ^ std::uint64_t(c[1]) << 21 ^ std::uint64_t(c[2]);
    };
    // === Points sorted by cell: a hash grid as one sorted array
    std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted(n);
    for (std::size_t i = 0; i < n; ++i) sorted[i] = {key(cellOf(geom.positions[i])), std::uint32_t(i)};
    std::sort(sorted.begin(), sorted.end());
    auto range = [&](std::uint64_t k) {
        auto lo = std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(k, std::uint32_t(0)));
        auto hi = lo;
        while (hi != sorted.end() && hi->first == k) ++hi;
        return std::make_pair(lo, hi);
    };
    // === Nearest neighbour of every stride-th point, by growing rings of cells
    const std::size_t stride = std::max<std::size_t>(1, n / 20000);
    std::vector<double> dist;
    for (std::size_t i = 0; i < n; i += stride) {
        const auto& p = geom.positions[i];
        const auto c = cellOf(p);
        double best = INFINITY;
        for (int r = 0; r <= 16; ++r) {
            for (int dx = -r; dx <= r; ++dx)
                for (int dy = -r; dy <= r; ++dy)
                    for (int dz = -r; dz <= r; ++dz) {
                        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue; // ring only
                        const auto [lo, hi] = range(key({c[0] + dx, c[1] + dy, c[2] + dz}));
                        for (auto it = lo; it != hi; ++it) {
                            const auto& q = geom.positions[it->second];
                            const double d = std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                                       (p[2] - q[2]) * (p[2] - q[2]));
                            if (d > 0 && d < best) best = d;
                        }
                    }
            if (best <= r * cell) break; // every point closer than r cells has been seen
        }
        if (std::isfinite(best)) dist.push_back(best);
    }
    if (dist.empty()) return 0;
    std::nth_element(dist.begin(), dist.begin() + dist.size() / 2, dist.end());
    return factor * dist[dist.size() / 2];
}

VoxelizeResult voxelize(const io::RawGeometry& geom, const VoxelizeOptions& opts)
{
    VoxelizeResult res;
    const GridSpec grid = gridFor(geom, opts);
    res.voxelSize = grid.voxelSize;
    res.resolution = std::max({grid.dims[0], grid.dims[1], grid.dims[2]}) - 2;

    auto t0 = std::chrono::steady_clock::now();
    CrustOptions copts = opts.crust;
    copts.progress = opts.progress;
    res.crust = Crust::rasterize(geom, grid, copts);
    res.seconds.rasterise = secondsSince(t0);

    if (opts.closeGaps != 0) {
        try {
            CloseGapsOptions gopts;
            gopts.width = opts.closeGaps;
            gopts.tileSize = opts.tileSize;
            gopts.progress = opts.progress;
            res.gaps = closeGaps(res.crust, gopts);
        } catch (const InputError& e) {
            throw InputError(geom.sourcePath, e.detail());
        }
        res.gamma = res.gaps.gamma;
        res.tiles = res.gaps.tiles;
        res.seconds.dilate = res.gaps.dilateSeconds;
        res.seconds.erode = res.gaps.erodeSeconds;
    }
    res.closeGaps = opts.closeGaps;
    res.solidCells = res.crust.solidCount();
    res.bridgeCells = res.crust.bridgeCount();
    if (opts.countNodes) res.nodes = countNodes(res.crust);
    return res;
}

} // namespace quadcrust::voxel
