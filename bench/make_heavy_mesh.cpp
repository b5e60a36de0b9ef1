// Makes a heavy mesh for benchmarks and reports from a small one (not committed: it is large):
// every mesh of IN, merged into one, midpoint-subdivided until it has at least N triangles, each
// new vertex moved along its normal by a deterministic pseudo-random amount of up to R times the
// mesh's bounding-box diagonal (scan-like detail finer than a hologram shows), written as binary
// PLY with normals.
//
//   hogel_make_heavy_mesh IN OUT [--min-triangles N] [--roughness R]
//
// Defaults: N = 1 000 000, R = 0.0005.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <glm/geometric.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "formats/texture.h"
#include "scene/mesh_import.h"
#include "scene/mesh_tools.h"

namespace hogel {
namespace {

int Main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s IN OUT [--min-triangles N] [--roughness R]\n", argv[0]);
    return 2;
  }
  const std::string in = argv[1], out = argv[2];
  // The output's folder (out/heavy/ on a fresh checkout) is made, as the jobs that read it expect.
  if (const auto folder = std::filesystem::path(out).parent_path(); !folder.empty())
    std::filesystem::create_directories(folder);
  long long min_triangles = 1000000;
  double roughness = 0.0005;
  for (int i = 3; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--min-triangles")
      min_triangles = std::atoll(argv[i + 1]);
    else if (a == "--roughness")
      roughness = std::atof(argv[i + 1]);
    else {
      std::fprintf(stderr, "%s: unknown option %s\n", argv[0], a.c_str());
      return 2;
    }
  }
  const SceneDesc scene = ImportMesh(in, DecodeTexture);
  Mesh mesh;
  for (const Mesh& m : scene.meshes) {
    const uint32_t base = uint32_t(mesh.positions.size());
    mesh.positions.insert(mesh.positions.end(), m.positions.begin(), m.positions.end());
    if (m.normals.size() == m.positions.size()) {
      mesh.normals.insert(mesh.normals.end(), m.normals.begin(), m.normals.end());
    } else {
      mesh.normals.resize(mesh.positions.size(), glm::vec3(0, 0, 1));
    }
    for (uint32_t i : m.indices) mesh.indices.push_back(base + i);
  }
  const size_t original_vertices = mesh.positions.size();
  while (int64_t(mesh.indices.size() / 3) < min_triangles) mesh = Subdivided(mesh);
  const Bounds box = SceneBounds(scene);
  const float amplitude = float(roughness * glm::length(box.hi - box.lo));
  for (size_t v = original_vertices; v < mesh.positions.size(); ++v) {
    const uint64_t h = Hash64(&v, sizeof v);  // the same file on every run
    const float u = float(double(h >> 11) / double(1ull << 53)) * 2.0f - 1.0f;
    mesh.positions[v] += amplitude * u * mesh.normals[v];
  }
  WritePly(mesh, out);
  std::printf(
      "%s: %zu triangles, %zu vertices (from %zu triangles of %s), roughness %.3g of the "
      "diagonal\n",
      out.c_str(), mesh.indices.size() / 3, mesh.positions.size(), size_t(TriangleCount(scene)),
      in.c_str(), roughness);
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  try {
    return hogel::Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
