// output.depth: depth files read back equal the analytic sphere's line distances and are oriented
// like the colour files (a rotated, mirrored profile); 16-bit files decode with the manifest's
// scale; per-row printers get one multi-page depth TIFF per row; the same job gives the same files
// on 1 and 2 threads and after a resume that lost a depth file; what cannot work is refused.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <filesystem>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "formats/encode.h"
#include "formats/manifest.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "pipeline/window_tracer.h"
#include "tests/run_util.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

const glm::dvec3 kCentre(0.5, -0.3, -6.0);
constexpr double kRadius = 3.0;

std::string SphereJob(const std::string& printer, const std::string& out, const std::string& method,
                      const std::string& output_extra) {
  return "[scene]\nambient = 0.4\nbackground = [0.0, 0.0, 0.0]\n[[scene.objects]]\ntype = "
         "\"sphere\"\n"
         "center_mm = [0.5, -0.3, -6.0]\nradius_mm = 3.0\nspecular = 0.0\n"
         "[hologram]\nhogels = [3, 2]\nprinter = \"" +
         printer + "\"\n[method]\n" + method + "\n[output]\ndir = \"" + out + "\"\ndepth = true\n" +
         output_extra;
}

RunStats RunQuiet(const Job& job, int threads = 2, bool resume = false) {
  return test::RunQuietly(job, threads, resume);
}

nlohmann::json Manifest(const std::string& dir) {
  return nlohmann::json::parse(test::ReadText(dir + "/" + kManifestName));
}

struct Read {
  int width = 0, height = 0, channels = 0;
  std::string channel_name;
  std::vector<float> f;
  std::vector<uint16_t> u16;
  std::vector<uint8_t> u8;
};

Read ReadFile(const std::string& path, OIIO::TypeDesc type, int subimage = 0) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << path;
  Read r;
  if (!in) return r;
  EXPECT_TRUE(in->seek_subimage(subimage, 0));
  const OIIO::ImageSpec& spec = in->spec();
  r.width = spec.width;
  r.height = spec.height;
  r.channels = spec.nchannels;
  r.channel_name = spec.channelnames.empty() ? "" : spec.channelnames[0];
  const size_t n = size_t(r.width) * r.height * r.channels;
  if (type == OIIO::TypeDesc::FLOAT) {
    r.f.resize(n);
    EXPECT_TRUE(in->read_image(subimage, 0, 0, r.channels, type, r.f.data()));
  } else if (type == OIIO::TypeDesc::UINT16) {
    r.u16.resize(n);
    EXPECT_TRUE(in->read_image(subimage, 0, 0, r.channels, type, r.u16.data()));
  } else {
    r.u8.resize(n);
    EXPECT_TRUE(in->read_image(subimage, 0, 0, r.channels, type, r.u8.data()));
  }
  return r;
}

double SphereDepth(const glm::dvec3& p, const glm::dvec3& d) {
  const glm::dvec3 m = p - kCentre;
  const double b = glm::dot(m, d), disc = b * b - glm::dot(m, m) + kRadius * kRadius;
  return disc > 0 ? b - std::sqrt(disc) : std::numeric_limits<double>::infinity();
}

// Checks one hogel's depth values (read in file order, `decode` to mm) against the analytic
// sphere, and against its colour file: lit exactly where the depth is finite.
void ExpectHogelDepth(const Job& job, HogelIndex h, const std::vector<float>& depth_mm,
                      const std::vector<uint8_t>& colour, int file_w, int file_h,
                      double tolerance) {
  const PrinterProfile& p = job.printer;
  const Window w = PrinterWindow(p);
  const HogelGrid grid{job.hogels_x, job.hogels_y, p.hogel_pitch_mm};
  const glm::dvec3 centre = grid.Center(h.col, h.row);
  int hits = 0, grazing = 0;
  for (int y = 0; y < file_h; ++y) {
    for (int x = 0; x < file_w; ++x) {
      int c, r;
      FileToCanonical(p.orientation, w.width, w.height, x, y, &c, &r);
      const glm::dvec3 d = PencilDirection(w, c, r, 0, 0, 1);
      const double want = SphereDepth(centre, d);
      const float got = depth_mm[size_t(y) * file_w + x];
      const uint8_t* rgb = &colour[(size_t(y) * file_w + x) * 3];
      const bool lit = rgb[0] + rgb[1] + rgb[2] > 0;
      ASSERT_EQ(lit, std::isfinite(got)) << "file pixel " << x << "," << y;
      if (std::isinf(want) != std::isinf(got)) {
        // Only a line grazing the silhouette may go either way.
        ++grazing;
        ASSERT_LT(std::abs(glm::length(glm::cross(kCentre - centre, d)) - kRadius), 1e-3);
        continue;
      }
      if (std::isinf(want)) continue;
      ++hits;
      ASSERT_NEAR(got, want, tolerance) << "file pixel " << x << "," << y;
    }
  }
  EXPECT_GT(hits, 100);
  EXPECT_LT(grazing, 3);
}

TEST(DepthFiles, ExrDepthIsTheLineDistanceOrientedLikeTheColourFiles) {
  test::TempDir dir;
  std::string profile = test::ReadText(test::SourcePath("printers/tiny.toml"));
  profile.replace(profile.find("flip_x = false"), 14, "flip_x = true");
  profile.replace(profile.find("rotate_deg = 0"), 14, "rotate_deg = 90");
  test::WriteText(dir.File("turned.toml"), profile);
  const Job job = ParseJob(SphereJob("turned.toml", dir.File("out"), "name = \"direct\"", ""),
                           "job.toml", dir.Path());
  const RunStats stats = RunQuiet(job);
  EXPECT_EQ(stats.depth_files, 6);
  EXPECT_GT(stats.depth_bytes, 0);
  const nlohmann::json m = Manifest(dir.File("out"));
  ASSERT_TRUE(m.contains("depth"));
  EXPECT_EQ(m["depth"]["format"], "exr");
  EXPECT_EQ(m["depth"]["channel"], "Z");
  ASSERT_EQ(m["depth"]["files"].size(), 6u);
  EXPECT_EQ(m["files"].size(), 6u);
  for (const HogelIndex h : {HogelIndex{0, 0}, HogelIndex{2, 1}}) {
    const std::string name =
        std::string(h.row < 10 ? "0" : "") + std::to_string(h.row) + "/0" + std::to_string(h.col);
    const Read depth = ReadFile(dir.File("out/depth/" + name + ".exr"), OIIO::TypeDesc::FLOAT);
    const Read colour = ReadFile(dir.File("out/" + name + ".png"), OIIO::TypeDesc::UINT8);
    ASSERT_EQ(depth.channels, 1);
    EXPECT_EQ(depth.channel_name, "Z");
    // Rotated a quarter turn: the files are 48 x 64, like the colour files.
    ASSERT_EQ(depth.width, 48);
    ASSERT_EQ(depth.height, 64);
    ASSERT_EQ(colour.width, 48);
    ExpectHogelDepth(job, h, depth.f, colour.u8, 48, 64, 1e-3);
  }
  // The resolved job keeps the keys and reads back equal.
  EXPECT_EQ(LoadJob(dir.File("out/job.resolved.toml")), job);
}

TEST(DepthFiles, SixteenBitDepthDecodesWithTheManifestScale) {
  test::TempDir dir;
  const Job job =
      ParseJob(SphereJob("tiny", dir.File("out"), "name = \"direct\"", "depth_format = \"png\"\n"),
               "job.toml", dir.Path());
  RunQuiet(job);
  const nlohmann::json m = Manifest(dir.File("out"));
  const double scale = m["depth"]["scale_mm"].get<double>();
  EXPECT_EQ(m["depth"]["zero_code"].get<int>(), kDepthZeroCode);
  EXPECT_GT(scale, 0);
  EXPECT_LT(scale, 1e-3);  // depths within ~20 mm: a fine scale
  const Read depth = ReadFile(dir.File("out/depth/01/01.png"), OIIO::TypeDesc::UINT16);
  const Read colour = ReadFile(dir.File("out/01/01.png"), OIIO::TypeDesc::UINT8);
  ASSERT_EQ(depth.channels, 1);
  std::vector<float> mm;
  for (uint16_t code : depth.u16) mm.push_back(DepthFromCode(code, scale));
  ExpectHogelDepth(job, {1, 1}, mm, colour.u8, 64, 48, scale / 2 + 1e-4);
}

TEST(DepthFiles, PerRowPrintersGetOneMultiPageDepthTiffPerRow) {
  test::TempDir dir;
  const std::string rows =
      "\n[printer]\nname = \"rows\"\nhogel_pitch_mm = 1.0\nmax_hogels = [16, 16]\n"
      "slm_resolution_px = [40, 30]\nfov_deg = [90.0, 73.7397952917]\n"
      "files = { layout = \"per_row\", pattern = \"row_{row:02}.{ext}\", format = \"tiff\", "
      "compression = \"deflate\" }\n";
  std::string text =
      SphereJob("x", dir.File("out"), "name = \"2pp\"\nwindow = [20, 15]\nfilter = \"depth\"", "") +
      rows;
  text.replace(text.find("printer = \"x\"\n"), 14, "");
  const Job job = ParseJob(text, "job.toml", dir.Path());
  EXPECT_EQ(job.output.depth_format, FileFormat::kTiff);
  const RunStats stats = RunQuiet(job);
  EXPECT_EQ(stats.depth_files, 2);
  auto in = OIIO::ImageInput::open(dir.File("out/depth/row_01.tif"));
  ASSERT_TRUE(in);
  int pages = 0;
  while (in->seek_subimage(pages, 0)) ++pages;
  EXPECT_EQ(pages, 3);
  in.reset();
  const Read page = ReadFile(dir.File("out/depth/row_01.tif"), OIIO::TypeDesc::UINT16, 2);
  EXPECT_EQ(page.width, 40);
  EXPECT_EQ(page.channels, 1);
  // exr cannot hold a row's pages.
  std::string exr = text;
  exr.replace(exr.find("depth = true\n"), 13, "depth = true\ndepth_format = \"exr\"\n");
  try {
    ParseJob(exr, "job.toml", dir.Path());
    FAIL() << "per-row exr depth accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.depth_format"), std::string::npos) << e.what();
  }
}

std::vector<std::string> Checksums(const std::string& dir) {
  const nlohmann::json m = Manifest(dir);
  std::vector<std::string> out;
  for (const char* list : {"files"}) {
    for (const auto& f : m[list])
      out.push_back(f["path"].get<std::string>() + " " + f["xxh3"].get<std::string>());
  }
  for (const auto& f : m["depth"]["files"]) {
    out.push_back(f["path"].get<std::string>() + " " + f["xxh3"].get<std::string>());
  }
  return out;
}

TEST(DepthFiles, SameFilesOnAnyThreadCountAndAfterAResumeThatLostADepthFile) {
  test::TempDir dir;
  const std::string method = "name = \"2pp\"\nwindow = [16, 12]\nfilter = \"depth\"";
  const Job one = ParseJob(SphereJob("tiny", dir.File("one"), method, ""), "job.toml", dir.Path());
  const Job two = ParseJob(SphereJob("tiny", dir.File("two"), method, ""), "job.toml", dir.Path());
  const RunStats s1 = RunQuiet(one, 1);
  RunQuiet(two, 2);
  EXPECT_GT(s1.edge_pixels, 0);  // the filter did trace edges
  const std::vector<std::string> want = Checksums(dir.File("one"));
  ASSERT_EQ(want.size(), 12u);
  EXPECT_EQ(Checksums(dir.File("two")), want);
  // A lost depth file: the resume renders that hogel again, and only it.
  fs::remove(dir.File("two/depth/01/02.exr"));
  const RunStats resumed = RunQuiet(two, 2, /*resume=*/true);
  EXPECT_EQ(resumed.hogels, 1);
  EXPECT_EQ(resumed.hogels_resumed, 5);
  EXPECT_EQ(Checksums(dir.File("two")), want);
}

TEST(DepthFiles, PlanShowsTheDepthFilesAndTheEdgeTracing) {
  test::TempDir dir;
  const Job job = ParseJob(SphereJob("tiny", dir.File("out"),
                                     "name = \"2pp\"\nwindow = [16, 12]\nfilter = \"depth\"", ""),
                           "job.toml", dir.Path());
  const JobPlan plan = PlanJob(job, std::nullopt);
  EXPECT_EQ(plan.samples_per_hogel, 18 * 14) << "the window and its one-sample margin";
  EXPECT_EQ(plan.depth_bytes_uncompressed, 6 * 64 * 48 * 4);
  const std::string text = FormatPlan(job, plan);
  EXPECT_NE(text.find("\ndepth        6 files (exr, float Z)"), std::string::npos) << text;
  EXPECT_NE(text.find("\nedges        depth-corrected"), std::string::npos) << text;
  // The plan's count of the margin is the run's.
  EXPECT_EQ(RunQuiet(job).window_w, 18);
}

TEST(DepthFiles, WhatCannotWorkIsRefused) {
  test::TempDir dir;
  auto refused = [&](const std::string& text, const std::string& key) {
    try {
      ParseJob(text, "job.toml", dir.Path());
      ADD_FAILURE() << "accepted: " << key;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  const std::string ortho = "name = \"2pp\"\nwindow = [16, 12]\nplanes = \"orthogonal\"";
  refused(SphereJob("tiny", "out", ortho, ""), "output.depth");
  std::string filter = SphereJob("tiny", "out", ortho + "\nfilter = \"depth\"", "");
  filter.replace(filter.find("depth = true\n"), 13, "");
  refused(filter, "method.filter");
  std::string kernel = SphereJob(
      "tiny", "out", "name = \"dpp\"\nlevel = 3\nkernel = \"depth\"\nplanes = \"orthogonal\"", "");
  kernel.replace(kernel.find("depth = true\n"), 13, "");
  refused(kernel, "method.kernel");
  std::string kept = SphereJob(
      "tiny", "out", "name = \"dpp\"\nlevel = 3\nkernel = \"depth\"\nkeep_lightfield = true", "");
  refused(kept, "method.keep_lightfield");
  std::string lone = SphereJob("tiny", "out", "name = \"direct\"", "depth_format = \"exr\"\n");
  lone.replace(lone.find("depth = true\n"), 13, "");
  refused(lone, "depth_format");
  refused(SphereJob("tiny", "out", "name = \"direct\"", "depth_format = \"jpeg\"\n"),
          "depth_format");
}

}  // namespace
}  // namespace hogel
