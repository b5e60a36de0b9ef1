#include "scene/mesh_import.h"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>

#include "common/error.h"
#include "common/process.h"
#include "common/text.h"
#include "scene/mesh_handover.h"
#include "scene/mesh_precheck.h"
#include "scene/mesh_reader.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

// A texture reference as a file: '\' separators become '/', relative references are taken from
// the mesh's folder, and when the exact name does not exist each component is looked up without
// regard to case (meshes written on Windows often disagree with their files' case).
std::string ResolveTexture(const std::string& mesh_path, std::string reference) {
  std::replace(reference.begin(), reference.end(), '\\', '/');
  if (reference.rfind("file://", 0) == 0) reference = reference.substr(7);
  fs::path p(reference);
  if (p.is_relative()) p = fs::path(mesh_path).parent_path() / p;
  p = p.lexically_normal();
  std::error_code ec;
  if (fs::exists(p, ec)) return p.string();
  fs::path found = p.root_path();
  for (const fs::path& part : p.relative_path()) {
    fs::path next = found / part;
    if (!fs::exists(next, ec)) {
      bool matched = false;
      for (const auto& entry : fs::directory_iterator(found.empty() ? "." : found, ec)) {
        if (AsciiLower(entry.path().filename().string()) == AsciiLower(part.string())) {
          next = entry.path();
          matched = true;
          break;
        }
      }
      if (!matched) return p.string();  // not there: reported by the decoder
    }
    found = next;
  }
  return found.string();
}

// Where the mesh reader is: PREFIX/libexec/hogel/hogel-mesh-reader beside PREFIX/bin/, for an
// installed hogel and for the build tree (whose programs are in build/bin and the reader in
// build/libexec/hogel) alike. Only there: a reader of another hogel version (one installed
// elsewhere) may hand back another layout.
std::string MeshReaderProgram() {
  const fs::path tail = fs::path(HOGEL_LIBEXEC_DIR) / "hogel" / "hogel-mesh-reader";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path reader = exe.parent_path().parent_path() / tail;
  if (ec || ::access(reader.c_str(), X_OK) != 0) {
    throw InputError("hogel-mesh-reader", "the mesh reader is not installed (looked for " +
                                              reader.string() + "); reinstall hogel");
  }
  return reader.string();
}

// Assimp in its own process, the hogel-mesh-reader helper: some of its readers crash on corrupt
// files (abort in an assertion, a stray pointer) instead of failing, and a crash there must not
// take hogel down. Its refusals come back as they are; a crash becomes one message.
Imported ImportInHelper(const std::string& path) {
  const HelperResult r = RunHelper(MeshReaderProgram(), {path, std::to_string(::getpid())});
  switch (r.outcome) {
    case HelperResult::Outcome::kReturned:
      return DecodeImported(r.bytes, path);
    case HelperResult::Outcome::kRefused: {
      // InputError's text is "PATH: why" (one line per diagnostic): handed on as it is.
      const std::string prefix = path + ": ";
      const std::string why =
          r.bytes.rfind(prefix, 0) == 0 ? r.bytes.substr(prefix.size()) : r.bytes;
      throw InputError(path, why);
    }
    case HelperResult::Outcome::kDied:
      break;
  }
  const std::string how = r.signal > 0 ? std::string("crashed (") + strsignal(r.signal) + ")"
                                       : "stopped (exit code " + std::to_string(r.exit_code) + ")";
  throw InputError(path, "the mesh reader (Assimp " + AssimpVersion() + ") " + how +
                             " reading this file: it is corrupt or truncated, or not what its "
                             "extension says");
}

// Textures, decoded in this process: each reference once; a texture that is missing or does not
// decode (external or embedded) is an error with strict_textures, else a warning and the
// material's base colour.
struct TextureLoader {
  const std::string& mesh_path;
  const TextureDecoder& decode;
  const ImportOptions& options;
  SceneDesc* out;
  std::map<std::string, int> cache;  // reference -> texture index (-1: unusable)

  int Load(const ImportedMaterial& m) {
    if (m.texture.empty()) return -1;
    if (auto it = cache.find(m.texture); it != cache.end()) return it->second;
    int index = -1;
    TextureSource source{m.texture, ResolveTexture(mesh_path, m.texture), false};
    try {
      if (m.embedded == ImportedMaterial::Embedded::kUncompressed) {
        throw InputError(mesh_path, "embedded texture '" + ShortValue(m.texture) +
                                        "' is uncompressed; only compressed (PNG/JPEG) embedded "
                                        "textures are supported");
      }
      const bool embedded = m.embedded == ImportedMaterial::Embedded::kCompressed;
      out->textures.push_back(embedded ? decode(mesh_path + ":" + m.texture,
                                                m.embedded_bytes.data(), m.embedded_bytes.size())
                                       : decode(source.path, nullptr, 0));
      source.found = true;
      index = int(out->textures.size() - 1);
    } catch (const InputError& e) {
      if (options.strict_textures) throw;
      out->warnings.push_back("texture '" + ShortValue(m.texture) + "' not used (" + e.what() +
                              "); rendered with the material's base colour");
    }
    if (m.embedded == ImportedMaterial::Embedded::kNo) out->texture_sources.push_back(source);
    cache[m.texture] = index;
    return index;
  }

  Material Finish(const ImportedMaterial& m) {
    Material material;
    if (m.has_color) material.base_color = m.color;
    material.texture = Load(m);
    // A texture already carries the colour; most exporters leave a grey diffuse factor beside it.
    if (material.texture >= 0 && !m.base_color_texture) material.base_color = glm::vec3(1.0f);
    return material;
  }
};

}  // namespace

SceneDesc ImportMesh(const std::string& path, const TextureDecoder& decode,
                     const ImportOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(path, "mesh file not found (expected a glTF, OBJ, PLY, STL or DAE file)");
  }
  PrecheckMeshFile(path);
  const Imported imported = ImportInHelper(path);
  SceneDesc out;
  TextureLoader textures{path, decode, options, &out};
  for (const ImportedMaterial& m : imported.materials) out.materials.push_back(textures.Finish(m));
  if (out.materials.empty()) out.materials.push_back(Material{});
  for (const Mesh& mesh : imported.meshes) {
    if (mesh.indices.empty()) continue;
    out.meshes.push_back(mesh);
    int& material = out.meshes.back().material;
    if (material < 0 || size_t(material) >= out.materials.size()) material = 0;
  }
  if (out.meshes.empty()) throw InputError(path, "the mesh file contains no triangles");
  return out;
}

}  // namespace hogel
