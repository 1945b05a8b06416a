// SPDX-License-Identifier: MPL-2.0
/// @file render.h
/// @brief Software preview renderer: shaded faces or point splats, optional per-vertex scalar
/// colouring and highlighted defect edges, written as PNG. No GPU or display needed.
#pragma once

#include "io/raw_geometry.h"

#include <array>
#include <string>
#include <vector>

namespace quadcrust::tools {

/// @brief How to draw a preview.
struct RenderOptions {
    int width = 800;
    int height = 800;
    double azimuthDeg = 35;   ///< view direction around +z
    double elevationDeg = 25; ///< above the xy-plane
    bool markDefects = false; ///< boundary edges red, non-manifold edges blue
    /// One value per vertex (e.g. a distance), drawn with a colour map; inf/NaN drawn grey.
    std::vector<double> scalar;

    /// @brief A 3D line segment drawn over the surface (e.g. one arm of a field cross).
    struct Segment {
        std::array<double, 3> a{}, b{}; ///< end points (model units)
        std::array<double, 3> rgb{};    ///< colour, components in [0, 1]
    };
    /// @brief A round dot drawn over the surface (e.g. a singularity).
    struct Dot {
        std::array<double, 3> p{};      ///< centre (model units)
        std::array<double, 3> rgb{};    ///< colour, components in [0, 1]
        double radiusPx = 5;            ///< radius in output pixels
    };
    std::vector<Segment> segments; ///< drawn after faces and defect edges, depth-tested
    std::vector<Dot> dots;         ///< drawn last, depth-tested
};

/// @brief Renders @p geom and writes the PNG atomically.
/// @throw RuntimeError if the file cannot be written.
void renderToPng(const std::string& path, const io::RawGeometry& geom, const RenderOptions& opts = {});

} // namespace quadcrust::tools
