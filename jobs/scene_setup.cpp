#include "jobs/scene_setup.h"

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/stats.h"
#include "formats/texture.h"
#include "scene/mesh_import.h"
#include "scene/mesh_simplify.h"
#include "scene/procedural.h"

namespace hogel {

double SimplifyBoundMm(const PrinterProfile& printer, const Bounds& box, double detail) {
  const double deg = M_PI / 180.0;
  const double spacing =
      std::min(2 * std::tan(0.5 * printer.fov_x_deg * deg) / printer.slm_width_px,
               2 * std::tan(0.5 * printer.fov_y_deg * deg) / printer.slm_height_px);
  const double depth =
      box.lo.z <= 0 && box.hi.z >= 0 ? 0.0 : std::min(std::abs(box.lo.z), std::abs(box.hi.z));
  return detail * std::max(0.5 * printer.hogel_pitch_mm, spacing * depth);
}

std::string FormatSimplify(const SimplifySummary& s, int64_t triangles_after) {
  char bound[64];
  if (s.bound_min_mm == s.bound_max_mm)
    std::snprintf(bound, sizeof bound, "%.3g", s.bound_min_mm);
  else
    std::snprintf(bound, sizeof bound, "%.3g-%.3g", s.bound_min_mm, s.bound_max_mm);
  char line[200];
  std::snprintf(line, sizeof line, "%lld -> %lld triangles (bound %s mm, reached %.3g mm, %.2f s)",
                (long long)s.triangles_before, (long long)triangles_after, bound, s.error_max_mm,
                s.seconds);
  return line;
}

void SimplifyScene(const Job& job, SceneDesc* scene) {
  const SceneSpec& spec = job.scene;
  if (!spec.SimplifyRequested()) return;
  Stopwatch watch;
  SimplifySummary& sum = scene->simplify;
  sum.triangles_before = TriangleCount(*scene);
  for (Mesh& mesh : scene->meshes) {
    Bounds box;
    for (const glm::vec3& p : mesh.positions) box.Extend(glm::dvec3(p));
    const double bound = spec.simplify_target_error_mm
                             ? *spec.simplify_target_error_mm
                             : SimplifyBoundMm(job.printer, box, spec.simplify_detail);
    const SimplifyResult r = SimplifyMesh(bound, &mesh);
    if (!r.simplified) continue;  // too small to be worth it (SimplifyMesh's rule)
    sum.bound_min_mm = sum.meshes_simplified == 0 ? bound : std::min(sum.bound_min_mm, bound);
    sum.bound_max_mm = std::max(sum.bound_max_mm, bound);
    sum.error_max_mm = std::max(sum.error_max_mm, r.error_mm);
    ++sum.meshes_simplified;
  }
  sum.seconds = watch.Seconds();
}

SceneDesc BuildScene(const Job& job, bool simplify) {
  const SceneSpec& spec = job.scene;
  SceneDesc scene;
  std::string source = "scene";
  if (!spec.mesh.empty()) {
    source = spec.mesh;
    ImportOptions import;
    import.strict_textures = spec.strict_textures;
    scene = ImportMesh(spec.mesh, DecodeTexture, import);
    for (Material& m : scene.materials) {
      m.specular = float(spec.specular);
      m.shininess = float(spec.shininess);
    }
  } else {
    std::vector<ObjectSpec> objects =
        spec.builtin ? BuiltinSceneObjects(*spec.builtin) : spec.objects;
    for (const ObjectSpec& o : objects) AddObject(o, &scene);
  }
  ValidateScene(scene, source);
  if (spec.placement == Placement::kFit) {
    TransformScene(FitTransform(SceneBounds(scene), spec.fit_center_mm, spec.fit_radius_mm),
                   &scene);
  } else if (spec.placement == Placement::kTransform) {
    glm::dmat4 m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m[c][r] = spec.transform[r * 4 + c];
    TransformScene(m, &scene);
  }
  for (const LightSpec& l : job.lights) {
    scene.lights.push_back(
        {glm::vec3(glm::normalize(l.direction)), glm::vec3(l.color), float(l.intensity)});
  }
  scene.background = glm::vec3(spec.background);
  scene.ambient = float(spec.ambient);
  // Placement must not have produced non-finite data, nor coordinates beyond what the tracer's
  // floats can hold with room to spare.
  ValidateScene(scene, source, kMaxSceneCoordinateMm);
  if (simplify) SimplifyScene(job, &scene);
  return scene;
}

std::string JobHashWithScene(const Job& job) {
  return JobHash(job, job.scene.mesh.empty() ? std::vector<TextureSource>{}
                                             : BuildScene(job, /*simplify=*/false).texture_sources);
}

}  // namespace hogel
