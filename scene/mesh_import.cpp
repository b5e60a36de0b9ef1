#include "scene/mesh_import.h"

#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <new>

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/version.h>
#include <assimp/Importer.hpp>

#include "common/binary.h"
#include "common/error.h"
#include "common/process.h"
#include "common/text.h"
#include "scene/mesh_precheck.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

// While Assimp reads a file, the process may grow by at most this much address space: a file that
// makes a reader reserve more fails with std::bad_alloc (which Assimp turns into an error) instead
// of exhausting the machine. Restored afterwards. Not under AddressSanitizer, whose shadow memory
// is address space too.
class ImportMemoryLimit {
 public:
  explicit ImportMemoryLimit(int64_t bytes) {
#if defined(__SANITIZE_ADDRESS__)
    (void)bytes;
#else
    if (getrlimit(RLIMIT_AS, &saved_) != 0) return;
    long pages = 0;
    std::ifstream statm("/proc/self/statm");
    if (!(statm >> pages) || pages <= 0) return;
    const rlim_t now = rlim_t(pages) * rlim_t(sysconf(_SC_PAGE_SIZE));
    rlimit limit = saved_;
    limit.rlim_cur = std::min<rlim_t>(saved_.rlim_max, now + rlim_t(bytes));
    active_ = limit.rlim_cur < saved_.rlim_cur && setrlimit(RLIMIT_AS, &limit) == 0;
#endif
  }
  ~ImportMemoryLimit() {
    if (active_) setrlimit(RLIMIT_AS, &saved_);
  }
  ImportMemoryLimit(const ImportMemoryLimit&) = delete;

 private:
  rlimit saved_{};
  bool active_ = false;
};

// Some of Assimp's readers print to stdout or stderr themselves (the OpenGEX parser's "nullptr
// returned by creating DDLNode."). While a file is read, both go to a buffer instead, so that a
// refusal stays one message (the reader's words are added to it) and a success prints nothing.
class StrayOutputCapture {
 public:
  StrayOutputCapture() {
    std::fflush(stdout);
    std::fflush(stderr);
    capture_ = ::memfd_create("hogel-import-output", MFD_CLOEXEC);
    saved_out_ = ::dup(1);
    saved_err_ = ::dup(2);
    if (capture_ < 0 || saved_out_ < 0 || saved_err_ < 0) return;
    active_ = ::dup2(capture_, 1) >= 0 && ::dup2(capture_, 2) >= 0;
  }
  ~StrayOutputCapture() { Restore(); }
  StrayOutputCapture(const StrayOutputCapture&) = delete;

  // Stops capturing; returns what was written, on one line.
  std::string Restore() {
    if (!active_) return "";
    active_ = false;
    std::fflush(stdout);
    std::fflush(stderr);
    ::dup2(saved_out_, 1);
    ::dup2(saved_err_, 2);
    std::string text(4096, '\0');
    const ssize_t n = ::pread(capture_, text.data(), text.size(), 0);
    text.resize(n > 0 ? size_t(n) : 0);
    for (int fd : {capture_, saved_out_, saved_err_}) ::close(fd);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    return ShortValue(text, 200);
  }

 private:
  int capture_ = -1, saved_out_ = -1, saved_err_ = -1;
  bool active_ = false;
};

int64_t ImportBudget(int64_t file_bytes) {
  // Readers expand text formats a few times over; 200x the file, at least 2 GiB, is far beyond
  // what any real mesh needs and far below what a lying header asks for. Never above 80% of RAM.
  const int64_t ram = int64_t(sysconf(_SC_PHYS_PAGES)) * int64_t(sysconf(_SC_PAGE_SIZE));
  return std::min(ram * 8 / 10, std::max(int64_t(2) << 30, file_bytes * 200));
}

std::string Lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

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
        if (Lower(entry.path().filename().string()) == Lower(part.string())) {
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

// What the importer's process hands back: the meshes, and per material what this process needs
// to finish it (textures are decoded here, by the caller's decoder).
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

ImportedMaterial ReadMaterial(const aiScene* scene, const aiMaterial* mat) {
  ImportedMaterial m;
  aiColor4D c;
  if (aiGetMaterialColor(mat, AI_MATKEY_BASE_COLOR, &c) == AI_SUCCESS ||
      aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &c) == AI_SUCCESS) {
    m.has_color = true;
    m.color = glm::vec3(c.r, c.g, c.b);
  }
  m.base_color_texture = mat->GetTextureCount(aiTextureType_BASE_COLOR) > 0;
  aiString tex_path;
  const bool found = mat->GetTexture(aiTextureType_BASE_COLOR, 0, &tex_path) == AI_SUCCESS ||
                     mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex_path) == AI_SUCCESS;
  if (!found || tex_path.length == 0) return m;
  m.texture = tex_path.C_Str();
  if (const aiTexture* embedded = scene->GetEmbeddedTexture(tex_path.C_Str())) {
    if (embedded->mHeight != 0) {
      m.embedded = ImportedMaterial::Embedded::kUncompressed;
    } else {
      m.embedded = ImportedMaterial::Embedded::kCompressed;
      m.embedded_bytes.assign(reinterpret_cast<const char*>(embedded->pcData), embedded->mWidth);
    }
  }
  return m;
}

Mesh ReadMeshData(const aiMesh* src, unsigned index) {
  Mesh mesh;
  mesh.name = src->mName.length ? ShortValue(src->mName.C_Str()) : "mesh" + std::to_string(index);
  mesh.material = int(src->mMaterialIndex);
  for (unsigned v = 0; v < src->mNumVertices; ++v) {
    const aiVector3D& p = src->mVertices[v];
    mesh.positions.emplace_back(p.x, p.y, p.z);
    if (src->mNormals) {
      const aiVector3D& n = src->mNormals[v];
      mesh.normals.emplace_back(n.x, n.y, n.z);
    }
    if (src->mTextureCoords[0]) {
      const aiVector3D& t = src->mTextureCoords[0][v];
      mesh.uvs.emplace_back(t.x, t.y);
    }
  }
  for (unsigned f = 0; f < src->mNumFaces; ++f) {
    const aiFace& face = src->mFaces[f];
    if (face.mNumIndices != 3) continue;
    mesh.indices.insert(mesh.indices.end(), face.mIndices, face.mIndices + 3);
  }
  return mesh;
}

// The handover, as bytes: counts, then each material's and mesh's fields in order.
void PutText(std::string* out, const std::string& s) {
  PutBinary(out, uint64_t(s.size()));
  PutBinaryBytes(out, s.data(), s.size());
}

std::string EncodeImported(const Imported& in) {
  std::string out;
  PutBinary(&out, uint64_t(in.materials.size()));
  for (const ImportedMaterial& m : in.materials) {
    PutBinary(&out, uint8_t(m.has_color));
    PutBinary(&out, m.color);
    PutText(&out, m.texture);
    PutBinary(&out, uint8_t(m.base_color_texture));
    PutBinary(&out, m.embedded);
    PutText(&out, m.embedded_bytes);
  }
  PutBinary(&out, uint64_t(in.meshes.size()));
  for (const Mesh& mesh : in.meshes) {
    PutText(&out, mesh.name);
    PutBinary(&out, int32_t(mesh.material));
    for (uint64_t n :
         {mesh.positions.size(), mesh.normals.size(), mesh.uvs.size(), mesh.indices.size()}) {
      PutBinary(&out, n);
    }
    PutBinaryArray(&out, mesh.positions);
    PutBinaryArray(&out, mesh.normals);
    PutBinaryArray(&out, mesh.uvs);
    PutBinaryArray(&out, mesh.indices);
  }
  return out;
}

std::string GetText(BinaryReader& r, const char* what) {
  const uint64_t n = r.Get<uint64_t>(what);
  return std::string(r.GetView(n, what));
}

// Trusts nothing the other process sent (it read an untrusted file): every count against the
// bytes left, every index against its mesh's vertices.
Imported DecodeImported(std::string_view bytes, const std::string& path) {
  BinaryReader r(path, bytes);
  Imported in;
  const uint64_t materials = r.Get<uint64_t>("the material count");
  if (materials > r.Left()) r.Fail("the importer handed back a corrupt scene");
  for (uint64_t i = 0; i < materials; ++i) {
    ImportedMaterial m;
    m.has_color = r.Get<uint8_t>("a material") != 0;
    m.color = r.Get<glm::vec3>("a material's colour");
    m.texture = GetText(r, "a texture reference");
    m.base_color_texture = r.Get<uint8_t>("a material") != 0;
    m.embedded = r.Get<ImportedMaterial::Embedded>("a material");
    m.embedded_bytes = GetText(r, "an embedded texture");
    in.materials.push_back(std::move(m));
  }
  const uint64_t meshes = r.Get<uint64_t>("the mesh count");
  if (meshes > r.Left()) r.Fail("the importer handed back a corrupt scene");
  for (uint64_t i = 0; i < meshes; ++i) {
    Mesh mesh;
    mesh.name = GetText(r, "a mesh name");
    mesh.material = r.Get<int32_t>("a mesh");
    uint64_t n[4];
    for (uint64_t& k : n) k = r.Get<uint64_t>("a mesh's sizes");
    r.GetArray(n[0], "a mesh's positions", &mesh.positions);
    r.GetArray(n[1], "a mesh's normals", &mesh.normals);
    r.GetArray(n[2], "a mesh's texture coordinates", &mesh.uvs);
    r.GetArray(n[3], "a mesh's triangles", &mesh.indices);
    for (uint32_t v : mesh.indices) {
      if (v >= mesh.positions.size())
        r.Fail("a triangle of mesh '" + mesh.name + "' names a missing vertex");
    }
    in.meshes.push_back(std::move(mesh));
  }
  return in;
}

const aiScene* Read(Assimp::Importer& importer, const std::string& path) {
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE,
                              aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  // ValidateDataStructure first: some readers produce scenes whose later processing would crash
  // (dangling node or mesh references); validated, they are refused with a message.
  const unsigned steps = aiProcess_ValidateDataStructure | aiProcess_PreTransformVertices |
                         aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                         aiProcess_SortByPType;
  std::error_code ec;
  const int64_t bytes = int64_t(fs::file_size(path, ec));
  const aiScene* scene = nullptr;
  std::string said;
  {
    // Both are process-wide (file descriptors 1 and 2, the address-space limit): this runs in the
    // importer's own process (ImportInChild), where nothing else needs them.
    StrayOutputCapture capture;
    ImportMemoryLimit limit(ImportBudget(bytes));
    try {
      scene = importer.ReadFile(path, steps);
    } catch (const std::bad_alloc&) {
      scene = nullptr;
    }
    said = capture.Restore();
  }
  if (!scene) {
    std::string why = importer.GetErrorString();
    if (why.empty()) why = "std::bad_alloc";
    if (!said.empty()) why += " (the reader said: " + said + ")";
    if (why.find("No meshes remaining") != std::string::npos ||
        why.find("no meshes") != std::string::npos) {
      throw InputError(path, "the mesh file contains no triangles (only points or lines)");
    }
    if (why.find("bad_alloc") != std::string::npos || why.find("memory") != std::string::npos) {
      throw InputError(path, "reading the mesh needs more memory than a " + std::to_string(bytes) +
                                 "-byte file can justify (a corrupt header?)");
    }
    throw InputError(path, "cannot read mesh: " + ShortValue(why, 300));
  }
  return scene;
}

// In the importer's process: the file read by Assimp and converted to plain data.
std::string ReadAndEncode(const std::string& path) {
  Assimp::Importer importer;
  const aiScene* scene = Read(importer, path);
  Imported out;
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
    out.materials.push_back(ReadMaterial(scene, scene->mMaterials[i]));
  }
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* src = scene->mMeshes[i];
    if (src->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) out.meshes.push_back(ReadMeshData(src, i));
  }
  return EncodeImported(out);
}

// Assimp in a child process (common/process.h): some of its readers crash on corrupt files
// (abort in an assertion, a stray pointer) instead of failing, and a crash there must not take
// hogel down. Its refusals come back as they are; a crash becomes one message.
Imported ImportInChild(const std::string& path) {
  const IsolatedResult r = RunIsolated([&] { return ReadAndEncode(path); });
  switch (r.outcome) {
    case IsolatedResult::Outcome::kReturned:
      return DecodeImported(r.bytes, path);
    case IsolatedResult::Outcome::kThrew: {
      // InputError's text is "PATH: why" (one line per diagnostic): handed on as it is.
      const std::string prefix = path + ": ";
      const std::string why =
          r.bytes.rfind(prefix, 0) == 0 ? r.bytes.substr(prefix.size()) : r.bytes;
      throw InputError(path, why);
    }
    case IsolatedResult::Outcome::kDied:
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

std::vector<std::string> MeshExtensions() {
  Assimp::Importer importer;
  std::string list;
  importer.GetExtensionList(list);  // "*.3d;*.3ds;..."
  std::vector<std::string> out;
  size_t start = 0;
  while (start < list.size()) {
    size_t end = list.find(';', start);
    if (end == std::string::npos) end = list.size();
    std::string ext = list.substr(start, end - start);
    if (ext.rfind("*.", 0) == 0) ext = ext.substr(2);
    if (!ext.empty() && ext.find('.') == std::string::npos) out.push_back(Lower(ext));
    start = end + 1;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string AssimpVersion() {
  return std::to_string(aiGetVersionMajor()) + "." + std::to_string(aiGetVersionMinor()) + "." +
         std::to_string(aiGetVersionPatch());
}

SceneDesc ImportMesh(const std::string& path, const TextureDecoder& decode,
                     const ImportOptions& options) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw InputError(path, "mesh file not found (expected a glTF, OBJ, PLY, STL or DAE file)");
  }
  PrecheckMeshFile(path);
  const Imported imported = ImportInChild(path);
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
