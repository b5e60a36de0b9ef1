// Mesh simplification (scene/mesh_simplify.h, scene.simplify): what it removes, how far the
// surface moves (against the bound), what the hogel images lose, and that UVs survive.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/geometric.hpp>

#include "common/progress.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "pipeline/ray_scene.h"
#include "pipeline/window_tracer.h"
#include "printers/profile.h"
#include "scene/mesh_simplify.h"
#include "scene/mesh_tools.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

double Psnr(const ImageF& a, const ImageF& b) {
  double se = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const double d = std::min(1.0f, a.pixels[i]) - std::min(1.0f, b.pixels[i]);
    se += d * d;
  }
  return se == 0 ? 200.0 : 10 * std::log10(double(a.pixels.size()) / se);
}

// Distance along the ray from `o` in unit direction `d` to the mesh (Möller–Trumbore over every
// triangle), or infinity.
double RayDistance(const Mesh& m, glm::dvec3 o, glm::dvec3 d) {
  double best = INFINITY;
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]),
        c(m.positions[m.indices[t + 2]]);
    const glm::dvec3 e1 = b - a, e2 = c - a, p = glm::cross(d, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-14) continue;
    const glm::dvec3 s = o - a;
    const double u = glm::dot(s, p) / det;
    if (u < -1e-9 || u > 1 + 1e-9) continue;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(d, q) / det;
    if (v < -1e-9 || u + v > 1 + 1e-9) continue;
    const double dist = glm::dot(e2, q) / det;
    if (dist > 0) best = std::min(best, dist);
  }
  return best;
}

// Hogel images of `scene` through a 320 x 256 seed-printer window at a few hogel centres.
std::vector<ImageF> Views(const SceneDesc& desc) {
  const RayScene scene(desc);
  const Window window = Window::FromFov(110, 98, 320, 256);
  const WindowTracer tracer(scene, window, 1);
  std::vector<ImageF> images;
  for (glm::dvec3 p : {glm::dvec3(0, 0, 0), glm::dvec3(6, -4, 0), glm::dvec3(-9, 7, 0)}) {
    TraceCounters c;
    images.emplace_back();
    tracer.Render(p, &images.back(), &c);
  }
  return images;
}

SceneDesc Lit(Mesh mesh) {
  SceneDesc desc;
  desc.meshes.push_back(std::move(mesh));
  desc.materials.push_back({});
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.85f});
  return desc;
}

TEST(Simplify, SphereWithinItsBound) {
  const glm::vec3 center(0, 0, -20);
  const float radius = 8;
  const Mesh full = Icosphere(center, radius, 7);
  ASSERT_EQ(full.indices.size() / 3, 327680u);
  for (double bound : {0.02, 0.1, 0.5}) {
    Mesh mesh = full;
    const SimplifyResult r = SimplifyMesh(bound, &mesh);
    std::printf("bound %.3g mm: %lld -> %lld triangles, reached %.4g mm\n", bound,
                (long long)r.triangles_before, (long long)r.triangles_after, r.error_mm);
    EXPECT_TRUE(r.simplified);
    EXPECT_EQ(r.triangles_before, 327680);
    EXPECT_LT(r.triangles_after, r.triangles_before / 10) << bound;
    EXPECT_LE(r.error_mm, bound * 1.0001);
    EXPECT_EQ(mesh.normals.size(), mesh.positions.size());
    // Hausdorff, both ways. Simplified -> full: every kept vertex is an original one (on the
    // sphere), and points across each kept triangle lie within the bound of the sphere (the
    // full mesh is within 1e-3 mm of it at this tessellation). Full -> simplified: the radial
    // distance from sampled full-mesh vertices to the simplified surface bounds their distance.
    // Stated tolerance: 5% over the bound (measured 2.7% over at 0.02 mm, on a long sliver edge
    // whose midpoint the simplifier's vertex quadrics do not see; under it at 0.1 and 0.5 mm).
    const double full_sagitta = 1e-3, tolerance = 1.05;
    double worst_in = 0;
    for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
      for (double u : {1 / 3.0, 0.5, 0.0, 0.25}) {
        for (double v : {1 / 3.0, 0.5, 0.25}) {
          if (u + v > 1) continue;
          const glm::dvec3 a(mesh.positions[mesh.indices[t]]),
              b(mesh.positions[mesh.indices[t + 1]]), c(mesh.positions[mesh.indices[t + 2]]);
          const glm::dvec3 p = a + u * (b - a) + v * (c - a);
          worst_in = std::max(worst_in, std::abs(glm::length(p - glm::dvec3(center)) - radius));
        }
      }
    }
    double worst_out = 0;
    for (size_t v = 0; v < full.positions.size(); v += full.positions.size() / 400) {
      const glm::dvec3 dir = glm::normalize(glm::dvec3(full.positions[v]) - glm::dvec3(center));
      const double d = RayDistance(mesh, glm::dvec3(center), dir);
      worst_out = std::max(worst_out, std::abs(d - radius));
    }
    std::printf(
        "  Hausdorff estimate: kept surface %.4g mm from the sphere, full vertices %.4g mm from "
        "the kept surface\n",
        worst_in, worst_out);
    EXPECT_LE(worst_in, tolerance * bound + full_sagitta) << bound;
    EXPECT_LE(worst_out, tolerance * bound + full_sagitta) << bound;
  }
}

TEST(Simplify, ImagesOfTheSimplifiedSphere) {
  // Hogel images (320 x 256 over the seed printer's window) of the simplified sphere against the
  // full one. Stated bounds, from measured 44.6 / 39.6 / 32.6 / 28.6 dB.
  const Mesh full = Icosphere({0, 0, -20}, 8, 7);
  const std::vector<ImageF> reference = Views(Lit(full));
  for (auto [bound, min_psnr] : {std::pair{0.02, 42.0}, {0.1, 37.0}, {0.5, 30.0}, {1.0, 26.0}}) {
    Mesh mesh = full;
    SimplifyMesh(bound, &mesh);
    const std::vector<ImageF> images = Views(Lit(mesh));
    double worst = 1e9;
    for (size_t i = 0; i < images.size(); ++i)
      worst = std::min(worst, Psnr(images[i], reference[i]));
    std::printf("bound %.3g mm: %zu triangles, worst PSNR %.2f dB\n", bound,
                mesh.indices.size() / 3, worst);
    EXPECT_GE(worst, min_psnr) << bound;
  }
}

TEST(Simplify, SmallMeshesAreLeftAlone) {
  Mesh mesh = Icosphere({0, 0, -20}, 8, 2);  // 320 triangles
  const Mesh before = mesh;
  const SimplifyResult r = SimplifyMesh(1.0, &mesh);
  EXPECT_FALSE(r.simplified);
  EXPECT_EQ(r.triangles_after, 320);
  EXPECT_EQ(mesh.indices, before.indices);
  EXPECT_EQ(mesh.positions, before.positions);
}

TEST(Simplify, TexturedPlaneKeepsItsUvs) {
  // A 64 x 64-quad plane (8192 triangles) with UVs across it and a checker texture: the
  // simplifier may reduce it to a few triangles, and the image must not change, because every
  // kept vertex keeps its own UV and UVs are linear across the plane.
  Mesh plane;
  const int n = 64;
  for (int y = 0; y <= n; ++y) {
    for (int x = 0; x <= n; ++x) {
      plane.positions.push_back({-15.0f + 30.0f * x / n, -12.0f + 24.0f * y / n, -10.0f});
      plane.normals.push_back({0, 0, 1});
      plane.uvs.push_back({float(x) / n, float(y) / n});
    }
  }
  for (int y = 0; y < n; ++y) {
    for (int x = 0; x < n; ++x) {
      const uint32_t a = y * (n + 1) + x, b = a + 1, c = a + n + 1, d = c + 1;
      for (uint32_t i : {a, b, d, a, d, c}) plane.indices.push_back(i);
    }
  }
  SceneDesc desc = Lit(plane);
  ImageF checker;
  checker.Resize(16, 16, 3);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c)
        checker.pixels[(y * 16 + x) * 3 + c] = ((x / 2 + y / 2) % 2) ? 0.9f : 0.1f;
  desc.textures.push_back(checker);
  desc.materials[0].texture = 0;
  const std::vector<ImageF> reference = Views(desc);
  const Mesh original = desc.meshes[0];
  const SimplifyResult r = SimplifyMesh(0.05, &desc.meshes[0]);
  std::printf("plane: %lld -> %lld triangles\n", (long long)r.triangles_before,
              (long long)r.triangles_after);
  EXPECT_LT(r.triangles_after, r.triangles_before / 10);
  // Every kept vertex is an original one, with its own UV.
  const Mesh& kept = desc.meshes[0];
  for (size_t v = 0; v < kept.positions.size(); ++v) {
    const glm::vec3 p = kept.positions[v];
    const int x = int(std::lround((p.x + 15.0f) / 30.0f * n)),
              y = int(std::lround((p.y + 12.0f) / 24.0f * n));
    EXPECT_EQ(kept.uvs[v], original.uvs[size_t(y) * (n + 1) + x]) << v;
  }
  const std::vector<ImageF> images = Views(desc);
  for (size_t i = 0; i < images.size(); ++i) {
    const double psnr = Psnr(images[i], reference[i]);
    std::printf("  view %zu: %.2f dB\n", i, psnr);
    EXPECT_GE(psnr, 45.0) << i;  // stated: 45 dB (checker edges may land on other pixels)
  }
}

TEST(Simplify, TheAutomaticBound) {
  // detail x max(pitch / 2, spacing x depth): the seed printer's spacing is the finer of
  // 2 tan(55°) / 1280 and 2 tan(49°) / 1024 (radians per pixel at the centre).
  PrinterProfile seed;
  seed.hogel_pitch_mm = 2.0;
  seed.slm_width_px = 1280;
  seed.slm_height_px = 1024;
  seed.fov_x_deg = 110;
  seed.fov_y_deg = 98;
  const double spacing =
      std::min(2 * std::tan(55 * M_PI / 180) / 1280, 2 * std::tan(49 * M_PI / 180) / 1024);
  Bounds near_plate;
  near_plate.Extend({-5, -5, -12});
  near_plate.Extend({5, 5, 3});  // straddles the plate: depth 0
  EXPECT_DOUBLE_EQ(SimplifyBoundMm(seed, near_plate, 1.0), 1.0);
  Bounds far;
  far.Extend({-5, -5, -2000});
  far.Extend({5, 5, -1000});  // 1000 mm behind
  EXPECT_DOUBLE_EQ(SimplifyBoundMm(seed, far, 1.0), spacing * 1000);
  EXPECT_DOUBLE_EQ(SimplifyBoundMm(seed, far, 0.5), 0.5 * spacing * 1000);
  Bounds in_front;
  in_front.Extend({-5, -5, 900});
  in_front.Extend({5, 5, 1500});  // in front of the plate: the nearer face counts
  EXPECT_DOUBLE_EQ(SimplifyBoundMm(seed, in_front, 1.0), spacing * 900);
}

TEST(Simplify, AJobSimplifiesItsMesh) {
  // Through the job: a real PLY file read by Assimp, scene.simplify = "auto" on the seed
  // printer (the bound is its half pitch, 1 mm, at this depth), the stats of a real run.
  test::TempDir dir;
  WritePly(Icosphere({0, 0, -20}, 8, 7), dir.File("sphere.ply"));
  const std::string job = "[scene]\nmesh = \"" + dir.File("sphere.ply") +
                          "\"\nSIMPLIFY\n"
                          "[hologram]\nhogels = [2, 2]\nprinter = \"seed-2mm\"\n"
                          "[method]\nname = \"2pp\"\nwindow = [64, 48]\nfilter = \"bilinear\"\n"
                          "[output]\ndir = \"OUT\"\npreview_pyramid = false\n";
  auto run = [&](const std::string& simplify, const std::string& out) {
    std::string text = job;
    text.replace(text.find("SIMPLIFY"), 8, simplify);
    text.replace(text.find("OUT"), 3, dir.File(out));
    Job parsed = ParseJob(text, dir.File("job.toml"), dir.Path());
    RunOptions o;
    o.show_progress = o.log = false;
    Progress progress;
    RunJob(parsed, o, &progress);
    return ReadStats(dir.File(out) + "/stats.json");
  };
  const RunStats full = run("", "full");
  const RunStats simplified = run("simplify = \"auto\"", "auto");
  EXPECT_EQ(full.triangles, 327680);
  EXPECT_EQ(full.triangles_before_simplify, 0);
  EXPECT_EQ(simplified.triangles_before_simplify, 327680);
  EXPECT_LT(simplified.triangles, 327680 / 10);  // >= 90% removed
  EXPECT_DOUBLE_EQ(simplified.simplify_bound_min_mm, 1.0);
  EXPECT_DOUBLE_EQ(simplified.simplify_bound_max_mm, 1.0);
  EXPECT_GT(simplified.simplify_error_mm, 0.0);
  EXPECT_LE(simplified.simplify_error_mm, 1.0);
  // A run that simplified nothing records no simplification time (how long simplifying takes is
  // bench/simplify_vs_full.sh's to measure, as a ratio).
  EXPECT_EQ(full.simplify_s, 0.0);
  EXPECT_NE(full.job_hash, simplified.job_hash);
  std::printf("auto: %lld -> %lld triangles\n", (long long)simplified.triangles_before_simplify,
              (long long)simplified.triangles);
}

}  // namespace
}  // namespace hogel
