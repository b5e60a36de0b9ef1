#include "scene/mesh_simplify.h"

#include <meshoptimizer.h>

#include <limits>
#include <vector>

namespace hogel {

SimplifyResult SimplifyMesh(double bound_mm, Mesh* mesh) {
  SimplifyResult r;
  r.triangles_before = r.triangles_after = int64_t(mesh->indices.size() / 3);
  if (!LargeEnoughToSimplify(*mesh) || !(bound_mm > 0)) return r;
  const float* positions = &mesh->positions[0].x;
  const size_t vertex_count = mesh->positions.size();
  const float scale = meshopt_simplifyScale(positions, vertex_count, sizeof(glm::vec3));
  if (!(scale > 0)) return r;
  std::vector<uint32_t> kept(mesh->indices.size());
  float relative_error = 0;
  // meshoptimizer's error is its quadric measure, which fell 1.6-2.6x below the measured
  // Hausdorff distance on a sphere (tests/simplify_test.cpp); it gets kQuadricShare of the bound.
  // Target 0 triangles: collapse as far as the error bound allows.
  const size_t count = meshopt_simplify(
      kept.data(), mesh->indices.data(), mesh->indices.size(), positions, vertex_count,
      sizeof(glm::vec3), 0, float(kQuadricShare * bound_mm / scale), 0, &relative_error);
  if (count == 0) return r;  // nothing would be left: keep the mesh as it is
  kept.resize(count);
  // Keep only the vertices the kept triangles use, numbered in first-use order.
  constexpr uint32_t kUnused = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> remap(vertex_count, kUnused);
  std::vector<glm::vec3> positions_out, normals_out;
  std::vector<glm::vec2> uvs_out;
  for (uint32_t& i : kept) {
    if (remap[i] == kUnused) {
      remap[i] = uint32_t(positions_out.size());
      positions_out.push_back(mesh->positions[i]);
      if (!mesh->normals.empty()) normals_out.push_back(mesh->normals[i]);
      if (!mesh->uvs.empty()) uvs_out.push_back(mesh->uvs[i]);
    }
    i = remap[i];
  }
  mesh->positions = std::move(positions_out);
  mesh->normals = std::move(normals_out);
  mesh->uvs = std::move(uvs_out);
  mesh->indices = std::move(kept);
  r.simplified = true;
  r.triangles_after = int64_t(mesh->indices.size() / 3);
  r.error_mm = double(relative_error) * scale;
  return r;
}

}  // namespace hogel
