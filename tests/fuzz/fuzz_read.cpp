// SPDX-License-Identifier: MPL-2.0
/// @file fuzz_read.cpp
/// @brief libFuzzer harness for one reader, chosen at compile time by QUADCRUST_FUZZ_FORMAT
/// (obj, off, ply, stl, xyz, pcd). A reader may accept or reject (InputError) any input; anything
/// else — a crash, a sanitizer report, another exception type, or an accepted geometry that
/// breaks RawGeometry's invariants — is a finding.
#include "io/errors.h"
#include "io/mesh_stats.h"
#include "io/read.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

void checkInvariants(const quadcrust::io::RawGeometry& g)
{
    const std::size_t n = g.vertexCount();
    if (g.faceOffsets.empty() || g.faceOffsets.front() != 0) std::abort();
    if (g.faceOffsets.back() != g.faceIndices.size()) std::abort();
    for (std::size_t f = 0; f + 1 < g.faceOffsets.size(); ++f)
        if (g.faceOffsets[f] > g.faceOffsets[f + 1]) std::abort();
    for (std::uint32_t i : g.faceIndices)
        if (i >= n) std::abort();
    if (!g.normals.empty() && g.normals.size() != n) std::abort();
    if (!g.colors.empty() && g.colors.size() != n) std::abort();
    if (g.fileFaces > g.faceCount()) std::abort();
    (void)quadcrust::io::computeStats(g); // statistics must accept whatever a reader accepted
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    namespace qio = quadcrust::io;
    const std::string fmt = QUADCRUST_FUZZ_FORMAT;
    const char* p = reinterpret_cast<const char*>(data);
    qio::ReadOptions opts;
    opts.memoryBudget = std::size_t(1) << 30;
    try {
        qio::RawGeometry g;
        if (fmt == "obj") g = qio::readObj(p, size, "fuzz.obj", opts);
        else if (fmt == "off") g = qio::readOff(p, size, "fuzz.off", opts);
        else if (fmt == "ply") g = qio::readPly(p, size, "fuzz.ply", opts);
        else if (fmt == "stl") g = qio::readStl(p, size, "fuzz.stl", opts);
        else if (fmt == "xyz") g = qio::readXyz(p, size, "fuzz.xyz", opts);
        else if (fmt == "pcd") {
            // PCD goes through PCL, which reads from a path.
            static const std::string path = "/tmp/quadcrust-fuzz-" + std::to_string(::getpid()) + ".pcd";
            std::FILE* f = std::fopen(path.c_str(), "wb");
            if (!f) return 0;
            std::fwrite(data, 1, size, f);
            std::fclose(f);
            g = qio::readPcd(path, opts);
        }
        checkInvariants(g);
    } catch (const quadcrust::InputError&) {
        // rejecting bad input with a clear message is the expected outcome
    }
    return 0;
}
