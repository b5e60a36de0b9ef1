// Job files: every validation rule rejected with file, line and key; all problems at once; the
// resolved job reads back equal.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include <glm/geometric.hpp>

#include "common/error.h"
#include "jobs/job.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

const char* kJob = R"([scene]
background = [0.0, 0.0, 0.1]
[[scene.objects]]
type = "sphere"
center_mm = [0.0, 0.0, 5.0]
radius_mm = 1.0
color = [1.0, 0.5, 0.2]

[[lights]]
direction = [0.0, 1.0, 1.0]
intensity = 0.8

[hologram]
hogels = [8, 6]
printer = "tiny"

[method]
name = "2pp"
window = [32, 24]
filter = "bilinear"

[output]
dir = "out"
)";

int LineOf(const std::string& text, const std::string& needle) {
  size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return 1 + int(std::count(text.begin(), text.begin() + at, '\n'));
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

std::vector<Diagnostic> Rejections(const std::string& text) {
  try {
    ParseJob(text, "job.toml", "/tmp");
  } catch (const InputError& e) {
    return e.Items();
  }
  return {};
}

// Expects a rejection naming job.toml, the line holding `at` and the key.
void ExpectRejected(const std::string& text, const std::string& at, const std::string& key,
                    const std::string& fragment = "") {
  std::vector<Diagnostic> items = Rejections(text);
  ASSERT_FALSE(items.empty()) << "accepted: " << at;
  bool found = false;
  for (const Diagnostic& d : items) {
    if (d.file == "job.toml" && d.line == LineOf(text, at) &&
        d.message.find(key) != std::string::npos && d.message.find(fragment) != std::string::npos) {
      found = true;
    }
  }
  std::string all;
  for (const Diagnostic& d : items) all += d.Format() + "\n";
  EXPECT_TRUE(found) << "expected '" << key << "' at line " << LineOf(text, at) << ", got\n" << all;
}

TEST(Job, ParsesAndFillsDefaults) {
  Job job = ParseJob(kJob, "job.toml", "/data/jobs");
  EXPECT_EQ(job.hogels_x, 8);
  EXPECT_EQ(job.hogels_y, 6);
  EXPECT_EQ(job.printer.name, "tiny");
  EXPECT_EQ(job.method.window_x, 32);
  EXPECT_EQ(job.method.filter, Filter::kBilinear);
  EXPECT_EQ(job.output.dir, "/data/jobs/out");  // relative to the job file's folder
  EXPECT_EQ(job.output.format, job.printer.file_format);
  ASSERT_EQ(job.lights.size(), 1u);
  EXPECT_EQ(job.lights[0].direction, glm::dvec3(0.0, 1.0, 1.0));
  ASSERT_EQ(job.scene.objects.size(), 1u);
}

TEST(Job, DefaultLightsWhenNoneGiven) {
  std::string text =
      Replace(kJob, "[[lights]]\ndirection = [0.0, 1.0, 1.0]\nintensity = 0.8\n", "");
  Job job = ParseJob(text, "job.toml", "/tmp");
  EXPECT_EQ(job.lights.size(), 2u);
}

TEST(Job, ResolvedJobReadsBackEqual) {
  for (const std::string method : {"2pp", "direct"}) {
    std::string text =
        method == "direct"
            ? Replace(Replace(Replace(kJob, "name = \"2pp\"", "name = \"direct\"\nsupersample = 3"),
                              "window = [32, 24]\n", ""),
                      "filter = \"bilinear\"\n", "")
            : std::string(kJob);
    Job job = ParseJob(text, "job.toml", "/tmp/j");
    std::string resolved = JobToToml(job);
    Job again = ParseJob(resolved, "resolved.toml", "/elsewhere");
    EXPECT_EQ(again, job) << resolved;
    EXPECT_EQ(JobToToml(again), resolved);
    EXPECT_EQ(JobHash(again, {}), JobHash(job, {}));
  }
  // The demo job and a mesh job with placement too.
  Job demo = LoadJob(test::SourcePath("jobs/demo.toml"));
  EXPECT_EQ(ParseJob(JobToToml(demo), "r.toml", "/"), demo);
  std::string mesh =
      Replace(kJob,
              "[[scene.objects]]\ntype = \"sphere\"\ncenter_mm = [0.0, 0.0, 5.0]\nradius_mm = "
              "1.0\ncolor = [1.0, 0.5, 0.2]\n",
              "mesh = \"" HOGEL_TEST_MODELS
              "/PLY/Wuson.ply\"\nfit = { center_mm = [0.1, 0.2, -3.0], radius_mm = 7.5 }\n");
  Job mesh_job = ParseJob(mesh, "job.toml", "/tmp");
  EXPECT_EQ(mesh_job.scene.placement, Placement::kFit);
  EXPECT_EQ(ParseJob(JobToToml(mesh_job), "r.toml", "/"), mesh_job);
}

TEST(Job, HashDependsOnWhatIsRendered) {
  Job a = ParseJob(kJob, "job.toml", "/tmp");
  Job b = ParseJob(Replace(kJob, "radius_mm = 1.0", "radius_mm = 1.5"), "job.toml", "/tmp");
  Job c = ParseJob(kJob, "job.toml", "/other");  // only the output folder differs
  EXPECT_NE(JobHash(a, {}), JobHash(b, {}));
  EXPECT_EQ(JobHash(a, {}), JobHash(c, {}));
  // The orthogonal-planes budget only cuts the same lattice into other tiles: the same bytes.
  Job tiles = a;
  tiles.method.planes = Planes::kOrthogonal;
  Job fewer_tiles = tiles;
  fewer_tiles.method.memory_budget_mb = 4096;
  EXPECT_EQ(JobHash(tiles, {}), JobHash(fewer_tiles, {}));
  EXPECT_NE(JobHash(tiles, {}), JobHash(a, {}));
  // The preview pyramid is part of what a run writes; left on (the default) a job keeps its hash.
  Job no_pyramid = ParseJob(Replace(kJob, "[output]\n", "[output]\npreview_pyramid = false\n"),
                            "job.toml", "/tmp");
  EXPECT_FALSE(no_pyramid.output.preview_pyramid);
  EXPECT_TRUE(a.output.preview_pyramid);
  EXPECT_NE(JobHash(no_pyramid, {}), JobHash(a, {}));
  EXPECT_EQ(ParseJob(JobToToml(no_pyramid), "r.toml", "/"), no_pyramid);
  EXPECT_EQ(JobToToml(a).find("preview_pyramid"), std::string::npos);
  // A texture the mesh uses is part of what is rendered: its bytes, or its absence.
  test::TempDir dir;
  test::WriteText(dir.File("t.png"), "one");
  const std::vector<TextureSource> one{{"t.png", dir.File("t.png"), true}};
  const std::string with_one = JobHash(a, one);
  test::WriteText(dir.File("t.png"), "two");
  EXPECT_NE(JobHash(a, one), with_one);
  EXPECT_NE(JobHash(a, {{"t.png", dir.File("t.png"), false}}), JobHash(a, one));
  EXPECT_NE(JobHash(a, one), JobHash(a, {}));
}

TEST(Job, HashIsOfTheJobNotOfItsText) {
  // The same job written another way: comments, key order, spacing, inline tables, 8 as 8.0.
  Job a = ParseJob(kJob, "job.toml", "/tmp");
  std::string reformatted = "# the same job, laid out differently\n" +
                            Replace(Replace(kJob, "radius_mm = 1.0", "radius_mm   =   1.00"),
                                    "hogels = [8, 6]", "hogels = [ 8, 6 ]  # columns, rows");
  Job b = ParseJob(reformatted, "other.toml", "/tmp");
  EXPECT_EQ(JobHash(a, {}), JobHash(b, {}));
  // And the resolved job, written by another formatter, hashes the same as the job it came from.
  EXPECT_EQ(JobHash(ParseJob(JobToToml(a), "r.toml", "/x"), {}), JobHash(a, {}));
}

TEST(Job, ResolvedJobIsValidTomlWhateverTheStrings) {
  // A profile description with a newline, a quote and a backslash; a path with a quote.
  std::string text = kJob;
  Job job = ParseJob(text, "job.toml", "/tmp/a \"quoted\" folder");
  job.printer.description = "line one\nline \"two\" \\ three\ttab";
  const std::string resolved = JobToToml(job);
  Job again = ParseJob(resolved, "resolved.toml", "/");
  EXPECT_EQ(again.printer.description, job.printer.description);
  EXPECT_EQ(again.output.dir, job.output.dir);
  EXPECT_EQ(again, job);
  // Floats as the shortest text that reads back to the same double.
  job.scene.ambient = 0.1;
  job.scene.specular = 1.0 / 3.0;
  const std::string floats = JobToToml(job);
  EXPECT_NE(floats.find("ambient = 0.1\n"), std::string::npos) << floats;
  EXPECT_NE(floats.find("specular = 0.3333333333333333\n"), std::string::npos) << floats;
  EXPECT_EQ(ParseJob(floats, "r.toml", "/").scene.specular, 1.0 / 3.0);
}

TEST(Job, RejectsEachBadValue) {
  ExpectRejected(Replace(kJob, "hogels = [8, 6]", "hogels = [65, 6]"), "hogels", "hologram.hogels",
                 "at most [64, 64]");
  ExpectRejected(Replace(kJob, "hogels = [8, 6]", "hogels = [0, 6]"), "hogels", "hologram.hogels");
  ExpectRejected(Replace(kJob, "hogels = [8, 6]", "hogels = \"8x6\""), "hogels", "hologram.hogels");
  ExpectRejected(Replace(kJob, "window = [32, 24]", "window = [65, 24]"), "window", "method.window",
                 "may not exceed");
  ExpectRejected(Replace(kJob, "name = \"2pp\"", "name = \"ddp\""), "name = \"ddp\"", "method.name",
                 "\"direct\", \"2pp\", \"dpp\"");
  ExpectRejected(Replace(kJob, "filter = \"bilinear\"", "filter = \"gauss\""), "filter",
                 "method.filter", "lanczos3");
  ExpectRejected(Replace(kJob, "radius_mm = 1.0", "radius_mm = -1.0"), "radius_mm",
                 "scene.objects[0].radius_mm");
  ExpectRejected(Replace(kJob, "type = \"sphere\"", "type = \"cone\""), "type",
                 "scene.objects[0].type");
  ExpectRejected(Replace(kJob, "intensity = 0.8", "intensity = 0.8\nintensty = 1"), "intensty",
                 "lights[0].intensty", "unknown key");
  ExpectRejected(Replace(kJob, "direction = [0.0, 1.0, 1.0]", "direction = [0.0, 0.0, 0.0]"),
                 "direction", "lights[0].direction", "zero vector");
  ExpectRejected(Replace(kJob, "printer = \"tiny\"", "printer = \"nosuch\""), "printer",
                 "hologram.printer", "neither a profile file");
  ExpectRejected(Replace(kJob, "[output]", "[output]\nbit_depth = 12"), "bit_depth",
                 "output.bit_depth");
  ExpectRejected(Replace(kJob, "[output]", "[output]\ncompression = \"lzw\""), "compression",
                 "output.compression", "png files do not support");
  ExpectRejected(Replace(kJob, "[output]", "[output]\nformat = \"exr\"\nbit_depth = 8"),
                 "bit_depth = 8", "output.bit_depth", "16 for exr");
  ExpectRejected(Replace(kJob, "[scene]", "[scene]\nmesh = \"/no/such/mesh.obj\""),
                 "mesh =", "scene.mesh", "does not exist");
  ExpectRejected(Replace(kJob, "[scene]", "[scene]\nbuiltin = \"demo\""), "builtin",
                 "scene.builtin", "exactly one scene source");
  ExpectRejected(Replace(kJob, "[scene]",
                         "[scene]\ntransform = [1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]"),
                 "transform", "scene.transform", "invertible");
  ExpectRejected(Replace(kJob, "[scene]", "[scene]\nfit = { radius_mm = 0.0 }"), "fit",
                 "scene.fit.radius_mm");
  ExpectRejected(Replace(kJob, "[method]", "[method]\nsupersample = 0"), "supersample",
                 "method.supersample");
  ExpectRejected(Replace(kJob, "[output]", "[outptu]"), "[outptu]", "unknown key 'outptu'");
  ExpectRejected(Replace(kJob, "window = [32, 24]", "window = 32"), "window", "method.window",
                 "2 integers");
  ExpectRejected(Replace(kJob, "[scene]", "[scene]\nplacement = \"scaled\""), "placement",
                 "scene.placement", "\"none\", \"fit\", \"transform\"");
  ExpectRejected(Replace(kJob, "[scene]", "[scene]\nambient = -0.5"), "ambient", "scene.ambient");
  ExpectRejected(Replace(kJob, "background = [0.0, 0.0, 0.1]", "background = [0.0, 0.0]"),
                 "background", "scene.background", "3 numbers");
  ExpectRejected(Replace(kJob, "color = [1.0, 0.5, 0.2]", "color = [1.0, -0.5, 0.2]"), "color",
                 "scene.objects[0].color");
  ExpectRejected(Replace(kJob, "intensity = 0.8", "intensity = 0.8\ncolor = \"white\""),
                 "color = \"white\"", "lights[0].color");
  ExpectRejected(Replace(kJob, "[output]", "[output]\nformat = \"bmp\""), "format", "output.format",
                 "\"tiff\", \"png\", \"exr\"");
  ExpectRejected(Replace(kJob, "dir = \"out\"", "dir = 3"), "dir = 3", "output.dir", "a string");
  ExpectRejected(Replace(kJob, "[scene]", "[scene]\ntransform = [1, 0]"), "transform",
                 "scene.transform", "16 numbers");
  ExpectRejected(Replace(kJob, "[scene]", "[scene]\nfit = { center_mm = [0, 0, 0] }"), "fit",
                 "scene.fit.radius_mm", "is missing");
  ExpectRejected(Replace(kJob, "[scene]",
                         "[scene]\nfit = { radius_mm = 2.0 }\ntransform = [1, 0, 0, 0, 0, 1, 0, 0, "
                         "0, 0, 1, 0, 0, 0, 0, 1]"),
                 "transform", "scene.transform", "cannot be combined");
  ExpectRejected(Replace(kJob, "hogels = [8, 6]\n", ""), "[hologram]", "hologram.hogels",
                 "is missing");
  ExpectRejected(Replace(kJob, "printer = \"tiny\"\n", ""), "[hologram]", "hologram.printer",
                 "is missing");
  // toml++ notices the unclosed array where the next line starts.
  ExpectRejected(Replace(kJob, "hogels = [8, 6]", "hogels = [8, 6"), "printer = \"tiny\"",
                 "not valid TOML");
}

std::string DppJob(const std::string& method_keys) {
  std::string text = Replace(kJob, "name = \"2pp\"\nwindow = [32, 24]\nfilter = \"bilinear\"\n",
                             "name = \"dpp\"\n" + method_keys);
  return text;
}

TEST(Job, SimplifyKeys) {
  const std::string with =
      Replace(kJob, "background = [0.0, 0.0, 0.1]",
              "background = [0.0, 0.0, 0.1]\nsimplify = \"auto\"\nsimplify_detail = 2.0");
  const Job a = ParseJob(with, "job.toml", "/tmp");
  EXPECT_EQ(a.scene.simplify, SimplifyMode::kAuto);
  EXPECT_FALSE(a.scene.simplify_target_error_mm.has_value());
  EXPECT_EQ(a.scene.simplify_detail, 2.0);
  EXPECT_TRUE(a.scene.SimplifyRequested());
  EXPECT_EQ(ParseJob(JobToToml(a), "r.toml", "/"), a);
  const Job b =
      ParseJob(Replace(kJob, "background = [0.0, 0.0, 0.1]",
                       "background = [0.0, 0.0, 0.1]\nsimplify = { target_error_mm = 0.05 }"),
               "job.toml", "/tmp");
  EXPECT_EQ(*b.scene.simplify_target_error_mm, 0.05);
  EXPECT_EQ(ParseJob(JobToToml(b), "r.toml", "/"), b);
  // The default, written or not, keeps the hash of a job that never heard of it; the others
  // change it.
  const Job none = ParseJob(Replace(kJob, "background = [0.0, 0.0, 0.1]",
                                    "background = [0.0, 0.0, 0.1]\nsimplify = \"none\""),
                            "job.toml", "/tmp");
  const Job plain = ParseJob(kJob, "job.toml", "/tmp");
  EXPECT_FALSE(plain.scene.SimplifyRequested());
  EXPECT_EQ(JobHash(none, {}), JobHash(plain, {}));
  EXPECT_NE(JobHash(a, {}), JobHash(plain, {}));
  EXPECT_NE(JobHash(b, {}), JobHash(plain, {}));
  EXPECT_NE(JobHash(a, {}), JobHash(b, {}));
  ExpectRejected(Replace(kJob, "background = [0.0, 0.0, 0.1]",
                         "background = [0.0, 0.0, 0.1]\nsimplify = \"sometimes\""),
                 "simplify", "scene.simplify", "\"auto\"");
  ExpectRejected(
      Replace(kJob, "background = [0.0, 0.0, 0.1]", "background = [0.0, 0.0, 0.1]\nsimplify = { }"),
      "simplify", "target_error_mm", "is missing");
  ExpectRejected(Replace(kJob, "background = [0.0, 0.0, 0.1]",
                         "background = [0.0, 0.0, 0.1]\nsimplify = { target_error_mm = -1.0 }"),
                 "simplify", "target_error_mm");
  ExpectRejected(Replace(kJob, "background = [0.0, 0.0, 0.1]",
                         "background = [0.0, 0.0, 0.1]\nsimplify_detail = 0.0"),
                 "simplify_detail", "scene.simplify_detail");
}

TEST(Job, AdaptiveDppKeys) {
  Job job =
      ParseJob(DppJob("adaptive = { max_level = 7, tolerance = 0.02 }\n"), "job.toml", "/tmp");
  EXPECT_TRUE(job.method.adaptive.Enabled());
  EXPECT_EQ(job.method.adaptive.max_level, 7);
  EXPECT_EQ(job.method.adaptive.min_level, 5) << "two levels above the finest by default";
  EXPECT_EQ(job.method.adaptive.tolerance, 0.02);
  EXPECT_EQ(job.method.frequency, 128);
  EXPECT_EQ(ParseJob(JobToToml(job), "r.toml", "/"), job);
  Job coarse = ParseJob(DppJob("adaptive = { max_level = 7, min_level = 3, tolerance = 0.0 }\n"),
                        "job.toml", "/tmp");
  EXPECT_EQ(coarse.method.adaptive.min_level, 3);
  EXPECT_EQ(ParseJob(JobToToml(coarse), "r.toml", "/"), coarse);
  EXPECT_NE(JobHash(job, {}), JobHash(coarse, {}));
  // Uniform DPP at the same level is another job.
  EXPECT_NE(JobHash(job, {}), JobHash(ParseJob(DppJob("level = 7\n"), "job.toml", "/tmp"), {}));
  ExpectRejected(DppJob("adaptive = { tolerance = 0.1 }\n"), "adaptive", "max_level", "is missing");
  ExpectRejected(DppJob("adaptive = { max_level = 6 }\n"), "adaptive", "tolerance", "is missing");
  ExpectRejected(DppJob("adaptive = { max_level = 10, tolerance = 0.1 }\n"), "adaptive",
                 "max_level", "[1, 9]");
  ExpectRejected(DppJob("adaptive = { max_level = 6, min_level = 7, tolerance = 0.1 }\n"),
                 "adaptive", "min_level", "[0, 6]");
  ExpectRejected(DppJob("adaptive = { max_level = 6, tolerance = -0.1 }\n"), "adaptive",
                 "tolerance");
  ExpectRejected(DppJob("adaptive = { max_level = 6, tolerance = 0.1, levels = 2 }\n"), "adaptive",
                 "levels");
  ExpectRejected(DppJob("level = 5\nadaptive = { max_level = 6, tolerance = 0.1 }\n"), "level = 5",
                 "method.level", "cannot be combined with adaptive");
  ExpectRejected(DppJob("adaptive = { max_level = 6, tolerance = 0.1 }\nplanes = \"orthogonal\"\n"),
                 "adaptive", "method.adaptive", "per_hogel");
}

TEST(Job, DppKeys) {
  Job job = ParseJob(DppJob("level = 4\nselection = \"cone\"\ncone_half_angle_deg = 60.0\n"
                            "kernel = \"constant\"\nkeep_lightfield = true\nsupersample = 2\n"),
                     "job.toml", "/tmp");
  EXPECT_EQ(job.method.frequency, 16);
  EXPECT_EQ(job.method.selection, DppSelection::kCone);
  EXPECT_DOUBLE_EQ(job.method.cone_half_angle_deg, 60.0);
  EXPECT_TRUE(job.method.keep_lightfield);
  EXPECT_EQ(ParseJob(JobToToml(job), "r.toml", "/"), job);
  Job matched = ParseJob(DppJob("match_2pp = [32, 24]\n"), "job.toml", "/tmp");
  EXPECT_EQ(matched.method.frequency, -1);
  EXPECT_EQ(matched.method.match_2pp_x, 32);
  EXPECT_EQ(ParseJob(JobToToml(matched), "r.toml", "/"), matched);
  ExpectRejected(DppJob("level = 10\n"), "level", "method.level", "[0, 9]");
  // Any geodesic frequency; a power of two is written back as the seed's level (the same hash).
  Job odd = ParseJob(DppJob("frequency = 75\n"), "job.toml", "/tmp");
  EXPECT_EQ(odd.method.frequency, 75);
  EXPECT_EQ(ParseJob(JobToToml(odd), "r.toml", "/"), odd);
  Job pow2 = ParseJob(DppJob("frequency = 16\n"), "job.toml", "/tmp");
  EXPECT_EQ(pow2.method.frequency, 16);
  EXPECT_NE(JobToToml(pow2).find("level = 4"), std::string::npos) << JobToToml(pow2);
  ExpectRejected(DppJob("frequency = 0\n"), "frequency", "method.frequency", "[1, 512]");
  ExpectRejected(DppJob("frequency = 513\n"), "frequency", "method.frequency", "[1, 512]");
  ExpectRejected(DppJob("level = 3\nfrequency = 8\n"), "frequency", "method.frequency",
                 "cannot be combined");
  ExpectRejected(DppJob("frequency = 9\nmatch_2pp = [32, 24]\n"), "match_2pp", "method.match_2pp",
                 "cannot be combined");
  ExpectRejected(DppJob("level = 3\nmatch_2pp = [32, 24]\n"), "match_2pp", "method.match_2pp",
                 "cannot be combined");
  ExpectRejected(DppJob("cone_half_angle_deg = 50.0\n"), "cone_half_angle_deg",
                 "method.cone_half_angle_deg", "needs selection");
  ExpectRejected(DppJob("selection = \"cone\"\ncone_half_angle_deg = 180.0\n"),
                 "cone_half_angle_deg", "method.cone_half_angle_deg", "(0, 180)");
  ExpectRejected(DppJob("kernel = \"cubic\"\n"), "kernel", "method.kernel",
                 "\"constant\", \"linear\"");
  ExpectRejected(DppJob("selection = \"all\"\n"), "selection", "method.selection");
  ExpectRejected(DppJob("window = [32, 24]\n"), "window", "unknown key 'method.window'");
  ExpectRejected(DppJob("match_2pp = [16384, 16384]\n"), "match_2pp", "method.match_2pp",
                 "finer than frequency 512");
}

TEST(Job, OrthogonalPlanesKeys) {
  std::string text = Replace(kJob, "filter = \"bilinear\"\n",
                             "filter = \"bilinear\"\nplanes = \"orthogonal\"\northo_spacing = 1.5\n"
                             "ortho_reconstruction = \"nearest\"\nmemory_budget_mb = 64\n");
  Job job = ParseJob(text, "job.toml", "/tmp");
  EXPECT_EQ(job.method.planes, Planes::kOrthogonal);
  EXPECT_DOUBLE_EQ(job.method.ortho_spacing, 1.5);
  EXPECT_EQ(job.method.memory_budget_mb, 64);
  EXPECT_EQ(ParseJob(JobToToml(job), "r.toml", "/"), job);
  ExpectRejected(Replace(text, "planes = \"orthogonal\"", "planes = \"ortho\""), "planes",
                 "method.planes", "\"per_hogel\", \"orthogonal\"");
  ExpectRejected(Replace(text, "ortho_spacing = 1.5", "ortho_spacing = 0.0"), "ortho_spacing",
                 "method.ortho_spacing");
  ExpectRejected(Replace(text, "memory_budget_mb = 64", "memory_budget_mb = 0"), "memory_budget_mb",
                 "method.memory_budget_mb");
  ExpectRejected(
      Replace(text, "ortho_reconstruction = \"nearest\"", "ortho_reconstruction = \"cubic\""),
      "ortho_reconstruction", "method.ortho_reconstruction");
  ExpectRejected(Replace(text, "[method]", "[method]\nsupersample = 2"), "supersample",
                 "method.supersample", "not supported yet");
  // The ortho keys mean nothing with per-hogel planes.
  ExpectRejected(
      Replace(kJob, "filter = \"bilinear\"\n", "filter = \"bilinear\"\nmemory_budget_mb = 64\n"),
      "memory_budget_mb", "unknown key 'method.memory_budget_mb'");
}

TEST(Job, MissingTablesAreReported) {
  std::vector<Diagnostic> items = Rejections("[method]\nname = \"direct\"\n");
  std::string all;
  for (const Diagnostic& d : items) all += d.Format() + "\n";
  EXPECT_NE(all.find("'scene' is missing"), std::string::npos) << all;
  EXPECT_NE(all.find("'hologram' is missing"), std::string::npos) << all;
}

TEST(Job, PerRowPrinterNeedsTiff) {
  std::string text = Replace(kJob, "printer = \"tiny\"\n", "");
  text +=
      "format = \"png\"\n[printer]\nname = \"rows\"\nhogel_pitch_mm = 1.0\nmax_hogels = [16, 16]\n"
      "slm_resolution_px = [64, 48]\nfov_deg = [90.0, 70.0]\n"
      "files = { layout = \"per_row\", pattern = \"r{row}.{ext}\", format = \"tiff\", compression "
      "= \"lzw\" }\n";
  ExpectRejected(text, "format = \"png\"", "output.format", "multi-page TIFF");
}

TEST(Job, ReportsAllProblemsAtOnce) {
  std::string text = Replace(kJob, "radius_mm = 1.0", "radius_mm = -1.0");
  text = Replace(text, "filter = \"bilinear\"", "filter = 3");
  text = Replace(text, "[output]", "[output]\nbogus = true");
  EXPECT_EQ(Rejections(text).size(), 3u);
}

TEST(Job, PrinterProblemsNameThePrinterFile) {
  test::TempDir dir;
  test::WriteText(dir.File("bad.toml"),
                  "name = \"bad\"\nhogel_pitch_mm = -1.0\nmax_hogels = [10, 10]\n"
                  "slm_resolution_px = [8, 8]\nfov_deg = [90.0, 190.0]\n");
  std::string job =
      Replace(kJob, "printer = \"tiny\"", "printer = \"" + dir.File("bad.toml") + "\"");
  std::vector<Diagnostic> items = Rejections(job);
  ASSERT_EQ(items.size(), 2u);
  EXPECT_EQ(items[0].file, dir.File("bad.toml"));
  EXPECT_EQ(items[0].line, 2);
  EXPECT_EQ(items[1].line, 5);
}

TEST(Job, MissingJobFile) {
  EXPECT_THROW(LoadJob("/no/such/job.toml"), InputError);
}

// Every shipped job reads, and its resolved form reads back as the same job (the heavy job's mesh
// is made by a bench and may be missing: then exactly that is the message). name = "auto" jobs
// keep "auto" in their resolved form.
TEST(JobFile, EveryShippedJobReadsAndRoundTrips) {
  namespace fs = std::filesystem;
  int read = 0;
  for (const auto& entry : fs::directory_iterator(test::SourcePath("jobs"))) {
    if (entry.path().extension() != ".toml") continue;
    try {
      const Job job = LoadJob(entry.path().string());
      EXPECT_EQ(ParseJob(JobToToml(job), "r.toml", "/"), job) << entry.path();
      if (job.method.planner.enabled) {
        EXPECT_NE(JobToToml(job).find("name = \"auto\""), std::string::npos) << entry.path();
      }
      ++read;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("wuson-heavy.ply\", which does not exist"),
                std::string::npos)
          << e.what();
    }
  }
  EXPECT_GE(read, 10);
}

}  // namespace
}  // namespace hogel

namespace hogel {
namespace {

TEST(Job, JobsBuiltInCodeGetTheDefaultsOfAJobFile) {
  const Job read = ParseJob(
      "[scene]\nbuiltin = \"demo\"\n[hologram]\nhogels = [4, 3]\nprinter = \"tiny\"\n"
      "[output]\ndir = \"/tmp/built\"\n",
      "j.toml", "/tmp");
  Job built = JobFor(read.printer, "/tmp/built");
  built.scene = read.scene;
  built.hogels_x = 4;
  built.hogels_y = 3;
  EXPECT_EQ(built, read) << JobToToml(built) << "\n---\n" << JobToToml(read);
  EXPECT_TRUE(JobProblems(built).empty());
  // The checks a job file's reader makes, without a file: the job's and the printer's.
  built.method.name = MethodKind::kDpp;
  built.method.frequency = 1024;
  const std::vector<std::string> frequency = JobProblems(built);
  ASSERT_EQ(frequency.size(), 1u);
  EXPECT_EQ(frequency[0], "'method.frequency' is 1024; expected 1..512 (level 0..9)");
  PrinterProfile flat = read.printer;
  flat.hogel_pitch_mm = 0;
  const std::vector<std::string> pitch = JobProblems(JobFor(flat, "/tmp/built"));
  ASSERT_FALSE(pitch.empty());
  EXPECT_EQ(pitch[0].rfind("'printer.hogel_pitch_mm' is 0.0", 0), 0u) << pitch[0];
}

}  // namespace
}  // namespace hogel
