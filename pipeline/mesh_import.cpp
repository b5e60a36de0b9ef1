#include "pipeline/mesh_import.h"

#include <filesystem>
#include <map>

#include <assimp/Importer.hpp>
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "common/error.h"

namespace hogel {
namespace {

// Returns the texture index for a material's diffuse/base-colour texture, decoding it once.
int LoadTexture(const aiScene* scene, const aiMaterial* mat, const std::string& mesh_path,
                const TextureDecoder& decode, std::map<std::string, int>* cache,
                SceneDesc* out) {
  aiString tex_path;
  bool found = mat->GetTexture(aiTextureType_BASE_COLOR, 0, &tex_path) == AI_SUCCESS ||
               mat->GetTexture(aiTextureType_DIFFUSE, 0, &tex_path) == AI_SUCCESS;
  if (!found || tex_path.length == 0) return -1;
  std::string key = tex_path.C_Str();
  if (auto it = cache->find(key); it != cache->end()) return it->second;
  ImageF image;
  if (const aiTexture* embedded = scene->GetEmbeddedTexture(tex_path.C_Str())) {
    if (embedded->mHeight != 0) {
      throw InputError(mesh_path, "embedded texture '" + key +
                                      "' is uncompressed; only compressed (PNG/JPEG) embedded "
                                      "textures are supported");
    }
    image = decode(mesh_path + ":" + key, embedded->pcData, embedded->mWidth);
  } else {
    std::filesystem::path p = std::filesystem::path(mesh_path).parent_path() / key;
    image = decode(p.lexically_normal().string(), nullptr, 0);
  }
  out->textures.push_back(std::move(image));
  int index = int(out->textures.size() - 1);
  (*cache)[key] = index;
  return index;
}

Material ReadMaterial(const aiScene* scene, const aiMaterial* mat, const std::string& path,
                      const TextureDecoder& decode, std::map<std::string, int>* cache,
                      SceneDesc* out) {
  Material m;
  aiColor4D c;
  if (aiGetMaterialColor(mat, AI_MATKEY_BASE_COLOR, &c) == AI_SUCCESS ||
      aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &c) == AI_SUCCESS) {
    m.base_color = glm::vec3(c.r, c.g, c.b);
  }
  m.texture = LoadTexture(scene, mat, path, decode, cache, out);
  // A texture already carries the colour; most exporters leave a grey diffuse factor beside it.
  if (m.texture >= 0 && mat->GetTextureCount(aiTextureType_BASE_COLOR) == 0) {
    m.base_color = glm::vec3(1.0f);
  }
  return m;
}

}  // namespace

SceneDesc ImportMesh(const std::string& path, const TextureDecoder& decode) {
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(path, "mesh file not found (expected a glTF, OBJ, PLY, STL or DAE file)");
  }
  Assimp::Importer importer;
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(
      path, aiProcess_PreTransformVertices | aiProcess_Triangulate |
                aiProcess_JoinIdenticalVertices | aiProcess_SortByPType);
  if (!scene) {
    std::string why = importer.GetErrorString();
    if (why.find("No meshes remaining") != std::string::npos) {
      throw InputError(path, "the mesh file contains no triangles (only points or lines)");
    }
    throw InputError(path, "cannot read mesh: " + why);
  }
  SceneDesc out;
  std::map<std::string, int> texture_cache;
  for (unsigned i = 0; i < scene->mNumMaterials; ++i) {
    out.materials.push_back(
        ReadMaterial(scene, scene->mMaterials[i], path, decode, &texture_cache, &out));
  }
  if (out.materials.empty()) out.materials.push_back(Material{});
  for (unsigned i = 0; i < scene->mNumMeshes; ++i) {
    const aiMesh* src = scene->mMeshes[i];
    if (!(src->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
    Mesh mesh;
    mesh.name = src->mName.length ? src->mName.C_Str() : "mesh" + std::to_string(i);
    mesh.material = int(src->mMaterialIndex < out.materials.size() ? src->mMaterialIndex : 0);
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
    if (!mesh.indices.empty()) out.meshes.push_back(std::move(mesh));
  }
  if (out.meshes.empty()) throw InputError(path, "the mesh file contains no triangles");
  return out;
}

}  // namespace hogel
