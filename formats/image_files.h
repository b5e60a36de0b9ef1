// Hogel image files: TIFF (libtiff: 8/16-bit, none/LZW/deflate, single- or multi-page), PNG (libpng,
// 8/16-bit) and OpenEXR (half, none/ZIP). Written with the libraries directly rather than through
// OIIO: lean, fast, and byte-deterministic (no timestamps). Every write is atomic; failures (a full
// disk, an unwritable folder) throw RuntimeError naming the file. Thread-safe.
#pragma once

#include <string>
#include <vector>

#include "formats/encode.h"

namespace hogel {

// The file name extension for a format ("tif", "png", "exr").
std::string FormatExtension(const std::string& format);
// Writes one image; `format` is "tiff", "png" or "exr", `compression` as in the printer profile.
void WriteImageFile(const std::string& path, const EncodedImage& image, const std::string& format,
                    const std::string& compression);
// Writes a multi-page TIFF, one page per image (all the same size), in the given order.
void WriteMultiPageTiff(const std::string& path, const std::vector<EncodedImage>& pages,
                        const std::string& compression);

}  // namespace hogel
