// Mesh detail to what the hologram can show: meshoptimizer's edge-collapse simplifier run to an
// absolute geometric error bound in millimetres. The kept triangles reference a subset of the
// original vertices, so normals and UVs stay those of the kept vertices; vertices that share a
// position but not their attributes (UV seams, hard edges) are seams the simplifier does not
// collapse across, and each Mesh (one material) is simplified on its own, so material borders
// stay where they are. Deterministic.
#pragma once

#include <cstdint>

#include "scene/scene.h"

namespace hogel {

// Meshes with fewer triangles are left as they are: their traversal cost is already small.
inline constexpr int64_t kMinTrianglesToSimplify = 4096;
inline bool LargeEnoughToSimplify(const Mesh& mesh) {
  return int64_t(mesh.indices.size() / 3) >= kMinTrianglesToSimplify;
}

// The share of the bound handed to meshoptimizer as its own error target (see the .cpp).
inline constexpr double kQuadricShare = 0.35;

struct SimplifyResult {
  bool simplified = false;  // the simplifier ran (false: the mesh was left as it was)
  int64_t triangles_before = 0, triangles_after = 0;
  double error_mm = 0;  // the simplifier's own measure of the error it reached, in mm
};

// Simplifies `mesh` so that no surface moves by more than `bound_mm`: meshoptimizer runs to
// kQuadricShare x the bound in its own (quadric, mesh-relative) error measure, which kept the
// measured Hausdorff distance within the bound on the test sphere; for arbitrary meshes that
// is measured, not proven. Then drops the vertices no triangle uses (first-use order). A mesh
// below kMinTrianglesToSimplify or a bound <= 0 is left alone.
SimplifyResult SimplifyMesh(double bound_mm, Mesh* mesh);

}  // namespace hogel
