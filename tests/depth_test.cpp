// Depth per sample and the resolution chosen from it: the analytic sphere's depth along every
// line, "auto" windows and levels against the formula on flat rects at known depths, the clamps,
// the job keys, and `plan` agreeing with `run`.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "pipeline/auto_resolution.h"
#include "pipeline/dpp_table.h"
#include "pipeline/ray_scene.h"
#include "pipeline/window_tracer.h"
#include "scene/procedural.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

Window TinyWindow() {
  return Window::FromFov(90.0, 2 * std::atan(0.75) * 180 / M_PI, 64, 48);
}

// The first surface a line meets coming from the viewer: the smaller root t of
// |p - t d - c|^2 = r^2 (depth t, positive behind the plate), or +infinity.
double SphereDepth(const glm::dvec3& p, const glm::dvec3& d, const glm::dvec3& c, double r) {
  const glm::dvec3 m = p - c;
  const double b = glm::dot(m, d), disc = b * b - glm::dot(m, m) + r * r;
  return disc > 0 ? b - std::sqrt(disc) : std::numeric_limits<double>::infinity();
}

TEST(Depth, EverySampleOfTheAnalyticSphereIsItsLineDistance) {
  for (const glm::dvec3 c :
       {glm::dvec3(1, -2, -8), glm::dvec3(-0.5, 0.5, 6), glm::dvec3(0, 0, 0)}) {
    SceneDesc desc;
    ObjectSpec sphere;
    sphere.center_mm = c;
    sphere.radius_mm = 3;
    AddObject(sphere, &desc);
    const RayScene scene(desc);
    const WindowTracer tracer(scene, TinyWindow(), 1);
    int64_t hits = 0, misses = 0;
    for (const glm::dvec3 p : {glm::dvec3(0, 0, 0), glm::dvec3(4, -3, 0), glm::dvec3(-6, 2, 0)}) {
      ImageF color, depth;
      TraceCounters counters;
      tracer.Render(p, &color, &counters, &depth);
      ASSERT_EQ(depth.channels, 1);
      for (int y = 0; y < depth.height; ++y)
        for (int x = 0; x < depth.width; ++x) {
          const glm::dvec3 d = PencilDirection(TinyWindow(), x, y, 0, 0, 1);
          const double want = SphereDepth(p, d, c, 3);
          const float got = depth.Pixel(x, y)[0];
          if (std::isinf(want)) {
            // Lines grazing the silhouette may go either way in float; elsewhere a miss is a miss.
            if (std::isfinite(got)) {
              EXPECT_LT(glm::length(glm::cross(c - p, d)), 3 + 1e-3);
            }
            ++misses;
          } else {
            ASSERT_TRUE(std::isfinite(got)) << x << "," << y;
            EXPECT_NEAR(got, want, 1e-4) << "pixel " << x << "," << y << " centre " << c.z;
            ++hits;
          }
        }
    }
    EXPECT_GT(hits, 100);
    EXPECT_GT(misses, 100);
  }
}

TEST(Depth, SingleRaysAndPacketsReportTheSameDepth) {
  SceneDesc desc;
  for (const ObjectSpec& o : BuiltinSceneObjects(BuiltinScene::kDemo)) AddObject(o, &desc);
  const RayScene scene(desc);
  const Window w = TinyWindow();
  LinePacket packet;
  LaneDirs dirs;
  for (int k = 0; k < 16; ++k) dirs.Set(k, PencilDirection(w, 8 + 3 * k, 20 + k, 0, 0, 1));
  const int valid = scene.SetLines({1.5, -0.5, 0}, dirs, 16, &packet);
  ASSERT_GT(valid, 8);
  glm::vec3 a[16], b[16];
  float da[16], db[16];
  scene.Trace16(packet, a, da);
  scene.Trace1(packet, b, db);
  for (int k = 0; k < 16; ++k) {
    if (std::isinf(da[k]) || std::isinf(db[k])) {
      EXPECT_EQ(da[k], db[k]) << k;
    } else {
      EXPECT_NEAR(da[k], db[k], 1e-4) << k;
    }
  }
}

// A flat rect filling the view at a known depth: the pre-pass sees exactly that depth.
Job RectJob(const test::TempDir& dir, double z, const std::string& method_extra,
            const std::string& method = "2pp", const std::string& key = "window",
            double detail = 1.0) {
  const std::string text =
      "[scene]\nambient = 1.0\n[[scene.objects]]\ntype = \"rect\"\ncenter_mm = [0.0, 0.0, " +
      std::to_string(z) +
      "]\nsize_mm = [400.0, 400.0]\nchecker = 40\nspecular = 0.0\n"
      "[hologram]\nhogels = [8, 8]\nprinter = \"tiny\"\n[method]\nname = \"" +
      method + "\"\n" + key + " = \"auto\"\ndetail = " + std::to_string(detail) + "\n" +
      method_extra + "[output]\ndir = \"" + dir.File("out") + "\"\n";
  return ParseJob(text, "job.toml", dir.Path());
}

AutoResolution Choose(const Job& job) {
  const RayScene scene(BuildScene(job));
  Job copy = job;
  return *ResolveAutoResolution(scene, &copy);
}

TEST(AutoResolution, AFlatRectGetsTheFormulasSpacing) {
  test::TempDir dir;
  // Tiny printer: tan(fovx/2) = 1, tan(fovy/2) = 0.75, 1 mm pitch. At 10 mm and detail 1 the
  // spacing is 1 / 10 rad, the window 2 / 0.1 = 20 by 1.5 / 0.1 = 15.
  const AutoResolution r = Choose(RectJob(dir, -10, ""));
  EXPECT_NEAR(r.depth_mm, 10.0, 1e-4);
  EXPECT_NEAR(r.seen_z_min, -10.0, 1e-4);
  EXPECT_NEAR(r.seen_z_max, -10.0, 1e-4);
  EXPECT_NEAR(r.spacing_rad, 0.1, 1e-6);
  EXPECT_EQ(r.window_x, 20);
  EXPECT_EQ(r.window_y, 15);
  EXPECT_EQ(r.dpp_frequency, MatchFrequency(Window{1.0, 0.75, 20, 15}));
  // In front of the plate alike.
  const AutoResolution front = Choose(RectJob(dir, 10, ""));
  EXPECT_EQ(front.window_x, 20);
  EXPECT_EQ(front.window_y, 15);
}

TEST(AutoResolution, TwiceAsDeepIsTwiceAsFineUpToThePrinter) {
  test::TempDir dir;
  const AutoResolution a = Choose(RectJob(dir, -6, "")), b = Choose(RectJob(dir, -12, ""));
  EXPECT_EQ(a.window_x, 12);
  EXPECT_EQ(b.window_x, 24);
  EXPECT_EQ(b.window_y, 2 * a.window_y);
  // detail 2 is the same as twice the depth.
  const AutoResolution d = Choose(RectJob(dir, -6, "", "2pp", "window", 2.0));
  EXPECT_EQ(d.window_x, b.window_x);
  EXPECT_EQ(d.window_y, b.window_y);
  // Never finer than the printer (64 x 48), never coarser than min_window.
  const AutoResolution deep = Choose(RectJob(dir, -200, ""));
  EXPECT_EQ(deep.window_x, 64);
  EXPECT_EQ(deep.window_y, 48);
  EXPECT_TRUE(deep.clamped_to_printer);
  const AutoResolution shallow = Choose(RectJob(dir, -1, "min_window = [10, 9]\n"));
  EXPECT_EQ(shallow.window_x, 10);
  EXPECT_EQ(shallow.window_y, 9);
  EXPECT_TRUE(shallow.clamped_to_min);
  // On the plate nothing is misplaced: the smallest window.
  const AutoResolution flat = Choose(RectJob(dir, 0, ""));
  EXPECT_EQ(flat.window_x, 2);
  EXPECT_EQ(flat.window_y, 2);
  EXPECT_TRUE(flat.clamped_to_min);
  EXPECT_LT(flat.depth_mm, 1e-3);
}

TEST(AutoResolution, PlanAndRunAgree) {
  for (const std::string method : {"2pp", "dpp"}) {
    test::TempDir dir;
    Job job = RectJob(dir, -9, "", method, method == "2pp" ? "window" : "level");
    const AutoResolution chosen = Choose(job);
    RunOptions o;
    o.show_progress = o.log = false;
    Progress progress;
    const RunStats stats = RunJob(job, o, &progress);
    if (method == "2pp") {
      EXPECT_EQ(stats.window_w, chosen.window_x);
      EXPECT_EQ(stats.window_h, chosen.window_y);
    } else {
      EXPECT_EQ(stats.dpp_frequency, chosen.dpp_frequency);
    }
    EXPECT_NEAR(stats.auto_depth_mm, 9.0, 1e-4);
    ASSERT_EQ(stats.resolution.size(), 4u);
    EXPECT_NE(stats.resolution[2].find("window: 18 x 14"), std::string::npos)
        << stats.resolution[2];
    // The written job keeps "auto": its hash is the job's, and rerunning resolves again.
    const std::string resolved = test::ReadText(dir.File("out/job.resolved.toml"));
    EXPECT_NE(resolved.find(method == "2pp" ? "window = \"auto\"" : "level = \"auto\""),
              std::string::npos)
        << resolved;
    Job again = LoadJob(dir.File("out/job.resolved.toml"));
    EXPECT_TRUE(again.method.auto_resolution);
    EXPECT_EQ(JobHashWithScene(again), stats.job_hash);
  }
}

TEST(AutoResolution, JobKeysAreCheckedWhereTheyAppear) {
  test::TempDir dir;
  auto expect_error = [&](const std::string& method, const std::string& fragment) {
    const std::string text =
        "[scene]\nbuiltin = \"demo\"\n[hologram]\nhogels = [4, 4]\nprinter = \"tiny\"\n"
        "[method]\n" +
        method + "[output]\ndir = \"" + dir.File("o") + "\"\n";
    try {
      ParseJob(text, "job.toml", dir.Path());
      ADD_FAILURE() << "accepted: " << method;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expect_error("name = \"2pp\"\nwindow = \"fine\"\n", "auto");
  expect_error("name = \"2pp\"\nwindow = [16, 12]\ndetail = 2.0\n", "needs window = \"auto\"");
  expect_error("name = \"dpp\"\nlevel = 4\nmin_window = [4, 4]\n", "needs level = \"auto\"");
  expect_error("name = \"dpp\"\nlevel = \"auto\"\nmatch_2pp = [16, 12]\n", "cannot be combined");
  expect_error("name = \"2pp\"\nwindow = \"auto\"\ndetail = 0.0\n", "detail");
  expect_error("name = \"2pp\"\nwindow = \"auto\"\nmin_window = [65, 4]\n",
               "may not exceed the printer");
}

}  // namespace
}  // namespace hogel
