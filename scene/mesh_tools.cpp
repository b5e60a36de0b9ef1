#include "scene/mesh_tools.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <unordered_map>

#include <glm/geometric.hpp>

#include "common/error.h"

namespace hogel {

Mesh Icosphere(glm::vec3 center, float radius, int levels) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2;
  Mesh m;
  m.positions = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                 {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  m.indices = {0, 11, 5,  0, 5,  1, 0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
               4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3,  9,  4, 3,  4,  2, 3, 2, 6, 3,
               6, 8,  3,  8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
  for (int i = 0; i < levels; ++i) m = Subdivided(m);
  m.normals.resize(m.positions.size());
  for (size_t v = 0; v < m.positions.size(); ++v) {
    m.normals[v] = glm::normalize(m.positions[v]);
    m.positions[v] = center + radius * m.normals[v];
  }
  return m;
}

Mesh Subdivided(const Mesh& mesh) {
  Mesh out;
  out.name = mesh.name;
  out.material = mesh.material;
  out.positions = mesh.positions;
  out.normals = mesh.normals;
  out.uvs = mesh.uvs;
  std::unordered_map<uint64_t, uint32_t> midpoint;
  auto mid = [&](uint32_t a, uint32_t b) {
    const uint64_t key = a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
    auto [it, fresh] = midpoint.try_emplace(key, uint32_t(out.positions.size()));
    if (fresh) {
      out.positions.push_back(0.5f * (mesh.positions[a] + mesh.positions[b]));
      if (!mesh.normals.empty()) {
        const glm::vec3 n = mesh.normals[a] + mesh.normals[b];
        const float len = glm::length(n);
        out.normals.push_back(len > 0 ? n / len : mesh.normals[a]);
      }
      if (!mesh.uvs.empty()) out.uvs.push_back(0.5f * (mesh.uvs[a] + mesh.uvs[b]));
    }
    return it->second;
  };
  out.indices.reserve(mesh.indices.size() * 4);
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    const uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    for (uint32_t i : {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca}) out.indices.push_back(i);
  }
  return out;
}

void WritePly(const Mesh& mesh, const std::string& path) {
  const bool normals = !mesh.normals.empty(), uvs = !mesh.uvs.empty();
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                       std::to_string(mesh.positions.size()) +
                       "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) header += "property float nx\nproperty float ny\nproperty float nz\n";
  if (uvs) header += "property float s\nproperty float t\n";
  header += "element face " + std::to_string(mesh.indices.size() / 3) +
            "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string body;
  body.reserve(mesh.positions.size() * 32 + mesh.indices.size() / 3 * 13);
  auto put = [&body](const void* p, size_t n) { body.append(static_cast<const char*>(p), n); };
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    put(&mesh.positions[v], 12);
    if (normals) put(&mesh.normals[v], 12);
    if (uvs) put(&mesh.uvs[v], 8);
  }
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const unsigned char three = 3;
    put(&three, 1);
    for (int k = 0; k < 3; ++k) {
      const int32_t i = int32_t(mesh.indices[t + k]);
      put(&i, 4);
    }
  }
  std::ofstream f(path, std::ios::binary);
  f << header << body;
  f.close();
  if (!f) throw RuntimeError(path + ": cannot write the PLY file");
}

}  // namespace hogel
