// What the mesh reader (the hogel-mesh-reader helper, which runs Assimp in its own process) hands
// back to hogel: the meshes, and per material what hogel needs to finish it (textures are
// decoded by hogel, with its own image decoder). One writer, one reader: the bytes on the pipe.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/vec3.hpp>

#include "scene/scene.h"

namespace hogel {

struct ImportedMaterial {
  bool has_color = false;
  glm::vec3 color{0.0f};
  std::string texture;              // the base-colour or diffuse texture reference; "" for none
  bool base_color_texture = false;  // the material has a glTF base-colour texture
  enum class Embedded : uint8_t { kNo, kCompressed, kUncompressed };
  Embedded embedded = Embedded::kNo;
  std::string embedded_bytes;  // kCompressed: the file's bytes (PNG, JPEG, ...)
};
struct Imported {
  std::vector<ImportedMaterial> materials;
  std::vector<Mesh> meshes;
};

// The handover as bytes: counts, then each material's and mesh's fields in order.
std::string EncodeImported(const Imported& in);
// Trusts nothing the other process sent (it read an untrusted file): every count against the
// bytes left, every index against its mesh's vertices. Throws InputError naming `path`.
Imported DecodeImported(std::string_view bytes, const std::string& path);

}  // namespace hogel
