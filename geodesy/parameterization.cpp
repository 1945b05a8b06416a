// SPDX-License-Identifier: MPL-2.0
/// @file parameterization.cpp
/// @brief Center-point parameterisation from the crust polar map (thesis 10.4, 10.3.2–10.3.3)
/// and per-face / per-point distortion measures.
#include "geodesy/parameterization.h"

#include "geodesy/crust_distance.h"
#include "io/raw_geometry.h"

#include <Eigen/Dense>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace quadcrust::geodesy {

namespace detail {

std::array<double, 2> singularValues2(double a, double b, double c, double d)
{
    // Closed form of the 2×2 SVD: the matrix is a rotation-scaling (E, H) plus a
    // reflection-scaling (F, G) part; σ = |q| ± |r|.
    const double e = 0.5 * (a + d), f = 0.5 * (a - d), g = 0.5 * (c + b), h = 0.5 * (c - b);
    const double q = std::hypot(e, h), r = std::hypot(f, g);
    return {q + r, std::abs(q - r)};
}

} // namespace detail

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

bool isZero(const Vec3& v) { return v[0] == 0 && v[1] == 0 && v[2] == 0; }

bool covered(const std::array<double, 2>& t)
{
    return t[0] >= 0 && t[0] <= 1 && t[1] >= 0 && t[1] <= 1; // false for NaN
}

/// @brief Median of @p v (reordered), 0 when empty.
double medianOf(std::vector<double>& v)
{
    if (v.empty()) return 0;
    const std::size_t mid = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
    double m = v[mid];
    if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(mid)));
    return m;
}

/// @brief Per-element singular values → the summary of the file comment.
ParamDistortion summarise(const std::vector<std::array<double, 2>>& sigma, bool fromPoints)
{
    ParamDistortion out;
    out.fromPoints = fromPoints;
    std::vector<double> areas;
    areas.reserve(sigma.size());
    for (const auto& s : sigma)
        if (s[1] > 0 && std::isfinite(s[0])) areas.push_back(s[0] * s[1]);
    if (areas.empty()) return out;
    const double median = medianOf(areas);
    out.available = true;
    out.angle.max = out.area.max = 1.0;
    double sumAngle = 0, sumArea = 0;
    std::vector<double> angles, areaRatios;
    angles.reserve(areas.size());
    areaRatios.reserve(areas.size());
    for (const auto& s : sigma) {
        if (!(s[1] > 0 && std::isfinite(s[0]))) continue;
        const double angle = s[0] / s[1];
        const double r = s[0] * s[1] / median;
        const double area = std::max(r, 1.0 / r);
        sumAngle += angle;
        sumArea += area;
        angles.push_back(angle);
        areaRatios.push_back(area);
        out.angle.max = std::max(out.angle.max, angle);
        out.area.max = std::max(out.area.max, area);
        ++out.elements;
    }
    out.angle.mean = sumAngle / double(out.elements);
    out.area.mean = sumArea / double(out.elements);
    out.angle.median = medianOf(angles);
    out.area.median = medianOf(areaRatios);
    return out;
}

/// @brief Singular values of each covered triangle's map (faces fan-triangulated).
std::vector<std::array<double, 2>> faceSigmas(const io::RawGeometry& g, const std::vector<std::array<double, 2>>& uv)
{
    std::vector<std::array<double, 2>> out;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t n = g.faceDegree(f);
        const std::uint32_t* c = g.faceBegin(f);
        for (std::uint32_t k = 1; k + 1 < n; ++k) {
            const std::uint32_t t[3] = {c[0], c[k], c[k + 1]};
            if (!covered(uv[t[0]]) || !covered(uv[t[1]]) || !covered(uv[t[2]])) continue;
            const Vec3 e1 = g.positions[t[1]] - g.positions[t[0]];
            const Vec3 e2 = g.positions[t[2]] - g.positions[t[0]];
            const Vec3 nrm = cross(e1, e2);
            if (!(norm(nrm) > 1e-12 * (dot(e1, e1) + dot(e2, e2)))) continue; // degenerate triangle
            // The triangle in its own plane: x1 = (|e1|, 0), x2 = (e2·t1, e2·t2).
            const double l1 = norm(e1);
            const Vec3 t1 = (1.0 / l1) * e1;
            const Vec3 t2 = normalized(cross(nrm, e1));
            const double a = l1, b = dot(e2, t1), d = dot(e2, t2);
            const double du1 = uv[t[1]][0] - uv[t[0]][0], dv1 = uv[t[1]][1] - uv[t[0]][1];
            const double du2 = uv[t[2]][0] - uv[t[0]][0], dv2 = uv[t[2]][1] - uv[t[0]][1];
            // J = W X⁻¹ with X = [[a, b], [0, d]], X⁻¹ = [[1/a, −b/(ad)], [0, 1/d]].
            const double j00 = du1 / a, j01 = (du2 - du1 * b / a) / d;
            const double j10 = dv1 / a, j11 = (dv2 - dv1 * b / a) / d;
            out.push_back(detail::singularValues2(j00, j01, j10, j11));
        }
    }
    return out;
}

/// @brief Singular values of the least-squares map of each covered point's k-neighbourhood
/// (neighbours among the points with finite uv), in the neighbourhood's PCA tangent plane.
std::vector<std::array<double, 2>> pointSigmas(const io::RawGeometry& g, const std::vector<std::array<double, 2>>& uv,
                                               int k)
{
    std::vector<std::uint32_t> finite, queries;
    for (std::uint32_t i = 0; i < g.vertexCount(); ++i) {
        if (std::isfinite(uv[i][0]) && std::isfinite(uv[i][1])) finite.push_back(i);
        if (covered(uv[i])) queries.push_back(i);
    }
    std::vector<std::array<double, 2>> out(queries.size(), {kInf, 0.0});
    if (finite.size() < 4 || queries.empty()) return out;
    k = std::clamp(k, 3, int(finite.size()) - 1);
    // Float tree: shift to the centroid so large coordinates keep their precision.
    Vec3 shift{0, 0, 0};
    for (auto i : finite) shift = shift + g.positions[i];
    shift = (1.0 / double(finite.size())) * shift;
    auto toPcl = [&](const Vec3& p) {
        return pcl::PointXYZ(float(p[0] - shift[0]), float(p[1] - shift[1]), float(p[2] - shift[2]));
    };
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->points.resize(finite.size());
    for (std::size_t i = 0; i < finite.size(); ++i) cloud->points[i] = toPcl(g.positions[finite[i]]);
    cloud->width = std::uint32_t(finite.size());
    cloud->height = 1;
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setSortedResults(true);
    tree.setInputCloud(cloud);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<int> idx(std::size_t(k) + 1);
        std::vector<float> d2(std::size_t(k) + 1);
        for (std::size_t q = r.begin(); q != r.end(); ++q) {
            const std::uint32_t pi = queries[q];
            const Eigen::Vector3d p(g.positions[pi].data());
            const int found = tree.nearestKSearch(toPcl(g.positions[pi]), k + 1, idx, d2);
            if (found < 4) continue;
            Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
            for (int i = 0; i < found; ++i) {
                const Eigen::Vector3d d = Eigen::Vector3d(g.positions[finite[std::size_t(idx[i])]].data()) - p;
                cov += d * d.transpose();
            }
            Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
            const Eigen::Vector3d t1 = eig.eigenvectors().col(2), t2 = eig.eigenvectors().col(1);
            Eigen::Matrix2d xx = Eigen::Matrix2d::Zero(), wx = Eigen::Matrix2d::Zero();
            for (int i = 0; i < found; ++i) {
                const std::uint32_t qi = finite[std::size_t(idx[i])];
                if (qi == pi) continue;
                const Eigen::Vector3d d = Eigen::Vector3d(g.positions[qi].data()) - p;
                const Eigen::Vector2d x(d.dot(t1), d.dot(t2));
                const Eigen::Vector2d w(uv[qi][0] - uv[pi][0], uv[qi][1] - uv[pi][1]);
                xx += x * x.transpose();
                wx += w * x.transpose();
            }
            // Ill-conditioned neighbourhoods (collinear points) give no estimate.
            const double tr = xx.trace();
            if (!(xx.determinant() > 1e-6 * tr * tr)) continue;
            const Eigen::Matrix2d j = wx * xx.inverse();
            out[q] = detail::singularValues2(j(0, 0), j(0, 1), j(1, 0), j(1, 1));
        }
    });
    return out;
}

} // namespace

VertexParam centerPointParam(const CrustDistanceSolver& solver, const Vec3& center, const CenterParamOptions& opts)
{
    // === Validate the orientation request
    const bool hasUp = !isZero(opts.up), hasTangent = !isZero(opts.tangent);
    if (hasUp && hasTangent) throw std::invalid_argument("give either an up or a tangent direction, not both");
    if (!(opts.size > 0) || !std::isfinite(opts.size))
        throw std::invalid_argument("decal size must be a positive number, got " + std::to_string(opts.size));
    if (!std::isfinite(opts.rotationDeg))
        throw std::invalid_argument("rotation must be a finite number of degrees");
    const Vec3 dir = hasUp ? opts.up : opts.tangent;

    // === Polar map with θ = 0 along the given direction
    PolarOptions po;
    po.axis = dir;
    po.normal = opts.normal;
    const CrustPolarField field = solver.solvePolar(center, po);
    if (hasUp || hasTangent) {
        const double c = std::abs(dot(normalized(dir), field.normal));
        if (c > std::cos(opts.minAngleToNormalDeg * M_PI / 180.0))
            throw std::invalid_argument(std::string(hasUp ? "up" : "tangent") +
                                        " direction is parallel to the surface normal at the centre "
                                        "(within " + std::to_string(int(std::lround(opts.minAngleToNormalDeg))) +
                                        " degrees); it gives no direction in the tangent plane");
    }

    // === Frame: image axes (U, V) with U × V = normal, then the rotation
    // The polar frame is (axis a, binormal b = n × a). A tangent gives U = a, V = b; an up gives
    // V = a, U = V × n = −b, so a polar vector (x, y) has image coordinates (−y, x).
    const double rot = opts.rotationDeg * M_PI / 180.0, cr = std::cos(rot), sr = std::sin(rot);
    auto imageCoords = [&](double x, double y) -> std::array<double, 2> {
        const double ix = hasUp ? -y : x, iy = hasUp ? x : y;
        return {cr * ix + sr * iy, -sr * ix + cr * iy};
    };
    const Vec3 u0 = hasUp ? -1.0 * field.binormal : field.axis;
    const Vec3 v0 = hasUp ? field.axis : field.binormal;

    // === Per-node (u, v), interpolated to the vertices (10.3.3)
    const double inv = 1.0 / opts.size;
    std::vector<double> nu(field.uv.size()), nv(field.uv.size());
    for (std::size_t n = 0; n < field.uv.size(); ++n) {
        if (!(field.node[n] < kInf) || !std::isfinite(field.uv[n][0]) || !std::isfinite(field.uv[n][1])) {
            nu[n] = nv[n] = kInf;
            continue;
        }
        const auto ic = imageCoords(field.uv[n][0], field.uv[n][1]);
        nu[n] = 0.5 + inv * ic[0];
        nv[n] = 0.5 + inv * ic[1];
    }
    const std::vector<double> vu = solver.atVertices(nu), vv = solver.atVertices(nv);

    VertexParam out;
    out.center = field.source;
    out.normal = field.normal;
    out.uAxis = cr * u0 + sr * v0;
    out.vAxis = (-sr) * u0 + cr * v0;
    out.uv.resize(vu.size());
    for (std::size_t i = 0; i < vu.size(); ++i) {
        if (std::isfinite(vu[i]) && std::isfinite(vv[i])) {
            out.uv[i] = {vu[i], vv[i]};
            ++out.reachedVertices;
            if (covered(out.uv[i])) ++out.coveredVertices;
        } else {
            out.uv[i] = {kNaN, kNaN};
        }
    }
    return out;
}

ParamDistortion parameterizationDistortion(const io::RawGeometry& geom, const std::vector<std::array<double, 2>>& uv,
                                           const DistortionOptions& opts)
{
    if (uv.size() != geom.vertexCount())
        throw std::invalid_argument("parameterizationDistortion: " + std::to_string(uv.size()) +
                                    " (u, v) for " + std::to_string(geom.vertexCount()) + " vertices");
    if (geom.faceCount() > 0) return summarise(faceSigmas(geom, uv), false);
    return summarise(pointSigmas(geom, uv, opts.pointNeighbours), true);
}

} // namespace quadcrust::geodesy
