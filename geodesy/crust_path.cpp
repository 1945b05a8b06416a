// SPDX-License-Identifier: MPL-2.0
/// @file crust_path.cpp
/// @brief Geodesic paths by gradient descent on a crust distance field (thesis 10.3.4), with
/// projection onto the input and a least-squares gradient over the projected node positions.
#include "geodesy/crust_path.h"

#include "geodesy/crust_distance.h"
#include "geodesy/detail/closest_point.h"
#include "io/errors.h"
#include "io/raw_geometry.h"
#include "voxel/crust.h"
#include "voxel/node_complex.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace quadcrust::geodesy {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
using NodeId = voxel::NodeComplex::NodeId;
using voxel::CellCoord;

std::string pointText(const Vec3& p)
{
    std::ostringstream s;
    s << p[0] << ',' << p[1] << ',' << p[2];
    return s.str();
}

bool isFinite(const Vec3& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b)
{
    return norm(p - detail::closestOnSegment(p, a, b));
}

/// @brief A node value at its position, and the position's distance to the fit point.
struct Sample {
    Vec3 p;
    double d, r;
};

/// @brief A local linear model of the field: value and gradient at a point.
struct LocalField {
    bool ok = false;
    double value = kInf;
    Vec3 gradient{0, 0, 0};
};

/// @brief One descent: the field, the crust and the geometry it is traced on.
class PathTracer {
public:
    PathTracer(const CrustDistanceSolver& solver, const CrustDistanceField& field, const io::RawGeometry& geom,
               const voxel::Crust& crust, const CrustPathOptions& opts)
        : mSolver(solver), mNodes(solver.nodes()), mPos(solver.nodePositions()), mValue(field.node), mGeom(geom),
          mCrust(crust), mOpts(opts), mGrid(solver.nodes().grid()), mH(solver.nodes().grid().voxelSize),
          mPointSet(geom.faceCount() == 0)
    {
        if (mValue.size() != mNodes.size())
            throw InputError(geom.sourcePath, "path: the distance field has " + std::to_string(mValue.size()) +
                                                  " node values, the crust " + std::to_string(mNodes.size()) +
                                                  " nodes");
    }

    double voxel() const { return mH; }

    /// @brief Grid coordinates of @p x (cell units from the grid origin); false if unusable.
    bool gridCoords(const Vec3& x, double g[3]) const
    {
        for (int a = 0; a < 3; ++a) {
            g[a] = (x[a] - mGrid.origin[a]) / mH;
            if (!std::isfinite(g[a]) || std::abs(g[a]) > 1e9) return false;
        }
        return true;
    }
    CellCoord cellOf(const Vec3& x) const
    {
        double g[3];
        if (!gridCoords(x, g)) return {std::numeric_limits<std::int32_t>::min(), 0, 0};
        return {std::int32_t(std::floor(g[0])), std::int32_t(std::floor(g[1])), std::int32_t(std::floor(g[2]))};
    }
    voxel::CellState stateAt(const Vec3& x) const
    {
        const CellCoord c = cellOf(x);
        if (c[0] == std::numeric_limits<std::int32_t>::min()) return voxel::CellState::Empty;
        return mCrust.state(c);
    }

    /// @brief Field value and gradient at @p x by the chosen estimate.
    LocalField estimate(const Vec3& x) const
    {
        if (mOpts.gradient == PathGradient::Trilinear) {
            const LocalField t = trilinear(x);
            if (t.ok) return t;
        }
        return leastSquares(x);
    }

    /// @brief Trilinear interpolation of the node values in the cell of @p x (10.3.3), as
    /// CrustDistanceSolver::interpolate().
    double interpolated(const Vec3& x) const { return mSolver.interpolate(mValue, {x})[0]; }

    bool anyFiniteNode(const Vec3& x) const
    {
        for (NodeId n : mNodes.cellNodes(cellOf(x)))
            if (n != voxel::NodeComplex::kNoNode && mValue[n] < kInf) return true;
        return false;
    }

    /// @brief Moves @p x into the crust and onto the input; false if no crust cell is near.
    bool place(Vec3& x, bool& projected) const
    {
        projected = false;
        if (!intoCrust(x, 1)) return false;
        if (mOpts.project) projected = projectOntoInput(x);
        return true;
    }

    /// @brief The point the path uses for a user-given @p p (source or target).
    /// @throw InputError if @p p is not finite or farther than the snap radius from the crust.
    Vec3 snap(const Vec3& p, const std::string& what) const
    {
        const std::string& file = mGeom.sourcePath;
        double g[3];
        if (!isFinite(p) || !gridCoords(p, g))
            throw InputError(file, what + " " + pointText(p) + " is not a finite point inside the grid");
        Vec3 x = p;
        if (!mCrust.contains(cellOf(p))) {
            // As the solver snaps a point source: the nearest crust cell centre within the radius.
            const CellCoord c0 = cellOf(p);
            const int r = int(std::ceil(mOpts.snapRadiusVoxels));
            double best = kInf;
            CellCoord bestCell{};
            for (int dz = -r; dz <= r; ++dz)
                for (int dy = -r; dy <= r; ++dy)
                    for (int dx = -r; dx <= r; ++dx) {
                        const CellCoord c{c0[0] + dx, c0[1] + dy, c0[2] + dz};
                        if (!mCrust.contains(c)) continue;
                        const double d = norm(mGrid.center(c) - p);
                        if (d < best) best = d, bestCell = c;
                    }
            if (!(best <= mOpts.snapRadiusVoxels * mH)) {
                std::ostringstream s;
                s << what << ' ' << pointText(p) << " is farther than " << mOpts.snapRadiusVoxels
                  << " voxels from the crust";
                throw InputError(file, s.str());
            }
            x = clampIntoCell(p, bestCell);
        }
        if (mOpts.project) projectOntoInput(x);
        return x;
    }

    /// @brief The reached node nearest to @p x among the corners of the 3³ cells around the
    /// cell of @p x, or kNoNode.
    NodeId nearestNode(const Vec3& x) const
    {
        const CellCoord c = cellOf(x);
        NodeId best = voxel::NodeComplex::kNoNode;
        double bestD = kInf;
        for (int k = -1; k <= 2; ++k)
            for (int j = -1; j <= 2; ++j)
                for (int i = -1; i <= 2; ++i) {
                    const NodeId n = mNodes.nodeAtCorner({c[0] + i, c[1] + j, c[2] + k});
                    if (n == voxel::NodeComplex::kNoNode || !(mValue[n] < kInf)) continue;
                    const double d = norm(mPos[n] - x);
                    if (d < bestD) bestD = d, best = n;
                }
        return best;
    }
    /// @brief The next node of a hop down from node @p n: its lowest 6-neighbour if that
    /// comes before @p n in (value, node id) order, else the lowest such node within three
    /// cells, else kNoNode. Usually a neighbour qualifies (the one @p n was finalised from).
    /// Near thin parts the circular update can give a node a value below all its neighbours'
    /// (the virtual source is seen through the part); the wider search leaves such a pit.
    NodeId lowerNeighbour(NodeId n) const
    {
        auto before = [&](NodeId m, NodeId ref) {
            return mValue[m] < mValue[ref] || (mValue[m] == mValue[ref] && m < ref);
        };
        NodeId best = n;
        for (NodeId m : mNodes.neighbors(n))
            if (m != voxel::NodeComplex::kNoNode && mValue[m] < kInf && before(m, best)) best = m;
        if (best != n) return best;
        const CellCoord c = mNodes.corner(n);
        for (int k = -3; k <= 3; ++k)
            for (int j = -3; j <= 3; ++j)
                for (int i = -3; i <= 3; ++i) {
                    const NodeId m = mNodes.nodeAtCorner({c[0] + i, c[1] + j, c[2] + k});
                    if (m != voxel::NodeComplex::kNoNode && mValue[m] < kInf && before(m, best)) best = m;
                }
        return best == n ? voxel::NodeComplex::kNoNode : best;
    }
    const Vec3& nodePosition(NodeId n) const { return mPos[n]; }
    double value(NodeId n) const { return mValue[n]; }

    /// @brief Path shortening: @p iterations Jacobi sweeps moving every inner point halfway to
    /// the midpoint of its neighbours, then back into the crust and onto the input. A geodesic
    /// on the input is a fixed point (its curvature is normal to the surface and the projection
    /// undoes the move); the wiggles a noisy field leaves are not.
    void relax(std::vector<Vec3>& pts, int iterations) const
    {
        std::vector<Vec3> next = pts;
        for (int it = 0; it < iterations; ++it) {
            for (std::size_t i = 1; i + 1 < pts.size(); ++i) {
                Vec3 q = 0.5 * pts[i] + 0.25 * (pts[i - 1] + pts[i + 1]);
                bool onInput = false;
                if (!place(q, onInput)) q = pts[i];
                next[i] = q;
            }
            pts.swap(next);
        }
    }

private:
    Vec3 clampIntoCell(const Vec3& p, const CellCoord& c) const
    {
        const Vec3 lo = mGrid.corner(c);
        const double eps = 1e-6 * mH;
        Vec3 q;
        for (int a = 0; a < 3; ++a) q[a] = std::clamp(p[a], lo[a] + eps, lo[a] + mH - eps);
        return q;
    }

    /// @brief Keeps @p x in the crust: a point outside moves to the nearest point of a crust
    /// cell within @p radius cells (scan order breaks ties).
    bool intoCrust(Vec3& x, int radius) const
    {
        const CellCoord c0 = cellOf(x);
        if (c0[0] == std::numeric_limits<std::int32_t>::min()) return false;
        if (mCrust.contains(c0)) return true;
        double best = kInf;
        Vec3 bestPoint{};
        for (int dz = -radius; dz <= radius; ++dz)
            for (int dy = -radius; dy <= radius; ++dy)
                for (int dx = -radius; dx <= radius; ++dx) {
                    const CellCoord c{c0[0] + dx, c0[1] + dy, c0[2] + dz};
                    if (!mCrust.contains(c)) continue;
                    const Vec3 q = clampIntoCell(x, c);
                    const double d = norm(q - x);
                    if (d < best) best = d, bestPoint = q;
                }
        if (!(best < kInf)) return false;
        x = bestPoint;
        return true;
    }

    /// @brief Projects @p x onto the input recorded in its cell (see file comment).
    bool projectOntoInput(Vec3& x) const
    {
        const std::int64_t si = mCrust.solidIndex(cellOf(x));
        if (si < 0) return false; // bridge cells keep the path in the sheet
        return mPointSet ? projectOntoPoints(x) : projectOntoFaces(x, std::size_t(si));
    }

    bool projectOntoFaces(Vec3& x, std::size_t solid) const
    {
        if (!mCrust.hasFaceRecords()) return false;
        const auto faces = mCrust.facesInCell(solid);
        const auto& P = mGeom.positions;
        struct Foot {
            Vec3 q, n;
            double d;
        };
        Foot feet[64];
        int nf = 0;
        double bestD = kInf;
        Vec3 bestQ{};
        for (std::uint32_t f : faces) {
            const std::uint32_t deg = mGeom.faceDegree(f);
            if (deg < 3) continue; // points and segments are no surface to project onto
            const std::uint32_t* v = mGeom.faceBegin(f);
            for (std::uint32_t k = 1; k + 1 < deg; ++k) {
                const Vec3 &a = P[v[0]], &b = P[v[k]], &c = P[v[k + 1]];
                const Vec3 q = detail::closestOnTriangle(x, a, b, c);
                const double d = norm(q - x);
                if (d < bestD) bestD = d, bestQ = q;
                // Keep the feet near the minimum for the normality test below.
                if (d <= bestD + 1e-6 * mH) {
                    const Vec3 n = normalized(cross(b - a, c - a));
                    if (nf < 64) feet[nf++] = {q, n, d};
                    else {
                        // Replace the farthest stored foot.
                        int far = 0;
                        for (int i = 1; i < nf; ++i)
                            if (feet[i].d > feet[far].d) far = i;
                        if (feet[far].d > d) feet[far] = {q, n, d};
                    }
                }
            }
        }
        if (!(bestD < kInf)) return false;
        if (bestD <= 1e-9 * mH) {
            x = bestQ;
            return true;
        }
        // An orthogonal foot: the offset is within 60° of the normal of a face attaining the
        // minimum. Past a boundary edge (a hole's rim) it is tangential: where the hole is
        // bridged the point stays off the rim and goes on into the bridge sheet; where it is
        // not, back onto the rim (the path would otherwise cut the hole's corners).
        const Vec3 off = x - bestQ;
        bool orthogonal = false;
        for (int i = 0; i < nf && !orthogonal; ++i)
            orthogonal = feet[i].d <= bestD + 1e-6 * mH && std::abs(dot(feet[i].n, off)) >= 0.5 * bestD;
        if (!orthogonal && bridgeNear(cellOf(x))) return false;
        x = bestQ;
        return true;
    }

    /// @brief True if a cell within one cell (26-neighbourhood) of @p c is a bridge cell.
    bool bridgeNear(const CellCoord& c) const
    {
        if (mCrust.bridgeCount() == 0) return false;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    if (mCrust.state({c[0] + dx, c[1] + dy, c[2] + dz}) == voxel::CellState::Bridge) return true;
        return false;
    }

    bool projectOntoPoints(Vec3& x) const
    {
        if (!mCrust.hasVertexRecords()) return false;
        const CellCoord c = cellOf(x);
        Eigen::Vector3d cen = Eigen::Vector3d::Zero();
        std::vector<Eigen::Vector3d> pts;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const std::int64_t si = mCrust.solidIndex({c[0] + dx, c[1] + dy, c[2] + dz});
                    if (si < 0) continue;
                    for (std::uint32_t v : mCrust.verticesInCell(std::size_t(si))) {
                        if (pts.size() >= 1024) break; // dense clouds: a deterministic subset
                        const auto& p = mGeom.positions[v];
                        pts.emplace_back(p[0], p[1], p[2]);
                        cen += pts.back();
                    }
                }
        if (pts.size() < 5) return false;
        cen /= double(pts.size());
        Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
        for (const auto& p : pts) C += (p - cen) * (p - cen).transpose();
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
        const Eigen::Vector3d ev = es.eigenvalues();
        if (!(ev[0] <= 0.05 * ev[1])) return false; // not a plane
        const Eigen::Vector3d n = es.eigenvectors().col(0);
        const Eigen::Vector3d xe(x[0], x[1], x[2]);
        const double off = n.dot(xe - cen);
        if (std::abs(off) > mH) return false;
        const Eigen::Vector3d q = xe - off * n;
        x = {q[0], q[1], q[2]};
        return true;
    }

    /// @brief Weighted least-squares linear fit over the node positions near @p x.
    LocalField leastSquares(const Vec3& x) const
    {
        LocalField out;
        double g[3];
        if (!gridCoords(x, g)) return out;
        const double R = mOpts.fitRadiusVoxels * mH;
        // Node positions lie within √3 λ of their lattice corner (projection stays in the
        // node's incident cells), so corners within R/λ + 2 cells cover every node within R.
        const int span = int(std::ceil(mOpts.fitRadiusVoxels)) + 2;
        CellCoord lo, hi;
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::int32_t(std::floor(g[a])) - span + 1;
            hi[a] = std::int32_t(std::floor(g[a])) + span;
        }
        std::vector<Sample>& s = mSamples;
        s.clear();
        for (std::int32_t k = lo[2]; k <= hi[2]; ++k)
            for (std::int32_t j = lo[1]; j <= hi[1]; ++j)
                for (std::int32_t i = lo[0]; i <= hi[0]; ++i) {
                    const NodeId n = mNodes.nodeAtCorner({i, j, k});
                    if (n == voxel::NodeComplex::kNoNode || !(mValue[n] < kInf)) continue;
                    const double r = norm(mPos[n] - x);
                    if (r < R) s.push_back({mPos[n], mValue[n], r});
                }
        if (s.size() < 4) return out;
        // Another sheet of a thin part: values that differ from the nearest node's by more
        // than a 1-Lipschitz field allows (with slack for the discretisation).
        const Sample ref = *std::min_element(s.begin(), s.end(), [](const Sample& a, const Sample& b) { return a.r < b.r; });
        double W = 0, dm = 0;
        Eigen::Vector3d pm = Eigen::Vector3d::Zero();
        std::size_t used = 0;
        for (Sample& e : s) {
            if (std::abs(e.d - ref.d) > 1.1 * norm(e.p - ref.p) + 0.5 * mH) {
                e.r = kInf;
                continue;
            }
            const double t = 1 - (e.r * e.r) / (R * R);
            const double w = t * t;
            W += w;
            dm += w * e.d;
            pm += w * Eigen::Vector3d(e.p[0], e.p[1], e.p[2]);
            ++used;
        }
        if (used < 4 || !(W > 0)) return out;
        dm /= W;
        pm /= W;
        Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
        Eigen::Vector3d b = Eigen::Vector3d::Zero();
        for (const Sample& e : s) {
            if (!(e.r < kInf)) continue;
            const double t = 1 - (e.r * e.r) / (R * R);
            const double w = t * t;
            const Eigen::Vector3d q = Eigen::Vector3d(e.p[0], e.p[1], e.p[2]) - pm;
            C += w * q * q.transpose();
            b += w * (e.d - dm) * q;
        }
        // Pseudo-inverse: directions in which the nodes do not spread (the normal of a sheet
        // of projected nodes) carry no information about the field.
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
        const Eigen::Vector3d ev = es.eigenvalues();
        if (!(ev[2] > 0)) return out;
        Eigen::Vector3d grad = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3; ++k)
            if (ev[k] > 1e-2 * ev[2]) {
                const Eigen::Vector3d e = es.eigenvectors().col(k);
                grad += (e.dot(b) / ev[k]) * e;
            }
        out.ok = true;
        out.gradient = {grad[0], grad[1], grad[2]};
        out.value = dm + grad.dot(Eigen::Vector3d(x[0], x[1], x[2]) - pm);
        return out;
    }

    /// @brief Value and gradient of the trilinear interpolant in the cell of @p x (lattice
    /// corners); not ok if a corner has no finite value.
    LocalField trilinear(const Vec3& x) const
    {
        LocalField out;
        double g[3];
        if (!gridCoords(x, g)) return out;
        CellCoord c;
        for (int a = 0; a < 3; ++a) {
            c[a] = std::int32_t(std::floor(g[a]));
            g[a] -= c[a];
        }
        const auto st = mNodes.cellNodes(c);
        double v[8];
        for (int b = 0; b < 8; ++b) {
            if (st[b] == voxel::NodeComplex::kNoNode || !(mValue[st[b]] < kInf)) return out;
            v[b] = mValue[st[b]];
        }
        double val = 0;
        Vec3 grad{0, 0, 0};
        for (int b = 0; b < 8; ++b) {
            const double wx = b & 1 ? g[0] : 1 - g[0], wy = b & 2 ? g[1] : 1 - g[1], wz = b & 4 ? g[2] : 1 - g[2];
            const double sx = b & 1 ? 1 : -1, sy = b & 2 ? 1 : -1, sz = b & 4 ? 1 : -1;
            val += wx * wy * wz * v[b];
            grad[0] += sx * wy * wz * v[b] / mH;
            grad[1] += wx * sy * wz * v[b] / mH;
            grad[2] += wx * wy * sz * v[b] / mH;
        }
        out.ok = true;
        out.value = val;
        out.gradient = grad;
        return out;
    }

    const CrustDistanceSolver& mSolver;
    const voxel::NodeComplex& mNodes;
    const std::vector<Vec3>& mPos;
    const std::vector<double>& mValue;
    const io::RawGeometry& mGeom;
    const voxel::Crust& mCrust;
    CrustPathOptions mOpts;
    voxel::GridSpec mGrid;
    double mH;
    bool mPointSet;
    mutable std::vector<Sample> mSamples; ///< scratch of leastSquares() (one tracer per thread)
};

/// @brief The polyline @p pts with points every @p spacing of arc length (ends kept).
std::vector<Vec3> resample(const std::vector<Vec3>& pts, double spacing)
{
    double total = 0;
    for (std::size_t i = 1; i < pts.size(); ++i) total += norm(pts[i] - pts[i - 1]);
    const std::size_t pieces = std::max<std::size_t>(1, std::size_t(std::ceil(total / spacing)));
    const double each = total / double(pieces);
    std::vector<Vec3> out{pts.front()};
    std::size_t i = 1;
    double before = 0; // arc length at pts[i - 1]
    for (std::size_t k = 1; k < pieces; ++k) {
        const double at = double(k) * each;
        while (i + 1 < pts.size() && before + norm(pts[i] - pts[i - 1]) < at) before += norm(pts[i] - pts[i - 1]), ++i;
        const double len = norm(pts[i] - pts[i - 1]);
        const double t = len > 0 ? std::clamp((at - before) / len, 0.0, 1.0) : 0.0;
        out.push_back(pts[i - 1] + t * (pts[i] - pts[i - 1]));
    }
    out.push_back(pts.back());
    return out;
}

/// @brief Drops points within @p tol of the chord between their kept neighbours (each chord
/// spans at most 64 points, so the cost stays linear).
std::vector<Vec3> simplify(const std::vector<Vec3>& pts, double tol)
{
    if (!(tol > 0) || pts.size() < 3) return pts;
    std::vector<Vec3> kept{pts.front()};
    std::size_t a = 0;
    const std::size_t n = pts.size();
    while (a + 1 < n) {
        std::size_t e = a + 1;
        while (e + 1 < n && e + 1 - a <= 64) {
            bool ok = true;
            for (std::size_t k = a + 1; k <= e && ok; ++k) ok = distanceToSegment(pts[k], pts[a], pts[e + 1]) <= tol;
            if (!ok) break;
            ++e;
        }
        kept.push_back(pts[e]);
        a = e;
    }
    return kept;
}

} // namespace

CrustPath tracePath(const CrustDistanceSolver& solver, const CrustDistanceField& fieldOfSource,
                    const Vec3& source, const Vec3& target, const io::RawGeometry& geom,
                    const voxel::Crust& crust, const CrustPathOptions& opts)
{
    if (!(opts.stepVoxels > 0) || !(opts.fitRadiusVoxels > 0) || !(opts.stopVoxels > 0) ||
        !(opts.snapRadiusVoxels >= 0) || opts.stallSteps < 1 || opts.relaxIterations < 0)
        throw std::invalid_argument("tracePath: step, fit radius and stop must be > 0, snap radius >= 0, "
                                    "stall steps >= 1, relax iterations >= 0");
    const PathTracer tr(solver, fieldOfSource, geom, crust, opts);
    const double h = tr.voxel();
    const double step = opts.stepVoxels * h, stop = opts.stopVoxels * h;
    CrustPath out;

    // === End points: in the crust, on the input, and reached by the field
    const Vec3 s = tr.snap(source, "source");
    Vec3 x = tr.snap(target, "target");
    if (!tr.anyFiniteNode(x))
        throw InputError(geom.sourcePath, "target " + pointText(target) +
                                              " is not connected to the source through the crust (another "
                                              "component); --close-gaps W bridges gaps up to W");
    out.targetDistance = tr.interpolated(x);

    // === Descent
    std::vector<Vec3> pts{x};
    std::vector<std::uint8_t> projected{0};
    double best = kInf;
    int sinceBest = 0;
    const double maxSteps = 20.0 * out.targetDistance / step + 10000.0;
    double v = kInf;
    constexpr int kHops = 4;
    int hopsLeft = 0; // node hops left in the fallback descent
    NodeId hopNode = voxel::NodeComplex::kNoNode;
    while (true) {
        const LocalField f = tr.estimate(x);
        v = f.ok ? f.value : tr.interpolated(x);
        if (v <= stop || norm(x - s) <= stop) {
            out.reached = true;
            break;
        }
        if (v < best - 1e-3 * h) best = v, sinceBest = 0;
        else if (++sinceBest > opts.stallSteps) {
            out.message = "stalled at " + pointText(x) + " (no descent in " + std::to_string(opts.stallSteps) +
                          " steps, distance left " + std::to_string(v) + ")";
            break;
        }
        if (double(out.steps) >= maxSteps) {
            out.message = "gave up at " + pointText(x) + " after " + std::to_string(out.steps) +
                          " steps (distance left " + std::to_string(v) + ")";
            break;
        }
        Vec3 next = x;
        bool moved = false, onInput = false;
        const double gn = norm(f.gradient);
        // |∇d| is about 1 for a distance field; a much smaller fitted gradient is a flat spot
        // (a ridge of the field, or too few nodes) where the direction means little.
        if (hopsLeft == 0 && f.ok && gn > 0.2) {
            next = x - (step / gn) * f.gradient;
            if (tr.place(next, onInput)) {
                const LocalField fn = tr.estimate(next);
                const double vn = fn.ok ? fn.value : tr.interpolated(next);
                moved = vn < v - 0.1 * step;
            }
        }
        if (!moved) {
            // The gradient failed, typically on a ridge of the field (a cut locus, e.g. behind
            // a hole), where the fit averages two descent directions, or at a hole's rim. Hop
            // down the node graph for a few nodes, which leaves the ridge to one side, then
            // trust the gradient again.
            if (hopsLeft == 0) {
                hopNode = tr.nearestNode(x);
                hopsLeft = kHops;
                // Already there: go on to its lower neighbour at once.
                if (hopNode != voxel::NodeComplex::kNoNode && norm(tr.nodePosition(hopNode) - x) <= 1e-9 * h)
                    hopNode = tr.lowerNeighbour(hopNode);
            } else {
                hopNode = tr.lowerNeighbour(hopNode);
            }
            if (hopNode != voxel::NodeComplex::kNoNode) {
                next = tr.nodePosition(hopNode); // in the crust, on the input where there is one
                moved = true;
                --hopsLeft;
                ++out.fallbackSteps;
            } else if (hopsLeft < kHops) {
                hopsLeft = 0; // a hop sequence ended early: give the gradient another chance
                continue;
            } else {
                hopsLeft = 0;
            }
        }
        if (!moved && norm(x - s) <= (opts.snapRadiusVoxels + 1) * h) {
            out.reached = true; // at a source node: the source is its (snapped) neighbour
            break;
        }
        if (!moved) {
            out.message = "stuck at " + pointText(x) + " (distance left " + std::to_string(v) +
                          "): no crust cell or lower node nearby";
            break;
        }
        x = next;
        pts.push_back(x);
        projected.push_back(onInput);
        ++out.steps;
    }

    // === Result: from the source to the target
    if (out.reached) {
        // The last stretch, subdivided so that relaxation can lay it onto the input too.
        const Vec3 e = pts.back();
        const int pieces = int(std::ceil(norm(s - e) / step));
        for (int k = 1; k < pieces; ++k) {
            Vec3 q = e + (double(k) / pieces) * (s - e);
            bool onInput = false;
            if (tr.place(q, onInput)) pts.push_back(q);
        }
        if (norm(pts.back() - s) > 1e-12 * h || pts.size() == 1) pts.push_back(s); // ≥ 2 points
    } else {
        out.remaining = v;
    }
    if (opts.relaxIterations > 0 && pts.size() > 2) {
        // Relaxation diffuses over a number of points, not a length: spacing fixes its reach
        // (about sqrt(iterations) · spacing), whatever the step was.
        pts = resample(pts, 0.5 * h);
        tr.relax(pts, opts.relaxIterations);
    }
    for (const Vec3& p : pts)
        if (tr.stateAt(p) == voxel::CellState::Bridge) out.bridged = true;
    for (std::uint8_t m : projected) out.projectedPoints += m;
    std::reverse(pts.begin(), pts.end());
    out.points = simplify(pts, opts.simplifyVoxels * h);
    for (std::size_t i = 1; i < out.points.size(); ++i) out.length += norm(out.points[i] - out.points[i - 1]);
    return out;
}

CrustPath crustGeodesicPath(const CrustDistanceSolver& solver, const Vec3& source, const Vec3& target,
                            const io::RawGeometry& geom, const voxel::Crust& crust, const CrustPathOptions& opts)
{
    CrustSources src;
    src.points = {source};
    const CrustDistanceField field = solver.solve(src);
    return tracePath(solver, field, source, target, geom, crust, opts);
}

} // namespace quadcrust::geodesy
