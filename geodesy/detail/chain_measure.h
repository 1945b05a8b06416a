// SPDX-License-Identifier: MPL-2.0
/// @file chain_measure.h
/// @brief Internal: per-half-edge metric data and the edge-chain unfolding + projection-weighted
/// measurement of thesis 9.6 (Figure 9.8), shared by plain STVD and the meta-graph variant.
#pragma once

#include "geodesy/surface_mesh.h"
#include "geodesy/surface_norm.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace quadcrust::geodesy::detail {

/// @brief What the chain measurement needs per half-edge ("slot"), computed once per norm.
struct SlotMetric {
    explicit SlotMetric(const SurfaceNorm& norm);

    const SurfaceMesh& mesh;
    const SurfaceNorm& norm;
    /// ℓ_g of the half-edge in its travel direction (origin → target); Dijkstra's edge weight.
    std::vector<double> weight;
    std::vector<double> length; ///< Euclidean length
    /// Riemannian case: the edge tensor in the half-edge frame (T, n×T) as {TᵀGT, TᵀGB, BᵀGB}.
    std::vector<std::array<double, 3>> frameTensor;
    /// General case: T and B per slot, to build the 3D vector handed to SurfaceNorm::edgeNorm.
    std::vector<Vec3> frameT, frameB;
    bool riemannian = true;

    /// @brief Norm of the unit tangent vector at angle ψ (cos @p c, sin @p s) from slot @p slot's
    /// direction, measured with the norm of the slot's edge.
    double unitNorm(std::uint32_t slot, double c, double s) const
    {
        if (riemannian) {
            const auto& g = frameTensor[slot];
            return std::sqrt(std::max(0.0, g[0] * c * c + 2.0 * g[1] * c * s + g[2] * s * s));
        }
        return norm.edgeNorm(mesh.slotEdge(slot), c * frameT[slot] + s * frameB[slot]);
    }
};

/// @brief Which 1-ring a chain is unfolded in: that of the triangles (SurfaceMesh::slotAngle)
/// or that of the input polygons (SurfaceMesh::polygonSlotAngle; chains on polygon sides only).
enum class UnfoldRing { Triangles, Polygons };

/// @brief An edge chain c_0 ← c_1 ← … ← c_i unfolded into the plane (lengths and relative
/// 1-ring angles preserved). Edges are added walking backwards from the chain's end c_0; each
/// is given by its travel half-edge c_j → c_{j-1}.
class ChainUnfolder {
public:
    explicit ChainUnfolder(const SlotMetric& m, int capacity, UnfoldRing ring = UnfoldRing::Triangles)
        : mM(m), mPolygonRing(ring == UnfoldRing::Polygons)
    {
        mU.reserve(static_cast<std::size_t>(capacity));
    }

    /// @brief Starts a chain with the travel half-edge c_1 → c_0.
    void start(std::uint32_t travelSlot)
    {
        mU.clear();
        mDx = mDy = 0;
        push(travelSlot, 1.0, 0.0);
    }

    /// @brief Appends the travel half-edge c_j → c_{j-1}; the turn at c_{j-1} is the polar angle
    /// from its half-edge towards c_{j-2} to its half-edge towards c_j.
    void extend(std::uint32_t travelSlot)
    {
        const Edge& prev = mU.back();
        const SurfaceMesh& mesh = mM.mesh;
        const double turn = angle(mesh.slotTwin(travelSlot)) - angle(prev.slot);
        // Direction towards c_{j-1} seen from c_{j-1}'s side is −u_{j-1}; rotate it by the turn.
        const double c = std::cos(turn), s = std::sin(turn);
        push(travelSlot, -(c * prev.ux - s * prev.uy), -(s * prev.ux + c * prev.uy));
    }

    /// @brief Removes the last edge (depth-first enumeration of chains).
    void pop()
    {
        const Edge& e = mU.back();
        mDx -= e.length * e.ux;
        mDy -= e.length * e.uy;
        mU.pop_back();
    }

    int size() const { return static_cast<int>(mU.size()); }
    /// @brief Travel half-edge of the j-th edge (0-based from the chain's end c_0).
    std::uint32_t slot(int j) const { return mU[static_cast<std::size_t>(j)].slot; }

    /// @brief ℓ_g of the sum vector E: Σ_j (ê_j·Ē)·‖Ē‖_{g_j}, clamped to ≥ 0 (thesis 9.6).
    double measure() const
    {
        const double len = std::hypot(mDx, mDy);
        if (!(len > 0)) return 0.0;
        const double ex = mDx / len, ey = mDy / len;
        double sum = 0;
        for (const Edge& e : mU) {
            const double c = e.ux * ex + e.uy * ey;  // cos ψ_j
            const double s = e.ux * ey - e.uy * ex;  // sin ψ_j
            sum += e.length * c * mM.unitNorm(e.slot, c, s);
        }
        return sum > 0 ? sum : 0.0;
    }

private:
    struct Edge {
        double ux, uy, length;
        std::uint32_t slot;
    };
    double angle(std::uint32_t slot) const
    {
        return mPolygonRing ? mM.mesh.polygonSlotAngle(slot) : mM.mesh.slotAngle(slot);
    }
    void push(std::uint32_t slot, double ux, double uy)
    {
        const double l = mM.length[slot];
        mU.push_back({ux, uy, l, slot});
        mDx += l * ux;
        mDy += l * uy;
    }

    const SlotMetric& mM;
    bool mPolygonRing;
    std::vector<Edge> mU;
    double mDx = 0, mDy = 0;
};

} // namespace quadcrust::geodesy::detail
