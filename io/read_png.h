// SPDX-License-Identifier: MPL-2.0
/// @file read_png.h
/// @brief PNG input (libpng) into an RGBA8 io::Image, for decal textures.
#pragma once

#include "io/image.h"

#include <string>

namespace quadcrust::io {

/// @brief Reads a PNG of any colour type and bit depth as 8-bit RGBA (row 0 at the top);
/// palette, grey and 16-bit images are converted, images without alpha come out opaque.
/// @param maxPixels refuse images with more pixels than this (decoded size guard)
/// @throw InputError (file = @p path) if the file is missing, not a PNG, truncated, corrupt or
/// too large; the detail is one line.
Image readPng(const std::string& path, std::size_t maxPixels = std::size_t(1) << 28);

} // namespace quadcrust::io
