#include "scene/scene.h"

#include <algorithm>

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>
#include <glm/matrix.hpp>

#include "common/error.h"

namespace hogel {

void Bounds::Extend(glm::dvec3 p) {
  lo = glm::min(lo, p);
  hi = glm::max(hi, p);
}

Bounds SceneBounds(const SceneDesc& scene) {
  Bounds b;
  for (const Mesh& m : scene.meshes) {
    for (const glm::vec3& p : m.positions) b.Extend(glm::dvec3(p));
  }
  for (const Sphere& s : scene.spheres) {
    b.Extend(glm::dvec3(s.center) - double(s.radius));
    b.Extend(glm::dvec3(s.center) + double(s.radius));
  }
  return b;
}

void TransformScene(const glm::dmat4& m, SceneDesc* scene) {
  glm::dmat3 normal_matrix = glm::transpose(glm::inverse(glm::dmat3(m)));
  double radius_scale = std::cbrt(std::abs(glm::determinant(glm::dmat3(m))));
  for (Mesh& mesh : scene->meshes) {
    for (glm::vec3& p : mesh.positions) p = glm::vec3(m * glm::dvec4(glm::dvec3(p), 1.0));
    for (glm::vec3& n : mesh.normals) {
      glm::dvec3 t = normal_matrix * glm::dvec3(n);
      double len = glm::length(t);
      n = len > 0 ? glm::vec3(t / len) : n;
    }
  }
  for (Sphere& s : scene->spheres) {
    s.center = glm::vec3(m * glm::dvec4(glm::dvec3(s.center), 1.0));
    s.radius = float(s.radius * radius_scale);
  }
}

glm::dmat4 FitTransform(const Bounds& b, glm::dvec3 center_mm, double radius_mm) {
  glm::dvec3 c = 0.5 * (b.lo + b.hi);
  double half_diagonal = 0.5 * glm::length(b.hi - b.lo);
  double scale = half_diagonal > 0 ? radius_mm / half_diagonal : 1.0;
  glm::dmat4 m(scale);
  m[3] = glm::dvec4(center_mm - scale * c, 1.0);
  return m;
}

int64_t TriangleCount(const SceneDesc& scene) {
  int64_t n = 0;
  for (const Mesh& m : scene.meshes) n += int64_t(m.indices.size() / 3);
  return n;
}

void ValidateScene(const SceneDesc& scene, const std::string& source, double max_abs) {
  if (scene.meshes.empty() && scene.spheres.empty()) {
    throw InputError(source, "the scene is empty: it has no triangles and no spheres");
  }
  for (const Mesh& m : scene.meshes) {
    for (size_t i = 0; i < m.positions.size(); ++i) {
      const glm::vec3& p = m.positions[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
        throw InputError(source, "mesh '" + m.name + "' vertex " + std::to_string(i) +
                                     " is not finite (NaN or infinity); expected finite "
                                     "coordinates");
      }
      if (max_abs > 0 && std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}) > max_abs) {
        throw InputError(source, "mesh '" + m.name + "' vertex " + std::to_string(i) +
                                     " lies at (" + std::to_string(p.x) + ", " +
                                     std::to_string(p.y) + ", " + std::to_string(p.z) +
                                     ") mm once placed, beyond the " +
                                     std::to_string(int64_t(max_abs)) +
                                     " mm the tracer can hold; place the scene with [scene.fit] or "
                                     "a transform");
      }
    }
    for (size_t i = 0; i < m.indices.size(); ++i) {
      if (m.indices[i] >= m.positions.size()) {
        throw InputError(source, "mesh '" + m.name + "' index " + std::to_string(i) +
                                     " points past its " + std::to_string(m.positions.size()) +
                                     " vertices");
      }
    }
  }
  for (size_t i = 0; i < scene.spheres.size(); ++i) {
    const Sphere& s = scene.spheres[i];
    if (!std::isfinite(s.center.x) || !std::isfinite(s.center.y) || !std::isfinite(s.center.z) ||
        !(s.radius > 0) || !std::isfinite(s.radius) ||
        (max_abs > 0 && std::max({std::abs(s.center.x), std::abs(s.center.y), std::abs(s.center.z),
                                  s.radius}) > max_abs)) {
      throw InputError(source, "sphere " + std::to_string(i) +
                                   " has a non-finite centre or a radius that is not > 0");
    }
  }
  Bounds b = SceneBounds(scene);
  if (b.Empty() || !(glm::length(b.hi - b.lo) > 0)) {
    throw InputError(source, "the scene has no extent (all geometry at one point)");
  }
}

}  // namespace hogel
