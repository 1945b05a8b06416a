// SPDX-License-Identifier: MPL-2.0
/// @file memory_estimate.cpp
/// @brief The phase-by-phase memory model of a crust build (see memory_estimate.h).
#include "voxel/memory_estimate.h"

#include <algorithm>
#include <cmath>

namespace quadcrust::voxel {

MemoryEstimate estimateCrustMemory(const CrustCounts& n, std::uint64_t concurrentTileBlocks, bool tiled,
                                   const MemoryModel& m)
{
    const double V = double(n.vertices), F = double(n.faces), cells = double(n.solidCells);
    const double blocks = double(n.solidBlocks), pairs = double(n.recordPairs);
    const double recV = double(n.recordVertices), threads = double(std::max(1, n.threads));
    const double nodes = double(n.nodes), nodeBlocks = double(n.nodeBlocks);
    const double tree = m.bytesPerBlockTree, index = m.bytesPerBlockIndex;
    // One tree over the crust's regions: root and internal nodes (leaves are counted apart).
    const double treeNodes = m.bytesPerTreeRoot + m.bytesPerTreeRegion * double(std::max<std::uint64_t>(1, n.solidRegions));

    // === Input (RawGeometry as the reader returns it)
    const double input = 24 * V + (n.vertexNormals ? 12 * V : 0) + (n.vertexColors ? 4 * V : 0) +
                         4 * double(n.faceIndices) + 4 * (F + 1);

    // === The finished crust: state tree, dense solid list, block index, CSR records
    const double crust = treeNodes + tree * blocks + 12 * cells + index * blocks + (pairs > 0 ? 4 * cells + 4 * pairs : 0) +
                         (recV > 0 ? 4 * cells + 4 * recV : 0);

    // === Rasterisation: fixed-point copy and point flags, thread-local + merged + state trees,
    // the crust, pair chunks (12 B) next to their CSR rows, counts, vertex row ids and cursors.
    const double rasterise = 25 * V + (threads + 1) * (treeNodes + tree * blocks) + crust + (pairs > 0 ? 12 * pairs + 4 * cells : 0) +
                             (recV > 0 ? 4 * V + 4 * cells : 0);

    // === Gap closing: per dilated block in the tiles processed at once (untiled: everything,
    // and the state tree grows to the dilated set); tiles also keep their bridge lists.
    double closing = crust;
    if (n.dilatedBlocks > 0) {
        closing += m.bytesPerDilatedBlock * double(concurrentTileBlocks) + 2 * treeNodes;
        if (tiled) closing += 12 * double(n.bridgeCells) + tree * double(n.dilatedBlocks) / 2; // stitched bridges
    }

    // === Node normals: node complex (cells 12 B, neighbours 24 B, arc flags 1 B, block index)
    // and its construction trees; per node 40 B results, 12 B normals, visit flags, heap and
    // region lists; face normals.
    const double complex = 37 * nodes + index * nodeBlocks;
    double normals = 0, write = 0;
    if (n.nodeNormals) {
        normals = crust + complex + std::max((threads + 1) * (treeNodes + tree * nodeBlocks), 12 * nodes + 40 * nodes + 16 * nodes) +
                  24 * F;
        // === Write: state copy, the normals grid (dense Vec3s leaves), the serialised file
        // (about 12 B per normal and 100 B per block) held up to three times while streamed.
        const double file = 12 * nodes + 100 * (blocks + nodeBlocks);
        write = crust + complex + 12 * nodes + treeNodes + tree * blocks + treeNodes + m.bytesPerNormalsBlock * nodeBlocks +
                3 * file;
    } else {
        write = crust + treeNodes + tree * blocks + 3 * 100 * blocks;
    }
    // === Preview: the cell list with flags, block masks, the supersampled canvas (fixed size).
    if (n.previewCells > 0) {
        const double preview = 13 * double(n.previewCells) + 120 * blocks + 40.0 * 1600 * 1600;
        write = std::max(write, crust + complex + preview);
    }

    auto bytes = [&m](double b) { return std::uint64_t(std::ceil(b * m.safety)); };
    MemoryEstimate e;
    e.input = bytes(input);
    e.rasterise = bytes(input + rasterise);
    e.closing = bytes(input + closing);
    e.normals = bytes(input + normals);
    e.write = bytes(input + write);
    e.peak = m.processBaseline + std::max({e.rasterise, e.closing, e.normals, e.write});
    return e;
}

} // namespace quadcrust::voxel
