// SPDX-License-Identifier: MPL-2.0
/// @file normals.h
/// @brief Node normals (thesis 10.2.1): per node, the average of the input normals of the faces
/// (or points) in its 8 incident cells, stored only where all pairs of those normals are less
/// than 2π/3 apart.
///
/// Orientation. Soups and shuffled meshes have no consistent face orientation, and opposite
/// normals would cancel in a plain average and fail the cone test although the surface is
/// smooth. Two modes:
/// - Input: the thesis as written — raw input normals, plain average, cone test. For inputs
///   whose orientation is known to be consistent.
/// - Propagate (default): the local average is sign-invariant — before the cone test and the
///   average, the normals are aligned along a maximum spanning tree on |n_i · n_j| grown from the
///   most central one, each flipped to agree with its tree parent; a consistently oriented
///   input is left unchanged — and the node normals are then oriented by propagation over the
///   node graph along a maximum spanning tree on |n_a · n_b| (Hoppe et al. 1992: flat regions are
///   traversed before creases are crossed), each node flipped to agree with the node it was
///   reached from; deterministic by node id. Each connected region then takes the sign for
///   which it agrees best with the input normals (a consistently oriented mesh keeps its own).
///   Propagation rather than sign-invariant use everywhere, because polar angles (10.3.2) and
///   decal frames need an orientation, not just a tangent plane.
/// Limits: across a sharp crease (≥ 90°) of a soup with flipped faces the local normals cannot
/// tell the two sides' orientations apart, so there the average and the propagated sign can be
/// wrong; smooth regions are coherent. Point sets without normals get PCA normals: the least-variance direction of the points in
/// the cells around the node. The crust already provides that neighbourhood, so PCL's
/// kd-tree-based estimation is not needed for it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace quadcrust {
class ProgressSink;
}
namespace quadcrust::io {
struct RawGeometry;
}

namespace quadcrust::voxel {

class Crust;
class NodeComplex;

/// @brief How node normals are oriented (see file comment).
enum class NormalOrientation { Input, Propagate };

/// @brief Options of computeNodeNormals().
struct NodeNormalOptions {
    NormalOrientation orientation = NormalOrientation::Propagate;
    /// Largest angle (radians) allowed between any two normals of a node (thesis: 2π/3).
    double maxPairAngle = 2.0943951023931957;
    /// Point sets without normals: PCA over the cells within this many cells of the node.
    int pcaRadius = 2;
    /// Minimum number of points for a PCA normal.
    int pcaMinPoints = 5;
};

/// @brief Normals per node of a NodeComplex.
struct NodeNormals {
    /// Unit normal per node id; (0, 0, 0) where none is stored.
    std::vector<std::array<float, 3>> normals;
    std::uint64_t stored = 0;     ///< nodes with a normal
    std::uint64_t incoherent = 0; ///< nodes whose normals failed the cone test
    std::uint64_t empty = 0;      ///< nodes without any incident normal
    std::uint64_t flipped = 0;    ///< nodes flipped by propagation (Propagate mode)
    int regions = 0;              ///< connected regions of stored normals (Propagate mode)
    /// What the normals came from: "faces", "vertex normals" or "pca".
    const char* source = "";

    bool has(std::uint32_t node) const
    {
        const auto& n = normals[node];
        return n[0] != 0 || n[1] != 0 || n[2] != 0;
    }
};

/// @brief Node normals of @p nodes (built from @p crust, which was rasterised from @p geom with
/// face records for meshes, vertex records for point sets). Faces give Newell normals; point
/// sets use their normals, or PCA when they have none. Parallel; the result does not depend on
/// the thread count.
NodeNormals computeNodeNormals(const io::RawGeometry& geom, const Crust& crust, const NodeComplex& nodes,
                               const NodeNormalOptions& opts = {});

/// @brief The normal computeNodeNormals() gives a mesh node whose 8 incident cells hold the
/// faces @p faces (ascending, distinct), before the orientation by propagation: the same vector
/// up to its sign; (0, 0, 0) where it stores none. For solvers that create nodes one at a time
/// (sweeping, thesis 10.5.2) and need only the tangent plane.
std::array<float, 3> faceNodeNormal(const io::RawGeometry& geom, const std::vector<std::uint32_t>& faces,
                                    const NodeNormalOptions& opts = {});
/// @brief As faceNodeNormal() for a node (identified with @p nodeCell) of a point set: from the
/// input normals of the points in its 8 incident cells, or by PCA when the input has none.
/// @p pointsInCell gives the points of a cell, ascending (empty for cells outside the crust).
std::array<float, 3> pointNodeNormal(const io::RawGeometry& geom, const std::array<std::int32_t, 3>& nodeCell,
                                     const std::function<std::vector<std::uint32_t>(const std::array<std::int32_t, 3>&)>& pointsInCell,
                                     const NodeNormalOptions& opts = {});

} // namespace quadcrust::voxel
