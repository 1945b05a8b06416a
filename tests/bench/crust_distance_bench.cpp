// SPDX-License-Identifier: MPL-2.0
/// @file crust_distance_bench.cpp
/// @brief Crust geodesics benchmark (issue [G]): mean relative error against the intact mesh's
/// polyhedral distances (Lanthier, 10 Steiner points per edge) over vertices beyond 5% of the
/// maximum distance, at 256³ and 512³, for the circular update on projected nodes, the thesis'
/// lattice nodes and the classic first-order update; node updates per second (1 thread); the
/// same error on a soup made from the mesh; and, as the outside baseline, OpenVDB's sparse fast
/// sweeping (tools::maskSdf) on the same crust cells from a small source sphere, with 1 and 8
/// iterations (8 sweeps each). Baselines are run in the same invocation.
#include "geodesy/crust_distance.h"
#include "geodesy/surface_distance.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/read.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/FastSweeping.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <vector>

using namespace quadcrust;

namespace {

double seconds(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double meanRelErr(const std::vector<double>& d, const std::vector<double>& ref)
{
    const double m = *std::max_element(ref.begin(), ref.end());
    double s = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < d.size(); ++i)
        if (ref[i] > 0.05 * m && std::isfinite(ref[i]))
            s += std::isfinite(d[i]) ? std::abs(d[i] - ref[i]) / ref[i] : 1.0, ++n; // unreached: 100%
    return n ? s / double(n) : 0;
}

io::RawGeometry soupOf(const io::RawGeometry& g, std::vector<std::uint32_t>& origin)
{
    std::vector<std::size_t> order(g.faceCount());
    std::iota(order.begin(), order.end(), 0);
    std::mt19937 rng(3);
    std::shuffle(order.begin(), order.end(), rng);
    io::RawGeometry s;
    for (std::size_t f : order) {
        const std::uint32_t* v = g.faceBegin(f);
        const std::uint32_t base = std::uint32_t(s.positions.size());
        for (int k = 0; k < 3; ++k) s.positions.push_back(g.positions[v[k]]), origin.push_back(v[k]);
        s.addTriangle(base, base + 1 + (f % 2), base + 2 - (f % 2));
    }
    s.fileFaces = s.faceCount();
    return s;
}

/// OpenVDB's fast sweeping restricted to the crust cells: the signed distance of a sphere of two
/// voxels around @p source, extended into the cells by tools::maskSdf, plus the radius. Voxel
/// (i, j, k) is crust cell (i, j, k); a vertex reads the value of the cell that contains it.
std::vector<double> fastSweepingDistance(const io::RawGeometry& g, const voxel::Crust& crust,
                                         const std::array<double, 3>& source, int iterations)
{
    const voxel::GridSpec& spec = crust.grid();
    const double h = spec.voxelSize, r = 2 * h;
    auto xform = openvdb::math::Transform::createLinearTransform(h);
    xform->postTranslate(openvdb::Vec3d(spec.origin[0] + 0.5 * h, spec.origin[1] + 0.5 * h, spec.origin[2] + 0.5 * h));
    auto mask = openvdb::MaskGrid::create(false);
    mask->setTransform(xform);
    {
        auto acc = mask->getAccessor();
        for (const voxel::CellCoord& c : crust.cells()) acc.setValueOn(openvdb::Coord(c[0], c[1], c[2]));
    }
    // The sphere's narrow band (3 voxels), written directly on the crust's lattice.
    auto sphere = openvdb::FloatGrid::create(float(3 * h));
    sphere->setTransform(xform);
    sphere->setGridClass(openvdb::GRID_LEVEL_SET);
    {
        auto acc = sphere->getAccessor();
        const openvdb::Vec3d ci = xform->worldToIndex(openvdb::Vec3d(source[0], source[1], source[2]));
        const int reach = 6;
        for (int i = -reach; i <= reach; ++i)
            for (int j = -reach; j <= reach; ++j)
                for (int k = -reach; k <= reach; ++k) {
                    const openvdb::Coord c(int(std::lround(ci[0])) + i, int(std::lround(ci[1])) + j, int(std::lround(ci[2])) + k);
                    const double d = (xform->indexToWorld(c) - openvdb::Vec3d(source[0], source[1], source[2])).length() - r;
                    if (std::abs(d) < 3 * h) acc.setValue(c, float(d));
                }
    }
    auto sdf = openvdb::tools::maskSdf(*sphere, *mask, false, iterations);
    auto acc = sdf->getConstAccessor();
    std::vector<double> out(g.positions.size());
    for (std::size_t v = 0; v < out.size(); ++v) {
        const auto& p = g.positions[v];
        openvdb::Coord c;
        for (int a = 0; a < 3; ++a) c[a] = int(std::floor((p[a] - spec.origin[a]) / h));
        bool active = acc.isValueOn(c);
        out[v] = active ? double(acc.getValue(c)) + r : std::numeric_limits<double>::infinity();
    }
    return out;
}

} // namespace

int main()
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    openvdb::initialize();
    const std::string dir = std::string(QUADCRUST_SHARED_DATA) + "/clean/";
    std::printf("# crust geodesics: mean relative error vs polyhedral reference (Lanthier s=10), 1 thread\n");
    std::printf("%-18s %5s %9s %9s %9s %9s %10s %10s %12s %9s %8s %9s %8s\n", "model", "res", "circ+proj",
                "circ+latt", "firstord", "soup", "crust_s", "solve_s", "updates/s", "fsm1", "fsm1_s", "fsm8", "fsm8_s");
    for (const char* name : {"bunny_libigl.off", "fertility.off", "rocker-arm.obj", "spot.obj"}) {
        io::RawGeometry g;
        try {
            g = io::read(dir + name);
        } catch (const std::exception& e) {
            std::printf("%s: skipped (%s)\n", name, e.what());
            continue;
        }
        geodesy::SurfaceMesh mesh(g);
        geodesy::StandardNorm norm(mesh);
        geodesy::SurfaceDistanceOptions lo;
        lo.method = geodesy::SurfaceDistanceMethod::Lanthier;
        lo.steiner = 10;
        const auto ref = geodesy::surfaceDistance(norm, {0}, lo).distance;
        std::vector<std::uint32_t> origin;
        const io::RawGeometry soup = soupOf(g, origin);
        geodesy::CrustSources src;
        src.points = {g.positions[0]};
        for (int res : {256, 512}) {
            double err[3] = {0, 0, 0}, crustS = 0, solveS = 0, rate = 0;
            voxel::VoxelizeOptions vo;
            vo.resolution = res;
            auto t0 = std::chrono::steady_clock::now();
            voxel::VoxelizeResult v = voxel::voxelize(g, vo);
            voxel::NodeComplex nodes(v.crust);
            const voxel::NodeNormals normals = voxel::computeNodeNormals(g, v.crust, nodes);
            crustS = seconds(t0);
            for (int mode = 0; mode < 3; ++mode) {
                geodesy::CrustDistanceOptions o;
                if (mode == 1) o.placement = geodesy::NodePlacement::Lattice;
                if (mode == 2) o.update = geodesy::CrustUpdate::FirstOrder;
                geodesy::CrustDistanceSolver solver(g, v.crust, nodes, &normals, o);
                t0 = std::chrono::steady_clock::now();
                const auto field = solver.solve(src);
                const double s = seconds(t0);
                if (mode == 0) solveS = s, rate = double(field.updates) / s;
                err[mode] = meanRelErr(solver.atVertices(field.node), ref);
            }
            double soupErr = 0;
            {
                voxel::VoxelizeResult vs = voxel::voxelize(soup, vo);
                voxel::NodeComplex ns(vs.crust);
                const voxel::NodeNormals nn = voxel::computeNodeNormals(soup, vs.crust, ns);
                geodesy::CrustDistanceSolver solver(soup, vs.crust, ns, &nn);
                const auto d = solver.atVertices(solver.solve(src).node);
                std::vector<double> r(d.size());
                for (std::size_t i = 0; i < d.size(); ++i) r[i] = ref[origin[i]];
                soupErr = meanRelErr(d, r);
            }
            double fsmErr[2], fsmS[2];
            for (int it = 0; it < 2; ++it) {
                t0 = std::chrono::steady_clock::now();
                const auto d = fastSweepingDistance(g, v.crust, g.positions[0], it ? 8 : 1);
                fsmS[it] = seconds(t0);
                fsmErr[it] = meanRelErr(d, ref);
            }
            std::printf("%-18s %5d %8.3f%% %8.3f%% %8.3f%% %8.3f%% %10.2f %10.2f %12.3g %8.2f%% %8.2f %8.2f%% %8.2f\n",
                        name, res, 100 * err[0], 100 * err[1], 100 * err[2], 100 * soupErr, crustS, solveS, rate,
                        100 * fsmErr[0], fsmS[0], 100 * fsmErr[1], fsmS[1]);
            std::fflush(stdout);
        }
    }
    return 0;
}
