// Rendering helpers for the pipeline tests: a sink that keeps every hogel image and depth, the tiny
// printer window, and a flat-white sphere scene.
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "common/progress.h"
#include "pipeline/method.h"
#include "pipeline/procedural.h"
#include "pipeline/render.h"
#include "printers/geometry.h"

namespace hogel::test {

// Keeps every hogel image (and depth image, when given) in memory.
class CollectSink : public HogelSink {
 public:
  void Consume(HogelIndex h, const ImageF& image, const ImageF* depth) override {
    std::lock_guard<std::mutex> lock(mutex_);
    images[{h.col, h.row}] = image;
    if (depth) depths[{h.col, h.row}] = *depth;
  }
  std::map<std::pair<int, int>, ImageF> images, depths;

 private:
  std::mutex mutex_;
};

// The tiny printer: 64 x 48 pixels over 90 x 73.74 degrees (square pixels), 1 mm hogels.
inline Window TinyWindow() { return Window::FromFov(90.0, 2 * std::atan(0.75) * 180 / M_PI, 64, 48); }

inline SceneDesc FlatSphere(glm::vec3 center, float radius) {
  SceneDesc scene;
  Material m;
  m.base_color = glm::vec3(1.0f);
  m.specular = 0;
  scene.materials.push_back(m);
  scene.spheres.push_back({center, radius, 0});
  scene.ambient = 1.0f;  // no lights: the sphere is flat white, the background black
  return scene;
}

// The built-in demo scene (checkered wall, spheres at three depths, a box through the plate) with
// one key light: textured, specular and with depth edges.
inline SceneDesc Demo() {
  SceneDesc desc;
  for (const ObjectSpec& o : BuiltinSceneObjects(BuiltinScene::kDemo)) AddObject(o, &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.8f});
  return desc;
}

struct Rendered {
  std::map<std::pair<int, int>, ImageF> images, depths;
  RenderTotals totals;
};

// Every hogel of `grid` through the method, kept in memory with the render loop's counters.
inline Rendered RenderGrid(const RayScene& scene, const MethodOptions& options, const Window& window,
                           const HogelGrid& grid, bool depth = false) {
  std::unique_ptr<Method> method = Method::Create(options, scene, window);
  const std::vector<HogelIndex> hogels = HogelRect{0, 0, grid.nx, grid.ny}.Hogels();
  CollectSink sink;
  Progress progress;
  Rendered out;
  out.totals = RenderHogels(*method, grid, hogels, &sink, &progress, depth);
  out.images = std::move(sink.images);
  out.depths = std::move(sink.depths);
  return out;
}

inline std::map<std::pair<int, int>, ImageF> RenderAll(const SceneDesc& desc, const MethodOptions& options,
                                                       const Window& window, const HogelGrid& grid) {
  RayScene scene(desc);
  return RenderGrid(scene, options, window, grid).images;
}

}  // namespace hogel::test
