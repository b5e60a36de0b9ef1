// The scene as plain data, in hologram millimetres (printers/geometry.h): triangle meshes and
// analytic spheres, their materials and textures, lights and background. Built by mesh import or a
// procedural builder, placed, then handed to RayScene for tracing. Radiances are linear RGB.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "common/image.h"

namespace hogel {

struct Material {
  glm::vec3 base_color{0.8f};  // linear albedo, multiplied by the texture when there is one
  int texture = -1;            // index into SceneDesc::textures, or -1
  float specular = 0.25f;      // weight of the Blinn-Phong highlight (0 = purely diffuse)
  float shininess = 32.0f;     // Blinn-Phong exponent
};

struct Mesh {
  std::string name;
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;  // per vertex, or empty (then the geometric normal is used)
  std::vector<glm::vec2> uvs;      // per vertex, or empty
  std::vector<uint32_t> indices;   // 3 per triangle
  int material = 0;
};

struct Sphere {
  glm::vec3 center{0.0f};
  float radius = 1.0f;
  int material = 0;
};

// A directional light. `direction` points from the scene toward the light.
struct Light {
  glm::vec3 direction{0.0f, 0.0f, 1.0f};
  glm::vec3 color{1.0f};
  float intensity = 1.0f;
};

// An external texture file a mesh refers to: `reference` as the mesh writes it, `path` as resolved
// (separators normalised, relative to the mesh, case-insensitive when the exact name is missing),
// `found` false when no file was found or it could not be decoded.
struct TextureSource {
  std::string reference;
  std::string path;
  bool found = false;
};

// What mesh simplification did to a scene (jobs/scene_setup.cpp), for stats and plan.
struct SimplifySummary {
  int meshes_simplified = 0;                  // meshes it ran on (SimplifyResult::simplified)
  int64_t triangles_before = 0;               // of the whole scene, before
  double bound_min_mm = 0, bound_max_mm = 0;  // the bounds it was given
  double error_max_mm = 0;                    // the largest error it reached
  double seconds = 0;
};

struct SceneDesc {
  std::vector<Mesh> meshes;
  std::vector<Sphere> spheres;
  std::vector<Material> materials;
  std::vector<ImageF> textures;  // linear RGB, row 0 = top of the image (v = 1)
  std::vector<Light> lights;
  float ambient = 0.15f;                       // ambient light, a fraction of the albedo
  glm::vec3 background{0.0f};                  // radiance of lines that meet nothing
  std::vector<TextureSource> texture_sources;  // external texture files, in the order first used
  std::vector<std::string> warnings;           // what the import let pass (a missing texture, ...)
  SimplifySummary simplify;
};

struct Bounds {
  glm::dvec3 lo{1e300};
  glm::dvec3 hi{-1e300};
  bool Empty() const { return lo.x > hi.x; }
  void Extend(glm::dvec3 p);
};

// Bounds of all geometry; empty when the scene has none.
Bounds SceneBounds(const SceneDesc& scene);
// Applies an affine transform to all geometry. Sphere radii scale by the cube root of |det|.
void TransformScene(const glm::dmat4& world_from_scene, SceneDesc* scene);
// The transform that fits the scene's bounding box centre to `center_mm` and its half diagonal to
// `radius_mm` (uniform scale).
glm::dmat4 FitTransform(const Bounds& bounds, glm::dvec3 center_mm, double radius_mm);
// The largest coordinate a placed scene may have, in mm (10 km): beyond it, a unit mistake.
inline constexpr double kMaxSceneCoordinateMm = 1e7;
// Throws InputError naming `source` if the scene is empty or has non-finite or degenerate data,
// or (when `max_abs` > 0) a coordinate larger than `max_abs` in magnitude.
void ValidateScene(const SceneDesc& scene, const std::string& source, double max_abs = 0);
// Total triangle count.
int64_t TriangleCount(const SceneDesc& scene);

}  // namespace hogel
