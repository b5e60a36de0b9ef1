// Texture decoding through OpenImageIO (any format it reads: PNG, JPEG, TGA, ...), to linear RGB.
// 8- and 16-bit textures are taken as sRGB-encoded and linearised; float textures as linear.
#pragma once

#include <cstddef>
#include <string>

#include "common/image.h"

namespace hogel {

// Decodes a file (bytes == nullptr) or an in-memory compressed image; `path` names it in errors.
// Throws InputError when the image cannot be read.
ImageF DecodeTexture(const std::string& path, const void* bytes, size_t size);
// The image formats textures may be in ("png (png), jpeg (jpg, jpe, jpeg), ...").
std::string TextureFormats();

}  // namespace hogel
