// SPDX-License-Identifier: MPL-2.0
/// @file crust_vdb_regressions_test.cpp
/// @brief Damaged .vdb crust files (issue [R]): every prefix-truncation and a sweep of byte
/// flips of a real crust file, and the inputs the .vdb fuzzer (tests/fuzz/fuzz_vdb.cpp) once
/// broke or that hung it, kept in tests/voxel/regressions/. readCrustVdb must either reject each with one
/// InputError line or return a crust whose counts agree with its cells — never crash, never
/// throw anything else (`make sanitize` runs this file under ASan + UBSan too).
#include "io/errors.h"
#include "io/synthetic.h"
#include "tests/support/test_data.h"
#include "voxel/crust_io.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"
#include "voxel/voxelize.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <sys/resource.h>

namespace fs = std::filesystem;
using namespace quadcrust;

namespace {

const std::string kDir = std::string(QUADCRUST_SOURCE_DIR) + "/tests/voxel/regressions/";

/// A small crust of a torus with bridge cells and node normals, written as the CLI writes it.
const std::string& goodFile()
{
    static const std::string bytes = [] {
        io::RawGeometry g = io::makeTorus(1.0, 0.35, 24, 12);
        io::breakDemoModel(g, 24, 12);
        voxel::VoxelizeOptions vo;
        vo.resolution = 20;
        vo.closeGaps = 0.3;
        vo.crust.recordFaces = vo.crust.recordVertices = true;
        voxel::VoxelizeResult r = voxel::voxelize(g, vo);
        const voxel::NodeComplex nodes(r.crust);
        const voxel::NodeNormals normals = voxel::computeNodeNormals(g, r.crust, nodes);
        voxel::CrustFileInfo info;
        info.resolution = r.resolution;
        info.closeGaps = r.closeGaps;
        info.gamma = r.gamma;
        info.source = "torus.ply";
        info.inputHash = voxel::inputHash(g);
        const std::string path = test::tempDir() + "/good.vdb";
        voxel::writeCrustVdb(path, r.crust, info, &nodes, &normals);
        return test::readFile(path);
    }();
    return bytes;
}

/// Outcome of reading @p bytes as a crust file: "" when it was rejected with a one-line
/// InputError or accepted with consistent counts; otherwise what went wrong.
std::string readOutcome(const std::string& bytes, bool* accepted = nullptr)
{
    const std::string path = test::tempDir() + "/damaged.vdb";
    {
        std::ofstream f(path, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size()));
    }
    if (accepted) *accepted = false;
    try {
        const voxel::CrustFile f = voxel::readCrustVdb(path);
        const auto& c = f.crust;
        if (c.cells().size() != c.cellCount() || c.cellCount() != c.solidCount() + c.bridgeCount())
            return "accepted with inconsistent counts";
        if (c.solidCells().size() != c.solidCount()) return "solid list and count disagree";
        if (accepted) *accepted = true;
        return {};
    } catch (const InputError& e) {
        if (e.detail().find('\n') != std::string::npos) return "multi-line error: " + e.detail();
        if (e.file() != path) return "error names another file: " + e.file();
        return {};
    } catch (const std::exception& e) {
        return std::string("not an InputError: ") + e.what();
    }
}

} // namespace

TEST(CrustVdbRegressions, GoodFileReads)
{
    bool accepted = false;
    EXPECT_EQ(readOutcome(goodFile(), &accepted), "");
    EXPECT_TRUE(accepted);
}

TEST(CrustVdbRegressions, EveryTruncationIsRejected)
{
    const std::string& good = goodFile();
    ASSERT_GT(good.size(), 1000u);
    // Every prefix in the header and metadata, then a spread through the grids.
    std::vector<std::size_t> cuts;
    for (std::size_t n = 0; n < 600 && n < good.size(); ++n) cuts.push_back(n);
    for (std::size_t k = 1; k < 200; ++k) cuts.push_back(good.size() * k / 200);
    for (std::size_t n : cuts) {
        bool accepted = true;
        EXPECT_EQ(readOutcome(good.substr(0, n), &accepted), "") << "truncated at " << n;
        EXPECT_FALSE(accepted) << "a crust file truncated at " << n << " of " << good.size() << " bytes was accepted";
    }
}

TEST(CrustVdbRegressions, ByteFlipsNeverCrash)
{
    const std::string& good = goodFile();
    std::size_t accepted = 0, tried = 0;
    for (std::size_t pos = 0; pos < good.size(); pos += (pos < 800 ? 1 : 97)) {
        for (unsigned char x : {0x01u, 0x80u, 0xffu}) {
            std::string bad = good;
            bad[pos] = char(static_cast<unsigned char>(bad[pos]) ^ x);
            bool ok = false;
            EXPECT_EQ(readOutcome(bad, &ok), "") << "byte " << pos << " xor " << int(x);
            accepted += ok;
            ++tried;
        }
    }
    EXPECT_LT(accepted, tried); // some flips must be detected (the header, the metadata names)
}

// Kept inputs: truncated_in_metadata.vdb (the first 99 bytes of a crust: OpenVDB read a string
// length past the end and allocated and zeroed gigabytes, 9.5 GB resident before it was
// stopped) and metadata_name_length_2g.vdb (a metadata name claiming 2^31 bytes). Both are now
// rejected by the trailer check before OpenVDB parses anything; the peak memory shows it.
TEST(CrustVdbRegressions, FuzzerFindingsStayFixed)
{
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(kDir)) {
        if (e.path().extension() != ".vdb") continue;
        ++n;
        EXPECT_EQ(readOutcome(test::readFile(e.path().string())), "") << e.path().filename();
    }
    EXPECT_GT(n, 0u) << "no regression inputs in " << kDir;
    rusage ru{};
    ::getrusage(RUSAGE_SELF, &ru);
    EXPECT_LT(ru.ru_maxrss / 1024, 1024) << "MiB peak resident: a damaged file made the reader allocate";
}

// Crafted files: fuzzer mutations given a valid trailer (`scripts/fuzz.sh N vdb-payload`), kept
// in regressions/crafted/. They get past the checksum, so OpenVDB 10's stream parser sees them,
// and it trusts their counts and lengths: root_child_leaked.vdb makes RootNode::readTopology
// leak a child node, blosc_length_94tb.vdb made bloscFromStream ask for 94 TB (a length read
// past the end of the stream, so the size varies). readCrustVdb turns what OpenVDB throws
// (std::bad_alloc included) into one InputError line. Under AddressSanitizer the leak and the
// oversized allocation are reports in OpenVDB itself (operator new aborts instead of throwing),
// so the test runs in unsanitized builds only.
#if defined(__SANITIZE_ADDRESS__)
#define QUADCRUST_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define QUADCRUST_TEST_ASAN 1
#endif
#endif
TEST(CrustVdbRegressions, CraftedFilesAreRejected)
{
#ifdef QUADCRUST_TEST_ASAN
    GTEST_SKIP() << "OpenVDB's own leak and allocation reports on crafted files (see the comment above)";
#endif
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(kDir + "crafted")) {
        if (e.path().extension() != ".vdb") continue;
        ++n;
        bool accepted = true;
        EXPECT_EQ(readOutcome(test::readFile(e.path().string()), &accepted), "") << e.path().filename();
        EXPECT_FALSE(accepted) << e.path().filename();
    }
    EXPECT_GT(n, 0u) << "no crafted inputs in " << kDir << "crafted";
}
