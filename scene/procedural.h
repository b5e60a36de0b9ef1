// Built-in procedural objects and scenes, in hologram millimetres. They need no files, so the demo
// job and the analytic tests (a sphere at a known point, a plane on the plate) run anywhere.
#pragma once

#include <string>
#include <vector>

#include "common/enum_names.h"
#include "scene/scene.h"

namespace hogel {

enum class ObjectType { kSphere, kBox, kRect };  // kRect: a rectangle in the plane z = centre.z
enum class BuiltinScene { kDemo };
template <>
struct EnumNames<ObjectType> {
  static constexpr std::array<std::pair<ObjectType, std::string_view>, 3> kNames{
      {{ObjectType::kSphere, "sphere"}, {ObjectType::kBox, "box"}, {ObjectType::kRect, "rect"}}};
};
template <>
struct EnumNames<BuiltinScene> {
  static constexpr std::array<std::pair<BuiltinScene, std::string_view>, 1> kNames{
      {{BuiltinScene::kDemo, "demo"}}};
};

// One object of a job's [[scene.objects]] list.
struct ObjectSpec {
  ObjectType type = ObjectType::kSphere;
  glm::dvec3 center_mm{0.0};  // centre of the sphere / box / rectangle
  double radius_mm = 1.0;     // sphere only
  glm::dvec3 size_mm{10.0};   // box: edge lengths; rect: [width, height] in the xy plane
  glm::dvec3 color{0.8};      // linear albedo
  double specular = 0.25;     // Blinn-Phong weight, 0 = diffuse
  double shininess = 32.0;
  int checker = 0;  // rect/box: checkerboard squares across (0 = plain colour)
  bool operator==(const ObjectSpec&) const = default;
};

// Adds one object (with its own material, and texture when checkered).
void AddObject(const ObjectSpec& spec, SceneDesc* scene);
// The objects of a built-in scene.
std::vector<ObjectSpec> BuiltinSceneObjects(BuiltinScene scene);

}  // namespace hogel
