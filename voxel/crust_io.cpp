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

#include <openvdb/io/Stream.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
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
// bytes that are exactly what writeCrustVdb wrote. OpenVDB readers ignore trailing bytes.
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
    std::ifstream is(path, std::ios_base::binary);
    if (!is) throw InputError(path, "cannot open the crust file");
    {
        // === Check the trailer before OpenVDB parses anything (see kTrailerMagic)
        is.seekg(0, std::ios_base::end);
        const std::streamoff size = is.tellg();
        char t[kTrailerBytes];
        if (size < std::streamoff(kTrailerBytes) || !is.seekg(size - std::streamoff(kTrailerBytes)) ||
            !is.read(t, kTrailerBytes) || std::memcmp(t, kTrailerMagic, sizeof kTrailerMagic) != 0)
            throw InputError(path, "no quadcrust trailer: not a crust written by quadcrust voxelize, or truncated");
        const std::uint64_t payload = loadLE64(t + 8);
        if (payload != std::uint64_t(size) - kTrailerBytes)
            throw InputError(path, "truncated or damaged crust file (length in the trailer differs)");
        is.seekg(0);
        std::uint64_t h = 0xcbf29ce484222325ull;
        std::vector<char> buf(std::size_t(1) << 20);
        for (std::uint64_t left = payload; left > 0;) {
            const std::size_t n = std::size_t(std::min<std::uint64_t>(left, buf.size()));
            if (!is.read(buf.data(), std::streamsize(n))) throw InputError(path, "cannot read the crust file");
            hashBytes(h, buf.data(), n);
            left -= n;
        }
        if (h != loadLE64(t + 16)) throw InputError(path, "damaged crust file (checksum differs)");
        is.seekg(0);
    }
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
    if (!(g.voxelSize > 0) || g.dims[0] < 1 || g.dims[1] < 1 || g.dims[2] < 1 || g.dims[0] > kMaxGridDim ||
        g.dims[1] > kMaxGridDim || g.dims[2] > kMaxGridDim)
        throw InputError(path, "invalid grid metadata");
    state->tree().voxelizeActiveTiles();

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
