// SPDX-License-Identifier: MPL-2.0
/// @file read_png.cpp
/// @brief PNG input through libpng's simplified API (png_image), which converts every colour
/// type to RGBA8 and reports errors without setjmp/longjmp crossing C++ frames.
#include "io/read_png.h"

#include "io/detail/file_buffer.h"
#include "io/errors.h"

#include <png.h>

#include <cstring>

namespace quadcrust::io {

Image readPng(const std::string& path, std::size_t maxPixels)
{
    detail::FileBuffer buf(path);
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (buf.size() < 8 || std::memcmp(buf.data(), kSignature, 8) != 0)
        throw InputError(path, "not a PNG file (no PNG signature in the first 8 bytes)");

    png_image img;
    std::memset(&img, 0, sizeof(img));
    img.version = PNG_IMAGE_VERSION;
    auto fail = [&](const std::string& what) {
        std::string msg = img.message;
        png_image_free(&img);
        for (char& c : msg)
            if (c == '\n' || c == '\r') c = ' ';
        throw InputError(path, what + (msg.empty() ? "" : ": " + msg));
    };
    if (!png_image_begin_read_from_memory(&img, buf.data(), buf.size())) fail("unreadable PNG header");
    if (img.width == 0 || img.height == 0) fail("PNG has no pixels");
    if (std::size_t(img.width) * img.height > maxPixels)
        fail("PNG of " + std::to_string(img.width) + "x" + std::to_string(img.height) +
             " pixels is larger than the limit of " + std::to_string(maxPixels) + " pixels");
    img.format = PNG_FORMAT_RGBA;
    Image out;
    out.width = int(img.width);
    out.height = int(img.height);
    out.rgba.resize(PNG_IMAGE_SIZE(img));
    if (!png_image_finish_read(&img, nullptr, out.rgba.data(), 0, nullptr)) fail("corrupt or truncated PNG");
    png_image_free(&img);
    return out;
}

} // namespace quadcrust::io
