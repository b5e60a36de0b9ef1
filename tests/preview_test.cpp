// The preview tool, on real outputs of real runs: analytic spheres seen from several eyes, a
// textured plane on the plate from a whole sweep, bad files named with their hogel, the page in
// headless Chromium.
#include <gtest/gtest.h>

#include <functional>

#include <cmath>
#include <filesystem>

#include <OpenImageIO/imageio.h>
#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "formats/encode.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "preview/hologram.h"
#include "preview/outputs.h"
#include "preview/preview_command.h"
#include "preview/views.h"
#include "scene/mesh_tools.h"
#include "tests/run_util.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string SphereJob(const std::string& out, const std::string& method) {
  return "[scene]\nambient = 1.0\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = "
         "\"sphere\"\n"
         "center_mm = [2.0, -1.5, 5.0]\nradius_mm = 2.5\ncolor = [1.0, 1.0, 1.0]\nspecular = 0.0\n"
         "[[lights]]\ndirection = [0.0, 0.0, 1.0]\nintensity = 0.0\n"
         "[hologram]\nhogels = [32, 32]\nprinter = \"tiny\"\n[method]\n" +
         method + "[output]\ndir = \"" + out + "\"\n";
}

// An image file's pixels as 8-bit RGB, with its size.
std::vector<uint8_t> ReadRgb8(const std::string& path, int* w, int* h) {
  auto in = OIIO::ImageInput::open(path);
  *w = in->spec().width;
  *h = in->spec().height;
  std::vector<uint8_t> px(size_t(*w) * *h * 3);
  in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data());
  return px;
}

RunStats RunText(const std::string& text, const std::string& dir, int threads = 0,
                 bool resume = false) {
  return test::RunQuietly(ParseJob(text, "job.toml", dir), threads, resume);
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
  for (const std::string& method :
       {std::string("name = \"2pp\"\nwindow = [32, 24]\nfilter = \"bilinear\"\nsupersample = 2\n"),
        std::string("name = \"dpp\"\nlevel = 6\nsupersample = 2\n")}) {
    const std::string out = dir.File(method.substr(8, 3));
    RunText(SphereJob(out, method), dir.Path());
    PrintedHologram h = PrintedHologram::Open(out);
    // Five eyes: on axis and towards the four edges of the 90 x 73.7 degree viewing zone.
    std::vector<glm::dvec3> eyes = {
        {0, 0, 200}, {150, 0, 200}, {-150, 0, 200}, {0, 110, 200}, {0, -110, 200}};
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
  RunText(
      "[scene]\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = \"rect\"\ncenter_mm = "
      "[0.0, 0.0, 0.0]\n"
      "size_mm = [40.0, 40.0]\ncolor = [0.9, 0.7, 0.4]\nspecular = 0.0\nchecker = 7\n"
      "[hologram]\nhogels = [24, 24]\nprinter = \"tiny\"\n[method]\nname = \"2pp\"\nwindow = [32, "
      "24]\n"
      "[output]\ndir = \"" +
          out + "\"\n",
      dir.Path());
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

// The sub-hogel viewer model (preview/views.h): a plane on the plate whose checker squares are
// the hogels is seen exactly at every K, since every line through a point of a hogel's aperture
// meets the plate in that hogel's square.
TEST(SubHogelViews, PlaneOnThePlateIsExactAtEveryK) {
  test::TempDir dir;
  const std::string out = dir.File("plane");
  RunText(
      "[scene]\nambient = 1.0\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = \"rect\"\n"
      "center_mm = [0.0, 0.0, 0.0]\nsize_mm = [24.0, 24.0]\ncolor = [0.9, 0.7, 0.4]\nspecular = "
      "0.0\n"
      "checker = 24\n[[lights]]\ndirection = [0.0, 0.0, 1.0]\nintensity = 0.0\n"
      "[hologram]\nhogels = [24, 24]\nprinter = \"tiny\"\n[method]\nname = \"direct\"\n"
      "[output]\ndir = \"" +
          out + "\"\n",
      dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  Job job = LoadJob(out + "/job.resolved.toml");
  RayScene scene(BuildScene(job));
  const std::vector<glm::dvec3> eyes = {{0, 0, 150}, {60, 20, 150}, {-40, -45, 120}};
  for (int k : {1, 3, 8}) {
    ViewOptions vo;
    vo.subsamples = k;
    std::vector<ImageF> views = SynthesizeViews(h, eyes, vo, nullptr);
    std::vector<ImageF> truth = GroundTruthViews(scene, h.Grid(), h.CanonicalWindow(), eyes, vo);
    for (size_t e = 0; e < eyes.size(); ++e) {
      ASSERT_EQ(views[e].width, 24 * k);
      ASSERT_EQ(views[e].height, 24 * k);
      // Only the 8-bit sRGB quantisation of the files separates them.
      EXPECT_LE(CompareViews(views[e], truth[e]).max_abs, 0.51 / 255) << "K " << k << " eye " << e;
    }
  }
}

// A sphere behind the plate, in views of K x K pixels per hogel: each view pixel (u, v) shows its
// hogel's image in the direction from its aperture point x to the eye, i.e. the line through the
// hogel centre parallel to q - x. Where that line meets the sphere the pixel is lit. The sphere's
// centroid in the view is the prediction's within one view pixel; pixels that disagree lie within
// one hogel (K view pixels) of the predicted edge, where the printer's 1.4-degree pixels blend.
TEST(SubHogelViews, SphereBehindThePlateIsWhereTheModelPutsIt) {
  test::TempDir dir;
  const glm::dvec3 s(2.0, -1.5, -6.0);
  const double radius = 3.0;
  const std::string out = dir.File("sphere");
  RunText(
      "[scene]\nambient = 1.0\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = \"sphere\"\n"
      "center_mm = [2.0, -1.5, -6.0]\nradius_mm = 3.0\ncolor = [1.0, 1.0, 1.0]\nspecular = 0.0\n"
      "[[lights]]\ndirection = [0.0, 0.0, 1.0]\nintensity = 0.0\n"
      "[hologram]\nhogels = [24, 24]\nprinter = \"tiny\"\n[method]\nname = \"direct\"\n"
      "[output]\ndir = \"" +
          out + "\"\n",
      dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  const int k = 8;
  ViewOptions vo;
  vo.subsamples = k;
  const std::vector<glm::dvec3> eyes = {
      {0, 0, 200}, {120, 0, 200}, {-120, 0, 200}, {0, 90, 200}, {0, -90, 200}};
  std::vector<ImageF> views = SynthesizeViews(h, eyes, vo, nullptr);
  const HogelGrid& g = h.Grid();
  const int n = g.nx * k;
  for (size_t e = 0; e < eyes.size(); ++e) {
    std::vector<int> predicted(size_t(n) * n);
    for (int v = 0; v < n; ++v)
      for (int u = 0; u < n; ++u) {
        const glm::dvec3 x = ViewPoint(g, u, v, k), p = g.Center(u / k, v / k);
        const glm::dvec3 d = glm::normalize(eyes[e] - x);
        predicted[size_t(v) * n + u] = glm::length(glm::cross(s - p, d)) < radius;
      }
    int64_t wrong = 0, far_wrong = 0;
    glm::dvec3 want_centroid(0.0);
    for (int v = 0; v < n; ++v)
      for (int u = 0; u < n; ++u) {
        const int seen = views[e].Pixel(u, v)[0] > 0.5f, want = predicted[size_t(v) * n + u];
        if (want) want_centroid += glm::dvec3(u, v, 1);
        if (seen == want) continue;
        ++wrong;
        bool near_edge = false;
        for (int dv = -k; dv <= k; ++dv)
          for (int du = -k; du <= k; ++du) {
            const int uu = std::clamp(u + du, 0, n - 1), vv = std::clamp(v + dv, 0, n - 1);
            near_edge |= predicted[size_t(vv) * n + uu] != want;
          }
        far_wrong += !near_edge;
      }
    ASSERT_GT(want_centroid.z, 500) << "eye " << e << ": the sphere is in view";
    const glm::dvec3 seen_centroid = Centroid(views[e]);
    EXPECT_NEAR(seen_centroid.x, want_centroid.x / want_centroid.z, 1.0) << "eye " << e;
    EXPECT_NEAR(seen_centroid.y, want_centroid.y / want_centroid.z, 1.0) << "eye " << e;
    EXPECT_NEAR(seen_centroid.z, want_centroid.z, 0.05 * want_centroid.z) << "eye " << e;
    EXPECT_EQ(far_wrong, 0) << "eye " << e << " (" << wrong << " pixels near the edge differ)";
  }
}

// K = 1 is the one-pixel-per-hogel model: hogel p's image read bilinearly at the direction from
// its centre to each pupil point, averaged; computed here without the views' code.
TEST(SubHogelViews, OnePerHogelIsTheHogelCentreModel) {
  test::TempDir dir;
  const std::string out = dir.File("dpp");
  RunText(SphereJob(out, "name = \"dpp\"\nlevel = 5\n"), dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  const Window& w = h.CanonicalWindow();
  const std::vector<glm::dvec3> eyes = {{0, 0, 200}, {70, -30, 180}};
  for (const ViewOptions& vo : {ViewOptions{0, 1, 1}, ViewOptions{6, 9, 1}}) {
    std::vector<ImageF> views = SynthesizeViews(h, eyes, vo, nullptr);
    for (int row = 0; row < 32; row += 5)
      for (int col = 0; col < 32; col += 3) {
        const ImageF image = h.DecodeHogel({col, row});
        const glm::dvec3 p = h.Grid().Center(col, row);
        for (size_t e = 0; e < eyes.size(); ++e) {
          double want[3] = {0, 0, 0};
          const std::vector<glm::dvec3> pupil = PupilPoints(eyes[e], vo);
          for (const glm::dvec3& q : pupil) {
            const glm::dvec3 d = glm::normalize(q - p);
            const double px = (d.x / d.z + w.tan_half_x) / (2 * w.tan_half_x) * w.width - 0.5;
            const double py = (w.tan_half_y - d.y / d.z) / (2 * w.tan_half_y) * w.height - 0.5;
            if (px < -0.5 || py < -0.5 || px > w.width - 0.5 || py > w.height - 0.5) continue;
            const double cx = std::clamp(px, 0.0, w.width - 1.0),
                         cy = std::clamp(py, 0.0, w.height - 1.0);
            const int x0 = std::min(int(cx), w.width - 2), y0 = std::min(int(cy), w.height - 2);
            const double fx = cx - x0, fy = cy - y0;
            for (int c = 0; c < 3; ++c) {
              want[c] += ((1 - fy) * ((1 - fx) * image.Pixel(x0, y0)[c] +
                                      fx * image.Pixel(x0 + 1, y0)[c]) +
                          fy * ((1 - fx) * image.Pixel(x0, y0 + 1)[c] +
                                fx * image.Pixel(x0 + 1, y0 + 1)[c])) /
                         double(pupil.size());
            }
          }
          for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(views[e].Pixel(col, row)[c], want[c], 1e-5)
                << col << "," << row << " eye " << e;
          }
        }
      }
  }
}

// The printer floor depends on the printer and the scene, not on how a job sampled it: the same
// for a 2PP and a DPP run of one job, and (up to the files' 8-bit quantisation) the view of a
// `direct` run at the floor's supersampling.
// TIFF hogel files are decoded by libtiff straight from their bytes; that decode is OpenImageIO's
// (an independent reader) pixel for pixel, through a rotated and mirrored profile, for 8- and
// 16-bit, RGB and grey files.
// A simplified run is judged against the real mesh: its preview's ground truth and printer floor
// are the unsimplified run's, pixel for pixel, while its print differs.
TEST(Preview, ASimplifiedRunIsJudgedAgainstTheFullMesh) {
  test::TempDir dir;
  WritePly(Icosphere({0.0f, 0.0f, 0.0f}, 1.0f, 5), dir.File("ball.ply"));  // 20 480 triangles
  auto text = [&](const std::string& out, const std::string& simplify) {
    return "[scene]\nmesh = \"" + dir.File("ball.ply") +
           "\"\nfit = { center_mm = [0.0, 0.0, -6.0], radius_mm = 5.0 }\n" + simplify +
           "[hologram]\nhogels = [8, 8]\nprinter = \"tiny\"\n[method]\nname = \"2pp\"\n"
           "window = [32, 24]\n[output]\ndir = \"" +
           dir.File(out) + "\"\n";
  };
  RunText(text("full", ""), dir.Path());
  const RunStats simplified =
      RunText(text("simple", "simplify = { target_error_mm = 0.5 }\n"), dir.Path());
  ASSERT_LT(simplified.triangles, 20480) << "the mesh was not simplified";
  for (const char* out : {"full", "simple"}) {
    PreviewOptions o;
    o.dir = dir.File(out);
    o.show_progress = false;
    RunPreview(o);
  }
  auto pixels = [&](const std::string& file) {
    int w = 0, h = 0;
    return ReadRgb8(dir.File(file), &w, &h);
  };
  EXPECT_EQ(pixels("full/preview.truth.png"), pixels("simple/preview.truth.png"));
  EXPECT_EQ(pixels("full/preview.floor.png"), pixels("simple/preview.floor.png"));
  EXPECT_NE(pixels("full/preview.png"), pixels("simple/preview.png"))
      << "the simplification changed nothing a view shows: the test shows nothing";
}

TEST(Preview, TiffFilesDecodeAsOpenImageIoReadsThem) {
  std::string tiny = test::ReadText(std::string(HOGEL_SOURCE_DIR) + "/printers/tiny.toml");
  auto set = [&](const std::string& key, const std::string& value) {
    const size_t at = tiny.find("\n" + key + " = ");  // at the start of a line
    ASSERT_NE(at, std::string::npos) << key;
    tiny.replace(at + 1, tiny.find('\n', at + 1) - at - 1, key + " = " + value);
  };
  set("format", "\"tiff\"");
  set("compression", "\"lzw\"");
  set("rotate_deg", "90");
  set("flip_x", "true");
  for (const char* variant : {"rgb8", "gray16"}) {
    SCOPED_TRACE(variant);
    test::TempDir dir;
    std::string profile = tiny;
    if (std::string(variant) == "gray16") {
      profile.replace(profile.find("pixel_format = \"rgb\""), 20, "pixel_format = \"gray\"");
      profile.replace(profile.find("bit_depth = 8"), 13, "bit_depth = 16");
    }
    test::WriteText(dir.File("tiff.toml"), profile);
    std::string job = SphereJob(dir.File("out"), "name = \"direct\"\n");
    job.replace(job.find("hogels = [32, 32]"), 17, "hogels = [3, 2]");
    job.replace(job.find("printer = \"tiny\""), 16, "printer = \"" + dir.File("tiff.toml") + "\"");
    RunText(job, dir.Path());
    PrintedHologram h = PrintedHologram::Open(dir.File("out"));
    const Window& w = h.CanonicalWindow();
    Orientation o;
    o.rotate_deg = 90;
    o.flip_x = true;
    const int levels = std::string(variant) == "gray16" ? 65535 : 255;
    for (int row = 0; row < 2; ++row)
      for (int col = 0; col < 3; ++col) {
        const ImageF ours = h.DecodeHogel({col, row});
        auto in = OIIO::ImageInput::open(h.FileOf({col, row}).first);
        ASSERT_TRUE(in);
        const OIIO::ImageSpec spec = in->spec();
        ASSERT_EQ(spec.width, w.height);  // rotated a quarter turn
        std::vector<uint16_t> codes(size_t(spec.width) * spec.height * spec.nchannels);
        ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT16, codes.data()));
        int lit = 0;
        for (int y = 0; y < spec.height; ++y)
          for (int x = 0; x < spec.width; ++x) {
            int c, r;
            FileToCanonical(o, w.width, w.height, x, y, &c, &r);
            for (int k = 0; k < 3; ++k) {
              const int ch = spec.nchannels >= 3 ? k : 0;
              const uint16_t code = codes[(size_t(y) * spec.width + x) * spec.nchannels + ch];
              // OIIO reads 8-bit codes scaled to 16 bits (x 257).
              const float want =
                  SrgbToLinear(float(levels == 255 ? code / 257 : code) / float(levels));
              ASSERT_EQ(ours.Pixel(c, r)[k], want) << x << "," << y;
              lit += want > 0.1f;
            }
          }
        EXPECT_GT(lit, 0);  // the sphere is in these files
      }
  }
}

// The preview pyramid on a run of the tiny printer (64 x 48: levels 1/4 and 1/16).
std::string DemoJob(const std::string& out, const std::string& output_keys = "") {
  return "[scene]\nbuiltin = \"demo\"\n[hologram]\nhogels = [6, 4]\nprinter = \"tiny\"\n"
         "[method]\nname = \"2pp\"\nwindow = [32, 24]\n[output]\ndir = \"" +
         out + "\"\n" + output_keys;
}

TEST(Pyramid, LevelsAreBoxMeansOfTheHogelImagesListedInTheManifest) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(DemoJob(out), dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  ASSERT_EQ(h.PyramidLevels(), (std::vector<int>{4, 16}));
  const nlohmann::json m = nlohmann::json::parse(test::ReadText(out + "/manifest.json"));
  ASSERT_EQ(m["pyramid"]["files"].size(), 2u * 6 * 4);
  for (const auto& e : m["pyramid"]["files"]) {
    const std::string bytes = test::ReadText(out + "/" + e["path"].get<std::string>());
    EXPECT_EQ(int64_t(bytes.size()), e["bytes"].get<int64_t>());
    EXPECT_EQ(HashHex(Hash64(bytes)), e["xxh3"].get<std::string>());
  }
  // Level 1/4 of hogel (2, 1): each pixel the mean of its 4 x 4 block of the hogel's image, to
  // within the 8-bit sRGB codes both are stored in (the level is reduced from the float image the
  // file was encoded from, this test from the file).
  const ImageF full = h.DecodeHogel({2, 1});
  DecodedHogel level;
  std::string why;
  ASSERT_TRUE(h.DecodePyramidInto({2, 1}, 4, &level, &why)) << why;
  ASSERT_EQ(level.CanonicalWidth(), 16);
  ASSERT_EQ(level.CanonicalHeight(), 12);
  int worst = 0;
  for (int r = 0; r < 12; ++r)
    for (int c = 0; c < 16; ++c) {
      float got[3], mean[3] = {0, 0, 0};
      level.Linear(c, r, got);
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
          for (int k = 0; k < 3; ++k) mean[k] += full.Pixel(c * 4 + x, r * 4 + y)[k] / 16;
      for (int k = 0; k < 3; ++k) {
        worst = std::max(worst, std::abs(int(std::lround(255 * LinearToSrgb(got[k]))) -
                                         int(std::lround(255 * LinearToSrgb(mean[k])))));
      }
    }
  EXPECT_LE(worst, 2);
  // Turned off: no pyramid files, no section.
  const std::string plain = dir.File("plain");
  RunText(DemoJob(plain, "preview_pyramid = false\n"), dir.Path());
  EXPECT_FALSE(fs::exists(plain + "/pyramid"));
  EXPECT_TRUE(PrintedHologram::Open(plain).PyramidLevels().empty());
}

TEST(Pyramid, ViewsFromALevelAgreeWithTheFilesAndAnAlteredLevelIsNotUsed) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(DemoJob(out), dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  const std::vector<glm::dvec3> eyes = {{0, 0, 100}, {30, -20, 100}};
  ViewOptions exact;
  exact.subsamples = 4;
  ViewOptions reduced = exact;
  reduced.pyramid_factor = 4;
  const std::vector<ImageF> a = SynthesizeViews(h, eyes, exact, nullptr);
  std::vector<std::string> fallbacks;
  const std::vector<ImageF> b = SynthesizeViews(h, eyes, reduced, nullptr, &fallbacks);
  EXPECT_TRUE(fallbacks.empty());
  for (size_t e = 0; e < eyes.size(); ++e) {
    const double psnr = SrgbPsnr(a[e], b[e]);
    EXPECT_GT(psnr, 20.0) << "eye " << e;  // a 4-pixel blur of the tiny printer's 31 mrad pixels
    EXPECT_LT(psnr, 99.0) << "eye " << e << ": the level was read";
  }
  // One level file altered in place (same size): that hogel is read from its file, and said so.
  const std::string victim = out + "/pyramid/4/0001/0002.tif";
  std::string bytes = test::ReadText(victim);
  bytes[bytes.size() / 2] ^= 0x5a;
  test::WriteText(victim, bytes);
  fallbacks.clear();
  const std::vector<ImageF> c = SynthesizeViews(h, eyes, reduced, nullptr, &fallbacks);
  ASSERT_EQ(fallbacks.size(), 1u);
  EXPECT_NE(fallbacks[0].find("0001/0002.tif"), std::string::npos) << fallbacks[0];
  EXPECT_NE(fallbacks[0].find("checksum"), std::string::npos) << fallbacks[0];
  for (size_t e = 0; e < eyes.size(); ++e)
    for (int y = 1 * 4; y < 2 * 4; ++y)
      for (int x = 2 * 4; x < 3 * 4; ++x)
        for (int k = 0; k < 3; ++k) {
          ASSERT_EQ(c[e].Pixel(x, y)[k], a[e].Pixel(x, y)[k]) << "hogel (2, 1) comes from its file";
        }
  // A missing level file likewise.
  fs::remove(victim);
  fallbacks.clear();
  SynthesizeViews(h, eyes, reduced, nullptr, &fallbacks);
  ASSERT_EQ(fallbacks.size(), 1u);
}

TEST(Pyramid, TheRuleReadsALevelOnlyWhereItsBlurStaysWithinAViewPixel) {
  test::TempDir dir;
  // The demo scene reaches 24 mm from the plate; the tiny printer's centre pixel is 31 mrad: even
  // the files blur more than pitch / 8 there, so no level is fine enough.
  const std::string deep = dir.File("deep");
  RunText(DemoJob(deep), dir.Path());
  std::string reason;
  EXPECT_EQ(PyramidFactorFor(PrintedHologram::Open(deep), 8, &reason), 1);
  EXPECT_NE(reason.find("no pyramid level is fine enough"), std::string::npos) << reason;
  // A sphere 0.8 mm from the plate at most: 4 x 31 mrad x 0.8 mm = 0.1 mm <= 1 mm / 8.
  const std::string flat = dir.File("flat");
  RunText(
      "[scene]\n[[scene.objects]]\ntype = \"sphere\"\ncenter_mm = [0.0, 0.0, -0.5]\n"
      "radius_mm = 0.3\n[hologram]\nhogels = [4, 4]\nprinter = \"tiny\"\n[method]\n"
      "name = \"direct\"\n[output]\ndir = \"" +
          flat + "\"\n",
      dir.Path());
  const PrintedHologram h = PrintedHologram::Open(flat);
  EXPECT_NEAR(h.SceneDepthMm(), 0.8, 1e-3);
  EXPECT_EQ(PyramidFactorFor(h, 8, &reason), 4) << reason;
  EXPECT_EQ(PyramidFactorFor(h, 1, &reason), 4) << "one pixel per hogel is held to pitch / 8 too";
  EXPECT_EQ(PyramidFactorFor(h, 64, &reason), 1) << reason;
}

TEST(Pyramid, SameLevelsOnAnyThreadCountAndAfterAResumeThatLostOne) {
  test::TempDir dir;
  auto run = [&](const std::string& out, int threads, bool resume) {
    return RunText(DemoJob(out), dir.Path(), threads, resume);
  };
  auto levels = [](const std::string& out) {
    return nlohmann::json::parse(test::ReadText(out + "/manifest.json"))["pyramid"]["files"].dump();
  };
  const RunStats one = run(dir.File("one"), 1, false);
  run(dir.File("two"), 2, false);
  EXPECT_EQ(one.pyramid_files, 48);
  EXPECT_GT(one.pyramid_bytes, 0);
  EXPECT_EQ(levels(dir.File("one")), levels(dir.File("two")));
  // A lost level file: the resume renders that hogel again, and only it.
  fs::remove(dir.File("two/pyramid/16/0002/0003.tif"));
  const RunStats resumed = run(dir.File("two"), 2, true);
  EXPECT_EQ(resumed.hogels, 1);
  EXPECT_EQ(resumed.hogels_resumed, 23);
  EXPECT_EQ(levels(dir.File("two")), levels(dir.File("one")));
}

TEST(PrinterFloor, IsThePrinterNotTheMethod) {
  test::TempDir dir;
  std::vector<std::vector<ImageF>> floors;
  ViewOptions vo;
  vo.subsamples = 4;
  const std::vector<glm::dvec3> eyes = {{0, 0, 200}, {100, 40, 200}};
  PrinterFloor last;
  for (const std::string& method : {std::string("name = \"2pp\"\nwindow = [16, 12]\n"),
                                    std::string("name = \"dpp\"\nlevel = 4\n")}) {
    const std::string out = dir.File(method.substr(8, 3));
    RunText(SphereJob(out, method), dir.Path());
    PrintedHologram h = PrintedHologram::Open(out);
    Job job = LoadJob(out + "/job.resolved.toml");
    RayScene scene(BuildScene(job));
    std::vector<ImageF> truth = GroundTruthViews(scene, h.Grid(), h.CanonicalWindow(), eyes, vo);
    last = ComputePrinterFloor(scene, h.Grid(), h.CanonicalWindow(), eyes, vo, truth,
                               h.QuantizationLevels());
    floors.push_back(last.views);
  }
  ASSERT_EQ(floors.size(), 2u);
  for (size_t e = 0; e < eyes.size(); ++e) EXPECT_EQ(floors[0][e].pixels, floors[1][e].pixels);
  EXPECT_TRUE(last.converged);
  EXPECT_LT(last.change_db, 0.1);
  const std::string out = dir.File("direct");
  RunText(
      SphereJob(out, "name = \"direct\"\nsupersample = " + std::to_string(last.supersample) + "\n"),
      dir.Path());
  std::vector<ImageF> direct = SynthesizeViews(PrintedHologram::Open(out), eyes, vo, nullptr);
  for (size_t e = 0; e < eyes.size(); ++e) {
    // Quantised like the files, the floor is the direct run's view: the same lines, averaged in
    // the same order, coded alike. (So a perfect floor cannot make the cost over it explode.)
    EXPECT_LE(CompareViews(direct[e], floors[0][e]).max_abs, 1e-5) << "eye " << e;
  }
}

TEST(Preview, BadHogelFilesAreNamedWithTheirHogel) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(SphereJob(out, "name = \"2pp\"\nwindow = [32, 24]\n"), dir.Path());
  auto expect_error = [&](const std::string& fragment, const std::string& index,
                          bool verify = true) {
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
    WriteViewPng(OutputDir::Open(fs::path(file).parent_path().string(), false),
                 fs::path(file).filename().string(), small, 1);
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
  with(
      [](nlohmann::json& m) {
        m["geometry"]["window"]["canonical_size_px"] = {640, 48};
      },
      "disagrees");
  with([](nlohmann::json& m) { m["geometry"]["orientation"]["rotate_deg_clockwise"] = 90; },
       "disagrees");
  with([](nlohmann::json& m) { m["geometry"]["orientation"]["rotate_deg_clockwise"] = 45; },
       "0, 90, 180 or 270");
  with([](nlohmann::json& m) { m["geometry"]["hogel_grid"] = {1e9, 8}; }, "hogel_grid[0]");
  with(
      [](nlohmann::json& m) {
        m["files"][0]["cols"] = {0, 2000000000};
        m["files"][0].erase("col");
      },
      "cols");
  test::WriteText(out + "/manifest.json", good.dump());
  fs::remove(out + "/manifest.json");
  expect_error("no manifest", "");
}

// `hogel preview --hogel 16,16 --scale 4 -o PNG` on a finished run; returns the scale.
int PreviewMiddleHogel(const std::string& out, const std::string& png) {
  PreviewOptions o;
  o.dir = out;
  o.hogel = HogelIndex{16, 16};
  o.scale = 4;
  o.output = png;
  RunPreview(o);
  return o.scale;
}

TEST(Preview, OneDppHogelWithItsPencilsAndItsKeptLightField) {
  test::TempDir dir;
  const std::string out = dir.File("dpp");
  RunText(SphereJob(out, "name = \"dpp\"\nlevel = 5\nkeep_lightfield = true\n"), dir.Path());
  PreviewMiddleHogel(out, dir.File("h.png"));
  for (const char* f : {"h.png", "h.pencils.png", "h.lightfield.png"}) {
    ASSERT_TRUE(fs::exists(dir.File(f))) << f;
  }
  int w, h, pw, ph, lw, lh;
  std::vector<uint8_t> image = ReadRgb8(dir.File("h.png"), &w, &h);
  std::vector<uint8_t> pencils = ReadRgb8(dir.File("h.pencils.png"), &pw, &ph);
  std::vector<uint8_t> kept = ReadRgb8(dir.File("h.lightfield.png"), &lw, &lh);
  EXPECT_EQ(pw, 64 * 8);  // boundaries are drawn at 8 pixels per hogel pixel at least
  EXPECT_EQ(ph, 48 * 8);
  // Boundaries are thin lines over the image, not a solid fill: a level-5 pencil is several
  // output pixels across.
  int64_t red = 0;
  for (size_t i = 0; i < pencils.size(); i += 3)
    red +=
        pencils[i] == 255 && pencils[i + 1] > 80 && pencils[i + 1] < 100;  // linear (1, 0.1, 0.1)
  EXPECT_GT(red, int64_t(pencils.size() / 3) / 20);
  EXPECT_LT(red, int64_t(pencils.size() / 3) / 2);
  // The kept samples through the constant kernel resemble the printed (linear) hogel.
  ASSERT_EQ(kept.size(), image.size());
  double se = 0;
  for (size_t i = 0; i < kept.size(); ++i) se += std::pow((kept[i] - image[i]) / 255.0, 2);
  EXPECT_GT(10 * std::log10(double(kept.size()) / se), 20.0);
}

// Adaptive DPP's kept leaves: `--hogel` also draws each pixel's leaf level. The finest leaves lie
// along the sphere's outline; the rest (plain disc, black background) stays at the coarse level.
TEST(Preview, OneAdaptiveDppHogelWithItsLeafLevels) {
  test::TempDir dir;
  const std::string out = dir.File("adaptive");
  RunText(
      SphereJob(out,
                "name = \"dpp\"\nadaptive = { max_level = 5, min_level = 3, tolerance = 0.05 }\n"
                "keep_lightfield = true\n"),
      dir.Path());
  const int scale = PreviewMiddleHogel(out, dir.File("h.png"));
  ASSERT_TRUE(fs::exists(dir.File("h.levels.png")));
  int w, h, lw, lh;
  const std::vector<uint8_t> image = ReadRgb8(dir.File("h.png"), &w, &h);
  const std::vector<uint8_t> levels = ReadRgb8(dir.File("h.levels.png"), &lw, &lh);
  ASSERT_EQ(lw, w);
  ASSERT_EQ(lh, h);
  int64_t finest = 0, coarse = 0, far_from_outline = 0;
  const int reach = 12 * scale;  // two level-3 spacings, in printer pixels, scaled
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = &levels[(size_t(y) * w + x) * 3];
      if (p[2] > p[0]) {
        ++coarse;
        continue;
      }
      ++finest;
      bool bright = false, dark = false;
      for (int dy = -reach; dy <= reach; ++dy)
        for (int dx = -reach; dx <= reach; ++dx) {
          const int u = std::clamp(x + dx, 0, w - 1), v = std::clamp(y + dy, 0, h - 1);
          const uint8_t g = image[(size_t(v) * w + u) * 3];
          bright |= g > 128;
          dark |= g < 128;
        }
      far_from_outline += !(bright && dark);
    }
  EXPECT_GT(finest, 0);
  EXPECT_GT(coarse, finest) << "most of the hogel stays coarse";
  EXPECT_EQ(far_from_outline, 0) << "finest leaves only near the outline";
}

TEST(Preview, PageWorksInHeadlessChromium) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(SphereJob(out, "name = \"2pp\"\nwindow = [32, 24]\n"), dir.Path());
  PrintedHologram h = PrintedHologram::Open(out);
  std::vector<glm::dvec3> eyes = {{-100, 50, 200},  {0, 50, 200},  {100, 50, 200},
                                  {-100, -50, 200}, {0, -50, 200}, {100, -50, 200}};
  std::vector<ImageF> views = SynthesizeViews(h, eyes, {}, nullptr);
  std::vector<SweepEntry> entries(eyes.size());
  for (size_t i = 0; i < eyes.size(); ++i) entries[i].eye = eyes[i];
  // Images are embedded from memory (no temporary files), the title is escaped.
  fs::create_directories(dir.File("tmp"));
  setenv("TMPDIR", dir.File("tmp").c_str(), 1);
  WriteSweepPage(OutputDir::Open(out, false), "index.html", views, entries, 3, 2, 8, "test <b>&");
  unsetenv("TMPDIR");
  EXPECT_TRUE(fs::is_empty(dir.File("tmp")));
  const std::string page = test::ReadText(out + "/index.html");
  EXPECT_NE(page.find("<title>test &lt;b&gt;&amp;</title>"), std::string::npos);
  EXPECT_EQ(page.find("<b>&"), std::string::npos);
  ASSERT_TRUE(fs::exists("/usr/bin/chromium")) << "scripts/deps.sh installs chromium";
  const std::string command =
      "timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic "
      "--no-first-run --disable-background-networking --disable-component-update --disable-sync "
      "--user-data-dir=" +
      dir.File("chrome") +
      " --window-size=800,600 --virtual-time-budget=3000 "
      "--dump-dom 'file://" +
      out + "/index.html#selftest' 2>/dev/null";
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
