// Built-in procedural objects and scenes, in hologram millimetres. They need no files, so the demo
// job and the analytic tests (a sphere at a known point, a plane on the plate) run anywhere.
#pragma once

#include <string>
#include <vector>

#include "pipeline/scene.h"

namespace hogel {

// One object of a job's [[scene.objects]] list.
struct ObjectSpec {
  std::string type = "sphere";     // "sphere", "box" or "rect"
  glm::dvec3 center_mm{0.0};       // centre of the sphere / box / rectangle
  double radius_mm = 1.0;          // sphere only
  glm::dvec3 size_mm{10.0};        // box: edge lengths; rect: [width, height] in the xy plane
  glm::dvec3 color{0.8};           // linear albedo
  double specular = 0.25;          // Blinn-Phong weight, 0 = diffuse
  double shininess = 32.0;
  int checker = 0;                 // rect/box: checkerboard squares across (0 = plain colour)
  bool operator==(const ObjectSpec&) const = default;
};

const std::vector<std::string>& ObjectTypes();
const std::vector<std::string>& BuiltinScenes();

// Adds one object (with its own material, and texture when checkered).
void AddObject(const ObjectSpec& spec, SceneDesc* scene);
// The objects of a built-in scene ("demo"); throws std::invalid_argument for an unknown name.
std::vector<ObjectSpec> BuiltinSceneObjects(const std::string& name);

}  // namespace hogel
