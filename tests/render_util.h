// Rendering helpers for the pipeline tests: a sink that keeps every hogel image and depth, the tiny
// printer window, and a flat-white sphere scene.
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "common/progress.h"
#include "pipeline/method.h"
#include "scene/procedural.h"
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

// CollectSink taking rows as they come (HogelSink::BeginRows): it puts each hogel's bands together
// and checks that they keep RowSink's contract (Begin first, bands in order of kBandRows rows but
// the last, every row once) before keeping the image as Consume would.
class CollectRowsSink : public CollectSink {
 public:
  RowSink* BeginRows(HogelIndex h, int slot) override {
    std::lock_guard<std::mutex> lock(streams_mutex_);
    Stream& s = streams_[slot];
    s = Stream{};
    s.hogel = h;
    return &s;
  }
  void EndRows(HogelIndex h, int slot, const ImageF* depth) override {
    Stream* s;
    {
      std::lock_guard<std::mutex> lock(streams_mutex_);
      s = &streams_.at(slot);
    }
    if (!(s->hogel == h) || s->next_row != s->image.height || s->image.height == 0 || !s->ok) {
      broken = true;
    }
    Consume(h, s->image, depth);
  }
  bool broken = false;  // a hogel's bands broke the contract

 private:
  struct Stream : RowSink {
    void Begin(int w, int h, int c) override {
      ok = ok && image.height == 0;
      image.Resize(w, h, c);
    }
    void Rows(int y0, const ImageF& band) override {
      const bool last = y0 + band.height == image.height;
      ok = ok && y0 == next_row && band.width == image.width && band.channels == image.channels &&
           band.height > 0 && (last || band.height % kBandRows == 0);
      if (!ok || y0 + band.height > image.height) return void(ok = false);
      std::copy(band.pixels.begin(), band.pixels.end(), image.Pixel(0, y0));
      next_row = y0 + band.height;
    }
    HogelIndex hogel;
    ImageF image;
    int next_row = 0;
    bool ok = true;
  };
  std::mutex streams_mutex_;
  std::map<int, Stream> streams_;
};

// The tiny printer: 64 x 48 pixels over 90 x 73.74 degrees (square pixels), 1 mm hogels.
inline Window TinyWindow() {
  return Window::FromFov(90.0, 2 * std::atan(0.75) * 180 / M_PI, 64, 48);
}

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
// With `rows`, the images are taken as rows as they come (CollectRowsSink, which must find the
// bands well formed).
inline Rendered RenderGrid(const RayScene& scene, const MethodOptions& options,
                           const Window& window, const HogelGrid& grid, bool depth = false,
                           bool rows = false) {
  std::unique_ptr<Method> method = Method::Create(options, scene, window);
  const std::vector<HogelIndex> hogels = HogelRect{0, 0, grid.nx, grid.ny}.Hogels();
  CollectSink whole;
  CollectRowsSink banded;
  CollectSink& sink = rows ? banded : whole;
  Progress progress;
  Rendered out;
  out.totals = RenderHogels(*method, grid, hogels, &sink, &progress, depth);
  EXPECT_FALSE(banded.broken) << "bands out of order, of the wrong size, or missing";
  out.images = std::move(sink.images);
  out.depths = std::move(sink.depths);
  return out;
}

inline std::map<std::pair<int, int>, ImageF> RenderAll(const SceneDesc& desc,
                                                       const MethodOptions& options,
                                                       const Window& window,
                                                       const HogelGrid& grid) {
  RayScene scene(desc);
  return RenderGrid(scene, options, window, grid).images;
}

}  // namespace hogel::test
