// SPDX-License-Identifier: MPL-2.0
/// @file triangle_box.h
/// @brief Exact closed-cube / triangle intersection (separating axis theorem) and the cells a
/// triangle, segment or point touches (thesis 10.2.1, 10.5.1: a cell belongs to the crust when
/// its cube meets an input element).
///
/// Exactness. Positions are mapped once to grid coordinates (voxel units, relative to
/// GridSpec::origin) and snapped to a fixed-point lattice of 2^-20 voxel. That snap is the only
/// rounding: every predicate afterwards is evaluated exactly in 64/128-bit integers, so the
/// answer is the true answer for the snapped triangle and the closed cube, including touching
/// contacts, slivers and degenerate triangles. The snap moves a vertex by at most 2^-21 voxel,
/// which also absorbs the last-bit error of (p - origin) / λ: a vertex meant to lie on a cell
/// face (axis-aligned CAD data) lands exactly on it and touches both cells.
///
/// Separating axes. For a possibly degenerate triangle T and a box B, the facet normals of the
/// Minkowski difference T - B are among: the 3 box axes, the triangle normal, and the 9 cross
/// products edge × box axis. For a segment (collinear triangle) the normal is zero and the
/// edge axes reduce to segment × box axis; for a point only the box axes remain. A zero axis
/// projects everything to 0 and never separates, so one 13-axis test serves all three cases.
#pragma once

#include "voxel/grid_spec.h"

#include <array>
#include <cstdint>
#include <vector>

namespace quadcrust::voxel {

/// @brief Fixed-point bits per voxel: grid coordinates are stored as integers × 2^-20 voxel.
inline constexpr int kFixedBits = 20;
/// @brief One voxel in fixed-point units.
inline constexpr std::int64_t kFixedOne = std::int64_t(1) << kFixedBits;
/// @brief Largest |grid coordinate| (voxels) a vertex may have: keeps every SAT product inside
/// 128 bits (normal · point < 3·2^83·2^40 < 2^127).
inline constexpr double kMaxAbsGridCoordinate = double(std::int64_t(1) << 20);

/// @brief A point in fixed-point grid coordinates (voxel units × 2^20, relative to the grid origin).
using FixedPoint = std::array<std::int64_t, 3>;

/// @brief Maps model-space @p p into fixed-point grid coordinates of @p grid.
/// @return false if a coordinate is not finite or |grid coordinate| > kMaxAbsGridCoordinate.
bool toFixed(const GridSpec& grid, const std::array<double, 3>& p, FixedPoint& out);

/// @brief The grid coordinates (voxel units) of @p p as doubles; exact (values < 2^53).
std::array<double, 3> fixedToGrid(const FixedPoint& p);

/// @brief The cell whose half-open cube [i, i+1) contains @p p (floor of the grid coordinate).
/// This is the cell a point of a point set, or a vertex for interpolation, belongs to.
CellCoord cellContaining(const FixedPoint& p);

/// @brief The box of cells whose closed cubes meet the bounding box of @p n points.
CellBox closedCellBounds(const FixedPoint* pts, int n);

/// @brief Exact test: does the closed cube of @p cell meet the closed triangle abc?
/// Degenerate triangles (collinear or coincident corners) are tested as segments or points.
bool triangleTouchesCell(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c,
                         const CellCoord& cell);

/// @brief Appends every cell of @p clip whose closed cube meets triangle abc, each exactly once.
/// Candidates come from a conservative floating-point slab/column clipping of the triangle;
/// each candidate is then decided by the exact test, so the set is exact.
/// Pass b == c for a segment and a == b == c for a point.
void appendTriangleCells(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c,
                         const CellBox& clip, std::vector<CellCoord>& out);

namespace detail {

/// @brief The 13 separating axes of one triangle with its projection intervals, prepared once
/// so that testing a cell costs a few integer multiply-adds. Box axes are not stored: callers
/// enumerate cells inside closedCellBounds(), which is exactly the box-axis test.
class TriangleSat {
public:
    TriangleSat(const FixedPoint& a, const FixedPoint& b, const FixedPoint& c);
    /// @brief Exact test against the closed cube of @p cell, box axes excluded.
    bool touches(const CellCoord& cell) const;
    /// @brief True if the corners are not collinear (the normal axis exists).
    bool hasNormal() const { return mHasNormal; }
    /// @brief The normal (b - a) × (c - a), rounded to double (for choosing a sweep axis).
    std::array<double, 3> normalApprox() const;

private:
    // One edge × box-axis axis. Its components fit 64 bits (|edge| < 2^41), so with cell
    // coordinates < 2^20 the per-cell dot product fits 64 bits; the triangle's projection
    // interval is stored already divided by 2^20 (floor/ceil), which keeps the comparison exact:
    // t < 2^20·m  <=>  floor(t / 2^20) < m for integer m.
    struct EdgeAxis {
        std::int64_t a[3];
        std::int64_t tLoCeil, tHiFloor; ///< triangle interval in cell units, rounded outward-exact
        std::int64_t offLo, offHi;      ///< box interval offsets: sum of min/max(0, a_k)
    };
    EdgeAxis mEdge[9];
    int mEdgeCount = 0;
    bool mHasNormal = false;
    __int128 mN[3];
    __int128 mNLoCeil = 0, mNHiFloor = 0;
    __int128 mNOffLo = 0, mNOffHi = 0;
};

} // namespace detail
} // namespace quadcrust::voxel
