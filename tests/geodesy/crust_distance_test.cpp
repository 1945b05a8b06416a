// SPDX-License-Identifier: MPL-2.0
/// @file crust_distance_test.cpp
/// @brief Fast Marching on the crust (thesis 10.3): the update rules on exact virtual sources,
/// exact geodesics on a plane, sphere and cylinder with the error falling with resolution,
/// broken versions of a shared model against the intact mesh's polyhedral distances, and the
/// solver's contracts (reuse, determinism, errors).
#include "geodesy/crust_distance.h"

#include "geodesy/surface_distance.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/errors.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "tests/geodesy/crust_fixture.h"
#include "tests/geodesy/test_meshes.h"
#include "tests/layout/shapes.h"
#include "tests/support/test_data.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numeric>
#include <random>

namespace quadcrust::test {
namespace {

using geodesy::CrustDistanceOptions;
using geodesy::CrustDistanceSolver;
using geodesy::CrustSources;
using geodesy::CrustUpdate;
using geodesy::NodePlacement;
using geodesy::Vec3;
using geodesy::operator-;
using geodesy::operator+;
using geodesy::operator*;
constexpr double kInf = std::numeric_limits<double>::infinity();

using CrustSetup = CrustFixture;

/// Distances at the vertices of @p g from @p src on its crust.
std::vector<double> crustDistances(const io::RawGeometry& g, int res, const CrustSources& src,
                                   CrustDistanceOptions opts = {}, double closeGaps = 0)
{
    CrustSetup s(g, res, closeGaps, opts);
    const CrustDistanceSolver& solver = *s.solver;
    return solver.atVertices(solver.solve(src).node);
}

/// Error statistics over vertices farther than 5% of the largest exact distance (the
/// benchmark measure of the issue).
ErrorStats errorFar(const std::vector<double>& d, const std::vector<double>& exact)
{
    const double maxEx = *std::max_element(exact.begin(), exact.end());
    return relativeError(d, exact, 0.05 * maxEx);
}

std::vector<double> exactAt(const io::RawGeometry& g, const std::function<double(const Vec3&)>& f)
{
    std::vector<double> e(g.vertexCount());
    for (std::size_t v = 0; v < e.size(); ++v) e[v] = f(g.positions[v]);
    return e;
}

// === Update rules on exact virtual sources

TEST(CrustUpdateRule, TwoNeighboursRecoverAPointSourceInTheirPlane)
{
    const Vec3 a{0, 0, 0}, b{1, 0, 0}, s{0.3, -2, 0}, n{0.5, 1, 0};
    const double d = geodesy::detail::circularUpdate2(a, geodesy::norm(a - s), b, geodesy::norm(b - s), n);
    EXPECT_NEAR(d, geodesy::norm(n - s), 1e-12);
    // Rotated out of the coordinate planes: the same answer.
    const Vec3 a2{0.1, 0.2, 0.3}, b2{0.1, 0.8, 1.1}, s2{1.5, 0.2, -0.2}, n2{-0.9, 0.9, 0.5};
    const double d2 = geodesy::detail::circularUpdate2(a2, geodesy::norm(a2 - s2), b2, geodesy::norm(b2 - s2), n2);
    // n2 lies in some plane with a2, b2; s2 is on the far side only if the segment crosses ab.
    if (std::isfinite(d2)) {
        EXPECT_GE(d2, std::max(geodesy::norm(a2 - s2), geodesy::norm(b2 - s2)) - 1e-12);
    }
}

TEST(CrustUpdateRule, TwoNeighboursRejectASourceThatIsNotUpwind)
{
    // The segment from the source to n passes beside ab, not between a and b.
    const Vec3 a{0, 0, 0}, b{1, 0, 0}, s{5, -1, 0}, n{0.5, 1, 0};
    EXPECT_EQ(geodesy::detail::circularUpdate2(a, geodesy::norm(a - s), b, geodesy::norm(b - s), n), kInf);
    // Distances that no point can have (|da − db| > |ab|).
    EXPECT_EQ(geodesy::detail::circularUpdate2(a, 0.1, b, 3.0, n), kInf);
}

TEST(CrustUpdateRule, ThreeNeighboursTrilaterateAndTakeTheFartherSolution)
{
    const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0}, s{0.2, 0.2, -3}, n{0.3, 0.3, 1};
    const double d = geodesy::detail::circularUpdate3(a, geodesy::norm(a - s), b, geodesy::norm(b - s), c,
                                                      geodesy::norm(c - s), n);
    // The mirror image (0.2, 0.2, 3) is 2 away; the upwind source is 4 away.
    EXPECT_NEAR(d, geodesy::norm(n - s), 1e-12);
    // n beside the triangle: the segment misses it.
    EXPECT_EQ(geodesy::detail::circularUpdate3(a, geodesy::norm(a - s), b, geodesy::norm(b - s), c,
                                               geodesy::norm(c - s), Vec3{3, 3, 1}),
              kInf);
}

// === Analytic shapes

struct Analytic {
    const char* name;
    io::RawGeometry geom;
    CrustSources src;
    std::vector<double> exact;
};

std::vector<Analytic> analyticShapes()
{
    std::vector<Analytic> out;
    {
        Analytic p{"plane", makePlaneGrid(64, 1.0, 0.25), {}, {}};
        p.src.points = {{0.3, 0.4, 0.0}};
        p.exact = exactAt(p.geom, [](const Vec3& q) { return std::hypot(q[0] - 0.3, q[1] - 0.4); });
        out.push_back(std::move(p));
    }
    {
        Analytic s{"sphere", io::makeSphere(1.0, 160, 80), {}, {}};
        s.src.points = {{0, 0, 1.0}};
        s.exact = exactAt(s.geom, [](const Vec3& q) { return std::acos(std::clamp(q[2] / geodesy::norm(q), -1.0, 1.0)); });
        out.push_back(std::move(s));
    }
    {
        Analytic c{"cylinder", makeCylinder(0.5, 2.0, 160, 160), {}, {}};
        c.src.points = {{0.5, 0, 1.0}};
        c.exact = exactAt(c.geom, [](const Vec3& q) {
            return std::hypot(0.5 * std::abs(std::atan2(q[1], q[0])), q[2] - 1.0);
        });
        out.push_back(std::move(c));
    }
    return out;
}

TEST(CrustDistance, AnalyticShapesAreAccurateAndConvergeWithResolution)
{
    for (const Analytic& s : analyticShapes()) {
        const ErrorStats e64 = errorFar(crustDistances(s.geom, 64, s.src), s.exact);
        const ErrorStats e128 = errorFar(crustDistances(s.geom, 128, s.src), s.exact);
        std::printf("%s: mean relative error %.5f at 64^3, %.5f at 128^3 (max %.4f)\n", s.name, e64.mean,
                    e128.mean, e128.max);
        EXPECT_GT(e128.count, s.geom.vertexCount() / 2) << s.name;
        // Goal of the issue: <= 1% at 512^3; the analytic shapes reach it at 64^3 already.
        EXPECT_LT(e64.mean, 0.01) << s.name;
        EXPECT_LT(e128.mean, 0.005) << s.name;
        EXPECT_LT(e128.max, 0.05) << s.name;
        // Observed order: doubling the resolution cuts the error by at least ~1.4 (first order
        // would be 2).
        EXPECT_LT(e128.mean, 0.7 * e64.mean) << s.name;
    }
}

TEST(CrustDistance, StvdOnTheNodeGraphAgreesWithFastMarching)
{
    // 3D STVD (9.6.2) and Fast Marching are independent propagations: both near the exact
    // answer, and STVD approaches it as the memory depth k grows (k = 1 is graph Dijkstra).
    for (const Analytic& s : analyticShapes()) {
        CrustDistanceOptions st;
        st.update = CrustUpdate::Stvd;
        st.k = 1;
        const double e1 = errorFar(crustDistances(s.geom, 96, s.src, st), s.exact).mean;
        st.k = 4;
        const double e4 = errorFar(crustDistances(s.geom, 96, s.src, st), s.exact).mean;
        st.k = 16;
        const auto dStvd = crustDistances(s.geom, 96, s.src, st);
        const double e16 = errorFar(dStvd, s.exact).mean;
        const auto dFm = crustDistances(s.geom, 96, s.src);
        const double agree = errorFar(dStvd, dFm).mean;
        std::printf("%s at 96^3: STVD k=1 %.4f, k=4 %.4f, k=16 %.4f; STVD vs FM %.4f\n", s.name, e1, e4, e16, agree);
        EXPECT_LT(e4, 0.5 * e1) << s.name;
        EXPECT_LT(e16, e4) << s.name;
        EXPECT_LT(e16, 0.02) << s.name;
        EXPECT_LT(agree, 0.02) << s.name;
    }
}

TEST(CrustDistance, CircularUpdateOnProjectedNodesBeatsTheAlternatives)
{
    // The independent cross-check: the classic first-order update on voxel corners and
    // graph Dijkstra are known to be biased high by several percent (DESIGN.md); the circular
    // update on projected nodes must be far below both on every shape.
    for (const Analytic& s : analyticShapes()) {
        CrustDistanceOptions first, dijkstra, lattice;
        first.update = CrustUpdate::FirstOrder;
        dijkstra.update = CrustUpdate::Dijkstra;
        lattice.placement = NodePlacement::Lattice;
        const double eBest = errorFar(crustDistances(s.geom, 96, s.src), s.exact).mean;
        const ErrorStats eFirst = errorFar(crustDistances(s.geom, 96, s.src, first), s.exact);
        const ErrorStats eDij = errorFar(crustDistances(s.geom, 96, s.src, dijkstra), s.exact);
        const double eLattice = errorFar(crustDistances(s.geom, 96, s.src, lattice), s.exact).mean;
        std::printf("%s at 96^3: circular+projected %.4f, circular+lattice %.4f, first-order %.4f, dijkstra %.4f\n",
                    s.name, eBest, eLattice, eFirst.mean, eDij.mean);
        EXPECT_LT(3 * eBest, eFirst.mean) << s.name;
        EXPECT_GT(eFirst.meanSigned, 0) << s.name; // first order overestimates [NK02]
        EXPECT_GT(eDij.meanSigned, 0.1) << s.name;  // 6-neighbour graph paths: Manhattan-like
        // Voxel corners cut through curved crusts (DESIGN.md); on the plane both are equal.
        if (std::string(s.name) != "plane") EXPECT_LT(5 * eBest, eLattice) << s.name;
        else EXPECT_LT(eBest, 1.1 * eLattice) << s.name;
    }
}

// === Shared model and its broken versions, against exact polyhedral distances

/// Exact-distance reference: Lanthier's Steiner graph with many points per edge on the intact
/// mesh (converges to the polyhedral geodesic; 10 points per edge are within ~0.2%).
std::vector<double> polyhedralReference(const io::RawGeometry& g, std::uint32_t source)
{
    geodesy::SurfaceMesh mesh(g);
    geodesy::StandardNorm norm(mesh);
    geodesy::SurfaceDistanceOptions o;
    o.method = geodesy::SurfaceDistanceMethod::Lanthier;
    o.steiner = 10;
    return geodesy::surfaceDistance(norm, {source}, o).distance;
}

/// Every face with its own three vertices, faces shuffled; origin[v'] = the intact vertex.
io::RawGeometry soupOf(const io::RawGeometry& g, std::vector<std::uint32_t>& origin)
{
    std::vector<std::size_t> order(g.faceCount());
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(3);
    std::shuffle(order.begin(), order.end(), rng);
    io::RawGeometry s;
    origin.clear();
    for (std::size_t f : order) {
        const std::uint32_t* v = g.faceBegin(f);
        const std::uint32_t base = std::uint32_t(s.positions.size());
        for (int k = 0; k < 3; ++k) {
            s.positions.push_back(g.positions[v[k]]);
            origin.push_back(v[k]);
        }
        // Flip every other face: soups have no consistent orientation.
        if (f % 2) s.addTriangle(base, base + 2, base + 1);
        else s.addTriangle(base, base + 1, base + 2);
    }
    s.fileFaces = s.faceCount();
    return s;
}

/// Removes the faces with a vertex within @p radius of any of @p centres (holes).
io::RawGeometry punchHoles(const io::RawGeometry& g, const std::vector<Vec3>& centres, double radius)
{
    io::RawGeometry h;
    h.positions = g.positions;
    for (std::size_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* v = g.faceBegin(f);
        bool keep = true;
        for (int k = 0; k < 3 && keep; ++k)
            for (const Vec3& c : centres)
                if (geodesy::norm(g.positions[v[k]] - c) < radius) keep = false;
        if (keep) h.addTriangle(v[0], v[1], v[2]);
    }
    h.fileFaces = h.faceCount();
    return h;
}

struct Variant {
    std::string name;
    io::RawGeometry geom;
    std::vector<std::uint32_t> origin; ///< intact vertex per variant vertex
    double closeGaps = 0;
    std::vector<char> skip;            ///< vertices left out of the comparison
};

TEST(CrustDistance, BrokenVersionsOfASharedModelMatchTheIntactMesh)
{
    const std::string path = sharedDataDir() + "/clean/bunny_libigl.off";
    const io::RawGeometry g = io::read(path);
    const std::uint32_t source = 0;
    const std::vector<double> ref = polyhedralReference(g, source);
    const double diag = voxel::boundingBox(g).diagonal();
    std::vector<std::uint32_t> identity(g.vertexCount());
    std::iota(identity.begin(), identity.end(), 0);

    std::vector<Variant> variants;
    variants.push_back({"intact", g, identity, 0, {}});
    {
        Variant v{"soup", {}, {}, 0, {}};
        v.geom = soupOf(g, v.origin);
        variants.push_back(std::move(v));
    }
    {
        // Five holes of radius 1.5% of the diagonal away from the source, bridged at 4%.
        std::vector<Vec3> centres;
        for (std::uint32_t k = 1; k <= 5; ++k) centres.push_back(g.positions[(k * 701) % g.vertexCount()]);
        Variant v{"holes", punchHoles(g, centres, 0.015 * diag), identity, 0.04 * diag, {}};
        variants.push_back(std::move(v));
    }
    {
        // Vertices only, with normals (area-weighted from the faces), no faces.
        Variant v{"points+normals", {}, identity, 0, {}};
        v.geom.positions = g.positions;
        v.geom.normals.assign(g.vertexCount(), {0, 0, 0});
        for (std::size_t f = 0; f < g.faceCount(); ++f) {
            const std::uint32_t* t = g.faceBegin(f);
            const Vec3 n = geodesy::cross(g.positions[t[1]] - g.positions[t[0]], g.positions[t[2]] - g.positions[t[0]]);
            for (int k = 0; k < 3; ++k)
                for (int c = 0; c < 3; ++c) v.geom.normals[t[k]][c] += float(n[c]);
        }
        v.closeGaps = 0.05 * diag;
        variants.push_back(std::move(v));
    }
    {
        Variant v{"points, no normals, noise", {}, identity, 0, {}};
        std::mt19937 rng(5);
        std::normal_distribution<double> noise(0.0, 0.0005 * diag);
        v.geom.positions = g.positions;
        for (auto& p : v.geom.positions)
            for (int c = 0; c < 3; ++c) p[c] += noise(rng);
        v.closeGaps = 0.05 * diag;
        variants.push_back(std::move(v));
    }
    for (const Variant& v : variants) {
        // The vertices of this model are a sparse, uneven sample (3485 points, spacing up to
        // ~8 voxels at 256^3): as a point cloud it needs a coarser crust and a gap width that
        // covers its sparsest regions (5% of the diagonal; `auto` is too small here).
        const bool points = v.geom.faceCount() == 0;
        CrustSources src;
        src.points = {g.positions[source]};
        const int res = points ? 128 : 256;
        const auto d = crustDistances(v.geom, res, src, {}, v.closeGaps);
        std::vector<double> got(d.size()), exact(d.size());
        for (std::size_t i = 0; i < d.size(); ++i) {
            got[i] = d[i];
            exact[i] = ref[v.origin[i]];
        }
        const ErrorStats e = errorFar(got, exact);
        const std::size_t unreached = std::count(got.begin(), got.end(), kInf);
        std::printf("bunny_libigl %s at %d^3: mean relative error %.4f (max %.3f), unreached %zu\n",
                    v.name.c_str(), res, e.mean, e.max, unreached);
        EXPECT_EQ(unreached, 0u) << v.name;
        // Issue goals: <= 1% on clean meshes at 512^3, <= 2% on broken variants; at 256^3 the
        // surface-backed variants are already within them; this sparse point sample within 4%.
        EXPECT_LT(e.mean, v.name == "intact" ? 0.01 : points ? 0.04 : 0.02) << v.name;
    }
}

// === Polar angles (10.3.2)

/// (u, v) at the vertices of @p g from the polar map of @p source.
std::vector<std::array<double, 2>> polarAtVertices(const io::RawGeometry& g, int res, const Vec3& source,
                                                   const geodesy::PolarOptions& po)
{
    CrustSetup s(g, res);
    const CrustDistanceSolver& solver = *s.solver;
    const auto field = solver.solvePolar(source, po);
    std::vector<double> u(field.uv.size()), v(field.uv.size());
    for (std::size_t n = 0; n < u.size(); ++n) {
        const bool ok = field.node[n] < kInf;
        u[n] = ok ? field.uv[n][0] : kInf;
        v[n] = ok ? field.uv[n][1] : kInf;
    }
    const auto iu = solver.atVertices(u), iv = solver.atVertices(v);
    std::vector<std::array<double, 2>> out(g.vertexCount());
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = {iu[i], iv[i]};
    return out;
}

TEST(CrustPolar, PlaneMapIsTheIdentityInTheGivenFrame)
{
    const io::RawGeometry g = makePlaneGrid(48, 1.0, 0.25);
    geodesy::PolarOptions po;
    po.axis = {1, 0, 0};
    po.normal = {0, 0, 1};
    const Vec3 s{0.4, 0.5, 0};
    const auto uv = polarAtVertices(g, 128, s, po);
    double worst = 0, sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < uv.size(); ++i) {
        const Vec3& p = g.positions[i];
        const double r = std::hypot(p[0] - s[0], p[1] - s[1]);
        if (r < 0.05) continue;
        const double e = std::hypot(uv[i][0] - (p[0] - s[0]), uv[i][1] - (p[1] - s[1])) / r;
        worst = std::max(worst, e);
        sum += e;
        ++n;
    }
    std::printf("plane polar map: mean relative error %.4f, max %.4f\n", sum / n, worst);
    EXPECT_LT(sum / n, 0.01);
    EXPECT_LT(worst, 0.05);
    // A flipped normal mirrors the map (v changes sign).
    po.normal = {0, 0, -1};
    const auto mirrored = polarAtVertices(g, 128, s, po);
    const std::size_t probe = nearestVertex(g, 0.8, 0.9);
    EXPECT_NEAR(mirrored[probe][1], -(g.positions[probe][1] - s[1]), 0.02);
}

TEST(CrustPolar, CylinderMapIsItsUnrolling)
{
    // On a cylinder the exponential map is the unrolling: u along the axis, v = −Rφ for the
    // frame normal (1,0,0), axis z (binormal = n × a = (0,−1,0)).
    const double R = 0.5;
    const io::RawGeometry g = makeCylinder(R, 2.0, 160, 160);
    geodesy::PolarOptions po;
    po.axis = {0, 0, 1};
    const auto uv = polarAtVertices(g, 128, {R, 0, 1.0}, po);
    double sum = 0, worst = 0;
    int n = 0;
    for (std::size_t i = 0; i < uv.size(); ++i) {
        const Vec3& p = g.positions[i];
        const double phi = std::atan2(p[1], p[0]);
        if (std::abs(phi) > 0.8 * M_PI) continue; // stay clear of the cut locus
        const double eu = p[2] - 1.0, ev = -R * phi;
        const double r = std::hypot(eu, ev);
        if (r < 0.1) continue;
        const double e = std::hypot(uv[i][0] - eu, uv[i][1] - ev) / r;
        sum += e, worst = std::max(worst, e), ++n;
    }
    std::printf("cylinder polar map: mean relative error %.4f, max %.4f over %d vertices\n", sum / n, worst, n);
    EXPECT_GT(n, 1000);
    EXPECT_LT(sum / n, 0.02);
}

TEST(CrustPolar, SphereAnglesAreAzimuthsAroundTheSource)
{
    // Source at the north pole, axis x: θ is the longitude atan2(y, x), d the colatitude.
    const io::RawGeometry g = io::makeSphere(1.0, 160, 80);
    geodesy::PolarOptions po;
    po.axis = {1, 0, 0};
    const auto uv = polarAtVertices(g, 128, {0, 0, 1}, po);
    double sumA = 0, sumD = 0;
    int n = 0;
    for (std::size_t i = 0; i < uv.size(); ++i) {
        const Vec3& p = g.positions[i];
        const double colat = std::acos(std::clamp(p[2], -1.0, 1.0));
        if (colat < 0.2 || colat > 2.5) continue;
        double da = std::atan2(uv[i][1], uv[i][0]) - std::atan2(p[1], p[0]);
        da = std::remainder(da, 2 * M_PI);
        sumA += std::abs(da);
        sumD += std::abs(std::hypot(uv[i][0], uv[i][1]) - colat) / colat;
        ++n;
    }
    std::printf("sphere polar map: mean angle error %.4f rad, mean radius error %.4f\n", sumA / n, sumD / n);
    EXPECT_LT(sumA / n, 0.03);
    EXPECT_LT(sumD / n, 0.01);
}

// === Contracts

TEST(CrustDistance, SolverIsReusableAndDistancesAreSymmetric)
{
    const io::RawGeometry g = io::makeSphere(1.0, 96, 48);
    CrustSetup s(g, 96);
    const CrustDistanceSolver& solver = *s.solver;
    const std::uint32_t a = 100, b = 3000;
    CrustSources sa, sb;
    sa.vertices = {a};
    sb.vertices = {b};
    const auto da = solver.atVertices(solver.solve(sa).node);
    const auto db = solver.atVertices(solver.solve(sb).node);
    const double exact = std::acos(std::clamp(geodesy::dot(g.positions[a], g.positions[b]), -1.0, 1.0));
    EXPECT_NEAR(da[b], db[a], 0.01 * exact);
    EXPECT_NEAR(da[b], exact, 0.01 * exact);
    // A second solve for the same source gives the same field.
    EXPECT_EQ(solver.atVertices(solver.solve(sa).node), da);
}

TEST(CrustDistance, SameFieldForAnyThreadCount)
{
    const io::RawGeometry g = io::makeTorus(1.0, 0.35, 96, 48);
    CrustSources src;
    src.points = {{1.35, 0, 0}};
    std::vector<double> one, two;
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
        CrustSetup s(g, 128);
        const CrustDistanceSolver& solver = *s.solver;
        one = solver.solve(src).node;
    }
    {
        tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
        CrustSetup s(g, 128);
        const CrustDistanceSolver& solver = *s.solver;
        two = solver.solve(src).node;
    }
    EXPECT_EQ(one, two);
}

TEST(CrustDistance, SeparateComponentsAreReportedUnreached)
{
    // Two planes 0.5 apart: the crust keeps them separate, the far one is unreached.
    const io::RawGeometry g = makeTwoParallelPlanes(0.5);
    const std::size_t n = g.vertexCount() / 2;
    CrustSources src;
    src.vertices = {0};
    const auto d = crustDistances(g, 64, src);
    for (std::size_t v = 0; v < n; ++v) EXPECT_LT(d[v], 2.0);
    for (std::size_t v = n; v < 2 * n; ++v) EXPECT_EQ(d[v], kInf);
}

TEST(CrustDistance, SourcesOutOfReachAreInputErrors)
{
    io::RawGeometry g = makePlaneGrid(16, 1.0, 0.0);
    g.sourcePath = "plane.obj";
    CrustSetup s(g, 32);
    const CrustDistanceSolver& solver = *s.solver;
    CrustSources far;
    far.points = {{0.5, 0.5, 0.4}}; // 12 voxels above the plane
    const std::string detail = inputErrorDetail([&] { solver.solve(far); }, "plane.obj");
    EXPECT_NE(detail.find("0.5,0.5,0.4"), std::string::npos) << detail;
    CrustSources bad;
    bad.vertices = {100000};
    expectInputError([&] { solver.solve(bad); }, "plane.obj", {"out of range"});
    expectInputError([&] { solver.solve(CrustSources{}); }, "plane.obj", {"no distance sources"});
    // Within the snap radius (one voxel above the plane) the source snaps onto the crust.
    CrustSources near;
    near.points = {{0.5, 0.5, 1.0 / 32}};
    EXPECT_GT(solver.solve(near).sourceNodes, 0u);
}

TEST(CrustDistance, FaceAndPolylineSourcesGiveDistanceToTheSet)
{
    // Distance to the line x = 0.5 on the plane: |x − 0.5|, from a polyline and from the faces
    // of a strip.
    const io::RawGeometry g = makePlaneGrid(32, 1.0, 0.0);
    CrustSetup s(g, 64);
    const CrustDistanceSolver& solver = *s.solver;
    CrustSources line;
    line.polylines = {{{0.5, 0.0, 0.0}, {0.5, 0.5, 0.0}, {0.5, 1.0, 0.0}}};
    const auto d = solver.atVertices(solver.solve(line).node);
    double err = 0;
    for (std::size_t v = 0; v < g.vertexCount(); ++v) err = std::max(err, std::abs(d[v] - std::abs(g.positions[v][0] - 0.5)));
    EXPECT_LT(err, 0.01);
    CrustSources faces;
    for (std::uint32_t f = 0; f < g.faceCount(); ++f) {
        const std::uint32_t* t = g.faceBegin(f);
        bool left = true;
        for (int k = 0; k < 3; ++k) left = left && g.positions[t[k]][0] <= 0.25 + 1e-9;
        if (left) faces.faces.push_back(f);
    }
    const auto df = solver.atVertices(solver.solve(faces).node);
    double errF = 0;
    for (std::size_t v = 0; v < g.vertexCount(); ++v)
        errF = std::max(errF, std::abs(df[v] - std::max(0.0, g.positions[v][0] - 0.25)));
    EXPECT_LT(errF, 0.01);
}

} // namespace
} // namespace quadcrust::test
