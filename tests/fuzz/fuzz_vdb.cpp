// SPDX-License-Identifier: MPL-2.0
/// @file fuzz_vdb.cpp
/// @brief libFuzzer harness for the .vdb crust reader (voxel::readCrustVdb, the file behind
/// `--crust CRUST.vdb`). The reader may accept a file or reject it with InputError; anything
/// else — a crash, a sanitizer report, another exception type, running out of the fuzzer's
/// memory limit, or an accepted crust whose counts disagree with its cells — is a finding.
/// Seeds: small crusts written by `quadcrust voxelize` (scripts/fuzz.sh makes them).
#include "io/errors.h"
#include "voxel/crust_io.h"

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

namespace {

void checkInvariants(const quadcrust::voxel::CrustFile& f)
{
    const auto& c = f.crust;
    const auto& g = c.grid();
    if (!(g.voxelSize > 0) || g.dims[0] < 1 || g.dims[1] < 1 || g.dims[2] < 1) std::abort();
    const auto cells = c.cells();
    if (cells.size() != c.cellCount() || c.cellCount() != c.solidCount() + c.bridgeCount()) std::abort();
    if (c.solidCells().size() != c.solidCount()) std::abort();
    for (std::size_t i = 0; i < c.solidCells().size(); ++i)
        if (c.solidIndex(c.solidCells()[i]) != std::int64_t(i)) std::abort();
    if (c.bridgeCells().size() != c.bridgeCount()) std::abort();
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    // readCrustVdb reads from a path (OpenVDB streams a file).
    static const std::string path = "/tmp/quadcrust-fuzz-" + std::to_string(::getpid()) + ".vdb";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        checkInvariants(quadcrust::voxel::readCrustVdb(path));
    } catch (const quadcrust::InputError&) {
        // rejecting a damaged crust file with a clear message is the expected outcome
    }
    return 0;
}
