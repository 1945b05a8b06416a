// SPDX-License-Identifier: MPL-2.0
/// @file crust.h
/// @brief voxel::Crust — the sparse crust volume: the cells of a uniform grid whose closed cube
/// meets an input element, plus bridge cells added by gap closing (thesis 10.2, 10.5.1).
///
/// Storage (OpenVDB, kept out of this header; see voxel/detail/crust_impl.h): one state grid,
/// an `openvdb::BoolGrid` named "state": inactive = empty; active with value true = solid
/// (meets the input); active with value false = bridge (kept by gap closing). A bool leaf costs
/// 128 bytes per 8³ block where an Int32 leaf costs 2 KB, and memory traffic is what limits
/// crust building. Its transform maps index (i, j, k) to the centre of cell (i, j, k): voxel
/// size λ, translation GridSpec::origin + λ/2. Dense indices come from per-block popcounts
/// (voxel/detail/leaf_index.h); per-cell records are CSR arrays keyed by the dense solid index.
///
/// Dense order. Solid cells are numbered in OpenVDB tree order (by 8³ leaf block, then x, y, z
/// inside the block). That order depends only on the set of cells, so it is the same for any
/// thread count, and it keeps neighbouring cells close in memory.
#pragma once

#include "voxel/grid_spec.h"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace quadcrust {
class ProgressSink;
}
namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::voxel {

/// @brief What a cell of the crust is.
enum class CellState : std::uint8_t {
    Empty = 0,  ///< not in the crust
    Solid = 1,  ///< its closed cube meets an input element
    Bridge = 2, ///< added by dilation and kept by the topology-preserving erosion
};

/// @brief A read-only view of a contiguous array (a CSR row).
template <typename T>
class ConstSpan {
public:
    ConstSpan() = default;
    ConstSpan(const T* first, const T* last) : mFirst(first), mLast(last) {}
    const T* begin() const { return mFirst; }
    const T* end() const { return mLast; }
    std::size_t size() const { return std::size_t(mLast - mFirst); }
    bool empty() const { return mFirst == mLast; }
    const T& operator[](std::size_t i) const { return mFirst[i]; }

private:
    const T* mFirst = nullptr;
    const T* mLast = nullptr;
};

/// @brief How Crust::rasterize treats the input.
struct CrustOptions {
    /// Record, per solid cell, the faces whose closed element meets it (sources, projection).
    bool recordFaces = true;
    /// Record, per solid cell, the vertices / points that lie in it (half-open cell, the cell
    /// used for trilinear interpolation back, thesis 10.3.3).
    bool recordVertices = true;
    /// In inputs with faces, rasterise vertices that no face references as points (the thesis
    /// asks that all of F, E and V lie in the crust). Inputs without faces are point sets and
    /// always rasterise every position.
    bool looseVertices = true;
    /// Rasterise only cells inside this box (tiles); default: the whole grid [0, dims).
    std::optional<CellBox> clip;
    /// Progress sink ("rasterise" phase, per batch of elements); null = none.
    ProgressSink* progress = nullptr;
};

/// @brief The crust: cell states in a sparse grid, and per-solid-cell records of the input.
///
/// Elements (a cell is solid exactly when its closed cube meets one, tested exactly, see
/// triangle_box.h): faces of degree 3 are triangles; faces of degree > 3 are fan-triangulated
/// from their first corner (non-planar faces allowed; the fan always covers the polygon's
/// boundary); degree 2 is a segment, degree 1 a point (closed cube: up to 8 cells); degenerate
/// triangles become segments or points. Points of a point set (and loose vertices) mark the one
/// cell whose half-open cube [i, i+1) contains them.
class Crust {
public:
    struct Impl; ///< OpenVDB-backed state; defined in voxel/detail/crust_impl.h

    Crust();
    ~Crust();
    Crust(Crust&&) noexcept;
    Crust& operator=(Crust&&) noexcept;
    Crust(const Crust&) = delete;
    Crust& operator=(const Crust&) = delete;

    /// @brief A deep copy (grids and records).
    Crust clone() const;

    /// @brief Exact rasterisation of @p geom on @p grid, in parallel (TBB); the result is the
    /// same for any thread count.
    /// @throw InputError (file = geom.sourcePath) for a position that is NaN/inf or farther than
    /// 2^20 voxels from the grid origin, a face index out of range, inconsistent face offsets,
    /// or a grid that is not valid (dims outside [1, kMaxGridDim], voxel size not positive).
    static Crust rasterize(const io::RawGeometry& geom, const GridSpec& grid,
                           const CrustOptions& opts = {});

    /// @brief The grid the crust lives on.
    const GridSpec& grid() const;

    std::uint64_t solidCount() const;  ///< number of solid cells
    std::uint64_t bridgeCount() const; ///< number of bridge cells
    std::uint64_t cellCount() const;   ///< solid + bridge

    /// @brief State of cell @p c (thread-safe).
    CellState state(const CellCoord& c) const;
    /// @brief True if @p c is solid or bridge (thread-safe).
    bool contains(const CellCoord& c) const { return state(c) != CellState::Empty; }
    /// @brief Inclusive bounding box of all cells (empty box if the crust is empty).
    CellBox bounds() const;

    /// @brief All cells (solid and bridge) in tree order.
    std::vector<CellCoord> cells() const;
    /// @brief Bridge cells in tree order.
    std::vector<CellCoord> bridgeCells() const;

    /// @brief Solid cells; position i is the dense solid index i.
    const std::vector<CellCoord>& solidCells() const;
    /// @brief Dense solid index of @p c, or -1 if @p c is not solid (thread-safe).
    std::int64_t solidIndex(const CellCoord& c) const;

    /// @brief True if face / vertex records were built (CrustOptions::recordFaces / recordVertices).
    bool hasFaceRecords() const;
    bool hasVertexRecords() const;
    /// @brief Faces (indices into RawGeometry faces) whose element meets solid cell @p i,
    /// ascending. Empty if records were not built.
    ConstSpan<std::uint32_t> facesInCell(std::size_t i) const;
    /// @brief Vertices / points (indices into RawGeometry positions) in solid cell @p i,
    /// ascending. Every vertex whose half-open cell is in the crust appears exactly once.
    ConstSpan<std::uint32_t> verticesInCell(std::size_t i) const;

    /// @brief Internal state for the voxel module's OpenVDB translation units.
    Impl& impl() { return *mImpl; }
    const Impl& impl() const { return *mImpl; }

private:
    std::unique_ptr<Impl> mImpl;
};

} // namespace quadcrust::voxel
