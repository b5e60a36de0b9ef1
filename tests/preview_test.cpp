// The preview tool, on real outputs of real runs: analytic spheres seen from several eyes, a
// textured plane on the plate from a whole sweep, bad files named with their hogel, the page in
// headless Chromium.
#include <gtest/gtest.h>

#include <functional>

#include <cmath>
#include <filesystem>

#include <glm/geometric.hpp>
#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "preview/hologram.h"
#include "preview/outputs.h"
#include "preview/preview_command.h"
#include "preview/views.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string SphereJob(const std::string& out, const std::string& method) {
  return "[scene]\nambient = 1.0\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = \"sphere\"\n"
         "center_mm = [2.0, -1.5, 5.0]\nradius_mm = 2.5\ncolor = [1.0, 1.0, 1.0]\nspecular = 0.0\n"
         "[[lights]]\ndirection = [0.0, 0.0, 1.0]\nintensity = 0.0\n"
         "[hologram]\nhogels = [32, 32]\nprinter = \"tiny\"\n[method]\n" + method +
         "[output]\ndir = \"" + out + "\"\n";
}

void RunText(const std::string& text, const std::string& dir) {
  Job job = ParseJob(text, "job.toml", dir);
  RunOptions o;
  o.show_progress = o.log = false;
  Progress progress;
  RunJob(job, o, &progress);
}

glm::dvec3 Centroid(const ImageF& v) {
  glm::dvec3 c(0.0);
  for (int y = 0; y < v.height; ++y)
    for (int x = 0; x < v.width; ++x) {
      double m = v.Pixel(x, y)[0];
      c += glm::dvec3(m * x, m * y, m);
    }
  return c.z > 0 ? glm::dvec3(c.x / c.z, c.y / c.z, c.z) : c;
}

TEST(Preview, SphereAppearsWhereGroundTruthPutsIt) {
  test::TempDir dir;
  for (const std::string& method : {std::string("name = \"2pp\"\nwindow = [32, 24]\nfilter = \"bilinear\"\nsupersample = 2\n"),
                                    std::string("name = \"dpp\"\nlevel = 6\nsupersample = 2\n")}) {
    const std::string out = dir.File(method.substr(8, 3));
    RunText(SphereJob(out, method), dir.Path());
    PrintedHologram h = PrintedHologram::Open(out);
    // Five eyes: on axis and towards the four edges of the 90 x 73.7 degree viewing zone.
    std::vector<glm::dvec3> eyes = {{0, 0, 200}, {150, 0, 200}, {-150, 0, 200}, {0, 110, 200}, {0, -110, 200}};
    std::vector<ImageF> views = SynthesizeViews(h, eyes, {}, nullptr);
    Job job = LoadJob(out + "/job.resolved.toml");
    RayScene scene(BuildScene(job));
    std::vector<ImageF> truth = GroundTruthViews(scene, h.Grid(), h.CanonicalWindow(), eyes, {});
    for (size_t e = 0; e < eyes.size(); ++e) {
      glm::dvec3 a = Centroid(views[e]), b = Centroid(truth[e]);
      ASSERT_GT(b.z, 5) << "eye " << e << ": the sphere is in view";
      EXPECT_NEAR(a.x, b.x, 0.5) << method << " eye " << e;
      EXPECT_NEAR(a.y, b.y, 0.5) << method << " eye " << e;
      EXPECT_NEAR(a.z, b.z, 0.2 * b.z) << "about the same size (silhouette hogels are fractional)";
      // And where the geometry says: the hogels whose line to the eye passes through the sphere.
      glm::dvec3 analytic(0.0);
      const glm::dvec3 s(2.0, -1.5, 5.0);
      for (int r = 0; r < 32; ++r)
        for (int c = 0; c < 32; ++c) {
          glm::dvec3 p = h.Grid().Center(c, r), d = glm::normalize(eyes[e] - p);
          if (glm::length(glm::cross(s - p, d)) < 2.5) analytic += glm::dvec3(c, r, 1);
        }
      EXPECT_NEAR(a.x, analytic.x / analytic.z, 0.5) << method << " eye " << e;
      EXPECT_NEAR(a.y, analytic.y / analytic.z, 0.5) << method << " eye " << e;
    }
  }
}

TEST(Preview, TexturedPlaneOnThePlateIsSeenAlikeFromEverywhere) {
  test::TempDir dir;
  const std::string out = dir.File("plane");
  RunText("[scene]\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = \"rect\"\ncenter_mm = [0.0, 0.0, 0.0]\n"
      "size_mm = [40.0, 40.0]\ncolor = [0.9, 0.7, 0.4]\nspecular = 0.0\nchecker = 7\n"
      "[hologram]\nhogels = [24, 24]\nprinter = \"tiny\"\n[method]\nname = \"2pp\"\nwindow = [32, 24]\n"
      "[output]\ndir = \"" + out + "\"\n", dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  std::vector<glm::dvec3> eyes;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 5; ++c) {
      glm::dvec2 t(0.9 * (c / 2.0 - 1), 0.9 * 0.75 * (1 - r));
      eyes.push_back(300.0 * Window::Direction(t));
    }
  for (const ViewOptions& vo : {ViewOptions{0, 1}, ViewOptions{5, 16}}) {
    std::vector<ImageF> views = SynthesizeViews(h, eyes, vo, nullptr);
    Job job = LoadJob(out + "/job.resolved.toml");
    RayScene scene(BuildScene(job));
    std::vector<ImageF> truth = GroundTruthViews(scene, h.Grid(), h.CanonicalWindow(), eyes, vo);
    for (size_t e = 0; e < eyes.size(); ++e) {
      ViewMetrics m = CompareViews(views[e], truth[e]);
      EXPECT_GT(m.psnr_db, 40.0) << "eye " << e;  // stated threshold: 40 dB (8-bit sRGB files)
      EXPECT_GT(m.ssim, 0.99);
    }
  }
}

TEST(Preview, BadHogelFilesAreNamedWithTheirHogel) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(SphereJob(out, "name = \"2pp\"\nwindow = [32, 24]\n"), dir.Path());
  auto expect_error = [&](const std::string& fragment, const std::string& index, bool verify = true) {
    try {
      PrintedHologram h = PrintedHologram::Open(out, verify);
      SynthesizeViews(h, {{0, 0, 200}}, {}, nullptr);
      ADD_FAILURE() << "accepted: " << fragment;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(index), std::string::npos) << e.what();
    }
  };
  const std::string file = out + "/03/05.png";
  const std::string original = test::ReadText(file);
  // Truncated (a shorter file than the manifest records).
  test::WriteText(file, original.substr(0, original.size() / 2));
  expect_error("03/05.png", "hogel (col 5, row 3)");
  // Same size but altered inside: the checksum tells, and without verification the decoder does.
  std::string corrupt = original;
  for (size_t i = 60; i < corrupt.size() - 20; ++i) corrupt[i] = char(i * 7);
  test::WriteText(file, corrupt);
  expect_error("checksum", "hogel (col 5, row 3)");
  expect_error("cannot decode", "hogel (col 5, row 3)", /*verify=*/false);
  // Missing.
  fs::remove(file);
  expect_error("missing", "hogel (col 5, row 3)");
  // Mismatched: a valid image of another size, with the manifest updated to its byte count.
  {
    ImageF small(10, 10, 3);
    WriteViewPng(file, small, 1);
    nlohmann::json m = nlohmann::json::parse(test::ReadText(out + "/manifest.json"));
    for (auto& f : m["files"])
      if (f["path"] == "03/05.png") {
        f["bytes"] = int64_t(fs::file_size(file));
        f["xxh3"] = HashHex(HashFile(file));
      }
    test::WriteText(out + "/manifest.json", m.dump());
    expect_error("is 10x10, the manifest says 64x48", "hogel (col 5, row 3)");
  }
  // A manifest whose geometry disagrees with itself is refused before any pixel is placed.
  const nlohmann::json good = nlohmann::json::parse(test::ReadText(out + "/manifest.json"));
  auto with = [&](const std::function<void(nlohmann::json&)>& change, const std::string& fragment) {
    nlohmann::json m = good;
    change(m);
    test::WriteText(out + "/manifest.json", m.dump());
    expect_error(fragment, "manifest.json");
  };
  with([](nlohmann::json& m) { m["geometry"]["window"]["canonical_size_px"] = {640, 48}; }, "disagrees");
  with([](nlohmann::json& m) { m["geometry"]["orientation"]["rotate_deg_clockwise"] = 90; }, "disagrees");
  with([](nlohmann::json& m) { m["geometry"]["orientation"]["rotate_deg_clockwise"] = 45; }, "0, 90, 180 or 270");
  with([](nlohmann::json& m) { m["geometry"]["hogel_grid"] = {1e9, 8}; }, "hogel_grid[0]");
  with([](nlohmann::json& m) { m["files"][0]["cols"] = {0, 2000000000}; m["files"][0].erase("col"); }, "cols");
  test::WriteText(out + "/manifest.json", good.dump());
  fs::remove(out + "/manifest.json");
  expect_error("no manifest", "");
}

TEST(Preview, OneDppHogelWithItsPencilsAndItsKeptLightField) {
  test::TempDir dir;
  const std::string out = dir.File("dpp");
  RunText(SphereJob(out, "name = \"dpp\"\nlevel = 5\nkeep_lightfield = true\n"), dir.Path());
  PreviewOptions o;
  o.dir = out;
  o.hogel = HogelIndex{16, 16};
  o.scale = 4;
  o.output = dir.File("h.png");
  RunPreview(o);
  for (const char* f : {"h.png", "h.pencils.png", "h.lightfield.png"}) {
    ASSERT_TRUE(fs::exists(dir.File(f))) << f;
  }
  auto read = [](const std::string& path, int* w, int* h) {
    auto in = OIIO::ImageInput::open(path);
    *w = in->spec().width;
    *h = in->spec().height;
    std::vector<uint8_t> px(size_t(*w) * *h * 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data());
    return px;
  };
  int w, h, pw, ph, lw, lh;
  std::vector<uint8_t> image = read(dir.File("h.png"), &w, &h);
  std::vector<uint8_t> pencils = read(dir.File("h.pencils.png"), &pw, &ph);
  std::vector<uint8_t> kept = read(dir.File("h.lightfield.png"), &lw, &lh);
  EXPECT_EQ(pw, 64 * 8);  // boundaries are drawn at 8 pixels per hogel pixel at least
  EXPECT_EQ(ph, 48 * 8);
  // Boundaries are thin lines over the image, not a solid fill: a level-5 pencil is several
  // output pixels across.
  int64_t red = 0;
  for (size_t i = 0; i < pencils.size(); i += 3) red += pencils[i] == 255 && pencils[i + 1] > 80 && pencils[i + 1] < 100;  // linear (1, 0.1, 0.1)
  EXPECT_GT(red, int64_t(pencils.size() / 3) / 20);
  EXPECT_LT(red, int64_t(pencils.size() / 3) / 2);
  // The kept samples through the constant kernel resemble the printed (linear) hogel.
  ASSERT_EQ(kept.size(), image.size());
  double se = 0;
  for (size_t i = 0; i < kept.size(); ++i) se += std::pow((kept[i] - image[i]) / 255.0, 2);
  EXPECT_GT(10 * std::log10(double(kept.size()) / se), 20.0);
}

TEST(Preview, PageWorksInHeadlessChromium) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(SphereJob(out, "name = \"2pp\"\nwindow = [32, 24]\n"), dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  std::vector<glm::dvec3> eyes = {{-100, 50, 200}, {0, 50, 200}, {100, 50, 200},
                                  {-100, -50, 200}, {0, -50, 200}, {100, -50, 200}};
  std::vector<ImageF> views = SynthesizeViews(h, eyes, {}, nullptr);
  std::vector<SweepEntry> entries(eyes.size());
  for (size_t i = 0; i < eyes.size(); ++i) entries[i].eye = eyes[i];
  // Images are embedded from memory (no temporary files), the title is escaped.
  fs::create_directories(dir.File("tmp"));
  setenv("TMPDIR", dir.File("tmp").c_str(), 1);
  WriteSweepPage(out + "/index.html", views, entries, 3, 2, 8, "test <b>&");
  unsetenv("TMPDIR");
  EXPECT_TRUE(fs::is_empty(dir.File("tmp")));
  const std::string page = test::ReadText(out + "/index.html");
  EXPECT_NE(page.find("<title>test &lt;b&gt;&amp;</title>"), std::string::npos);
  EXPECT_EQ(page.find("<b>&"), std::string::npos);
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "scripts/deps.sh installs chromium";
  const std::string command =
      "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
      "--no-first-run --disable-background-networking --disable-component-update --disable-sync "
      "--user-data-dir=" + dir.File("chrome") + " --window-size=800,600 --virtual-time-budget=3000 "
      "--dump-dom 'file://" + out + "/index.html#selftest' 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_TRUE(pipe);
  std::string dom;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) dom.append(buf, n);
  pclose(pipe);
  EXPECT_NE(dom.find("id=\"selftest\">selftest-ok"), std::string::npos) << dom.substr(0, 500);
}

}  // namespace
}  // namespace hogel
