// SPDX-License-Identifier: MPL-2.0
/// @file image.h
/// @brief RGBA8 images and PNG output (libpng), for previews and decal textures.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace quadcrust::io {

/// @brief Row-major RGBA8 image, row 0 at the top.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<std::uint8_t> rgba; ///< width·height·4 bytes

    Image() = default;
    Image(int w, int h, std::uint32_t fill = 0xffffffffu);
    std::uint8_t* pixel(int x, int y) { return rgba.data() + 4 * (std::size_t(y) * width + x); }
};

/// @brief Writes @p image as an 8-bit RGBA PNG, atomically.
/// @throw RuntimeError if the file cannot be written.
void writePng(const std::string& path, const Image& image);

} // namespace quadcrust::io
