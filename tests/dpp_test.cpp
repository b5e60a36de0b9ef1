// The isotropic direction sets and the DPP resampling tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "printers/geometry.h"

namespace hogel {
namespace {

bool Inside(const std::array<glm::dvec3, 3>& c, const glm::dvec3& d, double tolerance) {
  for (int e = 0; e < 3; ++e) {
    if (glm::dot(d, glm::normalize(glm::cross(c[e], c[(e + 1) % 3]))) < -tolerance) return false;
  }
  return true;
}

bool HasCorner(const std::array<glm::dvec3, 3>& c, const glm::dvec3& v) {
  return c[0] == v || c[1] == v || c[2] == v;
}

TEST(DirectionSet, BaseIcosahedronHasPolesOnY) {
  const auto& v = DirectionSet::BaseVertices();
  EXPECT_EQ(v[0], glm::dvec3(0, 1, 0));
  EXPECT_EQ(v[11], glm::dvec3(0, -1, 0));
  for (const auto& f : DirectionSet::BaseFaces()) {
    EXPECT_GT(glm::dot(v[f[0]], glm::cross(v[f[1]], v[f[2]])), 0) << "faces are counter-clockwise";
  }
}

TEST(DirectionSet, EveryLevelTilesTheSphere) {
  std::vector<double> ratio;
  for (int level = 0; level <= DirectionSet::kMaxLevel; ++level) {
    DirectionSet set(level);
    ASSERT_EQ(set.Size(), 20 * (int64_t(1) << (2 * level)));
    double total = 0;  // Kahan: 5 M terms
    double carry = 0;
    for (int64_t t = 0; t < set.Size(); ++t) {
      double y = set.SolidAngle(t) - carry;
      double sum = total + y;
      carry = (sum - total) - y;
      total = sum;
    }
    EXPECT_NEAR(total, 4 * M_PI, 1e-9) << "level " << level;
    ratio.push_back(set.MaxSolidAngle() / set.MinSolidAngle());
    // All samples distinct and unit length.
    std::vector<glm::dvec3> s(size_t(set.Size()));
    for (int64_t t = 0; t < set.Size(); ++t) s[size_t(t)] = set.Sample(t);
    for (size_t i = 0; i < s.size(); i += 997) ASSERT_NEAR(glm::length(s[i]), 1.0, 1e-12);
    auto less = [](const glm::dvec3& a, const glm::dvec3& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    };
    std::sort(s.begin(), s.end(), less);
    EXPECT_EQ(std::adjacent_find(s.begin(), s.end()), s.end()) << "level " << level;
  }
  EXPECT_DOUBLE_EQ(ratio[0], 1.0);  // the icosahedron's faces are congruent
  // The area ratio converges (to about 1.3) as the level grows.
  for (int level = 6; level <= DirectionSet::kMaxLevel; ++level) {
    EXPECT_GT(ratio[level], 1.2);
    EXPECT_LT(ratio[level], 1.4);
    EXPECT_LT(std::abs(ratio[level] - ratio[level - 1]), 0.01) << level;
  }
}

TEST(DirectionSet, HierarchyAndLocation) {
  DirectionSet set(5);
  for (int64_t t = 0; t < set.Size(); ++t) {
    ASSERT_EQ(set.Locate(set.Sample(t)), t);
    // The parent at every coarser level contains the sample; its index is t >> 2 per level.
    for (int l = 4; l >= 0; --l) {
      ASSERT_TRUE(Inside(set.Corners(t >> (2 * (5 - l)), l), set.Sample(t), 1e-12));
    }
  }
  DirectionSet fine(9);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    int64_t t = int64_t(rng() % uint64_t(fine.Size()));
    ASSERT_EQ(fine.Locate(fine.Sample(t)), t);
  }
}

TEST(DirectionSet, LocatesVerticesEdgesAndPoles) {
  DirectionSet set(3);
  for (int64_t t = 0; t < set.Size(); ++t) {
    const auto c = set.Corners(t);
    for (int e = 0; e < 3; ++e) {
      // A vertex: some triangle that has it as a corner, the same one every time.
      int64_t at_vertex = set.Locate(c[e]);
      ASSERT_TRUE(HasCorner(set.Corners(at_vertex), c[e])) << t;
      ASSERT_EQ(set.Locate(c[e]), at_vertex);
      // An edge midpoint: one of the two triangles sharing the edge.
      const glm::dvec3 mid = glm::normalize(c[e] + c[(e + 1) % 3]);
      const auto m = set.Corners(set.Locate(mid));
      ASSERT_TRUE(HasCorner(m, c[e]) && HasCorner(m, c[(e + 1) % 3])) << t;
    }
  }
  for (double y : {1.0, -1.0}) {
    for (int k = 0; k < 64; ++k) {
      double a = 2 * M_PI * k / 64, eps = std::pow(10.0, -(2 + k % 12));  // 0.6 degrees down to 1e-13
      glm::dvec3 d = glm::normalize(glm::dvec3(eps * std::cos(a), y, eps * std::sin(a)));
      int64_t t = set.Locate(d);
      EXPECT_TRUE(Inside(set.Corners(t), d, 1e-12)) << y << " " << a << " " << eps;
      EXPECT_TRUE(HasCorner(set.Corners(t), glm::dvec3(0, y, 0)));
    }
  }
}

TEST(DppTable, WeightsArePartitionsOfUnityOnTheSeedPrinter) {
  const Window seed = Window::FromFov(110, 98, 1280, 1024);
  const int level = MatchLevel(Window{seed.tan_half_x, seed.tan_half_y, 320, 256});
  ASSERT_EQ(level, 7);
  DirectionSet set(level);
  for (DppKernel kernel : {DppKernel::kConstant, DppKernel::kLinear}) {
    DppTable table = BuildDppTable(set, seed, kernel, DppSelection::kWindow, 0);
    ASSERT_EQ(table.Directions(), table.inside_window + table.margin);
    for (size_t i = 0; i < size_t(seed.width) * seed.height; ++i) {
      auto w = table.SampleWeights(i);
      ASSERT_FALSE(w.empty()) << i;
      double sum = 0;
      for (auto [index, weight] : w) {
        ASSERT_TRUE(std::isfinite(weight));
        ASSERT_GE(weight, 0.0) << Name(kernel) << " pixel " << i;
        ASSERT_LT(index, uint32_t(table.Directions()));
        sum += weight;
      }
      ASSERT_NEAR(sum, 1.0, 1e-5) << Name(kernel) << " pixel " << i;
    }
    if (kernel == DppKernel::kConstant) {
      // Exactly the samples whose pencils hold a pixel centre: all inside or at the window's rim.
      EXPECT_LT(table.margin, table.Directions() / 50);
    }
  }
}

TEST(DppTable, ConeSelectionHoldsTheWindowAndRefusesTooNarrowCones) {
  const Window w = Window::FromFov(90, 73.74, 64, 48);
  DirectionSet set(4);
  DppTable window = BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kWindow, 0);
  DppTable cone = BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kCone, 0);
  EXPECT_GE(cone.Directions(), window.Directions());
  EXPECT_GT(cone.cone_half_angle_deg, 45);
  DppTable wide = BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kCone, 89);
  EXPECT_GT(wide.Directions(), cone.Directions());
  EXPECT_THROW(BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kCone, 30), std::invalid_argument);
}

// The largest slope of a smooth function of direction, sampled at the centroids and interpolated
// by `kernel` along a fine scan line that crosses many triangles.
double WorstSlope(DppKernel kernel) {
  const Window w = Window::FromFov(100, 0.001, 4000, 1);
  DirectionSet set(4);
  DppTable table = BuildDppTable(set, w, kernel, DppSelection::kWindow, 0);
  std::vector<float> samples;
  for (int64_t t : table.triangles) {
    glm::dvec3 d = set.Sample(t);
    float f = float(std::sin(3 * d.x) + d.y);
    samples.insert(samples.end(), {f, f, f});
  }
  std::vector<float> out(size_t(w.width) * 3), scratch;
  table.Gather(samples.data(), &scratch, out.data(), size_t(w.width));
  double worst = 0;
  for (int c = 1; c < w.width; ++c) {
    glm::dvec3 a = Window::Direction(w.PixelToTan(c - 1, 0)), b = Window::Direction(w.PixelToTan(c, 0));
    double step = std::acos(std::min(1.0, glm::dot(a, b)));
    worst = std::max(worst, std::abs(double(out[c * 3]) - out[(c - 1) * 3]) / step);
  }
  return worst;
}

TEST(DppTable, LinearKernelIsContinuous) {
  // |grad f| <= 3. The linear interpolant's slope stays within a small multiple of it; the
  // constant kernel jumps at every pencil boundary (slope ~ jump / step, in the hundreds).
  double linear = WorstSlope(DppKernel::kLinear), constant = WorstSlope(DppKernel::kConstant);
  EXPECT_LT(linear, 10.0);
  EXPECT_GT(constant, 100.0);
}

TEST(DppTable, SolidAnglesAndPredictions) {
  // Seed Table 6.1 (square windows, 2 fov sin(fov/2)), three decimals.
  EXPECT_NEAR(PredictedDppRatio(SeedWindowSolidAngle(90, 90), 90, 90), 0.555, 5e-4);
  EXPECT_NEAR(PredictedDppRatio(SeedWindowSolidAngle(110, 110), 110, 110), 0.386, 5e-4);
  // The exact planar window: 4 asin(sin a sin b); a hemisphere in the limit.
  EXPECT_NEAR(ExactWindowSolidAngle(179.9999, 179.9999), 2 * M_PI, 1e-3);
  EXPECT_NEAR(RectangleSolidAngle(-1e3, 1e3, -1e3, 1e3), 2 * M_PI, 1e-2);
  EXPECT_NEAR(ExactWindowSolidAngle(90, 90), RectangleSolidAngle(-1, 1, -1, 1), 1e-12);
  // A tiny centre pixel has solid angle ~ its area.
  Window w = Window::FromFov(90, 90, 1000, 1000);
  EXPECT_NEAR(MaxPixelSolidAngle(w), 0.002 * 0.002, 1e-10);
}

TEST(DppTable, PencilDirectionsStayInTheirTriangle) {
  DirectionSet set(3);
  for (int n : {1, 2, 3, 4}) {
    auto dirs = PencilDirections(set, 77, n);
    ASSERT_EQ(dirs.size(), size_t(n * n));
    for (const auto& d : dirs) EXPECT_TRUE(Inside(set.Corners(77), d, 1e-12));
  }
}

}  // namespace
}  // namespace hogel
