// SPDX-License-Identifier: MPL-2.0
/// @file crust_io.cpp
/// @brief .vdb writing and reading of crusts (see crust_io.h).
#include "voxel/crust_io.h"

#include "io/detail/atomic_file.h"
#include "io/errors.h"
#include "io/raw_geometry.h"
#include "voxel/detail/crust_impl.h"
#include "voxel/node_complex.h"
#include "voxel/normals.h"

#include <blosc.h>
#include <openvdb/io/Compression.h>
#include <openvdb/io/Stream.h>
#include <openvdb/points/StreamCompression.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <streambuf>
#include <string_view>
#include <vector>

namespace quadcrust::voxel {

namespace {

void hashBytes(std::uint64_t& h, const void* data, std::size_t n)
{
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
}

// Trailer after the OpenVDB stream: magic, payload length, FNV-1a of the payload (all
// little-endian). OpenVDB's stream parser trusts the lengths and counts in the file (a damaged
// or truncated file makes it allocate gigabytes or read garbage), so readCrustVdb hands it only
// bytes that are exactly what some writer checksummed, and that StreamCheck (below) finds laid
// out as writeCrustVdb lays them out. OpenVDB readers ignore trailing bytes.
constexpr char kTrailerMagic[8] = {'Q', 'C', 'R', 'U', 'S', 'T', '0', '1'};
constexpr std::size_t kTrailerBytes = 24;

std::uint64_t loadLE64(const char* p)
{
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
    return v;
}

void appendLE64(std::string& s, std::uint64_t v)
{
    for (int i = 0; i < 8; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
}

// === Structure check of the OpenVDB stream
//
// The trailer only proves that the bytes are the ones some writer checksummed. OpenVDB 10's
// stream parser then trusts every count, length and flag in them: a crafted file (valid
// trailer, edited stream) makes it allocate terabytes, copy a chunk longer than its buffer in
// io::bloscFromStream (10.0 never compares an uncompressed chunk's length with the buffer),
// leak nodes with repeated origins, loop over four billion tiles, or load bools that are
// neither 0 nor 1; the library has no option to bound any of it. So StreamCheck walks the
// stream first, field by field in the order OpenVDB will read it (file format 224: Archive
// header, MetaMap, GridDescriptor, grid metadata, Transform, Tree topology, leaf buffers), and
// accepts only the structure writeCrustVdb writes: the "state" grid and optionally "normals",
// mask compression on, no active tiles, root children aligned, sorted and near the grid, every
// chunk length inside the stream and equal to what OpenVDB expects.
static_assert(openvdb::OPENVDB_FILE_VERSION == 224,
              "StreamCheck follows the OpenVDB file format 224; check it against the new version");

class StreamCheck {
public:
    StreamCheck(const std::string& path, const char* data, std::size_t size)
        : mPath(path), mData(data), mEnd(size)
    {}

    void run()
    {
        header();
        metaMap(false);
        const auto grids = pod<std::int32_t>("grid count");
        if (grids != 1 && grids != 2)
            fail(std::to_string(grids) + " grids (a crust has \"state\" and optionally \"normals\")");
        grid({"state", "Tree_bool_5_4_3", 1, true});
        if (grids == 2) grid({"normals", "Tree_vec3s_5_4_3", 12, false});
        mField = mPos;
        if (mPos != mEnd) fail(std::to_string(mEnd - mPos) + " bytes after the last grid");
    }

private:
    struct GridKind {
        const char* name;
        const char* type;
        std::size_t valueBytes; // sizeof(ValueType)
        bool isBool;
    };
    struct Leaf {
        openvdb::Coord origin;
        const char* mask; // the 64-byte value mask read with the topology
    };

    // --- Bytes
    [[noreturn]] void fail(const std::string& what) const
    {
        throw InputError(mPath, "not a crust file as quadcrust writes it: " + what + " (stream byte " +
                                    std::to_string(mField) + ")");
    }
    const char* take(std::size_t n, const char* what)
    {
        mField = mPos;
        if (n > mEnd - mPos)
            fail(std::string(what) + " of " + std::to_string(n) + " bytes runs past the end of the data");
        const char* p = mData + mPos;
        mPos += n;
        return p;
    }
    template <class T> T pod(const char* what)
    {
        T v;
        std::memcpy(&v, take(sizeof v, what), sizeof v);
        return v;
    }
    std::string_view string(const char* what, std::uint32_t maxBytes)
    {
        const auto n = pod<std::uint32_t>(what);
        if (n > maxBytes) fail(std::string(what) + " of " + std::to_string(n) + " bytes");
        return {take(n, what), n};
    }
    void boolByte(const char* what)
    {
        const auto b = pod<std::uint8_t>(what);
        if (b > 1) fail(std::string(what) + " is the byte " + std::to_string(b) + ", not a bool");
    }
    void value(const GridKind& k, const char* what)
    {
        if (k.isBool) boolByte(what);
        else take(k.valueBytes, what);
    }
    std::size_t left() const { return mEnd - mPos; }

    // --- Archive::readHeader: magic, versions, offsets flag, UUID (parsed by boost, which
    // fails the stream on anything but 8-4-4-4-12 hex digits)
    void header()
    {
        if (pod<std::int64_t>("magic number") != openvdb::OPENVDB_MAGIC) fail("no VDB magic number");
        const auto version = pod<std::uint32_t>("file version");
        if (version != openvdb::OPENVDB_FILE_VERSION)
            fail("file format version " + std::to_string(version) + ", expected " +
                 std::to_string(openvdb::OPENVDB_FILE_VERSION));
        pod<std::uint32_t>("library major version");
        pod<std::uint32_t>("library minor version");
        if (pod<std::uint8_t>("grid offsets flag") != 0) fail("grid offsets (a stream has none)");
        const char* u = take(36, "UUID");
        for (int i = 0; i < 36; ++i) {
            const bool dash = i == 8 || i == 13 || i == 18 || i == 23;
            if (dash ? u[i] != '-' : !std::isxdigit(static_cast<unsigned char>(u[i]))) fail("malformed UUID");
        }
    }

    // --- MetaMap::readMeta: count, then per entry name, type name, byte count, value; names in
    // increasing order (a std::map). TypedMetadata reads sizeof(T) whatever the byte count says.
    void metaMap(bool gridLevel)
    {
        const auto count = pod<std::uint32_t>("metadata count");
        if (count > 64) fail(std::to_string(count) + " metadata entries");
        std::string previous;
        for (std::uint32_t i = 0; i < count; ++i) {
            const std::string name(string("metadata name", 256));
            if (name.empty() || (i > 0 && name <= previous)) fail("metadata names not strictly increasing");
            previous = name;
            const std::string_view type = string("metadata type name", 64);
            const auto bytes = pod<std::uint32_t>("metadata size");
            const std::size_t start = mPos, end = mEnd;
            take(bytes, "metadata value");
            mPos = start;
            mEnd = start + bytes;
            std::size_t fixed = 0;
            if (type == "string") take(bytes, "string");
            else if (type == "bool" && bytes == 1) boolByte("bool metadata");
            else if (type == "__delayedload" && gridLevel) delayedLoad(bytes);
            else if (type == "int32") fixed = 4;
            else if (type == "int64" || type == "double") fixed = 8;
            else if (type == "vec3i") fixed = 12;
            else if (type == "vec3d") fixed = 24;
            else
                fail("metadata \"" + name + "\" of type \"" + std::string(type) + "\" and " + std::to_string(bytes) +
                     " bytes");
            if (fixed) {
                if (bytes != fixed)
                    fail("metadata \"" + name + "\" has " + std::to_string(bytes) + " bytes, its type " +
                         std::to_string(fixed));
                take(fixed, "metadata value");
            }
            if (mPos != mEnd) fail("metadata \"" + name + "\" is shorter than its " + std::to_string(bytes) + " bytes");
            mEnd = end;
        }
    }

    // DelayedLoadMetadata::readValue: leaf count, mask bytes (raw or a blosc chunk), compressed
    // sizes (raw, a blosc chunk, or none); it allocates for the count before reading anything.
    void delayedLoad(std::uint32_t bytes)
    {
        if (bytes == 0) return;
        const auto count = pod<std::uint32_t>("delayed-load leaf count");
        mDelayedLoadCount = count;
        const auto maskBytes = pod<std::uint32_t>("delayed-load mask size");
        if (maskBytes > 0) bloscChunk(take(maskBytes, "delayed-load mask"), maskBytes, count, true);
        else take(count, "delayed-load mask");
        const auto sizeBytes = pod<std::uint32_t>("delayed-load sizes size");
        if (sizeBytes == std::numeric_limits<std::uint32_t>::max()) return;
        if (sizeBytes > 0)
            bloscChunk(take(sizeBytes, "delayed-load sizes"), sizeBytes, std::size_t(count) * 8, true);
        else take(std::size_t(count) * 8, "delayed-load sizes");
    }

    // --- GridDescriptor::read, Archive::readGridCompression, the grid's metadata and transform,
    // Tree::readTopology, Tree::readBuffers
    void grid(const GridKind& k)
    {
        if (string("grid name", 256) != k.name)
            fail(std::string("grid ") + (k.isBool ? "1" : "2") + " is not \"" + k.name + "\"");
        if (string("grid type", 256) != k.type) fail(std::string("grid \"") + k.name + "\" is not a " + k.type);
        if (!string("instance parent", 256).empty()) fail("an instanced grid");
        for (int i = 0; i < 3; ++i)
            if (pod<std::int64_t>("grid offset") != 0) fail("grid offsets (a stream has none)");
        using namespace openvdb::io;
        mCompression = pod<std::uint32_t>("compression flags");
        const std::uint32_t known = COMPRESS_ZIP | COMPRESS_ACTIVE_MASK | COMPRESS_BLOSC;
        if (!(mCompression & COMPRESS_ACTIVE_MASK) || (mCompression & ~known) ||
            ((mCompression & COMPRESS_ZIP) && (mCompression & COMPRESS_BLOSC)))
            fail("compression flags " + std::to_string(mCompression));
        mDelayedLoadCount = -1;
        metaMap(true);
        const std::string_view map = string("transform type", 256);
        if (map == "UniformScaleTranslateMap") take(6 * 24, "transform");
        else if (map == "UniformScaleMap") take(5 * 24, "transform");
        else fail("transform " + std::string(map));
        tree(k);
    }

    void tree(const GridKind& k)
    {
        if (pod<std::int32_t>("buffer count") != 1) fail("buffer count other than 1");
        // RootNode::readTopology: background, tile count, child count, tiles, children.
        value(k, "background");
        const auto tiles = pod<std::uint32_t>("root tile count");
        const auto children = pod<std::uint32_t>("root child count");
        // Bound the counts by the bytes left (a tile takes 13 bytes or more, a child 8204):
        // OpenVDB loops over them, allocating a 256 KiB node per child.
        if (tiles > left() / (13 + k.valueBytes))
            fail(std::to_string(tiles) + " root tiles in the " + std::to_string(left()) + " bytes left");
        if (children > left() / (12 + 2 * 4096))
            fail(std::to_string(children) + " root children in the " + std::to_string(left()) + " bytes left");
        std::vector<openvdb::Coord> tileKeys;
        for (std::uint32_t i = 0; i < tiles; ++i) {
            tileKeys.push_back(rootKey(tileKeys.empty() ? nullptr : &tileKeys.back()));
            value(k, "tile value");
            if (pod<std::uint8_t>("tile state") != 0) fail("an active root tile (quadcrust writes cells, not tiles)");
        }
        std::vector<Leaf> leaves;
        openvdb::Coord previous;
        for (std::uint32_t i = 0; i < children; ++i) {
            const openvdb::Coord origin = rootKey(i > 0 ? &previous : nullptr);
            if (std::binary_search(tileKeys.begin(), tileKeys.end(), origin))
                fail("a root child where there is a tile");
            previous = origin;
            internal(k, 5, origin, leaves);
        }
        if (mDelayedLoadCount >= 0 && std::uint64_t(mDelayedLoadCount) != leaves.size())
            fail("delayed-load metadata for " + std::to_string(mDelayedLoadCount) + " leaves, the tree has " +
                 std::to_string(leaves.size()));
        // RootNode/InternalNode::readBuffers visit the leaves in topology order (root children
        // in key order, which they are in).
        for (const Leaf& leaf : leaves) {
            if (std::memcmp(take(64, "leaf value mask"), leaf.mask, 64) != 0)
                fail("leaf value mask differs from the topology's");
            if (k.isBool) {
                // LeafNode<bool>::readBuffers: mask, origin (overwrites the node's), value bits
                openvdb::Coord o;
                for (int a = 0; a < 3; ++a) o[a] = pod<std::int32_t>("leaf origin");
                if (o != leaf.origin) fail("leaf origin differs from its place in the tree");
                take(64, "leaf values");
            } else {
                std::size_t active = 0;
                for (int b = 0; b < 64; ++b)
                    active += std::size_t(__builtin_popcount(static_cast<unsigned char>(leaf.mask[b])));
                values(k, 512, active);
            }
        }
    }

    // Root table keys: OpenVDB stores them as read, so they must be child origins (multiples
    // of 4096), strictly increasing, and near the grid: crust cells lie in
    // [-kMaxGridDim, 2 kMaxGridDim) and BlockIndex keys need |c| < 2^23.
    openvdb::Coord rootKey(const openvdb::Coord* previous)
    {
        openvdb::Coord c;
        for (int a = 0; a < 3; ++a) c[a] = pod<std::int32_t>("root key");
        constexpr std::int32_t kLimit = std::int32_t(4 * kMaxGridDim);
        for (int a = 0; a < 3; ++a)
            if ((c[a] & 4095) != 0 || c[a] < -kLimit || c[a] >= kLimit)
                fail("root key (" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) +
                     ")");
        if (previous && !(*previous < c)) fail("root keys not strictly increasing");
        return c;
    }

    // InternalNode::readTopology: child mask, value mask, the node's tile values, children in
    // mask order (level 5: 32^3 entries of 128^3 cells, level 4: 16^3 entries of 8^3 cells).
    void internal(const GridKind& k, int log2, const openvdb::Coord& origin, std::vector<Leaf>& leaves)
    {
        const std::size_t n = std::size_t(1) << (3 * log2), maskBytes = n / 8;
        const int childLog2 = log2 == 5 ? 7 : 3;
        const char* childMask = take(maskBytes, "child mask");
        const char* valueMask = take(maskBytes, "value mask");
        for (std::size_t b = 0; b < maskBytes; ++b)
            if (valueMask[b] != 0) fail("an active tile (quadcrust writes cells, not tiles)");
        values(k, n, 0);
        for (std::size_t i = 0; i < n; ++i) {
            if (!(static_cast<unsigned char>(childMask[i >> 3]) >> (i & 7) & 1)) continue;
            const int m = (1 << log2) - 1, x = int(i >> (2 * log2)), y = int(i >> log2) & m, z = int(i) & m;
            const openvdb::Coord child = origin.offsetBy(x << childLog2, y << childLog2, z << childLog2);
            if (log2 == 5) internal(k, 4, child, leaves);
            else leaves.push_back({child, take(64, "leaf value mask")}); // LeafNode::readTopology
        }
    }

    // io::readCompressedValues with mask compression: a per-node byte saying which inactive
    // values follow (0-6, see io::NO_MASK_OR_INACTIVE_VALS), those values, a selection mask,
    // then the active values (all values for 6) through io::readData.
    void values(const GridKind& k, std::size_t n, std::size_t active)
    {
        const auto how = pod<std::int8_t>("value compression byte");
        if (how < 0 || how > 6) fail("value compression byte " + std::to_string(int(how)));
        if (how == 2 || how == 4 || how == 5) value(k, "inactive value");
        if (how == 5) value(k, "inactive value");
        if (how >= 3 && how <= 5) take(n / 8, "selection mask");
        const std::size_t count = how == 6 ? n : active;
        // Bools inside a compressed chunk could not be checked for 0/1; quadcrust's bool
        // leaves store bit masks and its internal nodes have no active tiles.
        if (k.isBool && count > 0) fail("bool values in a data chunk");
        chunk(count * k.valueBytes);
    }

    // io::readData: without zip or blosc the raw bytes; otherwise an int64 length, negative
    // for raw bytes, then the bytes.
    void chunk(std::size_t expected)
    {
        using namespace openvdb::io;
        if (!(mCompression & (COMPRESS_ZIP | COMPRESS_BLOSC))) {
            take(expected, "values");
            return;
        }
        const auto length = pod<std::int64_t>("chunk length");
        if (length <= 0) {
            if (std::uint64_t(0) - std::uint64_t(length) != expected)
                fail("raw chunk of " + std::to_string(std::uint64_t(0) - std::uint64_t(length)) + " bytes where " +
                     std::to_string(expected) + " are expected");
            take(expected, "raw chunk");
        } else {
            const char* c = take(std::size_t(length), "chunk");
            // zlib's uncompress() is bounded by both lengths; blosc needs its header checked.
            if (mCompression & COMPRESS_BLOSC) bloscChunk(c, std::size_t(length), expected, false);
        }
    }

    // blosc_decompress_ctx() takes the compressed size from the chunk's 16-byte header, not
    // from the caller, and reads that many bytes: the header must agree with the chunk's real
    // length and with the size OpenVDB expects. These are blosc_cbuffer_validate()'s checks,
    // the precondition blosc documents for safe decompression (its own fuzzer relies on it).
    // With @p padded (compression::bloscCompress, used for the delayed-load metadata) inputs
    // under 128 bytes were padded to 128, and the reader's buffer has room for that.
    void bloscChunk(const char* c, std::size_t length, std::size_t expected, bool padded)
    {
        if (length < BLOSC_MIN_HEADER_LENGTH) fail("blosc chunk of " + std::to_string(length) + " bytes");
        auto le32 = [c](int at) {
            std::uint32_t v = 0;
            for (int i = 3; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(c[at + i]);
            return v;
        };
        const unsigned version = static_cast<unsigned char>(c[0]), flags = static_cast<unsigned char>(c[2]);
        const std::uint32_t nbytes = le32(4), cbytes = le32(12);
        const std::size_t pad = openvdb::compression::BLOSC_PAD_BYTES;
        const bool sizeOk = nbytes == expected || (padded && expected < pad && nbytes == pad);
        if (version != BLOSC_VERSION_FORMAT || !sizeOk || cbytes != length ||
            ((flags & BLOSC_MEMCPYED) && std::size_t(cbytes) != std::size_t(nbytes) + BLOSC_MIN_HEADER_LENGTH))
            fail("blosc chunk header (version " + std::to_string(version) + ", " + std::to_string(nbytes) + " bytes in " +
                 std::to_string(cbytes) + ") for " + std::to_string(expected) + " bytes in " + std::to_string(length));
    }

    const std::string& mPath;
    const char* mData;
    std::size_t mEnd;
    std::size_t mPos = 0;
    std::size_t mField = 0; // start of the field being read, for messages
    std::uint32_t mCompression = 0;
    std::int64_t mDelayedLoadCount = -1;
};

// A read-only, seekable stream over the checked bytes, so that OpenVDB parses exactly them.
class MemoryBuf : public std::streambuf {
public:
    MemoryBuf(char* data, std::size_t size) { setg(data, data, data + size); }

protected:
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override
    {
        const char* from = dir == std::ios_base::beg ? eback() : dir == std::ios_base::cur ? gptr() : egptr();
        const off_type at = (from - eback()) + off;
        if (at < 0 || at > egptr() - eback()) return pos_type(off_type(-1));
        setg(eback(), eback() + at, egptr());
        return pos_type(at);
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode mode) override
    {
        return seekoff(off_type(pos), std::ios_base::beg, mode);
    }
};

} // namespace

std::string inputHash(const io::RawGeometry& geom)
{
    std::uint64_t h = 0xcbf29ce484222325ull;
    hashBytes(h, geom.positions.data(), geom.positions.size() * sizeof(geom.positions[0]));
    hashBytes(h, geom.faceOffsets.data(), geom.faceOffsets.size() * sizeof(std::uint32_t));
    hashBytes(h, geom.faceIndices.data(), geom.faceIndices.size() * sizeof(std::uint32_t));
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

void writeCrustVdb(const std::string& path, const Crust& crust, const CrustFileInfo& info,
                   const NodeComplex* nodes, const NodeNormals* normals)
{
    detail::ensureOpenVdb();
    const GridSpec& g = crust.grid();
    openvdb::GridPtrVec grids;
    openvdb::BoolGrid::Ptr state = crust.impl().state->deepCopy();
    state->setName("state");
    state->setTransform(detail::crustTransform(g));
    grids.push_back(state);
    if (nodes && normals && normals->normals.size() == nodes->size()) {
        auto ng = openvdb::Vec3SGrid::create(openvdb::Vec3s(0, 0, 0));
        ng->setName("normals");
        ng->setVectorType(openvdb::VEC_COVARIANT_NORMALIZE);
        auto xf = openvdb::math::Transform::createLinearTransform(g.voxelSize);
        xf->postTranslate(openvdb::Vec3d(g.origin[0], g.origin[1], g.origin[2]));
        ng->setTransform(xf);
        auto acc = ng->getAccessor();
        for (std::size_t n = 0; n < nodes->size(); ++n)
            if (normals->has(std::uint32_t(n))) {
                const auto& v = normals->normals[n];
                acc.setValue(detail::toVdb(nodes->corner(NodeComplex::NodeId(n))), openvdb::Vec3s(v[0], v[1], v[2]));
            }
        grids.push_back(ng);
    }
    openvdb::MetaMap meta;
    meta.insertMeta("quadcrust_origin", openvdb::Vec3DMetadata(openvdb::Vec3d(g.origin[0], g.origin[1], g.origin[2])));
    meta.insertMeta("quadcrust_voxel_size", openvdb::DoubleMetadata(g.voxelSize));
    meta.insertMeta("quadcrust_dims", openvdb::Vec3IMetadata(openvdb::Vec3i(int(g.dims[0]), int(g.dims[1]), int(g.dims[2]))));
    meta.insertMeta("quadcrust_resolution", openvdb::Int64Metadata(info.resolution));
    meta.insertMeta("quadcrust_close_gaps", openvdb::DoubleMetadata(info.closeGaps));
    meta.insertMeta("quadcrust_gamma", openvdb::Int32Metadata(info.gamma));
    meta.insertMeta("quadcrust_source", openvdb::StringMetadata(info.source));
    meta.insertMeta("quadcrust_input_hash", openvdb::StringMetadata(info.inputHash));

    std::ostringstream os(std::ios_base::binary);
    openvdb::io::Stream(os).write(grids, meta);
    std::string bytes = os.str();
    std::uint64_t h = 0xcbf29ce484222325ull;
    hashBytes(h, bytes.data(), bytes.size());
    const std::uint64_t payload = bytes.size();
    bytes.append(kTrailerMagic, sizeof kTrailerMagic);
    appendLE64(bytes, payload);
    appendLE64(bytes, h);
    io::detail::AtomicFile out(path);
    out.write(bytes);
    out.commit();
}

CrustFile readCrustVdb(const std::string& path, const io::RawGeometry* geom, const CrustOptions& opts)
{
    detail::ensureOpenVdb();
    std::ifstream file(path, std::ios_base::binary);
    if (!file) throw InputError(path, "cannot open the crust file");
    // === Check the trailer before OpenVDB parses anything (see kTrailerMagic)
    file.seekg(0, std::ios_base::end);
    const std::streamoff size = file.tellg();
    char t[kTrailerBytes];
    if (size < std::streamoff(kTrailerBytes) || !file.seekg(size - std::streamoff(kTrailerBytes)) ||
        !file.read(t, kTrailerBytes) || std::memcmp(t, kTrailerMagic, sizeof kTrailerMagic) != 0)
        throw InputError(path, "no quadcrust trailer: not a crust written by quadcrust voxelize, or truncated");
    const std::uint64_t payload = loadLE64(t + 8);
    if (payload != std::uint64_t(size) - kTrailerBytes)
        throw InputError(path, "truncated or damaged crust file (length in the trailer differs)");
    std::string bytes(std::size_t(payload), '\0');
    if (!file.seekg(0) || !file.read(bytes.data(), std::streamsize(payload)))
        throw InputError(path, "cannot read the crust file");
    std::uint64_t h = 0xcbf29ce484222325ull;
    hashBytes(h, bytes.data(), bytes.size());
    if (h != loadLE64(t + 16)) throw InputError(path, "damaged crust file (checksum differs)");
    file.close();
    // === Check the stream's structure (see StreamCheck), then let OpenVDB parse the same bytes
    StreamCheck(path, bytes.data(), bytes.size()).run();
    MemoryBuf buf(bytes.data(), bytes.size());
    std::istream is(&buf);
    openvdb::GridPtrVecPtr grids;
    openvdb::MetaMap::Ptr meta;
    try {
        openvdb::io::Stream stream(is, /*delayLoad=*/false);
        grids = stream.getGrids();
        meta = stream.getMetadata();
    } catch (const std::exception& e) {
        throw InputError(path, std::string("not a readable .vdb file (") + e.what() + ")");
    }
    openvdb::BoolGrid::Ptr state;
    for (const auto& base : *grids)
        if (base->getName() == "state") state = openvdb::gridPtrCast<openvdb::BoolGrid>(base);
    if (!state) throw InputError(path, "no bool grid named \"state\": not a quadcrust crust file");

    CrustFile out;
    GridSpec g;
    try {
        const auto o = meta->metaValue<openvdb::Vec3d>("quadcrust_origin");
        const auto d = meta->metaValue<openvdb::Vec3i>("quadcrust_dims");
        g.origin = {o[0], o[1], o[2]};
        g.voxelSize = meta->metaValue<double>("quadcrust_voxel_size");
        g.dims = {d[0], d[1], d[2]};
        out.info.resolution = meta->metaValue<openvdb::Int64>("quadcrust_resolution");
        out.info.closeGaps = meta->metaValue<double>("quadcrust_close_gaps");
        out.info.gamma = meta->metaValue<openvdb::Int32>("quadcrust_gamma");
        out.info.source = meta->metaValue<std::string>("quadcrust_source");
        out.info.inputHash = meta->metaValue<std::string>("quadcrust_input_hash");
    } catch (const std::exception& e) {
        throw InputError(path, std::string("missing quadcrust metadata (") + e.what() + ")");
    }
    if (!(g.voxelSize > 0) || !std::isfinite(g.voxelSize) || !std::isfinite(g.origin[0]) || !std::isfinite(g.origin[1]) ||
        !std::isfinite(g.origin[2]) || g.dims[0] < 1 || g.dims[1] < 1 || g.dims[2] < 1 || g.dims[0] > kMaxGridDim ||
        g.dims[1] > kMaxGridDim || g.dims[2] > kMaxGridDim)
        throw InputError(path, "invalid grid metadata");

    if (geom) {
        if (!out.info.inputHash.empty() && out.info.inputHash != inputHash(*geom))
            throw InputError(path, "crust was built from a different input (input hash differs)");
        out.crust = Crust::rasterize(*geom, g, opts);
        // The file's solid cells must be exactly what rasterising the input gives.
        Crust fromFile;
        fromFile.impl().grid = g;
        fromFile.impl().state = state;
        detail::rebuildSolidIndex(fromFile.impl());
        if (fromFile.solidCells() != out.crust.solidCells())
            throw InputError(path, "solid cells differ from the input's rasterisation");
        openvdb::BoolTree& dst = out.crust.impl().state->tree();
        dst.topologyUnion(state->tree()); // adds the bridge cells (value false)
        out.crust.impl().bridgeCount = dst.activeVoxelCount() - out.crust.solidCount();
    } else {
        out.crust.impl().grid = g;
        state->setTransform(detail::crustTransform(g));
        state->setName("state");
        out.crust.impl().state = state;
        detail::rebuildSolidIndex(out.crust.impl());
    }
    return out;
}

} // namespace quadcrust::voxel
