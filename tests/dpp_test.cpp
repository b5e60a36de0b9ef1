// The isotropic direction sets and the DPP resampling tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "common/error.h"
#include "common/hash.h"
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
    const DirectionSet set = DirectionSet::AtLevel(level);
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
  const DirectionSet set = DirectionSet::AtLevel(5);
  for (int64_t t = 0; t < set.Size(); ++t) {
    ASSERT_EQ(set.Locate(set.Sample(t)), t);
    // The parent at every coarser level contains the sample; its index is t >> 2 per level.
    for (int l = 4; l >= 0; --l) {
      ASSERT_TRUE(Inside(set.Corners(t >> (2 * (5 - l)), l), set.Sample(t), 1e-12));
    }
  }
  const DirectionSet fine = DirectionSet::AtLevel(9);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20000; ++i) {
    int64_t t = int64_t(rng() % uint64_t(fine.Size()));
    ASSERT_EQ(fine.Locate(fine.Sample(t)), t);
  }
}

void ExpectVerticesEdgesAndPolesLocated(const DirectionSet& set) {
  SCOPED_TRACE("frequency " + std::to_string(set.Frequency()));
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
      double a = 2 * M_PI * k / 64,
             eps = std::pow(10.0, -(2 + k % 12));  // 0.6 degrees down to 1e-13
      glm::dvec3 d = glm::normalize(glm::dvec3(eps * std::cos(a), y, eps * std::sin(a)));
      int64_t t = set.Locate(d);
      EXPECT_TRUE(Inside(set.Corners(t), d, 1e-12)) << y << " " << a << " " << eps;
      EXPECT_TRUE(HasCorner(set.Corners(t), glm::dvec3(0, y, 0)));
    }
  }
}

TEST(DirectionSet, LocatesVerticesEdgesAndPoles) {
  // Level 3, and odd and even frequencies of the equal-arc grid (5; 6 = 3 x 2; 12 = 3 x 4).
  for (int n : {8, 5, 6, 12}) ExpectVerticesEdgesAndPolesLocated(DirectionSet::AtFrequency(n));
}

TEST(DirectionSet, EveryFrequencyTilesTheSphere) {
  for (int n : {1, 2, 3, 5, 6, 7, 12, 31, 75, 96, 127, 255}) {
    SCOPED_TRACE("frequency " + std::to_string(n));
    const DirectionSet set = DirectionSet::AtFrequency(n);
    ASSERT_EQ(set.Size(), 20 * int64_t(n) * n);
    EXPECT_EQ(set.GridFrequency() << set.Levels(), n);
    EXPECT_EQ(set.GridFrequency() % 2, 1);
    double total = 0, carry = 0;  // Kahan
    for (int64_t t = 0; t < set.Size(); ++t) {
      const double y = set.SolidAngle(t) - carry, sum = total + y;
      carry = (sum - total) - y;
      total = sum;
      ASSERT_GT(set.SolidAngle(t), 0);
    }
    EXPECT_NEAR(total, 4 * M_PI, 1e-9);
    // Distinct unit samples, each in its own triangle.
    std::vector<glm::dvec3> s(size_t(set.Size()));
    for (int64_t t = 0; t < set.Size(); ++t) {
      s[size_t(t)] = set.Sample(t);
      ASSERT_NEAR(glm::length(s[size_t(t)]), 1.0, 1e-12);
      ASSERT_TRUE(Inside(set.Corners(t), s[size_t(t)], 0)) << t;
    }
    std::sort(s.begin(), s.end(), [](const glm::dvec3& a, const glm::dvec3& b) {
      return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z);
    });
    EXPECT_EQ(std::adjacent_find(s.begin(), s.end()), s.end());
    // The one-face largest solid angle (what the seed's rule compares) is the set's, but for the
    // rounding of the base vertices (about 1e-12 relative).
    EXPECT_NEAR(DirectionSet::FrequencyMaxSolidAngle(n), set.MaxSolidAngle(),
                1e-10 * set.MaxSolidAngle());
    // Near-equal triangles: the equal-arc grid is more even than midpoint subdivision (1.21).
    const double largest_over_mean = set.MaxSolidAngle() * double(set.Size()) / (4 * M_PI);
    if (set.Levels() == 0 && n >= 5) {
      EXPECT_LT(largest_over_mean, 1.09);
    }
    EXPECT_LT(largest_over_mean, 1.22);
  }
}

TEST(DirectionSet, PowersOfTwoAreTheSeedsLevels) {
  // The same triangles in the same order, bit for bit (the golden DPP job pins the output too).
  for (int level : {0, 1, 4}) {
    const DirectionSet a = DirectionSet::AtLevel(level), b = DirectionSet::AtFrequency(1 << level);
    ASSERT_EQ(a.Size(), b.Size());
    for (int64_t t = 0; t < a.Size(); ++t) ASSERT_EQ(a.Corners(t), b.Corners(t));
  }
  // Level 0 is the icosahedron itself, in base-face order.
  const DirectionSet ico = DirectionSet::AtFrequency(1);
  const auto& v = DirectionSet::BaseVertices();
  for (int f = 0; f < 20; ++f) {
    const auto& face = DirectionSet::BaseFaces()[size_t(f)];
    EXPECT_EQ(ico.Corners(f), (std::array<glm::dvec3, 3>{v[face[0]], v[face[1]], v[face[2]]}));
  }
  EXPECT_EQ(DirectionSet::LevelOf(128), 7);
  EXPECT_EQ(DirectionSet::LevelOf(96), -1);
}

TEST(DirectionSet, AnyFrequencyLocatesEveryDirectionAndKeepsItsHierarchy) {
  // 24 = 3 x 2^3: grid triangles with three levels below; 75: the grid alone.
  for (int n : {24, 75}) {
    SCOPED_TRACE("frequency " + std::to_string(n));
    const DirectionSet set = DirectionSet::AtFrequency(n);
    for (int64_t t = 0; t < set.Size(); ++t) {
      ASSERT_EQ(set.Locate(set.Sample(t)), t);
      for (int l = set.Levels() - 1; l >= 0; --l) {
        ASSERT_TRUE(Inside(set.Corners(t >> (2 * (set.Levels() - l)), l), set.Sample(t), 1e-12));
      }
    }
    std::mt19937_64 rng(11);
    std::normal_distribution<double> g;
    for (int i = 0; i < 20000; ++i) {
      const glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
      ASSERT_TRUE(Inside(set.Corners(set.Locate(d)), d, 1e-12)) << i;
    }
  }
}

TEST(DppTable, MatchingAnyFrequencyFollowsTheContinuousPrediction) {
  // The seed printer against 2PP 320 x 256: the seed's levels give level 7 (D/N^2 = 0.87 in the
  // seed's terms); any frequency gets close to Table 6.1's 0.44 (0.41 for the exact window).
  const Window seed = Window::FromFov(110, 98, 1280, 1024);
  const Window match{seed.tan_half_x, seed.tan_half_y, 320, 256};
  EXPECT_EQ(MatchLevel(match), 7);
  const int n = MatchFrequency(match);
  ASSERT_GT(n, 0);
  EXPECT_LT(n, 128);
  const double target = MaxPixelSolidAngle(match);
  EXPECT_LE(DirectionSet::FrequencyMaxSolidAngle(n), target);
  EXPECT_GT(DirectionSet::FrequencyMaxSolidAngle(n - 1), target);
  const DppTable table = BuildDppTable(DirectionSet::AtFrequency(n), seed, DppKernel::kConstant,
                                       DppSelection::kWindow, 0);
  const double ratio = double(table.Directions()) / (320.0 * 256.0);
  const double predicted = PredictedDppRatio(ExactWindowSolidAngle(110, 98), 110, 98);
  EXPECT_GT(ratio, predicted);
  EXPECT_LT(ratio, 1.25 * predicted) << "D/N^2 " << ratio << " against " << predicted;
}

TEST(DppTable, WeightsArePartitionsOfUnityOnTheSeedPrinter) {
  const Window seed = Window::FromFov(110, 98, 1280, 1024);
  // Level 7, and the frequency the seed's rule now picks (odd: the equal-arc grid).
  for (int n : {128, MatchFrequency(Window{seed.tan_half_x, seed.tan_half_y, 320, 256})}) {
    SCOPED_TRACE("frequency " + std::to_string(n));
    const DirectionSet set = DirectionSet::AtFrequency(n);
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
}

TEST(DppTable, ConeSelectionHoldsTheWindowAndRefusesTooNarrowCones) {
  const Window w = Window::FromFov(90, 73.74, 64, 48);
  const DirectionSet set = DirectionSet::AtLevel(4);
  DppTable window = BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kWindow, 0);
  DppTable cone = BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kCone, 0);
  EXPECT_GE(cone.Directions(), window.Directions());
  EXPECT_GT(cone.cone_half_angle_deg, 45);
  DppTable wide = BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kCone, 89);
  EXPECT_GT(wide.Directions(), cone.Directions());
  EXPECT_THROW(BuildDppTable(set, w, DppKernel::kLinear, DppSelection::kCone, 30),
               std::invalid_argument);
}

// ---- tables kept on disk (jobs/table_cache.h stores these bytes) -----------------------------

void ExpectSameTable(const DppTable& a, const DppTable& b) {
  EXPECT_EQ(a.frequency, b.frequency);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.ring_offsets, b.ring_offsets);
  EXPECT_EQ(a.ring_members, b.ring_members);
  EXPECT_EQ(a.taps_per_pixel, b.taps_per_pixel);
  EXPECT_TRUE(a.taps == b.taps);
  EXPECT_TRUE(a.weights == b.weights);
  EXPECT_EQ(a.inside_window, b.inside_window);
  EXPECT_EQ(a.margin, b.margin);
  EXPECT_EQ(a.cone_half_angle_deg, b.cone_half_angle_deg);
}

std::string View(const LargeVector<char>& bytes) {
  return std::string(bytes.data(), bytes.size());
}

TEST(DppTable, BytesRoundTripExactly) {
  const Window w = Window::FromFov(90, 73.74, 64, 48);
  for (int n : {8, 9}) {
    const DirectionSet set = DirectionSet::AtFrequency(n);
    for (DppKernel k : {DppKernel::kConstant, DppKernel::kLinear, DppKernel::kDepth}) {
      for (DppSelection sel : {DppSelection::kWindow, DppSelection::kCone}) {
        const DppTable t = BuildDppTable(set, w, k, sel, 0);
        const std::string bytes = View(EncodeDppTable(t));
        ExpectSameTable(t, DecodeDppTable(bytes, "t", n, 64 * 48, k));
      }
    }
  }
}

// When this fails, BuildDppTable gives another table for the same inputs: tables that earlier
// builds kept in output folders' caches would no longer be what this build computes. Bump
// kDppTableVersion (pipeline/dpp_table.h), so that they are rebuilt, and update the checksums.
TEST(DppTable, BuildIsPinnedToTheCacheVersion) {
  const Window w = Window::FromFov(90, 73.74, 64, 48);
  EXPECT_EQ(kDppTableVersion, 1);
  const LargeVector<char> linear = EncodeDppTable(BuildDppTable(
      DirectionSet::AtFrequency(12), w, DppKernel::kLinear, DppSelection::kWindow, 0));
  const LargeVector<char> cone = EncodeDppTable(
      BuildDppTable(DirectionSet::AtFrequency(9), w, DppKernel::kConstant, DppSelection::kCone, 0));
  EXPECT_EQ(HashHex(Hash64(linear.data(), linear.size())), "bcfe89307b46b865");
  EXPECT_EQ(HashHex(Hash64(cone.data(), cone.size())), "30a7dd24fe99b6e7");
}

TEST(DppTable, KeyNamesEverythingThatDeterminesTheTable) {
  const Window w = Window::FromFov(90, 73.74, 64, 48);
  const std::string base = DppTableKey(12, w, DppKernel::kLinear, DppSelection::kWindow, 0);
  Window wider = w;
  wider.tan_half_x = std::nextafter(w.tan_half_x, 2.0);
  Window taller = w;
  taller.height += 1;
  const std::vector<std::string> others = {
      DppTableKey(13, w, DppKernel::kLinear, DppSelection::kWindow, 0),
      DppTableKey(12, wider, DppKernel::kLinear, DppSelection::kWindow, 0),
      DppTableKey(12, taller, DppKernel::kLinear, DppSelection::kWindow, 0),
      DppTableKey(12, w, DppKernel::kDepth, DppSelection::kWindow, 0),
      DppTableKey(12, w, DppKernel::kLinear, DppSelection::kCone, 0),
      DppTableKey(12, w, DppKernel::kLinear, DppSelection::kCone, 60)};
  for (const std::string& k : others) EXPECT_NE(k, base);
  EXPECT_NE(others[4], others[5]);
  // A cone angle means nothing to a window selection.
  EXPECT_EQ(DppTableKey(12, w, DppKernel::kLinear, DppSelection::kWindow, 60), base);
  EXPECT_NE(base.find("dpp-table " + std::to_string(kDppTableVersion)), std::string::npos);
}

// Bytes that are intact but do not describe a usable table (a bug in the build that kept them, or
// a cache edited by hand) are refused with the reason, never indexed.
TEST(DppTable, UnusableBytesAreRefused) {
  const Window w = Window::FromFov(90, 73.74, 64, 48);
  const DppTable good =
      BuildDppTable(DirectionSet::AtFrequency(8), w, DppKernel::kLinear, DppSelection::kWindow, 0);
  auto refused = [&](const std::string& bytes, int n, DppKernel k, const std::string& why) {
    try {
      DecodeDppTable(bytes, "t", n, 64 * 48, k);
      ADD_FAILURE() << "accepted; expected: " << why;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  const std::string bytes = View(EncodeDppTable(good));
  refused(bytes, 9, DppKernel::kLinear, "holds frequency 8, expected 9");
  refused(bytes, 8, DppKernel::kConstant, "3 taps per pixel, expected 1");
  refused(bytes.substr(0, bytes.size() - 1), 8, DppKernel::kLinear, "size mismatch");
  refused(bytes + "x", 8, DppKernel::kLinear, "size mismatch");
  refused(bytes.substr(0, 20), 8, DppKernel::kLinear, "truncated");
  DppTable bad = good;
  bad.taps[100] = uint32_t(good.Directions() + good.Vertices());
  refused(View(EncodeDppTable(bad)), 8, DppKernel::kLinear, "pixel 33 has a tap out of range");
  bad = good;
  bad.weights[30] = 0.5f;
  refused(View(EncodeDppTable(bad)), 8, DppKernel::kLinear, "pixel 10's weights sum to");
  bad = good;
  bad.weights[31] = -bad.weights[31];
  refused(View(EncodeDppTable(bad)), 8, DppKernel::kLinear, "negative weight");
  bad = good;
  bad.ring_members[0] = uint32_t(good.Directions());
  refused(View(EncodeDppTable(bad)), 8, DppKernel::kLinear, "is not a sample");
  bad = good;
  std::swap(bad.triangles[0], bad.triangles[1]);
  refused(View(EncodeDppTable(bad)), 8, DppKernel::kLinear, "out of order");
  bad = good;
  bad.margin += 1;
  refused(View(EncodeDppTable(bad)), 8, DppKernel::kLinear, "do not add up");
}

// The largest slope of a smooth function of direction, sampled at the centroids and interpolated
// by `kernel` along a fine scan line that crosses many triangles.
double WorstSlope(DppKernel kernel, int frequency) {
  const Window w = Window::FromFov(100, 0.001, 4000, 1);
  const DirectionSet set = DirectionSet::AtFrequency(frequency);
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
    glm::dvec3 a = Window::Direction(w.PixelToTan(c - 1, 0)),
               b = Window::Direction(w.PixelToTan(c, 0));
    double step = std::acos(std::min(1.0, glm::dot(a, b)));
    worst = std::max(worst, std::abs(double(out[c * 3]) - out[(c - 1) * 3]) / step);
  }
  return worst;
}

TEST(DppTable, LinearKernelIsContinuous) {
  // |grad f| <= 3. The linear interpolant's slope stays within a small multiple of it; the
  // constant kernel jumps at every pencil boundary (slope ~ jump / step, in the hundreds).
  for (int n : {16, 15}) {  // level 4, and the odd frequency just below it
    double linear = WorstSlope(DppKernel::kLinear, n),
           constant = WorstSlope(DppKernel::kConstant, n);
    EXPECT_LT(linear, 10.0) << n;
    EXPECT_GT(constant, 100.0) << n;
  }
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
  const DirectionSet set = DirectionSet::AtLevel(3);
  for (int n : {1, 2, 3, 4}) {
    auto dirs = PencilDirections(set, 77, n);
    ASSERT_EQ(dirs.size(), size_t(n * n));
    for (const auto& d : dirs) EXPECT_TRUE(Inside(set.Corners(77), d, 1e-12));
  }
}

}  // namespace
}  // namespace hogel
