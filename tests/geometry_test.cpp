// The geometry conventions of printers/geometry.h, pinned by scenes with analytic answers, through
// the real Embree renderer with both methods.
//
// A small sphere at S is seen by hogel p in direction d with window coordinates
// (tx, ty) = ((S.x - p.x) / S.z, (S.y - p.y) / S.z), whether S is in front of (S.z > 0) or behind
// (S.z < 0) the plate: the hogel emits along the whole line through p. A plane lying on the plate
// is met at p by every line through p, so each hogel image is one constant colour.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <set>

#include <glm/geometric.hpp>

#include "common/parallel.h"
#include "common/progress.h"
#include "pipeline/method.h"
#include "pipeline/render.h"
#include "printers/geometry.h"
#include "scene/procedural.h"
#include "tests/render_util.h"

namespace hogel {
namespace {

using test::CollectSink;
using test::FlatSphere;
using test::RenderAll;
using test::TinyWindow;

struct Centroid {
  double x = 0, y = 0, mass = 0;
};

Centroid Measure(const ImageF& img) {
  Centroid c;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      double v = img.Pixel(x, y)[0];
      c.x += v * x;
      c.y += v * y;
      c.mass += v;
    }
  if (c.mass > 0) {
    c.x /= c.mass;
    c.y /= c.mass;
  }
  return c;
}

// Every hogel whose predicted pixel is well inside the window shows the sphere there, within half
// a pixel; hogels whose prediction is far outside show nothing.
void ExpectSphereAtPredictedPixel(glm::dvec3 s, const MethodOptions& options,
                                  double tolerance_px = 0.5) {
  const Window window = TinyWindow();
  const HogelGrid grid{8, 8, 1.0};
  const double radius = 0.3;
  auto images = RenderAll(FlatSphere(glm::vec3(s), float(radius)), options, window, grid);
  int checked = 0, empty = 0;
  for (const auto& [index, image] : images) {
    glm::dvec3 p = grid.Center(index.first, index.second);
    glm::dvec2 t((s.x - p.x) / s.z, (s.y - p.y) / s.z);
    glm::dvec2 predicted = window.TanToPixel(t);
    const double margin = 4;  // the sphere's image is ~3 pixels across
    Centroid c = Measure(image);
    if (predicted.x > margin && predicted.x < window.width - 1 - margin && predicted.y > margin &&
        predicted.y < window.height - 1 - margin) {
      ASSERT_GT(c.mass, 0.5) << "hogel " << index.first << "," << index.second << " sees nothing";
      EXPECT_NEAR(c.x, predicted.x, tolerance_px) << "hogel " << index.first << "," << index.second;
      EXPECT_NEAR(c.y, predicted.y, tolerance_px) << "hogel " << index.first << "," << index.second;
      ++checked;
    } else if (predicted.x < -margin || predicted.x > window.width + margin ||
               predicted.y < -margin || predicted.y > window.height + margin) {
      EXPECT_EQ(c.mass, 0.0) << "hogel " << index.first << "," << index.second;
      ++empty;
    }
  }
  EXPECT_GE(checked, 20);  // most hogels see it
}

MethodOptions Direct(int supersample) {
  MethodOptions o;
  o.name = MethodKind::kDirect;
  o.supersample = supersample;
  return o;
}

MethodOptions TwoPlane(int w, int h, const std::string& filter, int supersample) {
  MethodOptions o;
  o.name = MethodKind::kTwoPlane;
  o.window_x = w;
  o.window_y = h;
  o.filter = *FromName<Filter>(filter);  // the tests name filters as job files do
  o.supersample = supersample;
  return o;
}

// `frequency_or_level`: below 10 the seed's level L (frequency 2^L), else the frequency itself.
MethodOptions Dpp(int frequency_or_level, const std::string& kernel, int supersample) {
  MethodOptions o;
  o.name = MethodKind::kDpp;
  o.frequency = frequency_or_level < 10 ? 1 << frequency_or_level : frequency_or_level;
  o.kernel = *FromName<DppKernel>(kernel);
  o.supersample = supersample;
  return o;
}

TEST(Geometry, SphereInFrontLandsOnPredictedPixel) {
  ExpectSphereAtPredictedPixel({0.7, -0.4, 6.0}, Direct(4));
  ExpectSphereAtPredictedPixel({0.7, -0.4, 6.0}, TwoPlane(32, 24, "bilinear", 4));
  ExpectSphereAtPredictedPixel({0.7, -0.4, 6.0}, TwoPlane(32, 24, "lanczos3", 4));
  // DPP at level 6: samples 0.014 rad apart, under half the 0.031 rad printer pixel, so the
  // half-pixel tolerance holds for the interpolating kernel.
  ExpectSphereAtPredictedPixel({0.7, -0.4, 6.0}, Dpp(6, "linear", 4));
}

TEST(Geometry, SphereBehindLandsOnPredictedPixel) {
  // Behind the plate the image is mirrored: tx = (S.x - p.x) / S.z with S.z < 0.
  ExpectSphereAtPredictedPixel({-0.5, 0.3, -5.0}, Direct(4));
  ExpectSphereAtPredictedPixel({-0.5, 0.3, -5.0}, TwoPlane(32, 24, "catmull-rom", 4));
  ExpectSphereAtPredictedPixel({-0.5, 0.3, -5.0}, Dpp(6, "linear", 4));
  ExpectSphereAtPredictedPixel({-0.5, 0.3, -5.0}, Dpp(6, "constant", 4));
}

TEST(Geometry, DppSphereToleranceFollowsTheSampleSpacing) {
  // Coarser levels: samples further apart than a printer pixel. The tolerance is half the sample
  // spacing (sqrt of the mean sample solid angle) in printer pixels, and never under half a pixel.
  const double pixel_rad = 2.0 / 64;  // the tiny printer's centre pixel, radians
  // Levels 4 and 5 (frequencies 16, 32) and the odd frequencies between (the equal-arc grid).
  for (int frequency : {16, 21, 32, 45}) {
    const double spacing_rad = std::sqrt(4 * M_PI / (20.0 * frequency * frequency));
    const double tolerance = std::max(0.5, 0.5 * spacing_rad / pixel_rad);
    ExpectSphereAtPredictedPixel({0.7, -0.4, 6.0}, Dpp(frequency, "linear", 4), tolerance);
    ExpectSphereAtPredictedPixel({-0.5, 0.3, -5.0}, Dpp(frequency, "linear", 4), tolerance);
  }
}

// Pixel by pixel, the rendered sphere mask equals the analytic one: the line through p with the
// pixel's direction passes within the radius of the centre. Pixels within a small band of the
// silhouette are not judged.
void ExpectExactMask(glm::dvec3 s, double radius) {
  const Window window = TinyWindow();
  const HogelGrid grid{8, 8, 1.0};
  auto images = RenderAll(FlatSphere(glm::vec3(s), float(radius)), Direct(1), window, grid);
  int64_t hits = 0, judged = 0;
  for (const auto& [index, image] : images) {
    glm::dvec3 p = grid.Center(index.first, index.second);
    for (int r = 0; r < window.height; ++r)
      for (int c = 0; c < window.width; ++c) {
        glm::dvec3 d = Window::Direction(window.PixelToTan(c, r));
        double distance = glm::length(glm::cross(s - p, d));
        if (std::abs(distance - radius) < 1e-3 * radius) continue;
        bool expected = distance < radius;
        bool rendered = image.Pixel(c, r)[0] > 0.5f;
        ASSERT_EQ(rendered, expected)
            << "hogel " << index.first << "," << index.second << " pixel " << c << "," << r;
        hits += expected;
        ++judged;
      }
  }
  EXPECT_GT(hits, 0);
  EXPECT_GT(judged, 8 * 8 * 64 * 48 * 9 / 10);
}

TEST(Geometry, SphereMaskIsExactInFrontOnAndBehindThePlate) {
  ExpectExactMask({0.7, -0.4, 6.0}, 0.8);
  ExpectExactMask({-0.5, 0.3, -5.0}, 0.8);
  // Across the plate: centred on hogel (4, 3)'s centre. That hogel sees it in every direction;
  // every line through another hogel passes it at a distance > |S - p| * cos(51 deg) > radius.
  ExpectExactMask({0.5, 0.5, 0.0}, 0.3);
  const HogelGrid grid{8, 8, 1.0};
  for (const MethodOptions& o : {Direct(1), TwoPlane(32, 24, "lanczos3", 1), Dpp(4, "linear", 1)}) {
    auto images = RenderAll(FlatSphere({0.5f, 0.5f, 0.0f}, 0.3f), o, TinyWindow(), grid);
    for (const auto& [index, image] : images) {
      double mass = Measure(image).mass;
      if (index == std::pair<int, int>{4, 3}) {
        EXPECT_NEAR(mass, 64.0 * 48.0, 1e-2) << Name(o.name);
      } else {
        EXPECT_EQ(mass, 0.0) << Name(o.name) << " " << index.first << "," << index.second;
      }
    }
  }
}

TEST(Geometry, PlaneOnThePlateGivesConstantHogels) {
  SceneDesc desc;
  ObjectSpec plane;
  plane.type = ObjectType::kRect;
  plane.center_mm = {0, 0, 0};
  plane.size_mm = {20, 20, 0};
  plane.color = {0.9, 0.6, 0.3};
  plane.specular = 0;  // diffuse: the radiance does not depend on direction
  plane.checker = 5;
  AddObject(plane, &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.3f, 0.5f, 1.0f)), glm::vec3(1.0f), 0.9f});
  const HogelGrid grid{8, 8, 1.0};
  for (const MethodOptions& o :
       {Direct(1), TwoPlane(16, 12, "lanczos3", 1), Dpp(4, "linear", 1), Dpp(3, "constant", 1)}) {
    auto images = RenderAll(desc, o, TinyWindow(), grid);
    std::set<float> distinct;
    for (const auto& [index, image] : images) {
      const float* first = image.Pixel(0, 0);
      ASSERT_GT(first[0], 0.01f);
      for (size_t i = 0; i < image.pixels.size(); ++i) {
        ASSERT_NEAR(image.pixels[i], first[i % 3], 2e-4f)
            << Name(o.name) << " hogel " << index.first << "," << index.second;
      }
      distinct.insert(std::round(first[0] * 100) / 100);
    }
    EXPECT_GE(distinct.size(), 2u) << "the checker should vary between hogels";
  }
}

TEST(Geometry, SpecularMakesTheLightFieldDirectional) {
  SceneDesc desc;
  ObjectSpec plane;
  plane.type = ObjectType::kRect;
  plane.size_mm = {20, 20, 0};
  plane.specular = 1.0;
  AddObject(plane, &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(0.5f, 0.0f, 1.0f)), glm::vec3(1.0f), 1.0f});
  auto images = RenderAll(desc, Direct(1), TinyWindow(), HogelGrid{1, 1, 1.0});
  const ImageF& img = images.begin()->second;
  // The highlight is at the mirror direction of the light: (-0.5, 0, 1) in window coordinates.
  int best_x = 0;
  float best = 0;
  for (int x = 0; x < img.width; ++x) {
    if (img.Pixel(x, 24)[0] > best) {
      best = img.Pixel(x, 24)[0];
      best_x = x;
    }
  }
  EXPECT_NEAR(best_x, TinyWindow().TanToPixel({-0.5, 0.0}).x, 1.5);
}

double Psnr(const ImageF& a, const ImageF& b) {
  double se = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    double d = std::min(1.0f, a.pixels[i]) - std::min(1.0f, b.pixels[i]);
    se += d * d;
  }
  return 10 * std::log10(double(a.pixels.size()) / se);
}

TEST(Geometry, SmoothSceneDppIsCloseToTheReference) {
  // A large sphere behind the plate, seen from outside, filling every window: smooth shading and
  // a broad highlight, no silhouettes.
  SceneDesc desc;
  Material m;
  m.base_color = glm::vec3(0.8f, 0.6f, 0.4f);
  m.specular = 0.5f;
  m.shininess = 20;
  desc.materials.push_back(m);
  desc.spheres.push_back({glm::vec3(0, 0, -60), 55.0f, 0});
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.8f});
  const HogelGrid grid{4, 4, 1.0};
  auto reference = RenderAll(desc, Direct(3), TinyWindow(), grid);
  auto linear = RenderAll(desc, Dpp(6, "linear", 1), TinyWindow(), grid);
  auto constant = RenderAll(desc, Dpp(6, "constant", 1), TinyWindow(), grid);
  for (const auto& [index, image] : reference) {
    double p_linear = Psnr(linear.at(index), image), p_constant = Psnr(constant.at(index), image);
    // Stated bound: 60 dB (measured ~87 dB for linear, ~56 dB for constant at level 6).
    EXPECT_GT(p_linear, 60.0) << index.first << "," << index.second;
    EXPECT_GT(p_linear, p_constant + 20.0);  // interpolation beats the nearest pencil by far
  }
}

TEST(Geometry, LinesMissingTheBoundsAreCulled) {
  // A sphere far to the right: most lines of a hogel at the origin miss its bounding sphere.
  RayScene scene(FlatSphere({30.0f, 0.0f, 5.0f}, 1.0f));
  WindowTracer tracer(scene, TinyWindow(), 1);
  ImageF img;
  TraceCounters counters;
  tracer.Render({0, 0, 0}, &img, &counters);
  EXPECT_EQ(counters.traced + counters.culled, 64 * 48);
  EXPECT_GT(counters.culled, 64 * 48 * 9 / 10);
}

TEST(Geometry, WindowDirectionTableGivesTheComputedDirections) {
  // Render reads each packet's directions from a table made once per window when it fits, and
  // computes them packet by packet otherwise; both must give the same bytes. Windows with edge
  // blocks (not multiples of 4) and supersampling included, depth too.
  SceneDesc desc;
  for (const ObjectSpec& o : BuiltinSceneObjects(BuiltinScene::kDemo)) AddObject(o, &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.8f});
  RayScene scene(desc);
  for (const Window& window : {TinyWindow(), Window::FromFov(80.0, 60.0, 30, 21)}) {
    for (int n : {1, 3}) {
      const WindowTracer table(scene, window, n), computed(scene, window, n, 0);
      ImageF a, b, da, db;
      TraceCounters ca, cb;
      const glm::dvec3 p(1.3, -0.7, 0.0);
      table.Render(p, &a, &ca, &da);
      computed.Render(p, &b, &cb, &db);
      ASSERT_EQ(a.pixels.size(), size_t(window.width) * window.height * 3);
      EXPECT_EQ(0, std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)))
          << window.width << "x" << window.height << " n=" << n;
      EXPECT_EQ(0,
                std::memcmp(da.pixels.data(), db.pixels.data(), da.pixels.size() * sizeof(float)));
      EXPECT_EQ(ca.traced, cb.traced);
      EXPECT_GT(ca.traced, 0);
      // A reused image (stale contents) is overwritten completely.
      table.Render({-2.1, 0.4, 0.0}, &a, &ca, &da);
      computed.Render({-2.1, 0.4, 0.0}, &b, &cb, &db);
      ImageF fresh, fresh_depth;
      table.Render({-2.1, 0.4, 0.0}, &fresh, &ca, &fresh_depth);
      EXPECT_EQ(0,
                std::memcmp(a.pixels.data(), fresh.pixels.data(), a.pixels.size() * sizeof(float)));
      EXPECT_EQ(0,
                std::memcmp(b.pixels.data(), fresh.pixels.data(), b.pixels.size() * sizeof(float)));
      EXPECT_EQ(0, std::memcmp(da.pixels.data(), fresh_depth.pixels.data(),
                               da.pixels.size() * sizeof(float)));
    }
  }
}

TEST(Geometry, PacketsAgreeWithSingleRays) {
  SceneDesc desc;
  for (const ObjectSpec& o : BuiltinSceneObjects(BuiltinScene::kDemo)) AddObject(o, &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.8f});
  RayScene scene(desc);
  const Window window = TinyWindow();
  int64_t differing = 0, total = 0;
  for (int hogel = 0; hogel < 16; ++hogel) {
    // Off the box's edges: a hogel exactly on an edge sees faces edge-on, where packet and
    // single-ray intersectors legitimately disagree.
    glm::dvec3 p((hogel % 4 - 1.5) * 4 + 0.3, (hogel / 4 - 1.5) * 4 + 0.3, 0);
    for (int y = 0; y < window.height; y += 4)
      for (int x = 0; x < window.width; x += 4) {
        LinePacket packet;
        LaneDirs dirs;
        for (int k = 0; k < 16; ++k)
          dirs.Set(k, PencilDirection(window, x + (k & 3), y + (k >> 2), 0, 0, 1));
        scene.SetLines(p, dirs, 16, &packet);
        glm::vec3 a[16], b[16];
        scene.Trace16(packet, a);
        scene.Trace1(packet, b);
        for (int k = 0; k < 16; ++k) {
          ++total;
          differing += glm::length(a[k] - b[k]) > 1e-4f;
        }
      }
  }
  // Coherent packets may differ from single rays on a handful of silhouette pixels (Embree's packet
  // and single-ray kernels round differently).
  EXPECT_LE(differing, total / 1000) << differing << " of " << total;
}

TEST(Geometry, OutputDoesNotDependOnThreadCount) {
  SceneDesc desc;
  for (const ObjectSpec& o : BuiltinSceneObjects(BuiltinScene::kDemo)) AddObject(o, &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.8f});
  const HogelGrid grid{6, 5, 2.0};
  std::map<std::pair<int, int>, ImageF> one, two;
  {
    ThreadLimit limit(1);
    one = RenderAll(desc, TwoPlane(32, 24, "lanczos3", 2), TinyWindow(), grid);
    auto dpp = RenderAll(desc, Dpp(5, "linear", 2), TinyWindow(), grid);
    for (auto& [k, v] : dpp) one[{k.first + 100, k.second}] = v;
  }
  {
    ThreadLimit limit(2);
    two = RenderAll(desc, TwoPlane(32, 24, "lanczos3", 2), TinyWindow(), grid);
    auto dpp = RenderAll(desc, Dpp(5, "linear", 2), TinyWindow(), grid);
    for (auto& [k, v] : dpp) two[{k.first + 100, k.second}] = v;
  }
  ASSERT_EQ(one.size(), two.size());
  for (const auto& [index, image] : one) {
    EXPECT_EQ(image.pixels, two.at(index).pixels) << index.first << "," << index.second;
  }
}

}  // namespace
}  // namespace hogel

namespace hogel {
namespace {

// What plan prices (MethodFootprint) is what each method reports it traces: one rule for both.
TEST(Geometry, EveryMethodReportsItsFootprint) {
  const RayScene scene(test::Demo());
  const Window printer = test::TinyWindow();
  MethodOptions depth_filter = TwoPlane(16, 12, "depth", 1);
  MethodOptions adaptive = Dpp(5, "linear", 1);
  adaptive.adaptive.max_level = 5;
  adaptive.adaptive.tolerance = 0.02;
  MethodOptions supersampled_dpp = Dpp(3, "constant", 2);
  for (const MethodOptions& o : {Direct(2), TwoPlane(16, 12, "lanczos3", 3), depth_filter,
                                 Dpp(4, "linear", 1), supersampled_dpp, adaptive}) {
    SCOPED_TRACE(NameOf(o.name) + " " + std::to_string(o.supersample));
    const MethodReport r = Method::Create(o, scene, printer)->Report();
    const Footprint f = MethodFootprint(o, printer, r.directions > 0 ? r.directions : -1);
    EXPECT_EQ(r.lines_per_hogel, f.samples_per_hogel);
    EXPECT_EQ(r.traced_w, f.traced_w);
    EXPECT_EQ(r.traced_h, f.traced_h);
    EXPECT_EQ(f.traces_edges, o.filter == Filter::kDepth && o.name == MethodKind::kTwoPlane);
  }
  // The depth filter traces a one-sample margin; DPP without a table estimates D from the window.
  EXPECT_EQ(MethodFootprint(depth_filter, printer).traced_w, 18);
  const Footprint estimate = MethodFootprint(Dpp(4, "linear", 1), printer);
  const MethodReport exact = Method::Create(Dpp(4, "linear", 1), scene, printer)->Report();
  EXPECT_GT(estimate.samples_per_hogel, exact.lines_per_hogel);
  EXPECT_LT(estimate.samples_per_hogel, 2 * exact.lines_per_hogel);
}

}  // namespace
}  // namespace hogel
