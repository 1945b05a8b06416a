// SPDX-License-Identifier: MPL-2.0
/// @file crust_distance_bench.cpp
/// @brief Crust geodesics benchmark (issue [G]): mean relative error against the intact mesh's
/// polyhedral distances (Lanthier, 10 Steiner points per edge) over vertices beyond 5% of the
/// maximum distance, at 256³ and 512³, for the circular update on projected nodes, the thesis'
/// lattice nodes and the classic first-order update; node updates per second (1 thread); and
/// the same error on a soup made from the mesh. Baselines are run in the same invocation.
#include "geodesy/crust_distance.h"
#include "geodesy/surface_distance.h"
#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"
#include "io/read.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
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
        if (ref[i] > 0.05 * m && std::isfinite(ref[i])) s += std::abs(d[i] - ref[i]) / ref[i], ++n;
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

} // namespace

int main()
{
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const std::string dir = std::string(QUADCRUST_SHARED_DATA) + "/clean/";
    std::printf("# crust geodesics: mean relative error vs polyhedral reference (Lanthier s=10), 1 thread\n");
    std::printf("%-18s %5s %9s %9s %9s %9s %10s %10s %12s\n", "model", "res", "circ+proj", "circ+latt",
                "firstord", "soup", "crust_s", "solve_s", "updates/s");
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
            std::printf("%-18s %5d %8.3f%% %8.3f%% %8.3f%% %8.3f%% %10.2f %10.2f %12.3g\n", name, res,
                        100 * err[0], 100 * err[1], 100 * err[2], 100 * soupErr, crustS, solveS, rate);
            std::fflush(stdout);
        }
    }
    return 0;
}
