// SPDX-License-Identifier: MPL-2.0
/// @file memory_estimate.h
/// @brief Peak memory of building a crust (`voxelize --memory-budget`), predicted from cheap
/// counts before the big allocations, so that the tile size of gap closing (thesis 10.5.2) can
/// be chosen to fit a budget, or the run refused at once.
///
/// Model. The crust build goes through phases whose live data add up; the peak is the largest
/// phase total. Every term is (count) × (bytes per item), the bytes taken from the data
/// structures (sizeof plus allocator overhead) and checked against measured peak RSS (see
/// kMemoryModel below and tests/tools/voxelize_cli_test.cpp):
/// - input:      positions 24 B, normals 12 B, colours 4 B per vertex; 4 B per face index and
///               per face (the RawGeometry the reader returns; reading transients are smaller).
/// - rasterise:  input + 24 B fixed-point copy and 1 B flag per vertex + thread-local, merged
///               and state trees (bytesPerBlockTree per 8³ block each; a thread-local tree may
///               touch every block) + 12 B per solid cell (dense list) + block index + records:
///               (cell, face) pairs 16 B while they are sorted into CSR rows, 12 B per solid cell
///               for counts and offsets, 12 B per recorded vertex.
/// - closing:    input + crust (state tree, dense list, index, records) + per concurrently
///               processed tile (= min(threads, tiles) tiles, untiled: one "tile" = everything)
///               bytesPerDilatedBlock per 8³ block touched by the dilation in the tile's grown
///               domain (mask tree, OpenVDB dilation buffers, the eroder's per-block neighbour
///               table and masks; untiled also the state tree growing to the dilated set).
/// - normals:    input + crust + node complex (37 B per node + block index) + per-node normal
///               work (53 B per node) + 24 B per face normal.
/// - write:      input + crust + node complex + 12 B per node normal + the normals grid
///               (dense Vec3s blocks, ~6.3 KB per 8³ node block) + the serialised file (about
///               10 B per node measured, modelled 12 B per node + 100 B per block) held in
///               memory up to three times (stream growth and copy).
/// Plus a fixed process baseline (code, shared libraries, OpenVDB registry, TBB) measured
/// on this machine. Estimate vs measured peak RSS (`voxelize --json`, 2 threads, MiB): bunny
/// scan 512³ with normals 420 / 342; without normals 104 / 92; 4% gaps without normals 169 /
/// 128; ABC soup 512³, 0.5% gaps 194 / 152; 320³, 2% gaps, no normals, tiled to fit 95: ≤ 95 / 77.
/// The estimate is meant to be an upper bound; its largest slack is in the normals grid (only
/// nodes with a stored normal get a Vec3s leaf) and the dilation bound. Counts the model cannot know before closing (the bridge cells and hence
/// the final node count) enter as the caller's estimate; voxelize() checks again with the
/// exact counts before it builds normals.
#pragma once

#include <cstdint>

namespace quadcrust::voxel {

/// @brief The measured constants of the memory model (bytes). See the file comment.
struct MemoryModel {
    /// Peak RSS of `quadcrust voxelize` on a one-triangle input: the executable and its shared
    /// libraries, OpenVDB's registries, TBB (measured 64.0-64.5 MiB with 1 and 2 threads).
    std::uint64_t processBaseline = 66ull << 20;
    double bytesPerBlockTree = 180;    ///< one OpenVDB bool/mask leaf (144 B + malloc) + internal nodes
    /// Per OpenVDB tree: its 32³-child root-level node (~264 KB) and one 16³-child internal
    /// node (~33 KB) per 128³ region the tree touches.
    double bytesPerTreeRoot = 270000;
    double bytesPerTreeRegion = 33800;
    double bytesPerBlockIndex = 140;   ///< BlockIndex: block (72 B), origin, hash slots
    /// Closing, per 8³ block of the bound on the dilated set in the tiles processed at once
    /// (mask tree, dilation buffers, eroder tables; untiled also the grown state tree). Measured
    /// 390-520 B per bound block on the bunny scan at 512³ (γ = 8 and 29).
    double bytesPerDilatedBlock = 600;
    double bytesPerNormalsBlock = 6400; ///< Vec3s leaf of the written normals grid (6144 B values)
    double safety = 1.2;                ///< multiplies the data terms (allocator slack, rounding)
};

/// @brief The measured model used by voxelize(); tests and benchmarks use the same one.
inline constexpr MemoryModel kMemoryModel{};

/// @brief What the estimate is computed from: counts that are cheap to obtain before the
/// build (the input, one record-free rasterisation count, the dilated block counts).
struct CrustCounts {
    std::uint64_t vertices = 0;
    std::uint64_t faces = 0;
    std::uint64_t faceIndices = 0;
    bool vertexNormals = false;        ///< input has per-vertex normals
    bool vertexColors = false;         ///< input has per-vertex colours
    std::uint64_t solidCells = 0;      ///< crust cells (exact: from a count pass)
    std::uint64_t solidBlocks = 0;     ///< 8³ blocks holding them
    std::uint64_t solidRegions = 1;    ///< 128³ regions holding them (OpenVDB internal nodes)
    std::uint64_t recordPairs = 0;     ///< (cell, face) records; an upper bound is fine
    std::uint64_t recordVertices = 0;  ///< vertex records (0 if not recorded)
    int threads = 1;                   ///< worker threads
    /// 8³ blocks of the dilated set, untiled (all of it); 0 without gap closing.
    std::uint64_t dilatedBlocks = 0;
    std::uint64_t bridgeCells = 0;     ///< estimate (before closing) or exact (after)
    bool nodeNormals = true;           ///< node complex and normals are built and written
    std::uint64_t nodes = 0;           ///< node count (estimate or exact)
    std::uint64_t nodeBlocks = 0;      ///< 8³ blocks of nodes (estimate or exact)
    std::uint64_t previewCells = 0;    ///< cells drawn by --preview (0 = no preview)
};

/// @brief Estimated bytes per phase; peak is the largest, plus the baseline.
struct MemoryEstimate {
    std::uint64_t input = 0;
    std::uint64_t rasterise = 0;
    std::uint64_t closing = 0;
    std::uint64_t normals = 0;
    std::uint64_t write = 0;
    std::uint64_t peak = 0; ///< baseline + max of the phases (each includes what stays live)
};

/// @brief Estimates the peak memory of a crust build whose gap closing processes, at any one
/// time, tiles holding together @p concurrentTileBlocks dilated 8³ blocks (the sum over the
/// min(threads, tiles) largest tiles of their grown domains; untiled: all dilated blocks).
/// A pure function of the counts.
MemoryEstimate estimateCrustMemory(const CrustCounts& counts, std::uint64_t concurrentTileBlocks,
                                   bool tiled, const MemoryModel& model = kMemoryModel);

} // namespace quadcrust::voxel
