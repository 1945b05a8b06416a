// SPDX-License-Identifier: MPL-2.0
/// @file curvature.h
/// @brief Per-sample shape operator, principal curvatures and directions, and the anisotropy
/// measure that decides where principal directions are reliable enough to align a cross field
/// to ([BZK09] selection of reliable directions; thesis 4.2.2, 6.3.2).
///
/// The shape operator of a sample is estimated with the normal-cycle construction [CSM03]:
/// the creases its neighbourhood's links cross, each weighted by signed dihedral angle and
/// width, averaged over the neighbourhood's area. It needs only sample normals, positions and
/// links, so every SurfaceDomain supports it; a larger integration radius averages over more of
/// the surface, which makes the estimate scale-aware and robust on noisy input.
#pragma once

#include "layout/surface_domain.h"

#include <cstddef>
#include <vector>

namespace quadcrust {
class ProgressSink;
}

namespace quadcrust::layout {

/// @brief Options for estimateCurvature().
struct CurvatureOptions {
    /// Neighbourhood radius (model units): samples reachable through links whose positions lie
    /// within it take part in the fit. 0 = automatic: the samples within two link hops, with
    /// a nominal radius of twice the mean link length for the anisotropy measure.
    double integrationRadius = 0;
    /// A sample's principal directions are reliable when |κmax − κmin| · radius reaches this
    /// (dimensionless: how differently the normal turns along the two directions across the
    /// neighbourhood, in radians; an estimate of how far the anisotropy stands above the
    /// discretisation noise). 0.5 keeps the clearly anisotropic regions: on the shared clean
    /// models lower values also constrain weakly anisotropic faces whose directions are noisy,
    /// which adds singularity pairs (total over the 12 models: 0.1 → 1094 nodes, 0.3 → 684,
    /// 0.6 → 518, pure smoothness → 470). Note the measure grows with the radius, so on a
    /// finer mesh with the automatic radius fewer faces qualify.
    double anisotropyThreshold = 0.5;
    ProgressSink* progress = nullptr;
};

/// @brief Curvature of one sample.
struct SampleCurvature {
    double kMax = 0;        ///< larger principal curvature (1 / model units; > 0 convex, outward normals)
    double kMin = 0;        ///< smaller principal curvature
    double maxAngle = 0;    ///< angle of the κmax direction in the sample frame (radians)
    double anisotropy = 0;  ///< |κmax − κmin| · radius (dimensionless)
    bool reliable = false;  ///< anisotropy ≥ threshold and a well-posed fit
};

/// @brief Curvature of every sample of a domain.
struct CurvatureField {
    std::vector<SampleCurvature> samples;
    double radius = 0;            ///< radius the anisotropy was measured with (model units)
    std::size_t reliableCount = 0;
};

/// @brief Estimates shape operators for all samples (in parallel; the result does not depend
/// on the thread count).
/// @throw InputError if the options are negative or not finite.
CurvatureField estimateCurvature(const SurfaceDomain& domain, const CurvatureOptions& opts = {});

} // namespace quadcrust::layout
