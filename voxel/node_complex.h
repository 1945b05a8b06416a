// SPDX-License-Identifier: MPL-2.0
/// @file node_complex.h
/// @brief The node graph Fast Marching runs on (thesis 10.5.1): the nodes are the voxel corners
/// of crust cells; each node is identified with the cell at whose upper corner it sits, so the
/// node graph is the 6-neighbourhood graph of a set of cells.
///
/// Node set: the cells c - δ for every crust cell c and δ ∈ {0,1}³ (the crust cells plus the
/// cells incident to their lower corner). Node n of cell (i, j, k) is the corner
/// origin + λ·(i+1, j+1, k+1). As in the thesis, two 6-adjacent node cells are neighbours even
/// if the arc between their corners is not an edge of a crust cell (possible only across a
/// one-cell gap between crust cells); arcInCrust() tells the two cases apart.
#pragma once

#include "voxel/grid_spec.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace quadcrust::voxel {

class Crust;

/// @brief Nodes of the crust complex with their 6-neighbourhood, built once from a Crust.
class NodeComplex {
public:
    using NodeId = std::uint32_t;
    static constexpr NodeId kNoNode = 0xFFFFFFFFu;
    /// @brief Neighbour directions: index 2a is -axis a, 2a+1 is +axis a.
    enum Direction : int { MinusX = 0, PlusX = 1, MinusY = 2, PlusY = 3, MinusZ = 4, PlusZ = 5 };

    /// @brief Builds nodes, neighbour table and arc flags (parallel, thread-count independent).
    explicit NodeComplex(const Crust& crust);
    ~NodeComplex();
    NodeComplex(NodeComplex&&) noexcept;
    NodeComplex& operator=(NodeComplex&&) noexcept;

    /// @brief Number of nodes; node ids are 0 .. size()-1 in OpenVDB tree order of their cells.
    std::size_t size() const { return mCells.size(); }
    const GridSpec& grid() const { return mGrid; }

    /// @brief The cell identified with node @p n (the node is its upper corner).
    const CellCoord& cell(NodeId n) const { return mCells[n]; }
    /// @brief The lattice corner of node @p n: cell(n) + (1, 1, 1).
    CellCoord corner(NodeId n) const { return {mCells[n][0] + 1, mCells[n][1] + 1, mCells[n][2] + 1}; }
    /// @brief Model-space position of node @p n.
    std::array<double, 3> position(NodeId n) const { return mGrid.corner(corner(n)); }

    /// @brief Neighbour of @p n in direction @p dir (Direction), or kNoNode.
    NodeId neighbor(NodeId n, int dir) const { return mNeighbors[n][dir]; }
    /// @brief All 6 neighbours of @p n (kNoNode where absent), indexed by Direction.
    const std::array<NodeId, 6>& neighbors(NodeId n) const { return mNeighbors[n]; }
    /// @brief True if the arc from @p n in direction @p dir is an edge of a crust cell.
    bool arcInCrust(NodeId n, int dir) const { return mArcs[n] >> dir & 1; }

    /// @brief The node identified with @p cell, or kNoNode.
    NodeId find(const CellCoord& cell) const;
    /// @brief The node at lattice corner @p corner, or kNoNode.
    NodeId nodeAtCorner(const CellCoord& corner) const
    {
        return find({corner[0] - 1, corner[1] - 1, corner[2] - 1});
    }
    /// @brief The 8 nodes at the corners of cell @p c: entry bx | by << 1 | bz << 2 is the
    /// corner c + (bx, by, bz) (the trilinear interpolation stencil, thesis 10.3.3). For a crust
    /// cell all 8 exist; otherwise missing corners are kNoNode.
    std::array<NodeId, 8> cellNodes(const CellCoord& c) const;

private:
    struct Impl; // node cell -> id (block index)
    std::unique_ptr<Impl> mImpl;
    GridSpec mGrid;
    std::vector<CellCoord> mCells;
    std::vector<std::array<NodeId, 6>> mNeighbors;
    std::vector<std::uint8_t> mArcs;
};

/// @brief Number of nodes NodeComplex would have, without building the graph.
std::uint64_t countNodes(const Crust& crust);

} // namespace quadcrust::voxel
