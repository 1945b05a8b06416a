// SPDX-License-Identifier: MPL-2.0
/// @file point_planes.h
/// @brief Local planes of a point set (private to geodesy/): moves query positions onto the
/// least-squares plane of their k nearest input points, the sub-voxel correction for crusts of
/// point clouds (see crust_distance.h).
#pragma once

#include "geodesy/vec3.h"

#include <cstdint>
#include <memory>
#include <vector>

namespace quadcrust::geodesy::detail {

/// @brief For every query position, fits a plane (PCA) to its @p k nearest @p points and
/// replaces the position by its orthogonal projection onto that plane. Queries whose nearest
/// point is farther than @p maxDistance are left alone. Returns how many were moved; parallel,
/// the result does not depend on the thread count.
std::uint64_t projectOntoPointPlanes(const std::vector<Vec3>& points, std::vector<Vec3>& queries, int k,
                                     double maxDistance);

/// @brief The kd-tree of projectOntoPointPlanes() kept for queries one at a time (the sweeping
/// solver creates nodes as the front reaches them). Same result per query.
class PointPlanes {
public:
    /// @brief Builds the tree over @p points (kept by reference: must outlive this object).
    PointPlanes(const std::vector<Vec3>& points, int k);
    ~PointPlanes();
    PointPlanes(const PointPlanes&) = delete;
    PointPlanes& operator=(const PointPlanes&) = delete;
    /// @brief Projects @p x as projectOntoPointPlanes() does; false if it is left alone.
    /// Thread-safe.
    bool project(Vec3& x, double maxDistance) const;

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
};

} // namespace quadcrust::geodesy::detail
