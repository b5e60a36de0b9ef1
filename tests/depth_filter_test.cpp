// Depth-corrected reconstruction (2pp filter = "depth", dpp kernel = "depth") on the analytic
// sphere at a traced resolution 4x coarser than the printer: every printer pixel further than half
// a printer pixel from the silhouette is on the right side of it, the error along the silhouette is
// well below Lanczos-3's (2pp) and the linear kernel's (dpp), flat scenes trace nothing extra, and
// the pixels traced at edges get exactly what `direct` gives them.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include <glm/geometric.hpp>

#include "pipeline/method.h"
#include "pipeline/ray_scene.h"
#include "pipeline/resample.h"
#include "pipeline/window_tracer.h"
#include "scene/procedural.h"

namespace hogel {
namespace {

// 128 x 96 over 90 x 73.74 degrees (square pixels); traced at 32 x 24.
Window Printer() {
  return Window::FromFov(90.0, 2 * std::atan(0.75) * 180 / M_PI, 128, 96);
}
constexpr int kCoarseX = 32, kCoarseY = 24;
const glm::dvec3 kCentre(0.7, -0.4, -9.0);
constexpr double kRadius = 4.0;

// A lit sphere (smooth shading across it) on black.
SceneDesc LitSphere() {
  SceneDesc scene;
  Material m;
  m.base_color = glm::vec3(0.8f, 0.6f, 0.4f);
  m.specular = 0;
  scene.materials.push_back(m);
  scene.spheres.push_back({glm::vec3(kCentre), float(kRadius), 0});
  scene.lights.push_back({glm::vec3(-0.5f, 0.6f, 1.0f), glm::vec3(1.0f), 1.0f});
  scene.ambient = 0.2f;
  return scene;
}

const std::vector<glm::dvec3>& HogelCentres() {
  static const std::vector<glm::dvec3> p{{0, 0, 0}, {2.5, 1.5, 0}, {-3, -2, 0}, {0.3, 2.7, 0}};
  return p;
}

struct Rendered {
  std::vector<ImageF> images, depths;
  int64_t edge_pixels = 0, traced = 0;
};

Rendered Render(const RayScene& scene, const MethodOptions& o) {
  std::unique_ptr<Method> method = Method::Create(o, scene, Printer());
  Rendered r;
  for (size_t i = 0; i < HogelCentres().size(); ++i) {
    ImageF image, depth;
    HogelCounters c;
    method->RenderHogel({int(i), 0}, HogelCentres()[i], &image, 0, &c, &depth);
    r.images.push_back(image);
    r.depths.push_back(depth);
    r.edge_pixels += c.edge_pixels;
    r.traced += c.trace.traced;
  }
  return r;
}

MethodOptions TwoPlane(Filter f) {
  MethodOptions o;
  o.name = MethodKind::kTwoPlane;
  o.window_x = kCoarseX;
  o.window_y = kCoarseY;
  o.filter = f;
  return o;
}

MethodOptions Dpp(DppKernel k) {
  MethodOptions o;
  o.name = MethodKind::kDpp;
  o.match_2pp_x = kCoarseX;
  o.match_2pp_y = kCoarseY;
  o.kernel = k;
  return o;
}

// Signed angular distance of pixel (x, y)'s line from hogel p to the sphere's silhouette, in
// printer pixels (positive outside), using the pixel's angular size at its direction.
double SilhouetteDistancePx(const glm::dvec3& p, int x, int y) {
  const Window w = Printer();
  const glm::dvec3 d = PencilDirection(w, x, y, 0, 0, 1);
  // The line runs from p into the scene along -d.
  const glm::dvec3 to_centre = glm::normalize(kCentre - p);
  const double alpha = std::acos(std::clamp(glm::dot(-d, to_centre), -1.0, 1.0));
  const double beta = std::asin(kRadius / glm::length(kCentre - p));
  const double pixel = (2 * w.tan_half_x / w.width) * d.z * d.z;  // d(angle) = d(tan) cos^2
  return (alpha - beta) / pixel;
}

// Printer pixels further than half a pixel from the silhouette on the wrong side of it: background
// pixels that are not background, or sphere pixels that are.
int64_t MisplacedEdgePixels(const Rendered& r) {
  const Window w = Printer();
  int64_t wrong = 0;
  for (size_t i = 0; i < r.images.size(); ++i) {
    for (int y = 0; y < w.height; ++y)
      for (int x = 0; x < w.width; ++x) {
        const double s = SilhouetteDistancePx(HogelCentres()[i], x, y);
        if (std::abs(s) <= 0.5) continue;
        const float* px = r.images[i].Pixel(x, y);
        const bool lit = px[0] + px[1] + px[2] > 1e-6f;
        if (lit != (s < 0)) ++wrong;
      }
  }
  return wrong;
}

// RMS difference from the reference over the pixels within 3 printer pixels of the silhouette.
double SilhouetteRms(const Rendered& r, const Rendered& reference) {
  const Window w = Printer();
  double sum = 0;
  int64_t n = 0;
  for (size_t i = 0; i < r.images.size(); ++i) {
    for (int y = 0; y < w.height; ++y)
      for (int x = 0; x < w.width; ++x) {
        if (std::abs(SilhouetteDistancePx(HogelCentres()[i], x, y)) > 3) continue;
        for (int k = 0; k < 3; ++k) {
          const double e = r.images[i].Pixel(x, y)[k] - reference.images[i].Pixel(x, y)[k];
          sum += e * e;
        }
        ++n;
      }
  }
  return std::sqrt(sum / double(3 * n));
}

TEST(DepthFilter, EdgesWithinHalfAPrinterPixelAtAFourTimesCoarserWindow) {
  const RayScene scene(LitSphere());
  MethodOptions direct;
  direct.name = MethodKind::kDirect;
  const Rendered truth = Render(scene, direct);
  ASSERT_EQ(MisplacedEdgePixels(truth), 0);  // the measure itself, on the reference

  const Rendered depth2pp = Render(scene, TwoPlane(Filter::kDepth));
  const Rendered lanczos = Render(scene, TwoPlane(Filter::kLanczos3));
  const Rendered bilinear = Render(scene, TwoPlane(Filter::kBilinear));
  EXPECT_EQ(MisplacedEdgePixels(depth2pp), 0);
  // The measure can fail: interpolating filters put light outside the silhouette.
  EXPECT_GT(MisplacedEdgePixels(lanczos), 100);
  EXPECT_GT(MisplacedEdgePixels(bilinear), 100);
  const double rms_depth = SilhouetteRms(depth2pp, truth),
               rms_lanczos = SilhouetteRms(lanczos, truth);
  EXPECT_LT(rms_depth, 0.25 * rms_lanczos) << rms_depth << " vs lanczos3 " << rms_lanczos;
  // The extra lines are the silhouette band only: far fewer than tracing every printer pixel.
  EXPECT_GT(depth2pp.edge_pixels, 0);
  EXPECT_LT(depth2pp.traced, truth.traced / 3);

  const Rendered depth_dpp = Render(scene, Dpp(DppKernel::kDepth));
  const Rendered linear = Render(scene, Dpp(DppKernel::kLinear));
  EXPECT_EQ(MisplacedEdgePixels(depth_dpp), 0);
  EXPECT_GT(MisplacedEdgePixels(linear), 100);
  const double rms_dpp = SilhouetteRms(depth_dpp, truth), rms_linear = SilhouetteRms(linear, truth);
  EXPECT_LT(rms_dpp, 0.25 * rms_linear) << rms_dpp << " vs linear " << rms_linear;
  if (std::getenv("HOGEL_TEST_VERBOSE")) {  // the measures, for the README
    std::printf(
        "2pp: rms depth %.4f lanczos3 %.4f bilinear %.4f, traced %lld (edges %lld) vs direct %lld, "
        "window %lld\n",
        rms_depth, rms_lanczos, SilhouetteRms(bilinear, truth), (long long)depth2pp.traced,
        (long long)depth2pp.edge_pixels, (long long)truth.traced, (long long)lanczos.traced);
    std::printf("dpp: rms depth %.4f linear %.4f, traced %lld (edges %lld), linear %lld\n", rms_dpp,
                rms_linear, (long long)depth_dpp.traced, (long long)depth_dpp.edge_pixels,
                (long long)linear.traced);
  }
  EXPECT_LT(depth_dpp.traced, truth.traced / 3);
}

TEST(DepthFilter, PixelsTracedAtEdgesGetWhatDirectGivesThem) {
  const RayScene scene(LitSphere());
  const WindowTracer tracer(scene, Printer(), 2);
  const glm::dvec3 p(0.5, -0.5, 0);
  ImageF full, full_depth, some, some_depth;
  TraceCounters counters;
  tracer.Render(p, &full, &counters, &full_depth);
  // A scattered, increasing list (as the filter makes it), not aligned to 4 x 4 blocks.
  std::vector<uint32_t> pixels;
  for (uint32_t i = 7; i < uint32_t(full.width * full.height); i += 37) pixels.push_back(i);
  some.Resize(full.width, full.height, 3);
  some_depth.Resize(full.width, full.height, 1);
  tracer.RenderPixels(p, pixels, &some, &counters, &some_depth);
  for (uint32_t i : pixels) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(some.pixels[i * 3 + k], full.pixels[i * 3 + k]) << i;
    ASSERT_EQ(some_depth.pixels[i], full_depth.pixels[i]) << i;
  }
}

TEST(DepthFilter, OneSurfaceTracesNothingExtra) {
  // A checkered rect filling the view: one surface (its depth grows toward the window's edges),
  // no edges.
  SceneDesc desc;
  ObjectSpec rect;
  rect.type = ObjectType::kRect;
  rect.center_mm = {0, 0, -5};
  rect.size_mm = {400, 400, 0};
  rect.checker = 8;
  AddObject(rect, &desc);
  const RayScene scene(desc);
  const Rendered depth2pp = Render(scene, TwoPlane(Filter::kDepth));
  const Rendered bilinear = Render(scene, TwoPlane(Filter::kBilinear));
  EXPECT_EQ(depth2pp.edge_pixels, 0);
  // Bilinear, except in the border band where the depth filter's margin samples replace clamping.
  const Window w = Printer();
  const int band = w.width / kCoarseX;
  for (size_t i = 0; i < depth2pp.images.size(); ++i) {
    for (int y = band; y < w.height - band; ++y)
      for (int x = band; x < w.width - band; ++x)
        for (int k = 0; k < 3; ++k) {
          ASSERT_EQ(depth2pp.images[i].Pixel(x, y)[k], bilinear.images[i].Pixel(x, y)[k])
              << x << "," << y;
        }
  }
  const Rendered depth_dpp = Render(scene, Dpp(DppKernel::kDepth));
  EXPECT_EQ(depth_dpp.edge_pixels, 0);
}

TEST(DepthFilter, OneSurfaceRule) {
  const float inf = kBackgroundDepth;
  const float background[] = {inf, inf, inf};
  const float mixed[] = {10, 10.1f, inf};
  EXPECT_TRUE(OneSurface(background, 3, 0.01));
  EXPECT_FALSE(OneSurface(mixed, 3, 0.01));
  // At 10 mm over 0.01 rad a surface turned 75 degrees spreads 10 * 0.01 * 3.73 = 0.373 mm.
  const float steep[] = {10, 10.37f}, step[] = {10, 10.38f}, plate[] = {0.0f, 0.0009f};
  EXPECT_TRUE(OneSurface(steep, 2, 0.01));
  EXPECT_FALSE(OneSurface(step, 2, 0.01));
  EXPECT_TRUE(OneSurface(plate, 2, 0.01));
}

}  // namespace
}  // namespace hogel
