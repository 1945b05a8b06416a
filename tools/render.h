// SPDX-License-Identifier: MPL-2.0
/// @file render.h
/// @brief Software preview renderer: shaded faces or point splats, optional per-vertex scalar
/// colouring and highlighted defect edges, written as PNG. No GPU or display needed.
#pragma once

#include "io/raw_geometry.h"
#include "voxel/grid_spec.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace quadcrust::io {
struct Image;
}

namespace quadcrust::tools {

/// @brief How to draw a preview.
struct RenderOptions {
    int width = 800;
    int height = 800;
    double azimuthDeg = 35;   ///< view direction around the up axis (+z: from +x towards +y)
    double elevationDeg = 25; ///< above the plane normal to the up axis, in [−90, 90]
    bool markDefects = false; ///< boundary edges red, non-manifold edges blue
    /// One value per vertex (e.g. a distance), drawn with a colour map; inf/NaN drawn grey.
    std::vector<double> scalar;

    /// @brief A 3D line segment drawn over the surface (e.g. one arm of a field cross).
    struct Segment {
        std::array<double, 3> a{}, b{}; ///< end points (model units)
        std::array<double, 3> rgb{};    ///< colour, components in [0, 1]
        double widthPx = 1;             ///< line width in output pixels
    };
    /// @brief A round dot drawn over the surface (e.g. a singularity).
    struct Dot {
        std::array<double, 3> p{};      ///< centre (model units)
        std::array<double, 3> rgb{};    ///< colour, components in [0, 1]
        double radiusPx = 5;            ///< radius in output pixels
    };
    std::vector<Segment> segments; ///< drawn after faces and defect edges, depth-tested
    std::vector<Dot> dots;         ///< drawn last, depth-tested

    /// The model direction that points up in the picture (unit or not; nonzero). Azimuth 0 looks
    /// from the coordinate axis after the largest component of up (x for up = z, z for up = y,
    /// y for up = x). Looking straight along it (elevation ±90°), the azimuth still turns the
    /// picture as in the limit of the views beside it.
    std::array<double, 3> upAxis{0, 0, 1};
    /// With a scalar: this many dark isolines at equal steps over its range (0 = none).
    int isolines = 0;
};

/// @brief Renders @p geom and writes the PNG atomically.
/// @throw RuntimeError if the file cannot be written.
void renderToPng(const std::string& path, const io::RawGeometry& geom, const RenderOptions& opts = {});

/// @brief Voxel cells to draw with renderCellsToPng(), e.g. a crust (solid and bridge cells).
struct CellPicture {
    voxel::GridSpec grid;                ///< origin and voxel size λ (model units) of the cells
    std::vector<voxel::CellCoord> cells; ///< any order, no duplicates
    std::vector<std::uint8_t> bridge;    ///< per cell: nonzero = bridge cell (drawn orange)
};

/// @brief Summary of what renderCellsToPng() drew.
struct CellPictureStats {
    std::uint64_t faces = 0;         ///< cell faces rasterised (boundary faces towards the viewer)
    std::uint64_t bridgeFaces = 0;   ///< of which bridge-cell faces
    std::uint64_t bridgePixels = 0;  ///< output pixels showing bridge colour (visible or x-ray)
};

/// @brief Renders cells as cubes: only the faces between a cell and an empty neighbour that
/// face the viewer are drawn, flat-shaded per axis, so the cost is linear in the number of
/// cells with no subsampling. Solid cells are grey-blue; bridge cells orange (0.98, 0.55,
/// 0.12), and bridge faces hidden behind other cells still tint their pixels orange (x-ray),
/// so every closed hole shows. Uses @p opts' size and view only. Deterministic.
/// @throw RuntimeError if the file cannot be written.
CellPictureStats renderCellsToPng(const std::string& path, const CellPicture& cells, const RenderOptions& opts = {});

// === Decal pictures (appended for `decal`)

/// @brief The (u, v) test texture of previews and `render --uv`: an @p squares × @p squares
/// checkerboard over [0,1]² of @p side pixels, white (244) and teal (42, 157, 143), with the
/// top-left square orange (244, 162, 97) so that the orientation shows (up = +v, right = +u).
io::Image checkerboardImage(int squares = 8, int side = 256);

/// @brief Bilinear sample of @p image at texture coordinates (@p u, @p v) in [0,1]² (v = 0 at
/// the image's bottom row, as in OBJ), clamped to the edge texels: premultiplied
/// (r·a, g·a, b·a) and alpha, all in [0, 1].
std::array<double, 4> sampleImageBilinear(const io::Image& image, double u, double v);

/// @brief Renders @p geom like renderToPng() (same view and shading) with the decal @p image
/// mapped by one (u, v) per vertex in @p uv: faces sample the image per pixel (bilinear, alpha
/// blended over @p base), point splats at their own (u, v); outside [0,1]² or NaN: @p base.
/// Uses @p opts' size, view, segments and dots.
/// @throw RuntimeError if the file cannot be written; std::invalid_argument if @p uv does not
/// have one entry per vertex.
void renderDecalToPng(const std::string& path, const io::RawGeometry& geom,
                      const std::vector<std::array<double, 2>>& uv, const io::Image& image,
                      const RenderOptions& opts = {}, const std::array<double, 3>& base = {0.8, 0.8, 0.8});

} // namespace quadcrust::tools
