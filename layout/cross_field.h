// SPDX-License-Identifier: MPL-2.0
/// @file cross_field.h
/// @brief Smooth, principal-direction aligned cross field with explicit integer period jumps:
/// the mixed-integer smoothness energy (4.6) of the thesis, solved by greedy rounding
/// [BZK09, BZK12], with soft alignment to reliable principal directions (weight 100, 6.3.2)
/// and hard alignment to sharp features (5.3) and boundaries.
#pragma once

#include "layout/curvature.h"
#include "layout/surface_domain.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::layout {

/// @brief Options for computeCrossField().
struct CrossFieldOptions {
    /// Soft alignment to reliable principal directions; 0 disables it.
    double alignmentWeight = 100;
    /// Links whose dihedral angle reaches this (degrees) are sharp features; the crosses of
    /// both samples are fixed to the crease direction. 0 = no feature alignment.
    double featureAngleDeg = 0;
    /// Fix the crosses of samples on the boundary to the boundary tangent.
    bool alignBoundary = true;
    CurvatureOptions curvature;
    /// Upper bound on re-solves during rounding (see detail::GreedyRoundingOptions).
    int maxRoundingSolves = 32;
    ProgressSink* progress = nullptr;
};

/// @brief Why a sample's cross is where it is.
enum class CrossConstraint : std::uint8_t { Free, Principal, Feature, Boundary };

/// @brief A cross field on a domain.
///
/// The cross of sample s is the set of directions theta[s] + kπ/2 in its frame. Across link l
/// (a→b) the crosses are matched by the period jump: the direction theta[a] carried to b is
/// compared with theta[b] − periodJump[l]·π/2, so the link's smoothness residual is
/// theta[a] + transport + periodJump·π/2 − theta[b].
struct CrossField {
    std::vector<double> theta;            ///< per sample (radians, sample frame)
    std::vector<int> periodJump;          ///< per link
    std::vector<CrossConstraint> constraint; ///< per sample
    std::vector<double> target;           ///< per sample: aligned direction (radians) if constrained
    std::vector<int> alignTurns;          ///< per sample: quarter turns matching theta to target
    std::vector<char> gaugeFixed;         ///< per sample: theta held at 0 (component without constraints)
    std::vector<char> treeLink;           ///< per link: in the dual spanning forest (jump fixed to 0)
    CurvatureField curvature;
    double smoothnessEnergy = 0;          ///< Σ weight · residual² over links
    std::size_t integerVariables = 0;
    int solves = 0;
};

/// @brief Computes the cross field (curvature, constraints, spanning forest, greedy
/// mixed-integer solve).
/// @throw InputError on invalid options; RuntimeError if the sparse solver fails.
CrossField computeCrossField(const SurfaceDomain& domain, const CrossFieldOptions& opts = {});

/// @brief Re-solves the angles with all integers (period jumps, alignment turns) held, e.g.
/// after singularities were moved by editing period jumps.
void resolveAngles(const SurfaceDomain& domain, CrossField& field, const CrossFieldOptions& opts = {});

/// @brief Smoothness residual of link @p l (radians).
double linkResidual(const SurfaceDomain& domain, const CrossField& field, std::uint32_t l);

/// @brief The links whose dihedral angle reaches @p angleDeg degrees: the sharp features the
/// cross field aligns to (CrossFieldOptions::featureAngleDeg), which stage 2 keeps loops from
/// crossing and stage 3 makes iso-lines. Empty for 0.
std::vector<std::uint32_t> sharpFeatureLinks(const SurfaceDomain& domain, double angleDeg);

} // namespace quadcrust::layout
