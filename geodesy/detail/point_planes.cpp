// SPDX-License-Identifier: MPL-2.0
/// @file point_planes.cpp
/// @brief k-nearest-neighbour plane fits with PCL's kd-tree (FLANN) and Eigen's 3×3 solver.
#include "geodesy/detail/point_planes.h"

#include <Eigen/Dense>
#include <pcl/common/point_tests.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

namespace quadcrust::geodesy::detail {

struct PointPlanes::Impl {
    const std::vector<Vec3>& points;
    int k = 0;
    bool usable = false;
    Vec3 shift{0, 0, 0};
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    explicit Impl(const std::vector<Vec3>& p) : points(p) {}
};

PointPlanes::PointPlanes(const std::vector<Vec3>& points, int k) : mImpl(std::make_unique<Impl>(points))
{
    Impl& im = *mImpl;
    if (points.size() < 3) return;
    im.k = std::min<int>(k, int(points.size()));
    // The tree is in float: shift to the centroid first so large scan coordinates keep their
    // precision; the fit itself uses the double positions.
    for (const Vec3& p : points) im.shift = im.shift + p;
    im.shift = (1.0 / double(points.size())) * im.shift;
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->points.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
        cloud->points[i] = pcl::PointXYZ(float(points[i][0] - im.shift[0]), float(points[i][1] - im.shift[1]),
                                         float(points[i][2] - im.shift[2]));
        // PCL drops non-finite points and FLANN aborts on the empty tree that may leave: beyond
        // float's range the nodes stay where they are.
        if (!pcl::isFinite(cloud->points[i])) return;
    }
    cloud->width = std::uint32_t(points.size());
    cloud->height = 1;
    im.tree.setSortedResults(true);
    im.tree.setInputCloud(cloud);
    im.usable = true;
}

PointPlanes::~PointPlanes() = default;

bool PointPlanes::project(Vec3& x, double maxDistance) const
{
    const Impl& im = *mImpl;
    if (!im.usable) return false;
    const auto& points = im.points;
    std::vector<int> idx(im.k);
    std::vector<float> d2(im.k);
    const pcl::PointXYZ p(float(x[0] - im.shift[0]), float(x[1] - im.shift[1]), float(x[2] - im.shift[2]));
    if (!pcl::isFinite(p)) return false;
    const int found = im.tree.nearestKSearch(p, im.k, idx, d2);
    if (found < 3) return false;
    if (norm(points[idx[0]] - x) > maxDistance) return false;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i = 0; i < found; ++i) c += Eigen::Vector3d(points[idx[i]].data());
    c /= found;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int i = 0; i < found; ++i) {
        const Eigen::Vector3d d = Eigen::Vector3d(points[idx[i]].data()) - c;
        cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    const Eigen::Vector3d n = eig.eigenvectors().col(0);
    const Eigen::Vector3d xv(x.data());
    const Eigen::Vector3d y = xv - (xv - c).dot(n) * n;
    x = {y[0], y[1], y[2]};
    return true;
}

std::uint64_t projectOntoPointPlanes(const std::vector<Vec3>& points, std::vector<Vec3>& queries, int k,
                                     double maxDistance)
{
    if (points.size() < 3 || queries.empty()) return 0;
    const PointPlanes planes(points, k);
    std::atomic<std::uint64_t> moved{0};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 2048), [&](const tbb::blocked_range<std::size_t>& r) {
        std::uint64_t local = 0;
        for (std::size_t q = r.begin(); q != r.end(); ++q) local += planes.project(queries[q], maxDistance);
        moved += local;
    });
    return moved.load();
}

} // namespace quadcrust::geodesy::detail
