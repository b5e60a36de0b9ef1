#include "scene/procedural.h"

#include <stdexcept>

#include <glm/geometric.hpp>

namespace hogel {
namespace {

// A checkerboard texture of n x n squares, 8 texels each, alternating the colour and a darker one.
int AddChecker(int n, glm::vec3 color, SceneDesc* scene) {
  const int texels = 8 * n;
  ImageF tex(texels, texels);
  for (int y = 0; y < texels; ++y) {
    for (int x = 0; x < texels; ++x) {
      bool odd = ((x / 8) + (y / 8)) % 2;
      glm::vec3 c = odd ? color : color * 0.25f;
      float* p = tex.Pixel(x, y);
      p[0] = c.r;
      p[1] = c.g;
      p[2] = c.b;
    }
  }
  scene->textures.push_back(std::move(tex));
  return int(scene->textures.size() - 1);
}

// Appends a quad (p0, p1, p2, p3 counter-clockwise seen from its front) with uvs 0..1.
void AddQuad(Mesh* mesh, glm::vec3 p0, glm::vec3 p1, glm::vec3 p2, glm::vec3 p3) {
  uint32_t base = uint32_t(mesh->positions.size());
  glm::vec3 n = glm::normalize(glm::cross(p1 - p0, p3 - p0));
  for (glm::vec3 p : {p0, p1, p2, p3}) {
    mesh->positions.push_back(p);
    mesh->normals.push_back(n);
  }
  mesh->uvs.insert(mesh->uvs.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
  mesh->indices.insert(mesh->indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

Mesh MakeBox(glm::vec3 c, glm::vec3 h) {
  Mesh m;
  m.name = "box";
  auto P = [&](float sx, float sy, float sz) { return c + glm::vec3(sx, sy, sz) * h; };
  AddQuad(&m, P(-1, -1, 1), P(1, -1, 1), P(1, 1, 1), P(-1, 1, 1));      // +z
  AddQuad(&m, P(1, -1, -1), P(-1, -1, -1), P(-1, 1, -1), P(1, 1, -1));  // -z
  AddQuad(&m, P(1, -1, 1), P(1, -1, -1), P(1, 1, -1), P(1, 1, 1));      // +x
  AddQuad(&m, P(-1, -1, -1), P(-1, -1, 1), P(-1, 1, 1), P(-1, 1, -1));  // -x
  AddQuad(&m, P(-1, 1, 1), P(1, 1, 1), P(1, 1, -1), P(-1, 1, -1));      // +y
  AddQuad(&m, P(-1, -1, -1), P(1, -1, -1), P(1, -1, 1), P(-1, -1, 1));  // -y
  return m;
}

}  // namespace

void AddObject(const ObjectSpec& spec, SceneDesc* scene) {
  Material mat;
  mat.base_color = glm::vec3(spec.color);
  mat.specular = float(spec.specular);
  mat.shininess = float(spec.shininess);
  if (spec.checker > 0 && spec.type != ObjectType::kSphere) {
    mat.texture = AddChecker(spec.checker, mat.base_color, scene);
    mat.base_color = glm::vec3(1.0f);
  }
  scene->materials.push_back(mat);
  int material = int(scene->materials.size() - 1);
  glm::vec3 c(spec.center_mm);
  if (spec.type == ObjectType::kSphere) {
    scene->spheres.push_back({c, float(spec.radius_mm), material});
    return;
  }
  Mesh mesh;
  if (spec.type == ObjectType::kBox) {
    mesh = MakeBox(c, glm::vec3(spec.size_mm) * 0.5f);
  } else {
    glm::vec3 h(spec.size_mm.x * 0.5, spec.size_mm.y * 0.5, 0.0);
    mesh.name = "rect";
    AddQuad(&mesh, c + glm::vec3(-h.x, -h.y, 0), c + glm::vec3(h.x, -h.y, 0),
            c + glm::vec3(h.x, h.y, 0), c + glm::vec3(-h.x, h.y, 0));
  }
  mesh.material = material;
  scene->meshes.push_back(std::move(mesh));
}

std::vector<ObjectSpec> BuiltinSceneObjects(BuiltinScene scene) {
  (void)scene;  // kDemo is the only one
  // A scene in front of, across and behind the plate of a 16 x 16-hogel, 2 mm hologram
  // (32 x 32 mm): a checkered wall behind, spheres at three depths, a box through the plate.
  auto sphere = [](glm::dvec3 c, double r, glm::dvec3 color) {
    ObjectSpec s;
    s.type = ObjectType::kSphere;
    s.center_mm = c;
    s.radius_mm = r;
    s.color = color;
    s.specular = 0.5;
    s.shininess = 48;
    return s;
  };
  ObjectSpec wall;
  wall.type = ObjectType::kRect;
  wall.center_mm = {0, 0, -24};
  wall.size_mm = {90, 90, 0};
  wall.color = {0.85, 0.8, 0.7};
  wall.specular = 0.0;
  wall.checker = 9;
  ObjectSpec box;
  box.type = ObjectType::kBox;
  box.center_mm = {6, 6, 0};
  box.size_mm = {8, 8, 8};
  box.color = {0.2, 0.35, 0.9};
  box.specular = 0.3;
  return {wall, sphere({-6, 3, 7}, 5, {0.9, 0.15, 0.1}), sphere({7, -6, -10}, 5, {0.15, 0.8, 0.2}),
          sphere({-7, -8, 14}, 2.5, {0.95, 0.8, 0.1}), box};
}

}  // namespace hogel
