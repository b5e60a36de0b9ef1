// Scene import through Assimp (glTF, OBJ, PLY, STL, DAE, ...): triangles with their materials
// (base colour and diffuse/base-colour texture). Assimp runs in a helper program, hogel-mesh-reader
// (scene/mesh_reader.h), so that a reader crashing on a corrupt file cannot take hogel down.
// Textures are decoded by a callback so that image libraries stay in formats/.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "common/image.h"
#include "scene/mesh_reader.h"  // MeshExtensions, AssimpVersion
#include "scene/scene.h"

namespace hogel {

// Decodes a texture to linear RGB. Either `path` is a file, or `bytes`/`size` hold an embedded
// compressed image (`path` then names it for messages). Throws InputError when it cannot.
using TextureDecoder =
    std::function<ImageF(const std::string& path, const void* bytes, size_t size)>;

struct ImportOptions {
  // A texture file that is missing or cannot be decoded: an InputError when true; otherwise the
  // material keeps its base colour and SceneDesc::warnings says which texture was not used.
  bool strict_textures = false;
};

// Loads every triangle of `path` (points and lines are dropped) with its material, in the file's
// own units. Throws InputError naming the file for a missing, unreadable, corrupt or empty mesh —
// including files whose headers declare more than they hold, and files that would make the reader
// allocate far more than their size justifies. Texture references are resolved with '\'
// separators normalised and case-insensitively as a fallback; the files used are listed in
// SceneDesc::texture_sources.
SceneDesc ImportMesh(const std::string& path, const TextureDecoder& decode_texture,
                     const ImportOptions& options = {});

}  // namespace hogel
