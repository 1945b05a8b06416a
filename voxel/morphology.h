// SPDX-License-Identifier: MPL-2.0
/// @file morphology.h
/// @brief Gap bridging: dilation over the 6-neighbourhood, then topology-preserving erosion of
/// the added cells until none can be removed (thesis 10.2.2, 10.5.1; [BK05]).
///
/// Dilation: γ = ceil(W / (2λ/√3)) steps of 6-neighbourhood dilation (OpenVDB
/// tools::dilateActiveValues, NN_FACE). After γ steps the dilated set reaches L1 distance γ;
/// the slowest direction is the space diagonal, where that is Euclidean distance γλ/√3, so gaps
/// up to 2γλ/√3 ≥ W close in every direction. Along the axes the same γ reaches γλ, so
/// axis-aligned gaps up to about √3·W close too: the thesis' rule is conservative, not exact.
///
/// Erosion: removes bridge (non-solid) cells that are simple points of the cell set for
/// (26,6) topology (simple_point.h), repeated until a full round removes nothing — not just γ
/// steps, so the closing does not fill cavities and concave regions. Solid cells are never
/// removed. Removal order: rounds of 8 sub-passes, one per parity class (x mod 2, y mod 2,
/// z mod 2). Two cells of one class are never 26-adjacent, so each candidate's 26-neighbourhood
/// holds no other candidate: deleting all simple candidates of a class at once equals deleting
/// them one after another in any order, each still simple, which preserves topology. Each
/// decision reads the state at the start of its sub-pass, so the result does not depend on the
/// thread count or on scheduling.
///
/// Tiling (10.5.2): with CloseGapsOptions::tileSize > 0 the dilation and erosion run per tile
/// of T³ cells (in parallel), each on the tile grown by a margin, keeping only the tile's own
/// cells. Because the erosion runs until stable, no fixed overlap bounds how far the boundary can
/// influence the result; each tile therefore tracks taint. Of the one-cell ring around the grown
/// tile, solid cells are known present and cells outside the dilation known absent; its bridge
/// candidates are unknown and start tainted. A bridge cell becomes tainted when its simple-point
/// decision could differ for some presence/absence of its unknown or tainted 26-neighbours
/// (enumerated when there are at most 6 of them, otherwise counted as uncertain); new taint
/// wakes the neighbourhood like a removal.
/// Untainted cells provably took every decision exactly as the untiled run does. If a tainted
/// cell reaches the tile itself, the tile is recomputed with twice the margin (the initial
/// margin is 2γ + 2, the thesis' half overlap 2γ + δ with δ = 2). The tiled result is therefore
/// identical, cell for cell, to the untiled one; peak memory follows the largest grown tile.
#pragma once

#include <cstdint>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::voxel {

class Crust;

/// @brief Dilation steps for gap width @p width (model units) at voxel size @p voxelSize:
/// ceil(W / (2λ/√3)); 0 for W = 0.
/// @throw InputError if @p width is negative or not finite.
int gammaForWidth(double width, double voxelSize);

/// @brief Options of closeGaps().
struct CloseGapsOptions {
    double width = 0;                ///< W, model units; 0 = no gap closing
    std::int64_t tileSize = 0;       ///< T, cells per tile side; 0 = untiled
    ProgressSink* progress = nullptr; ///< phases "dilate", "erode" (untiled) or "tiles"; null = none
};

/// @brief Outcome of erodeBridges().
struct ErodeStats {
    std::uint64_t removed = 0;     ///< bridge cells removed
    int rounds = 0;                ///< rounds of 8 parity sub-passes, including the last empty one
    std::uint64_t simpleTests = 0; ///< candidate cells tested
};

/// @brief Outcome of closeGaps().
struct CloseGapsResult {
    double width = 0;               ///< W used, model units
    int gamma = 0;                  ///< dilation steps
    std::uint64_t dilatedCells = 0; ///< cells after dilation (solid + new)
    std::uint64_t bridgeCells = 0;  ///< bridge cells kept by the erosion
    ErodeStats erosion;             ///< untiled only
    int tiles = 1;                  ///< tiles processed (1 = untiled)
    int tileRetries = 0;            ///< tiles recomputed with a larger margin
    std::uint64_t peakTileCells = 0; ///< largest dilated cell count of one grown tile
    double dilateSeconds = 0;       ///< untiled: dilation; tiled: sum over tiles
    double erodeSeconds = 0;        ///< untiled: erosion; tiled: sum over tiles
};

/// @brief Adds every empty cell within @p gamma 6-steps of a crust cell, as a bridge cell.
/// @return the number of cells added.
std::uint64_t dilate(Crust& crust, int gamma, ProgressSink* progress = nullptr);

/// @brief Removes bridge cells that are (26,6)-simple until none is left (see file comment).
ErodeStats erodeBridges(Crust& crust, ProgressSink* progress = nullptr);

/// @brief dilate(gammaForWidth(W, λ)) followed by erodeBridges(), untiled or tiled (same result).
/// @throw InputError if the width is invalid, γ exceeds the grid's largest dimension, or the
/// tile size is negative.
CloseGapsResult closeGaps(Crust& crust, const CloseGapsOptions& opts);

} // namespace quadcrust::voxel
