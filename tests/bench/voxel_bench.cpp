// SPDX-License-Identifier: MPL-2.0
/// @file voxel_bench.cpp
/// @brief Crust benchmark: rasterise, dilate and erode at 256³, 512³ and 1024³ on the largest
/// shared scan and soup and on a generated ~1M-triangle torus, with 1 and 2 threads; cells/s and
/// peak memory per run. Each configuration runs in its own child process so that its peak RSS
/// is its own. The 1-thread run is the baseline of the 2-thread speed-up in the same invocation.
/// Not a test: run with `make bench` or build/bin/quadcrust_voxel_bench [DATA_DIR].
#include "io/read.h"
#include "io/synthetic.h"
#include "voxel/voxelize.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

namespace {

struct Model {
    std::string name;
    std::string path; // empty = generated torus
    double gapPercent;
};

double peakRssMb()
{
    struct rusage u {};
    ::getrusage(RUSAGE_SELF, &u);
    return double(u.ru_maxrss) / 1024.0;
}

void runOne(const Model& m, int resolution, int threads)
{
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
    namespace qio = quadcrust::io;
    namespace qv = quadcrust::voxel;
    qio::RawGeometry g = m.path.empty() ? qio::makeTorus(10.0, 3.0, 1000, 500) : qio::read(m.path);
    qv::VoxelizeOptions o;
    o.resolution = resolution;
    o.closeGaps = qv::gapWidthFromPercent(qv::boundingBox(g), m.gapPercent);
    o.countNodes = false;
    o.crust.recordFaces = false;
    o.crust.recordVertices = false;
    const qv::VoxelizeResult r = qv::voxelize(g, o);
    const double dilated = double(r.gaps.dilatedCells);
    std::printf("%-18s %5d %2d %10llu %10llu %9.3f %8.2f %9.3f %8.2f %9.3f %8.2f %8.0f\n", m.name.c_str(),
                resolution, threads, (unsigned long long)r.solidCells, (unsigned long long)r.bridgeCells,
                r.seconds.rasterise, r.solidCells / r.seconds.rasterise / 1e6, r.seconds.dilate,
                dilated / std::max(r.seconds.dilate, 1e-9) / 1e6, r.seconds.erode,
                dilated / std::max(r.seconds.erode, 1e-9) / 1e6, peakRssMb());
    std::fflush(stdout);
}

} // namespace

int main(int argc, char** argv)
{
    const std::string data = argc > 1 ? argv[1] : QUADCRUST_SHARED_DATA;
    const std::vector<Model> models = {
        {"bunny_zipper", data + "/scans/stanford-bunny_zipper.obj", 1.0},
        {"abc_soup", data + "/soups/abc_00000002_trimesh_001.stl", 1.0},
        {"torus_1M", "", 1.0},
    };
    std::printf("%-18s %5s %2s %10s %10s %9s %8s %9s %8s %9s %8s %8s\n", "model", "res", "th", "solid",
                "bridge", "raster_s", "Mcell/s", "dilate_s", "Mcell/s", "erode_s", "Mcell/s", "rss_MB");
    std::fflush(stdout); // before fork(), or every child prints the buffered header again
    for (const auto& m : models)
        for (int res : {256, 512, 1024})
            for (int threads : {1, 2}) {
                const pid_t pid = ::fork();
                if (pid == 0) {
                    try {
                        runOne(m, res, threads);
                    } catch (const std::exception& e) {
                        std::printf("%-18s %5d %2d failed: %s\n", m.name.c_str(), res, threads, e.what());
                    }
                    std::fflush(stdout);
                    ::_exit(0);
                }
                int status = 0;
                ::waitpid(pid, &status, 0);
            }
    return 0;
}
