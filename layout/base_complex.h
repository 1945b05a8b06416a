// SPDX-License-Identifier: MPL-2.0
/// @file base_complex.h
/// @brief The embedding a layout-constrained parameterisation induces (thesis 6.4.2): arcs
/// traced as iso-parametric curves from the nodes until another node is reached, and the check
/// that this traced base complex is the layout (Figure 6.5, right).
///
/// At a node's vertex the map is a cone of k quarter turns (k the valence), so k directions
/// along ±u or ±v of the incident faces' charts leave it; a node without a vertex (a thin
/// region) sits at its face's centroid, where the four axis directions of that face leave. Each
/// direction is traced straight through the faces of the mesh: across an edge into the next
/// face's chart by the transition of the cut, through a vertex (where the line meets one) by
/// the direction a half turn round the vertex's fan, until it meets a node's vertex (or passes
/// a vertexless node's centroid). A trace fails where the map folds (a face of non-positive
/// parametric area in a fan it passes, or a face the line cannot leave), at the boundary away
/// from a node, at a cone that is not a node, or after crossing more faces than the mesh has
/// three times over.
///
/// The traced complex matches the layout when every node has one direction per arc, every
/// trace from node n reaches the node m at its arc's other end, and the end it arrives by is
/// that arc's half-arc at m — all with one cyclic shift per node between its directions
/// (counter-clockwise round the vertex) and its rotation system (counter-clockwise). This is
/// an isomorphism of the two graphs with their rotation systems that keeps every node, so the
/// patches (the faces of the rotation system) match too.
#pragma once

#include "layout/surface_domain.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace quadcrust::layout {

struct AlignedParam;
struct QuadLayoutGraph;
class TriangleMeshDomain;

/// @brief The traced base complex of a parameterisation and its comparison with the layout.
struct BaseComplex {
    bool matchesLayout = false;
    std::string mismatch;         ///< the first difference found (empty when it matches)
    std::size_t traces = 0;       ///< iso-lines started (one per direction leaving a node)
    std::size_t failedTraces = 0; ///< of them: lost in a fold, at the boundary, or reaching no node
    std::size_t crossedFaces = 0; ///< faces crossed by all traces together
    /// Arcs whose iso-lines from both ends reach the other end, arriving by the direction of
    /// the arc there (all of them when matchesLayout).
    std::size_t matchedArcs = 0;
    /// Per matched arc: its iso-line from nodes[0] to nodes[1] (model units): the node, the
    /// points where it crosses edges or passes vertices, the other node; empty for the others.
    std::vector<std::vector<Vec3>> arcCurves;
};

/// @brief Traces the iso-lines of @p param from the nodes of @p g and compares them with it.
/// @param d the mesh the layout and the map live on (LayoutEmbedding::domain)
/// @param nodeCell per node its vertex (LayoutEmbedding::nodeCell); kNoIndex for a node at the
///        centroid of its face (LayoutNode::sample)
BaseComplex traceBaseComplex(const TriangleMeshDomain& d, const QuadLayoutGraph& g, const AlignedParam& param,
                             const std::vector<std::uint32_t>& nodeCell);

} // namespace quadcrust::layout
