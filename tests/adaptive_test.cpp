// Adaptive DPP (pipeline/adaptive_dpp.h) through the real Embree renderer: tolerance 0 is uniform
// DPP to the byte, flat and smoothly shaded light fields stay coarse, refinement follows an
// analytic silhouette, and
// the result does not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numeric>

#include <glm/geometric.hpp>

#include "common/parallel.h"
#include "pipeline/adaptive_dpp.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/method.h"
#include "scene/procedural.h"
#include "tests/render_util.h"

namespace hogel {
namespace {

using test::Demo;
using test::FlatSphere;
using test::RenderGrid;
using test::TinyWindow;

MethodOptions Uniform(int level, DppKernel kernel, int supersample) {
  MethodOptions o;
  o.name = MethodKind::kDpp;
  o.frequency = 1 << level;
  o.kernel = kernel;
  o.supersample = supersample;
  return o;
}

MethodOptions Adaptive(int max_level, int min_level, double tolerance, DppKernel kernel,
                       int supersample) {
  MethodOptions o = Uniform(max_level, kernel, supersample);
  o.adaptive.max_level = max_level;
  o.adaptive.min_level = min_level;
  o.adaptive.tolerance = tolerance;
  return o;
}

bool SameBytes(const ImageF& a, const ImageF& b) {
  return a.width == b.width && a.height == b.height && a.channels == b.channels &&
         std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0;
}

int64_t Sum(const std::array<int64_t, kMaxDppLevel + 1>& a) {
  return std::accumulate(a.begin(), a.end(), int64_t(0));
}

TEST(AdaptiveDpp, ToleranceZeroIsUniformDppToTheByte) {
  RayScene scene(Demo());
  const Window window = TinyWindow();
  const HogelGrid grid{4, 3, 4.0};
  struct Case {
    DppKernel kernel;
    int supersample;
  };
  for (const Case& c :
       {Case{DppKernel::kLinear, 1}, Case{DppKernel::kConstant, 2}, Case{DppKernel::kDepth, 1}}) {
    SCOPED_TRACE(std::string(Name(c.kernel)) + ", supersample " + std::to_string(c.supersample));
    const auto uniform = RenderGrid(scene, Uniform(5, c.kernel, c.supersample), window, grid, true);
    const auto adaptive =
        RenderGrid(scene, Adaptive(5, 2, 0.0, c.kernel, c.supersample), window, grid, true);
    ASSERT_EQ(uniform.images.size(), 12u);
    for (const auto& [hogel, image] : uniform.images) {
      EXPECT_TRUE(SameBytes(image, adaptive.images.at(hogel)))
          << hogel.first << "," << hogel.second;
      EXPECT_TRUE(SameBytes(uniform.depths.at(hogel), adaptive.depths.at(hogel)));
    }
    // Every level was traced in full: the finest as uniform DPP traces it, plus the levels above.
    const AdaptiveCounts& a = adaptive.totals.adaptive;
    const int64_t n2 = int64_t(c.supersample) * c.supersample;
    EXPECT_EQ(a.hogels, 12);
    EXPECT_EQ(adaptive.totals.edge_pixels, uniform.totals.edge_pixels);
    const int64_t edge_lines = uniform.totals.edge_pixels * n2;  // the depth kernel's own lines
    EXPECT_EQ(a.traced_by_level[5] * n2 + edge_lines,
              uniform.totals.lines_traced + uniform.totals.lines_culled);
    EXPECT_GT(a.traced_by_level[2], 0);
    EXPECT_EQ(a.traced_by_level[1], 0);
    EXPECT_EQ(a.leaves, a.traced_by_level[5]);
    EXPECT_EQ(Sum(a.traced_by_level) * n2 + edge_lines,
              adaptive.totals.lines_traced + adaptive.totals.lines_culled);
  }
}

TEST(AdaptiveDpp, AFlatLightFieldStaysAtTheCoarseLevel) {
  // One plain diffuse rectangle far wider than the cone of directions, lit by a directional light:
  // every line meets it and returns the same radiance.
  SceneDesc desc;
  ObjectSpec rect;
  rect.type = ObjectType::kRect;
  rect.center_mm = glm::dvec3(0, 0, -30);
  rect.size_mm = glm::dvec3(1e5, 1e5, 0);
  rect.color = glm::dvec3(0.6, 0.5, 0.3);
  rect.specular = 0;
  AddObject(rect, &desc);
  desc.lights.push_back({glm::vec3(0, 0, 1), glm::vec3(1.0f), 0.7f});
  RayScene scene(desc);
  const HogelGrid grid{3, 3, 2.0};
  const Window window = TinyWindow();
  for (bool depth : {false, true}) {
    SCOPED_TRACE(depth ? "with depth" : "without depth");
    const auto adaptive =
        RenderGrid(scene, Adaptive(6, 3, 0.01, DppKernel::kLinear, 1), window, grid, depth);
    const AdaptiveCounts& a = adaptive.totals.adaptive;
    const int64_t coarse = a.traced_by_level[3];
    EXPECT_GT(coarse, 0);
    EXPECT_EQ(Sum(a.traced_by_level), coarse) << "nothing refined";
    EXPECT_EQ(a.leaves, coarse);
    EXPECT_EQ(a.traced_min, a.traced_max);
    EXPECT_EQ(a.traced_min * 9, coarse);
    // The printer image is the uniform level-6 one: one colour everywhere.
    const auto uniform = RenderGrid(scene, Uniform(6, DppKernel::kLinear, 1), window, grid);
    EXPECT_GT(uniform.totals.lines_traced + uniform.totals.lines_culled, 20 * coarse)
        << "three levels down";
    for (const auto& [hogel, image] : uniform.images) {
      EXPECT_TRUE(SameBytes(image, adaptive.images.at(hogel)));
    }
  }
}

TEST(AdaptiveDpp, RefinesAlongTheSilhouetteOfASphere) {
  // A flat white sphere on black, seen from the hogel at the origin: its silhouette is the cone
  // of half-angle asin(r / |S|) around S.
  const glm::dvec3 centre(0.5, -0.3, 6.0);
  const double radius = 1.5;
  RayScene scene(FlatSphere(glm::vec3(centre), float(radius)));
  const int max_level = 7, coarse_level = 4;
  const DirectionSet set = DirectionSet::AtLevel(max_level);
  const DppTable table =
      BuildDppTable(set, TinyWindow(), DppKernel::kLinear, DppSelection::kWindow, 0);
  const AdaptiveSampler sampler(set, table.triangles, max_level - coarse_level, 0.1, 1, 1.0);
  AdaptiveSampler::Scratch scratch;
  std::vector<float> samples;
  SampleLeaves leaves;
  TraceCounters trace;
  AdaptiveCounts counts;
  sampler.Trace(scene, glm::dvec3(0), &scratch, &samples, nullptr, &leaves, &trace, &counts);

  const glm::dvec3 axis = glm::normalize(centre);
  const double alpha = std::asin(radius / glm::length(centre));
  auto off_silhouette = [&](const glm::dvec3& d) {
    return std::abs(std::acos(glm::dot(d, axis)) - alpha);
  };
  // A split triangle differs from a neighbour sharing a corner, so one of the two centroids is
  // inside the cone and the other outside: its children lie within about two coarse spacings of it.
  const double coarse_spacing = std::sqrt(DirectionSet::AtLevel(coarse_level).MaxSolidAngle());
  int64_t refined = 0;
  for (size_t i = 0; i < leaves.starts.size(); ++i) {
    const int level = leaves.levels[i];
    if (level == coarse_level) continue;
    ++refined;
    const int64_t t = table.triangles[leaves.starts[i]] >> (2 * (max_level - level));
    const auto c = set.Corners(t, level);
    EXPECT_LT(off_silhouette(glm::normalize(c[0] + c[1] + c[2])), 2.5 * coarse_spacing)
        << "leaf " << i << " at level " << level;
  }
  EXPECT_GT(refined, 100);
  // Measured: 1853 samples traced of the 18272 uniform level 7 traces.
  EXPECT_LT(Sum(counts.traced_by_level), int64_t(table.triangles.size()) / 5)
      << "fewer samples than uniform";
  // Along the silhouette the finest level is reached: of the finest triangles the silhouette
  // crosses (corners on both sides), nearly all are finest leaves.
  std::vector<int> level_of(table.triangles.size());
  for (size_t i = 0; i < leaves.starts.size(); ++i) {
    const size_t end = i + 1 < leaves.starts.size() ? leaves.starts[i + 1] : table.triangles.size();
    for (size_t k = leaves.starts[i]; k < end; ++k) level_of[k] = leaves.levels[i];
  }
  int crossed = 0, finest = 0;
  for (size_t k = 0; k < table.triangles.size(); ++k) {
    const auto c = set.Corners(table.triangles[k]);
    int inside = 0;
    for (const glm::dvec3& v : c) inside += glm::dot(v, axis) > std::cos(alpha);
    if (inside == 0 || inside == 3) continue;
    ++crossed;
    finest += level_of[k] == max_level;
  }
  EXPECT_GT(crossed, 50);
  EXPECT_GE(finest, 0.85 * crossed) << finest << " of " << crossed;  // measured: 91 of 100
  // Uniform level 7 of the same hogel, for the samples: they differ only where the adaptive
  // leaves are coarse and the silhouette clips a corner no coarse centroid sees.
  const auto uniform = RenderGrid(scene, Uniform(max_level, DppKernel::kLinear, 1), TinyWindow(),
                                  HogelGrid{1, 1, 1.0});
  const auto adaptive =
      RenderGrid(scene, Adaptive(max_level, coarse_level, 0.1, DppKernel::kLinear, 1), TinyWindow(),
                 HogelGrid{1, 1, 1.0});
  const ImageF& u = uniform.images.begin()->second;
  const ImageF& a = adaptive.images.begin()->second;
  int differing = 0;
  for (size_t i = 0; i < u.pixels.size(); i += 3)
    differing += std::abs(u.pixels[i] - a.pixels[i]) > 0.02f;
  EXPECT_LT(differing, int(u.pixels.size() / 3) / 100) << differing << " pixels";  // measured: 3
}

TEST(AdaptiveDpp, ASmoothlyShadedSphereStaysCoarseInsideItsSilhouette) {
  // A diffuse sphere lit from the hogel's side (no terminator, a kink in the shading that a plane
  // does not fit, crosses its disc): its radiance varies smoothly over the disc, so the plane
  // fitted to each coarse sample's neighbours predicts them and only the silhouette refines.
  // Comparing neighbours as constants, as the first adaptive sampler did, splits most of the
  // disc: a smooth ramp differs between neighbours by more than the tolerance.
  const glm::dvec3 centre(0.5, -0.3, 6.0);
  const double radius = 2.5;
  SceneDesc desc;
  ObjectSpec ball;
  ball.center_mm = centre;
  ball.radius_mm = radius;
  ball.color = glm::dvec3(0.8, 0.6, 0.4);
  ball.specular = 0;
  AddObject(ball, &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.2f, -0.3f, 1.0f)), glm::vec3(1.0f), 0.9f});
  RayScene scene(desc);
  const int max_level = 7, coarse_level = 4;
  const double tolerance = 0.02;
  const DirectionSet set = DirectionSet::AtLevel(max_level);
  const DppTable table =
      BuildDppTable(set, TinyWindow(), DppKernel::kLinear, DppSelection::kWindow, 0);
  auto trace = [&](double t, SampleLeaves* leaves, AdaptiveCounts* counts) {
    const AdaptiveSampler sampler(set, table.triangles, max_level - coarse_level, t, 1, 1.0);
    AdaptiveSampler::Scratch scratch;
    std::vector<float> samples;
    TraceCounters lines;
    sampler.Trace(scene, glm::dvec3(0), &scratch, &samples, nullptr, leaves, &lines, counts);
    return samples;
  };
  SampleLeaves leaves, all;
  AdaptiveCounts counts, uniform_counts;
  const std::vector<float> adaptive = trace(tolerance, &leaves, &counts);
  const std::vector<float> uniform = trace(0, &all, &uniform_counts);  // T = 0: every sample
  // The disc's interior: further than two coarse spacings inside the silhouette.
  const glm::dvec3 axis = glm::normalize(centre);
  const double alpha = std::asin(radius / glm::length(centre));
  const double margin = 2 * std::sqrt(DirectionSet::AtLevel(coarse_level).MaxSolidAngle());
  std::vector<int> level_of(table.triangles.size());
  for (size_t i = 0; i < leaves.starts.size(); ++i) {
    const size_t end = i + 1 < leaves.starts.size() ? leaves.starts[i + 1] : table.triangles.size();
    for (size_t k = leaves.starts[i]; k < end; ++k) level_of[k] = leaves.levels[i];
  }
  int interior = 0, finest = 0;
  double worst = 0;
  for (size_t k = 0; k < table.triangles.size(); ++k) {
    const glm::dvec3 d = set.Sample(table.triangles[k]);
    if (std::acos(glm::dot(d, axis)) > alpha - margin) continue;
    ++interior;
    finest += level_of[k] == max_level;
    for (int c = 0; c < 3; ++c)
      worst = std::max(worst, double(std::abs(adaptive[k * 3 + c] - uniform[k * 3 + c])));
  }
  ASSERT_GT(interior, 1000);
  // Measured: 27 of 2146 interior samples are finest leaves (all within a few finest spacings of
  // the margin), the planes off by at most 0.0065; comparing neighbours as constants made 1571 of
  // them finest leaves.
  EXPECT_LT(finest, interior / 20) << finest << " of " << interior << " interior samples";
  EXPECT_LT(worst, tolerance) << "the planes fill the interior to within the tolerance";
  EXPECT_LT(Sum(counts.traced_by_level), Sum(uniform_counts.traced_by_level) / 4);
}

TEST(AdaptiveDpp, SameResultOnOneAndTwoThreads) {
  RayScene scene(Demo());
  const HogelGrid grid{5, 4, 3.0};
  const MethodOptions options = Adaptive(6, 3, 0.02, DppKernel::kLinear, 1);
  test::Rendered one, two;
  {
    ThreadLimit limit(1);
    one = RenderGrid(scene, options, TinyWindow(), grid, true);
  }
  {
    ThreadLimit limit(2);
    two = RenderGrid(scene, options, TinyWindow(), grid, true);
  }
  for (const auto& [hogel, image] : one.images) {
    EXPECT_TRUE(SameBytes(image, two.images.at(hogel)));
    EXPECT_TRUE(SameBytes(one.depths.at(hogel), two.depths.at(hogel)));
  }
  const AdaptiveCounts &a = one.totals.adaptive, &b = two.totals.adaptive;
  EXPECT_EQ(a.traced_by_level, b.traced_by_level);
  EXPECT_EQ(a.leaves, b.leaves);
  EXPECT_EQ(a.traced_min, b.traced_min);
  EXPECT_EQ(a.traced_max, b.traced_max);
  EXPECT_LT(a.traced_min, a.traced_max) << "hogels see different amounts of detail";
  EXPECT_EQ(Sum(a.traced_by_level), one.totals.lines_traced + one.totals.lines_culled);
}

TEST(AdaptiveDpp, RefusesMoreStepsThanTheHierarchyHas) {
  const DirectionSet set = DirectionSet::AtLevel(2);
  EXPECT_THROW(AdaptiveSampler(set, {0, 1, 2}, 3, 0.1, 1, 1.0), std::invalid_argument);
  EXPECT_THROW(AdaptiveSampler(set, {}, 1, 0.1, 1, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace hogel
