// SPDX-License-Identifier: MPL-2.0
/// @file read_bench.cpp
/// @brief Reader throughput on a generated ~5M-triangle torus in binary PLY, binary STL and OBJ,
/// one thread. Each reader's MB/s is reported next to a baseline measured in the same run:
/// one pass over the same file's bytes (page-cache bandwidth), so ratios are comparable across
/// machines. Not a test: run with `make bench`.
#include "io/detail/atomic_file.h"
#include "io/read.h"
#include "io/synthetic.h"
#include "io/write.h"

#include <tbb/global_control.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0)
{
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// Binary STL, written here because quadcrust has no STL writer (it reads STL, it never needs
/// to produce one).
void writeBinaryStl(const std::string& path, const quadcrust::io::RawGeometry& g)
{
    quadcrust::io::detail::AtomicFile f(path);
    char header[80] = "quadcrust benchmark torus";
    f.write(header, 80);
    const std::uint32_t n = static_cast<std::uint32_t>(g.faceCount());
    f.write(&n, 4);
    std::vector<char> rec(50, 0);
    for (std::size_t t = 0; t < g.faceCount(); ++t) {
        float v[12] = {0, 0, 0};
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) v[3 + 3 * k + a] = float(g.positions[g.faceBegin(t)[k]][a]);
        std::memcpy(rec.data(), v, 48);
        f.write(rec.data(), 50);
    }
    f.commit();
}

/// Baseline: touch every byte of the file once (open, read into a buffer, checksum).
double baselineMBps(const std::string& path, double& bytes)
{
    std::ifstream in(path, std::ios::binary);
    std::vector<char> buf(1 << 22);
    std::uint64_t sum = 0, total = 0;
    const auto t0 = Clock::now();
    while (in) {
        in.read(buf.data(), std::streamsize(buf.size()));
        const std::streamsize got = in.gcount();
        for (std::streamsize i = 0; i < got; i += 64) sum += std::uint8_t(buf[std::size_t(i)]);
        total += std::uint64_t(got);
    }
    const double s = secondsSince(t0);
    bytes = double(total);
    if (sum == 42) std::printf(" ");
    return bytes / 1e6 / s;
}

} // namespace

int main(int argc, char** argv)
{
    namespace qio = quadcrust::io;
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    const std::string dir = argc > 1 ? argv[1] : "bench-out";
    std::filesystem::create_directories(dir);

    std::printf("generating torus with ~5M triangles...\n");
    auto g = qio::makeTorus(10.0, 3.0, 2000, 1250);
    g.normals.clear();
    const std::string ply = dir + "/torus5m.ply", stl = dir + "/torus5m.stl", obj = dir + "/torus5m.obj";
    qio::writePly(ply, g);
    writeBinaryStl(stl, g);
    qio::writeObj(obj, g);

    std::printf("%-12s %10s %10s %12s %12s %8s\n", "format", "MB", "seconds", "reader MB/s",
                "baseline MB/s", "ratio");
    for (const auto& [name, path] : {std::pair{"ply-binary", ply}, {"stl-binary", stl}, {"obj", obj}}) {
        double bytes = 0;
        baselineMBps(path, bytes); // warm the page cache
        const double base = baselineMBps(path, bytes);
        double best = 1e30;
        std::size_t faces = 0;
        for (int rep = 0; rep < 3; ++rep) {
            const auto t0 = Clock::now();
            const auto r = qio::read(path);
            best = std::min(best, secondsSince(t0));
            faces = r.faceCount();
        }
        const double mbps = bytes / 1e6 / best;
        std::printf("%-12s %10.1f %10.3f %12.1f %12.1f %8.3f   (%zu faces)\n", name, bytes / 1e6, best,
                    mbps, base, mbps / base, faces);
    }
    std::filesystem::remove(ply);
    std::filesystem::remove(stl);
    std::filesystem::remove(obj);
    return 0;
}
