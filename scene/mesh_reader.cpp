#include "scene/mesh_reader.h"

#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <new>

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/version.h>
#include <assimp/Importer.hpp>

#include "common/error.h"
#include "common/text.h"
#include "scene/mesh_handover.h"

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
    // mesh reader's own process, where nothing else needs them.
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

}  // namespace

std::string ReadMeshForHandover(const std::string& path) {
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
    if (!ext.empty() && ext.find('.') == std::string::npos) out.push_back(AsciiLower(ext));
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

}  // namespace hogel
