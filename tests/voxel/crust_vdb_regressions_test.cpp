// SPDX-License-Identifier: MPL-2.0
/// @file crust_vdb_regressions_test.cpp
/// @brief Damaged and crafted .vdb crust files (issue [R]): every prefix-truncation and a sweep
/// of byte flips of a real crust file, one edit per field that readCrustVdb's stream check
/// guards (with a valid trailer, so that only the check stands between the edit and OpenVDB's
/// parser), and the inputs the .vdb fuzzer (tests/fuzz/fuzz_vdb.cpp) once broke or that hung
/// it, kept in tests/voxel/regressions/. readCrustVdb must either reject each with one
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
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/resource.h>

namespace fs = std::filesystem;
using namespace quadcrust;
using namespace std::string_literals;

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

/// @p payload (an OpenVDB stream) followed by the trailer writeCrustVdb gives it: what someone
/// who edits a crust file and recomputes the checksum produces.
std::string withTrailer(const std::string& payload)
{
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (unsigned char c : payload) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    std::string s = payload + "QCRUST01";
    for (std::uint64_t v : {std::uint64_t(payload.size()), h})
        for (int i = 0; i < 8; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
    return s;
}

template <class T> T load(const std::string& s, std::size_t at)
{
    T v;
    std::memcpy(&v, s.data() + at, sizeof v);
    return v;
}

template <class T> void store(std::string& s, std::size_t at, T v) { std::memcpy(&s[at], &v, sizeof v); }

/// Message of the InputError that reading @p bytes throws; "" if it is accepted, and a
/// description starting with "!" for any other outcome.
std::string rejection(const std::string& bytes)
{
    const std::string path = test::tempDir() + "/crafted.vdb";
    {
        std::ofstream f(path, std::ios::binary);
        f.write(bytes.data(), std::streamsize(bytes.size()));
    }
    try {
        voxel::readCrustVdb(path);
        return "";
    } catch (const InputError& e) {
        if (e.file() != path || e.detail().find('\n') != std::string::npos) return "!badly formed error: " + std::string(e.what());
        return e.detail();
    } catch (const std::exception& e) {
        return std::string("!not an InputError: ") + e.what();
    }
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

// One edit per field the stream check in readCrustVdb guards, each with a valid trailer. The
// edits are the shapes of the fuzzer's findings: before the check, OpenVDB 10 copied the raw
// chunk's 5018 bytes into a 0-byte buffer (heap-buffer-overflow in io::bloscFromStream),
// handed blosc a header promising more bytes than the chunk has, allocated for the lengths and
// counts, voxelized an active tile, kept an unaligned root key and loaded a bool byte of 2.
TEST(CrustVdbRegressions, EachGuardedFieldIsChecked)
{
    const std::string& good = goodFile();
    const std::string payload = good.substr(0, good.size() - 24);
    ASSERT_EQ(withTrailer(payload), good) << "the test's trailer differs from writeCrustVdb's";
    ASSERT_EQ(rejection(good), "");

    // The state grid's first node: background, tile and child counts, root key, the level-5
    // node's child and value masks (4096 bytes each), a compression byte and its empty tile
    // value chunk (length 16: a blosc header for 0 bytes).
    std::size_t chunk = 0;
    for (std::size_t i = 1; i + 24 <= payload.size() && !chunk; ++i)
        if (load<std::int64_t>(payload, i) == 16 && payload[i + 8] == 2 && load<std::uint32_t>(payload, i + 12) == 0 &&
            load<std::uint32_t>(payload, i + 20) == 16 && payload[i - 1] == 0)
            chunk = i;
    ASSERT_GT(chunk, 2u * 4096 + 30) << "no empty blosc chunk of a level-5 node in the good file";
    const std::size_t valueMask = chunk - 1 - 4096, rootKey = valueMask - 4096 - 12, children = rootKey - 4,
                      background = rootKey - 9;
    ASSERT_EQ(load<std::uint32_t>(payload, children), 1u);
    ASSERT_EQ(load<std::int32_t>(payload, rootKey), 0);
    const auto at = [&payload](const std::string& text) {
        const std::size_t p = payload.find(text);
        EXPECT_NE(p, std::string::npos) << text;
        return p + text.size();
    };

    struct Edit {
        const char* name;
        std::string bytes;
        const char* expected; // part of the message
    };
    std::vector<Edit> edits;
    auto edit = [&](const char* name, const char* expected, auto&& change) {
        std::string b = payload;
        change(b);
        edits.push_back({name, withTrailer(b), expected});
    };
    edit("raw chunk longer than its buffer", "raw chunk of 5018 bytes where 0 are expected",
         [&](std::string& b) { store<std::int64_t>(b, chunk, -5018); });
    edit("chunk length past the end", "runs past the end", [&](std::string& b) { store<std::int64_t>(b, chunk, std::int64_t(1) << 46); });
    edit("blosc header promising more bytes", "blosc chunk header",
         [&](std::string& b) { store<std::uint32_t>(b, chunk + 20, 4096); });
    edit("blosc header for other data", "blosc chunk header", [&](std::string& b) { store<std::uint32_t>(b, chunk + 12, 512); });
    edit("active tile", "active tile", [&](std::string& b) { b[valueMask + 100] = char(0x10); });
    edit("four billion root children", "root children", [&](std::string& b) { store<std::uint32_t>(b, children, 0xFFFFFFFFu); });
    edit("unaligned root key", "root key", [&](std::string& b) { store<std::int32_t>(b, rootKey, 8); });
    edit("root key beyond any grid", "root key", [&](std::string& b) { store<std::int32_t>(b, rootKey + 4, -(1 << 30)); });
    edit("bool byte 2", "not a bool", [&](std::string& b) { b[background] = 2; });
    edit("compression byte 9", "value compression byte", [&](std::string& b) { b[chunk - 1] = 9; });
    edit("malformed UUID", "UUID", [&](std::string& b) { b[8 + 4 + 8 + 1 + 8] = 'x'; });
    edit("metadata string of 2 GB", "runs past the end",
         [&](std::string& b) { store<std::uint32_t>(b, at("quadcrust_source\x06\0\0\0string"s), 0x7FFFFFFFu); });
    edit("delayed-load count of 2^30 leaves", "delayed-load",
         [&](std::string& b) { store<std::uint32_t>(b, at("__delayedload") + 4, 1u << 30); });
    edit("second grid renamed", "is not \"normals\"", [&](std::string& b) { b[at("\x07\0\0\0normals"s) - 1] = 'z'; });
    edit("bytes after the last grid", "after the last grid", [](std::string& b) { b += "trailing"; });

    for (const Edit& e : edits) {
        const std::string message = rejection(e.bytes);
        EXPECT_NE(message.find(e.expected), std::string::npos) << e.name << ": " << (message.empty() ? "accepted" : message);
        EXPECT_NE(message.find("stream byte"), std::string::npos) << e.name << ": " << message;
    }
}

// Crafted files: fuzzer findings given a valid trailer (`scripts/fuzz.sh N vdb-payload`), kept
// in regressions/crafted/ (the names say what OpenVDB 10 did with them before the stream
// check): raw_chunk_overflows_buffer.vdb (heap-buffer-overflow in io::bloscFromStream, from
// InternalNode::readTopology), blosc_length_94tb.vdb and metadata_value_1g.vdb (allocations
// of terabytes and gigabytes), metadata_type_name_1_6g.vdb (a hang), leaf_mask_differs_oom.vdb
// (out of memory), root_child_leaked.vdb (a leaked root child), buffer_count_not_one.vdb and
// truncated_in_topology.vdb. The stream check rejects them all before OpenVDB parses a byte,
// so the test runs under AddressSanitizer too, leak checks included.
TEST(CrustVdbRegressions, CraftedFilesAreRejected)
{
    std::size_t n = 0;
    for (const auto& e : fs::directory_iterator(kDir + "crafted")) {
        if (e.path().extension() != ".vdb") continue;
        ++n;
        const std::string message = rejection(test::readFile(e.path().string()));
        EXPECT_FALSE(message.empty()) << e.path().filename() << " was accepted";
        EXPECT_NE(message.rfind("not a crust file as quadcrust writes it: ", 0), std::string::npos)
            << e.path().filename() << ": not rejected by the stream check: " << message;
    }
    EXPECT_GE(n, 8u) << "crafted inputs missing in " << kDir << "crafted";
}

// A crust with some hundred leaves and node normals (so the delayed-load metadata OpenVDB
// writes is blosc-compressed) passes the stream check and reads back cell for cell.
TEST(CrustVdbRegressions, LargerCrustPassesTheCheck)
{
    const io::RawGeometry g = io::makeTorus(1.0, 0.35, 96, 48);
    voxel::VoxelizeOptions vo;
    vo.resolution = 160;
    const voxel::VoxelizeResult r = voxel::voxelize(g, vo);
    const voxel::NodeComplex nodes(r.crust);
    const voxel::NodeNormals normals = voxel::computeNodeNormals(g, r.crust, nodes);
    const std::string path = test::tempDir() + "/larger.vdb";
    voxel::writeCrustVdb(path, r.crust, {}, &nodes, &normals);
    const std::string bytes = test::readFile(path);
    const std::size_t dl = bytes.find("__delayedload");
    ASSERT_NE(dl, std::string::npos);
    const std::uint32_t leaves = load<std::uint32_t>(bytes, dl + 13 + 4);
    ASSERT_GT(leaves, 128u) << "too few leaves for a compressed delayed-load mask";
    ASSERT_GT(load<std::uint32_t>(bytes, dl + 13 + 8), 0u) << "delayed-load mask not compressed";
    const voxel::CrustFile back = voxel::readCrustVdb(path);
    EXPECT_EQ(back.crust.cells(), r.crust.cells());
    EXPECT_EQ(back.crust.solidCells(), r.crust.solidCells());
}

// Zip-compressed grids: OpenVDB writes them where blosc is not available, and the stream check
// accepts them (zlib's uncompress is bounded by both lengths). The same crust re-written with
// zip instead of blosc reads back cell for cell; byte flips inside its grids (with a valid
// trailer) give the crust or a one-line InputError, never another outcome.
TEST(CrustVdbRegressions, ZipCompressedGridsReadAndDamagedOnesAreRejected)
{
    openvdb::initialize();
    const std::string& good = goodFile();
    std::string zipped;
    {
        std::istringstream in(good.substr(0, good.size() - 24), std::ios_base::binary);
        openvdb::io::Stream reader(in, /*delayLoad=*/false);
        openvdb::GridPtrVecPtr grids = reader.getGrids();
        openvdb::MetaMap::Ptr meta = reader.getMetadata();
        ASSERT_TRUE(grids && meta);
        std::ostringstream out(std::ios_base::binary);
        openvdb::io::Stream writer(out);
        writer.setCompression(openvdb::io::COMPRESS_ZIP | openvdb::io::COMPRESS_ACTIVE_MASK);
        writer.write(*grids, *meta);
        zipped = withTrailer(out.str());
    }
    ASSERT_NE(zipped, good);
    const std::string path = test::tempDir() + "/zipped.vdb";
    {
        std::ofstream f(path, std::ios::binary);
        f.write(zipped.data(), std::streamsize(zipped.size()));
    }
    const std::string goodPath = test::tempDir() + "/good_for_zip.vdb";
    {
        std::ofstream f(goodPath, std::ios::binary);
        f.write(good.data(), std::streamsize(good.size()));
    }
    const voxel::CrustFile a = voxel::readCrustVdb(goodPath), b = voxel::readCrustVdb(path);
    EXPECT_EQ(b.crust.solidCount(), a.crust.solidCount());
    EXPECT_EQ(b.crust.bridgeCount(), a.crust.bridgeCount());
    EXPECT_EQ(b.crust.solidCells(), a.crust.solidCells());
    EXPECT_EQ(b.info.inputHash, a.info.inputHash);

    const std::string payload = zipped.substr(0, zipped.size() - 24);
    const std::size_t grids = payload.find("state");
    ASSERT_NE(grids, std::string::npos);
    int rejected = 0;
    for (std::size_t k = 0; k < 300; ++k) {
        std::string b2 = payload;
        const std::size_t at = grids + (payload.size() - grids) * k / 300;
        b2[at] = char(b2[at] ^ 0x5A);
        bool accepted = true;
        EXPECT_EQ(readOutcome(withTrailer(b2), &accepted), "") << "byte " << at;
        rejected += !accepted;
    }
    EXPECT_GT(rejected, 0);
}

