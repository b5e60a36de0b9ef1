#include "jobs/scene_setup.h"

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>

#include "formats/texture.h"
#include "pipeline/mesh_import.h"
#include "pipeline/procedural.h"

namespace hogel {

SceneDesc BuildScene(const Job& job) {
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
    scene.lights.push_back({glm::vec3(glm::normalize(l.direction)), glm::vec3(l.color), float(l.intensity)});
  }
  scene.background = glm::vec3(spec.background);
  scene.ambient = float(spec.ambient);
  // Placement must not have produced non-finite data, nor coordinates beyond what the tracer's
  // floats can hold with room to spare.
  ValidateScene(scene, source, kMaxSceneCoordinateMm);
  return scene;
}

std::string JobHashWithScene(const Job& job) {
  return JobHash(job, job.scene.mesh.empty() ? std::vector<TextureSource>{}
                                             : BuildScene(job).texture_sources);
}

}  // namespace hogel
