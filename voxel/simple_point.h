// SPDX-License-Identifier: MPL-2.0
/// @file simple_point.h
/// @brief Simple-point test for (26,6) digital topology, the criterion of the topology-preserving
/// erosion (thesis 10.2.2, 10.5.1, after Bischoff & Kobbelt [BK05]).
///
/// Topology. The crust is the union of closed cubes, and the node complex identifies cells that
/// share only a corner or an edge through the node(s) they share, so Fast Marching crosses there.
/// The connectivity of that union is 26-adjacency of cells; its complement (the open exterior)
/// is then 6-connected. Hence foreground 26 / background 6. (The thesis speaks of wall
/// adjacency, i.e. (6,26); that would keep staircase bridges two cells thick where a diagonal
/// one-cell bridge already connects the node graph.)
///
/// Characterisation (Bertrand & Malandain): p is simple iff
///   T26 = number of 26-components of X ∩ N26*(p) equals 1, and
///   T6  = number of 6-components of X̄ ∩ N18*(p) that contain a 6-neighbour of p equals 1.
/// Both are counted with bit-parallel flood fills on a 27-bit word.
#pragma once

#include <cstdint>

namespace quadcrust::voxel {

/// @brief Bit of the offset (dx, dy, dz) ∈ {-1, 0, 1}³ in a 27-bit neighbourhood word.
constexpr int neighbourBit(int dx, int dy, int dz) { return (dx + 1) * 9 + (dy + 1) * 3 + (dz + 1); }

/// @brief The centre bit (offset 0, 0, 0); its value is ignored by the tests below.
inline constexpr int kCenterBit = 13;

/// @brief Number of 26-connected components of the foreground in the 26-neighbourhood of the
/// centre (centre excluded). @p n27: bit neighbourBit(dx,dy,dz) set = that cell is foreground.
int foregroundComponents26(std::uint32_t n27);

/// @brief Number of 6-connected components of the background in the 18-neighbourhood of the
/// centre (centre excluded) that contain one of the 6 face neighbours.
int backgroundComponents6(std::uint32_t n27);

/// @brief True if the centre is a simple point for (26,6) topology: removing it from the
/// foreground changes neither components, cavities nor tunnels.
bool isSimple26_6(std::uint32_t n27);

} // namespace quadcrust::voxel
