// SPDX-License-Identifier: MPL-2.0
/// @file write_png.cpp
/// @brief PNG output through libpng, into a temporary file renamed into place.
#include "io/image.h"

#include "io/detail/atomic_file.h"
#include "io/errors.h"

#include <png.h>

namespace quadcrust::io {

Image::Image(int w, int h, std::uint32_t fill) : width(w), height(h), rgba(std::size_t(w) * h * 4)
{
    for (std::size_t i = 0; i < rgba.size(); i += 4) {
        rgba[i + 0] = std::uint8_t(fill >> 24);
        rgba[i + 1] = std::uint8_t(fill >> 16);
        rgba[i + 2] = std::uint8_t(fill >> 8);
        rgba[i + 3] = std::uint8_t(fill);
    }
}

void writePng(const std::string& path, const Image& image)
{
    if (image.width <= 0 || image.height <= 0 ||
        image.rgba.size() != std::size_t(image.width) * image.height * 4)
        throw RuntimeError(path, "writePng: image has no pixels or a wrong buffer size");
    detail::AtomicFile file(path);
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
    png_infop info = png ? png_create_info_struct(png) : nullptr;
    if (!png || !info) {
        png_destroy_write_struct(&png, &info);
        throw RuntimeError(path, "cannot initialise libpng");
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        throw RuntimeError(path, "libpng failed while writing");
    }
    png_init_io(png, file.handle());
    png_set_IHDR(png, info, image.width, image.height, 8, PNG_COLOR_TYPE_RGBA, PNG_INTERLACE_NONE,
                 PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    for (int y = 0; y < image.height; ++y)
        png_write_row(png, image.rgba.data() + std::size_t(y) * image.width * 4);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    file.commit();
}

} // namespace quadcrust::io
