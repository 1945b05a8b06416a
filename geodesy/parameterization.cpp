// SPDX-License-Identifier: MPL-2.0
/// @file parameterization.cpp
/// @brief Center-point parameterisation from the crust polar map (thesis 10.4, 10.3.2–10.3.3),
/// boundary-curve and corner-point parameterisations from blended crust distance fields (10.4,
/// paths of 10.3.4), and per-face / per-point distortion measures.
#include "geodesy/parameterization.h"

#include "geodesy/crust_distance.h"
#include "geodesy/crust_path.h"
#include "io/errors.h"
#include "io/raw_geometry.h"
#include "voxel/node_complex.h"

#include <Eigen/Dense>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

/// @brief "x,y,z" with 6 significant digits, for messages.
std::string pointText(const Vec3& p)
{
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.6g,%.6g,%.6g", p[0], p[1], p[2]);
    return buf;
}

std::string numberText(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

constexpr const char* kCurveNames[4] = {"u0", "v0", "u1", "v1"};

double polylineLength(const std::vector<Vec3>& p)
{
    double l = 0;
    for (std::size_t i = 1; i < p.size(); ++i) l += norm(p[i] - p[i - 1]);
    return l;
}

/// @brief Per node, the least-squares gradients of the four fields (3 doubles each; zero where
/// a fit is impossible). Stencil: the 6 neighbours and the 12 reached over two axis steps, at
/// the positions the propagation used. Directions in which the stencil does not spread (across
/// the thin crust) are damped by a small ridge term, so they come out near zero.
std::vector<std::array<Vec3, 4>> nodeGradients(const CrustDistanceSolver& solver,
                                               const std::array<const std::vector<double>*, 4>& fields)
{
    const voxel::NodeComplex& nodes = solver.nodes();
    const std::vector<Vec3>& pos = solver.nodePositions();
    const std::size_t n = nodes.size();
    std::vector<std::array<Vec3, 4>> grad(n);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        std::vector<voxel::NodeComplex::NodeId> stencil;
        stencil.reserve(18);
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const auto id = voxel::NodeComplex::NodeId(i);
            stencil.clear();
            const auto& nb = nodes.neighbors(id);
            for (int d = 0; d < 6; ++d) {
                if (nb[d] == voxel::NodeComplex::kNoNode) continue;
                stencil.push_back(nb[d]);
                // Edge diagonals: one step along a later axis from this neighbour.
                for (int e = 2 * (d / 2 + 1); e < 6; ++e) {
                    const auto m = nodes.neighbor(nb[d], e);
                    if (m != voxel::NodeComplex::kNoNode) stencil.push_back(m);
                }
            }
            for (int f = 0; f < 4; ++f) {
                const std::vector<double>& val = *fields[f];
                grad[i][f] = {0, 0, 0};
                if (!(val[i] < kInf)) continue;
                Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
                Eigen::Vector3d b = Eigen::Vector3d::Zero();
                int used = 0;
                for (const auto s : stencil) {
                    if (!(val[s] < kInf)) continue;
                    const Vec3 d = pos[s] - pos[i];
                    const Eigen::Vector3d e(d[0], d[1], d[2]);
                    m += e * e.transpose();
                    b += (val[s] - val[i]) * e;
                    ++used;
                }
                if (used < 2) continue;
                m += 1e-3 * m.trace() * Eigen::Matrix3d::Identity();
                const Eigen::Vector3d g = m.ldlt().solve(b);
                grad[i][f] = {g[0], g[1], g[2]};
            }
        }
    });
    return grad;
}

/// @brief The point of polyline @p c nearest to @p x.
Vec3 nearestOnPolyline(const std::vector<Vec3>& c, const Vec3& x)
{
    Vec3 best = c.front();
    double bd = kInf;
    for (std::size_t i = 0; i + 1 < c.size(); ++i) {
        const Vec3 e = c[i + 1] - c[i];
        const double ee = dot(e, e);
        const double t = ee > 0 ? std::clamp(dot(x - c[i], e) / ee, 0.0, 1.0) : 0.0;
        const Vec3 p = c[i] + t * e;
        const double d = dot(x - p, x - p);
        if (d < bd) bd = d, best = p;
    }
    return best;
}

/// @brief @p c with extra points so that no segment is longer than @p spacing.
std::vector<Vec3> densified(const std::vector<Vec3>& c, double spacing)
{
    std::vector<Vec3> out{c.front()};
    for (std::size_t i = 1; i < c.size(); ++i) {
        const int n = std::max(1, int(std::ceil(norm(c[i] - c[i - 1]) / spacing)));
        for (int k = 1; k <= n; ++k) out.push_back(c[i - 1] + (double(k) / n) * (c[i] - c[i - 1]));
    }
    return out;
}

} // namespace

QuadParam boundaryCurveParam(const CrustDistanceSolver& solver, const std::array<std::vector<Vec3>, 4>& curvesIn,
                             const io::RawGeometry& geom, const QuadParamOptions& opts)
{
    const std::string& file = geom.sourcePath;
    const double lambda = solver.nodes().grid().voxelSize;

    // === Validate the curves and orient them along the loop P3 → P0 → P1 → P2 → P3
    for (int k = 0; k < 4; ++k) {
        if (curvesIn[k].size() < 2)
            throw InputError(file, std::string("boundary curve ") + kCurveNames[k] + " has " +
                                       std::to_string(curvesIn[k].size()) + " points (at least 2 needed)");
        for (const auto& p : curvesIn[k])
            if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
                throw InputError(file, std::string("boundary curve ") + kCurveNames[k] + " has a non-finite point");
    }
    // Corner k joins curve k and curve k + 1 (u0|v0 = P0, v0|u1 = P1, u1|v1 = P2, v1|u0 = P3):
    // per corner, the closest pair of ends.
    std::array<std::array<int, 2>, 4> endAt{}; // endAt[k] = {end of curve k, end of curve k+1}
    QuadParam out;
    for (int k = 0; k < 4; ++k) {
        const auto& a = curvesIn[k];
        const auto& b = curvesIn[(k + 1) % 4];
        double best = kInf;
        for (int ea = 0; ea < 2; ++ea)
            for (int eb = 0; eb < 2; ++eb) {
                const double d = norm((ea ? a.back() : a.front()) - (eb ? b.back() : b.front()));
                if (d < best) best = d, endAt[k] = {ea, eb};
            }
        if (!(best <= opts.cornerGapVoxels * lambda))
            throw InputError(file, std::string("boundary curves ") + kCurveNames[k] + " and " +
                                       kCurveNames[(k + 1) % 4] + " do not meet: their nearest ends are " +
                                       numberText(best) + " apart (more than " + numberText(opts.cornerGapVoxels) +
                                       " voxels, " + numberText(opts.cornerGapVoxels * lambda) + ")");
        const Vec3 pa = endAt[k][0] ? a.back() : a.front(), pb = endAt[k][1] ? b.back() : b.front();
        out.corners[k] = 0.5 * (pa + pb);
    }
    for (int k = 0; k < 4; ++k) {
        // Curve k ends at corner k (endAt[k][0]) and starts at corner k − 1 (endAt[k−1][1]).
        const int toEnd = endAt[k][0], fromEnd = endAt[(k + 3) % 4][1];
        if (toEnd == fromEnd)
            throw InputError(file, std::string("boundary curve ") + kCurveNames[k] +
                                       " meets both neighbouring curves with the same end (the four curves "
                                       "must form a closed loop u0, v0, u1, v1)");
        std::vector<Vec3> c = curvesIn[k];
        if (toEnd == 0) std::reverse(c.begin(), c.end());
        out.curveLength[k] = polylineLength(c);
        if (norm(c.back() - c.front()) < opts.minSideVoxels * lambda && out.curveLength[k] < opts.minSideVoxels * lambda)
            throw InputError(file, std::string("boundary curve ") + kCurveNames[k] + " is " +
                                       numberText(out.curveLength[k]) + " long (under " +
                                       numberText(opts.minSideVoxels) + " voxels): its corners coincide");
        // Curve order u0, v0, u1, v1 = the loop sides P3P0, P0P1, P1P2, P2P3.
        out.curves[k] = std::move(c);
    }

    // === The four distance fields (one solver)
    std::array<CrustDistanceField, 4> field;
    for (int k = 0; k < 4; ++k) {
        CrustSources src;
        src.polylines.push_back(out.curves[k]);
        try {
            field[k] = solver.solve(src);
        } catch (const InputError& e) {
            throw InputError(e.file(), std::string("boundary curve ") + kCurveNames[k] + ": " + e.detail());
        }
    }
    // Opposite curves: each field reaches the other curve and the two do not touch.
    for (int k = 0; k < 4; ++k) {
        const int opp = (k + 2) % 4;
        // Sampled densely: a straight path keeps its two end points only.
        const std::vector<double> d = solver.interpolate(field[k].node, densified(out.curves[opp], 0.5 * lambda));
        double lo = kInf;
        bool reached = false;
        for (double x : d)
            if (x < kInf) lo = std::min(lo, x), reached = true;
        if (!reached)
            throw InputError(file, std::string("boundary curve ") + kCurveNames[opp] + " is not reached from " +
                                       kCurveNames[k] + " (another crust component; try --close-gaps)");
        if (k < 2 && lo < std::max(1.0, 0.5 * opts.minSideVoxels) * lambda)
            throw InputError(file, std::string("opposite boundary curves ") + kCurveNames[k] + " and " +
                                       kCurveNames[opp] + " touch (" + numberText(lo) +
                                       " apart): the curves span no quadrilateral (corners out of order?)");
    }

    // === Blend at the nodes; outside the quadrilateral, undo the fold (file comment)
    const auto grad = nodeGradients(solver, {&field[0].node, &field[1].node, &field[2].node, &field[3].node});
    const std::size_t n = solver.nodes().size();
    std::vector<double> nu(n, kInf), nv(n, kInf), rawU(n, kInf), rawV(n, kInf);
    const double kink = opts.kinkVoxels * lambda;
    const std::vector<Vec3>& pos = solver.nodePositions();
    std::vector<std::uint8_t> inside(n, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            double t[2];
            bool between[2];
            bool ok = true;
            for (int pair = 0; pair < 2; ++pair) {
                // Pair 0: u0 (curve 0) and u1 (curve 2); pair 1: v0 (curve 1) and v1 (curve 3).
                const int c0 = pair, c1 = pair + 2;
                const double d0 = field[c0].node[i], d1 = field[c1].node[i];
                if (!(d0 < kInf) || !(d1 < kInf) || !(d0 + d1 > 0)) {
                    ok = false;
                    break;
                }
                t[pair] = d0 / (d0 + d1);
                const Vec3 &g0 = grad[i][c0], &g1 = grad[i][c1];
                if (d0 < kink || d1 < kink) {
                    // Kink zone of the nearer curve c: beyond it when the step from its nearest
                    // point goes on along the other field's gradient (away from the other curve).
                    const bool near0 = d0 <= d1;
                    const Vec3& g = near0 ? g1 : g0;
                    const Vec3 foot = nearestOnPolyline(out.curves[near0 ? c0 : c1], pos[i]);
                    between[pair] = !(norm(g) > 0.3) || dot(pos[i] - foot, g) <= 0;
                } else {
                    // Both fields must have a gradient: cut loci (ridges, e.g. far behind a
                    // sphere's quadrilateral) have none and are not between the curves.
                    between[pair] = norm(g0) > 0.5 && norm(g1) > 0.5 && dot(g0, g1) < 0;
                }
                if (!between[pair]) t[pair] = d0 < d1 ? -t[pair] : 2 - t[pair];
            }
            if (!ok) continue;
            const double d0 = field[0].node[i], d1 = field[1].node[i];
            rawU[i] = d0 / (d0 + field[2].node[i]);
            rawV[i] = d1 / (d1 + field[3].node[i]);
            nu[i] = t[0];
            nv[i] = t[1];
            inside[i] = between[0] && between[1];
        }
    });
    // Inside must also mean connected to the quadrilateral: on closed surfaces the local rule
    // also holds in a mirrored region behind the cut loci (e.g. around the antipode of a
    // sphere's quadrilateral). Flood from the inside nodes next to the curves through inside
    // nodes; whatever is not reached is outside (unfolded in u).
    {
        const voxel::NodeComplex& nodes = solver.nodes();
        std::vector<std::uint8_t> seen(n, 0);
        std::vector<voxel::NodeComplex::NodeId> stack;
        for (std::size_t i = 0; i < n; ++i)
            if (inside[i] && std::min({field[0].node[i], field[1].node[i], field[2].node[i], field[3].node[i]}) < kink) {
                seen[i] = 1;
                stack.push_back(voxel::NodeComplex::NodeId(i));
            }
        while (!stack.empty()) {
            const auto m = stack.back();
            stack.pop_back();
            for (const auto nb : nodes.neighbors(m))
                if (nb != voxel::NodeComplex::kNoNode && inside[nb] && !seen[nb]) {
                    seen[nb] = 1;
                    stack.push_back(nb);
                }
        }
        for (std::size_t i = 0; i < n; ++i)
            if (inside[i] && !seen[i]) {
                inside[i] = 0;
                nu[i] = field[0].node[i] < field[2].node[i] ? -nu[i] : 2 - nu[i];
            }
        // Holes: outside nodes enclosed by the inside (where strong curvature, a bump or a
        // thin feature spoils the gradients) are inside. The exterior is what connects, through
        // outside nodes, to nodes farther from all four curves than the longest curve (no
        // inside node is); without such nodes the quadrilateral fills its component and
        // nothing is changed.
        const double far = *std::max_element(out.curveLength.begin(), out.curveLength.end());
        std::fill(seen.begin(), seen.end(), 0);
        for (std::size_t i = 0; i < n; ++i)
            if (!inside[i] && rawU[i] < kInf &&
                std::min({field[0].node[i], field[1].node[i], field[2].node[i], field[3].node[i]}) > far) {
                seen[i] = 1;
                stack.push_back(voxel::NodeComplex::NodeId(i));
            }
        if (!stack.empty()) {
            while (!stack.empty()) {
                const auto m = stack.back();
                stack.pop_back();
                for (const auto nb : nodes.neighbors(m))
                    if (nb != voxel::NodeComplex::kNoNode && !inside[nb] && !seen[nb] && rawU[nb] < kInf) {
                        seen[nb] = 1;
                        stack.push_back(nb);
                    }
            }
            for (std::size_t i = 0; i < n; ++i)
                if (!inside[i] && !seen[i] && rawU[i] < kInf) {
                    inside[i] = 1;
                    nu[i] = rawU[i];
                    nv[i] = rawV[i];
                }
        }
    }
    for (std::size_t i = 0; i < n; ++i) {
        if (nu[i] < kInf) ++out.reachedNodes;
        out.insideNodes += inside[i];
    }
    const std::vector<double> vu = solver.atVertices(nu), vv = solver.atVertices(nv);

    // === Result and frame
    VertexParam& p = out.param;
    p.uv.resize(vu.size());
    for (std::size_t i = 0; i < vu.size(); ++i) {
        if (std::isfinite(vu[i]) && std::isfinite(vv[i])) {
            p.uv[i] = {vu[i], vv[i]};
            ++p.reachedVertices;
            if (covered(p.uv[i])) ++p.coveredVertices;
        } else {
            p.uv[i] = {kNaN, kNaN};
        }
    }
    const auto& P = out.corners;
    p.center = 0.25 * (P[0] + P[1] + P[2] + P[3]);
    p.normal = normalized(cross(P[2] - P[0], P[3] - P[1]));
    p.uAxis = normalized((P[1] - P[0]) + (P[2] - P[3]));
    p.vAxis = normalized((P[3] - P[0]) + (P[2] - P[1]));
    return out;
}

QuadParam cornerPointParam(const CrustDistanceSolver& solver, const std::array<Vec3, 4>& corners,
                           const io::RawGeometry& geom, const voxel::Crust& crust, const QuadParamOptions& opts)
{
    const std::string& file = geom.sourcePath;
    const double lambda = solver.nodes().grid().voxelSize;
    auto cornerName = [&](int k) { return "corner " + std::to_string(k + 1) + " (" + pointText(corners[k]) + ")"; };
    for (int k = 0; k < 4; ++k)
        if (!std::isfinite(corners[k][0]) || !std::isfinite(corners[k][1]) || !std::isfinite(corners[k][2]))
            throw InputError(file, "corner " + std::to_string(k + 1) + " is not a finite point");

    // === One field per corner; its snapped position is the start of its path
    std::array<CrustDistanceField, 4> field;
    for (int k = 0; k < 4; ++k) {
        CrustSources src;
        src.points.push_back(corners[k]);
        try {
            field[k] = solver.solve(src);
        } catch (const InputError& e) {
            throw InputError(e.file(), cornerName(k) + ": " + e.detail());
        }
    }

    // === Do the corners span a quadrilateral? The geodesic distance of corners i and j is
    // min over nodes of d_i + d_j (attained along the geodesic), which needs no snapping.
    double dist[4][4] = {};
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            double best = kInf;
            const auto &fi = field[i].node, &fj = field[j].node;
            for (std::size_t m = 0; m < fi.size(); ++m) best = std::min(best, fi[m] + fj[m]);
            dist[i][j] = dist[j][i] = best;
        }
    for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) {
            const double d = dist[i][j];
            if (!(d < kInf))
                throw InputError(file, cornerName(j) + " is not reached from " + cornerName(i) +
                                           " (another crust component; try --close-gaps)");
            if (d < opts.minSideVoxels * lambda)
                throw InputError(file, "corners " + std::to_string(i + 1) + " and " + std::to_string(j + 1) +
                                           " coincide (geodesic distance " + numberText(d) + ", under " +
                                           numberText(opts.minSideVoxels) + " voxels)");
        }
    auto geo = [&](int i, int j) { return dist[i][j]; };
    for (int k = 0; k < 4; ++k) {
        const int a = (k + 3) % 4, c = (k + 1) % 4;
        const double sides = geo(a, k) + geo(k, c);
        const double detour = sides - geo(a, c);
        if (detour < 2 * lambda + opts.minCornerDetour * sides)
            throw InputError(file, cornerName(k) + " lies on the geodesic between corners " + std::to_string(a + 1) +
                                       " and " + std::to_string(c + 1) + " (detour " + numberText(detour) +
                                       "): the four corners span no quadrilateral");
    }

    // === Geodesic sides P0P1, P1P2, P2P3, P3P0 → curves v0, u1, v1, u0
    std::array<std::vector<Vec3>, 4> curves;
    bool bridged = false;
    for (int k = 0; k < 4; ++k) {
        const int next = (k + 1) % 4;
        CrustPath path;
        try {
            path = tracePath(solver, field[k], corners[k], corners[next], geom, crust, opts.path);
        } catch (const InputError& e) {
            throw InputError(e.file(), cornerName(next) + ": " + e.detail());
        }
        if (!path.reached)
            throw InputError(file, "no geodesic from " + cornerName(k) + " to " + cornerName(next) + ": " +
                                       path.message);
        bridged = bridged || path.bridged;
        curves[next] = std::move(path.points); // side P_k P_{k+1} is curve k + 1 (mod 4)
    }
    QuadParam out = boundaryCurveParam(solver, curves, geom, opts);
    out.bridged = bridged;
    return out;
}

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
