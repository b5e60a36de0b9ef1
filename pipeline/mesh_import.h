// Scene import through Assimp (glTF, OBJ, PLY, STL, DAE, ...): triangles with their materials
// (base colour and diffuse/base-colour texture). Textures are decoded by a callback so that image
// libraries stay in formats/.
#pragma once

#include <functional>
#include <string>

#include "common/image.h"
#include "pipeline/scene.h"

namespace hogel {

// Decodes a texture to linear RGB. Either `path` is a file, or `bytes`/`size` hold an embedded
// compressed image (`path` then names it for messages). Throws InputError when it cannot.
using TextureDecoder =
    std::function<ImageF(const std::string& path, const void* bytes, size_t size)>;

// Loads every triangle of `path` (points and lines are dropped) with its material, in the file's
// own units. Throws InputError naming the file for a missing, unreadable or empty mesh. A texture
// that cannot be decoded is an error too: silently printing an untextured scene would be worse.
SceneDesc ImportMesh(const std::string& path, const TextureDecoder& decode_texture);

}  // namespace hogel
