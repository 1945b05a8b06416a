// SPDX-License-Identifier: MPL-2.0
/// @file fuzz_vdb.cpp
/// @brief libFuzzer harness for the .vdb crust reader (voxel::readCrustVdb, the file behind
/// `--crust CRUST.vdb`). The reader may accept a file or reject it with InputError; anything
/// else — a crash, a sanitizer report, another exception type, running out of the fuzzer's
/// memory limit, or an accepted crust whose counts disagree with its cells — is a finding.
/// Seeds: small crusts written by `quadcrust voxelize` (scripts/fuzz.sh makes them).
///
/// Two modes. By default each input is read as it is: damaged files, which the trailer check
/// (magic, payload length, FNV-1a checksum; see voxel/crust_io.cpp) must reject before OpenVDB
/// parses anything. With QUADCRUST_FUZZ_VDB=payload each input is the payload and gets a valid
/// trailer appended, so mutations get past the checksum to readCrustVdb's stream check and,
/// where they pass it, to OpenVDB's stream parser and the metadata checks: crafted files, which
/// only someone recomputing the checksum can make (`scripts/fuzz.sh N vdb-payload`).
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

void appendLE64(std::string& s, std::uint64_t v)
{
    for (int i = 0; i < 8; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}

std::uint64_t fnv1a(const std::uint8_t* data, std::size_t size)
{
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t i = 0; i < size; ++i) {
        h ^= data[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

/// @p payload followed by the trailer writeCrustVdb would give it. An input that already ends
/// in its valid trailer (a seed written by the CLI, or a mutation that kept it) is used as it
/// is: appending a second trailer would leave 24 stray bytes after the stream, which the
/// reader rejects before OpenVDB sees anything.
std::string withTrailer(const std::uint8_t* data, std::size_t size)
{
    std::string s(reinterpret_cast<const char*>(data), size);
    if (size >= 24) {
        std::string tail = "QCRUST01";
        appendLE64(tail, size - 24);
        appendLE64(tail, fnv1a(data, size - 24));
        if (s.compare(size - 24, 24, tail) == 0) return s;
    }
    s += "QCRUST01";
    appendLE64(s, size);
    appendLE64(s, fnv1a(data, size));
    return s;
}

void readOne(const std::string& path, const char* data, std::size_t size)
{
    // readCrustVdb reads from a path (OpenVDB streams a file).
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        checkInvariants(quadcrust::voxel::readCrustVdb(path));
    } catch (const quadcrust::InputError&) {
        // rejecting a damaged crust file with a clear message is the expected outcome
    }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    static const std::string path = "/tmp/quadcrust-fuzz-" + std::to_string(::getpid()) + ".vdb";
    static const bool payload = [] {
        const char* m = std::getenv("QUADCRUST_FUZZ_VDB");
        return m && std::string(m) == "payload";
    }();
    if (payload) {
        const std::string fixed = withTrailer(data, size);
        readOne(path, fixed.data(), fixed.size());
    } else {
        readOne(path, reinterpret_cast<const char*>(data), size);
    }
    return 0;
}
