// End to end: real jobs on real meshes from Debian's assimp-testmodels through the whole pipeline,
// files read back and checked against the manifest; thread-count independence; resume after an
// interruption; orientation at write time; and the CLI's handling of bad input.
#include <gtest/gtest.h>

#include <sys/mount.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <thread>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "formats/encode.h"
#include "formats/lightfield.h"
#include "formats/manifest.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/merge.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "jobs/shards.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string MeshJob(const std::string& mesh, const std::string& out,
                    const std::string& extra = "") {
  return "[scene]\nmesh = \"" + mesh +
         "\"\nfit = { center_mm = [0.0, 0.0, -1.0], radius_mm = 4.0 }\n"
         "background = [0.05, 0.05, 0.1]\n\n[hologram]\nhogels = [6, 5]\nprinter = \"tiny\"\n\n"
         "[method]\nname = \"2pp\"\nwindow = [32, 24]\nfilter = \"lanczos3\"\n\n[output]\ndir = "
         "\"" +
         out + "\"\n" + extra;
}

const std::string kDuck = std::string(HOGEL_TEST_MODELS) + "/Collada/duck.dae";

RunStats RunQuiet(const Job& job, int threads, bool resume = false, Progress* progress = nullptr) {
  RunOptions o;
  o.threads = threads;
  o.resume = resume;
  o.show_progress = false;
  o.log = false;
  Progress local;
  return RunJob(job, o, progress ? progress : &local);
}

nlohmann::json Manifest(const std::string& dir) {
  return nlohmann::json::parse(test::ReadText(dir + "/" + kManifestName));
}

// Every manifest entry's file exists with its size and checksum, reads back as an image of the
// printer's size, and nothing else but the manifest's files is in the folder.
void ExpectOutputMatchesManifest(const std::string& dir, int expected_files) {
  nlohmann::json m = Manifest(dir);
  ASSERT_EQ(int(m["files"].size()), expected_files);
  std::set<std::string> listed{kManifestName, kStatsName, "job.resolved.toml"};
  for (const auto& f : m["files"]) {
    std::string path = dir + "/" + f["path"].get<std::string>();
    listed.insert(f["path"].get<std::string>());
    ASSERT_TRUE(fs::exists(path)) << path;
    EXPECT_EQ(int64_t(fs::file_size(path)), f["bytes"].get<int64_t>());
    EXPECT_EQ(HashHex(HashFile(path)), f["xxh3"].get<std::string>());
    auto in = OIIO::ImageInput::open(path);
    ASSERT_TRUE(in) << path;
    EXPECT_EQ(in->spec().width, m["geometry"]["file_size_px"][0].get<int>());
    EXPECT_EQ(in->spec().height, m["geometry"]["file_size_px"][1].get<int>());
  }
  // The preview pyramid: derived files, each listed with its size and checksum.
  if (m.contains("pyramid")) {
    for (const auto& f : m["pyramid"]["files"]) {
      const std::string path = dir + "/" + f["path"].get<std::string>();
      listed.insert(f["path"].get<std::string>());
      ASSERT_TRUE(fs::exists(path)) << path;
      EXPECT_EQ(int64_t(fs::file_size(path)), f["bytes"].get<int64_t>());
      EXPECT_EQ(HashHex(HashFile(path)), f["xxh3"].get<std::string>());
    }
  }
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    // lightfield/ is listed in its own section; cache/ holds tables and shards/ the shards' own
    // records, not output.
    if (e.is_regular_file() && rel.rfind("lightfield/", 0) != 0 && rel.rfind("cache/", 0) != 0 &&
        rel.rfind("shards/", 0) != 0) {
      EXPECT_TRUE(listed.count(rel)) << e.path();
    }
  }
}

std::vector<std::string> Checksums(const std::string& dir) {
  std::vector<std::string> out;
  const nlohmann::json manifest = Manifest(dir);  // kept alive: the loop runs over a part of it
  for (const auto& f : manifest["files"])
    out.push_back(f["path"].get<std::string>() + " " + f["xxh3"].get<std::string>());
  return out;
}

TEST(EndToEnd, EveryLineMeetsAWallThatFillsTheView) {
  // stats.json lines_hit: a rect far wider than any view, just behind the plate, meets every
  // traced line (and none is culled).
  test::TempDir dir;
  const Job job = ParseJob(
      "[scene]\n[[scene.objects]]\ntype = \"rect\"\ncenter_mm = [0.0, 0.0, -1.0]\n"
      "size_mm = [4000.0, 4000.0]\n[hologram]\nhogels = [3, 2]\nprinter = \"tiny\"\n"
      "[method]\nname = \"2pp\"\nwindow = [16, 12]\n[output]\ndir = \"" +
          dir.File("out") + "\"\npreview_pyramid = false\n",
      "job.toml", dir.Path());
  const RunStats s = RunQuiet(job, 2);
  EXPECT_EQ(s.lines_culled, 0);
  EXPECT_EQ(s.samples_traced, 6 * 16 * 12);
  EXPECT_EQ(s.lines_hit, s.samples_traced);
  EXPECT_EQ(ReadStats(dir.File("out/stats.json")).lines_hit, s.lines_hit);
}

TEST(EndToEnd, TexturedMeshJobWritesWhatTheManifestSays) {
  test::TempDir dir;
  std::string out = dir.File("out");
  Job job = ParseJob(MeshJob(kDuck, out), "job.toml", dir.Path());
  RunStats s = RunQuiet(job, 2);
  EXPECT_EQ(s.hogels, 30);
  EXPECT_EQ(s.files, 30);
  EXPECT_EQ(s.samples_per_hogel, 32 * 24);
  EXPECT_EQ(s.samples_traced + s.lines_culled, 30 * 32 * 24);
  // The duck fills part of each view: some traced lines meet it, not all.
  EXPECT_GT(s.lines_hit, 0);
  EXPECT_LT(s.lines_hit, s.samples_traced);
  EXPECT_EQ(s.printer_pixels, 30 * 64 * 48);
  EXPECT_GT(s.triangles, 1000);
  ExpectOutputMatchesManifest(out, 30);
  RunStats back = ReadStats(out + "/" + kStatsName);
  EXPECT_EQ(back.samples_traced, s.samples_traced);
  EXPECT_EQ(back.job_hash, JobHashWithScene(job));
  // The resolved job next to the outputs reads back to the same job.
  EXPECT_EQ(LoadJob(out + "/job.resolved.toml"), job);
  // The duck is textured and yellow: the middle hogel is not just background.
  auto in = OIIO::ImageInput::open(out + "/02/03.png");
  ASSERT_TRUE(in);
  std::vector<uint8_t> px(64 * 48 * 3);
  in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data());
  int bright = 0;
  for (size_t i = 0; i < px.size(); i += 3) bright += px[i] > 100 && px[i + 1] > 80;
  EXPECT_GT(bright, 200);
}

TEST(EndToEnd, SameBytesForOneAndTwoThreads) {
  test::TempDir dir;
  for (const std::string& mesh : {kDuck, std::string(HOGEL_TEST_MODELS) + "/PLY/Wuson.ply"}) {
    Job one = ParseJob(MeshJob(mesh, dir.File("one"), "format = \"tiff\"\ncompression = \"lzw\"\n"),
                       "job.toml", dir.Path());
    Job two = ParseJob(MeshJob(mesh, dir.File("two"), "format = \"tiff\"\ncompression = \"lzw\"\n"),
                       "job.toml", dir.Path());
    RunQuiet(one, 1);
    RunQuiet(two, 2);
    EXPECT_EQ(Checksums(dir.File("one")), Checksums(dir.File("two"))) << mesh;
  }
}

TEST(EndToEnd, InterruptedJobResumesToIdenticalOutput) {
  test::TempDir dir;
  Job reference = ParseJob(MeshJob(kDuck, dir.File("ref")), "job.toml", dir.Path());
  RunQuiet(reference, 2);
  Job job = ParseJob(MeshJob(kDuck, dir.File("out")), "job.toml", dir.Path());
  Progress progress;
  progress.StopAfter(10);  // interrupted once 10 hogels are done
  EXPECT_THROW(RunQuiet(job, 2, false, &progress), RuntimeError);
  // Interrupted: complete files and a journal, but nothing that looks finished.
  EXPECT_FALSE(fs::exists(dir.File("out/manifest.json")));
  EXPECT_FALSE(fs::exists(dir.File("out/stats.json")));
  EXPECT_TRUE(fs::exists(dir.File("out/manifest.journal")));
  // Damage one finished file: resume must notice and render it again.
  std::vector<ManifestEntry> done;  // the printer files (the journal lists the pyramid's too)
  for (const ManifestEntry& e : ParseJournal(test::ReadText(dir.File("out/manifest.journal")),
                                             "journal", JobHashWithScene(job), GridBounds{6, 5})) {
    if (e.kind == FileKind::kHogelImage) done.push_back(e);
  }
  ASSERT_GE(done.size(), 10u);
  ASSERT_LT(done.size(), 30u);
  test::WriteText(dir.File("out/" + done[0].path), "garbage");
  RunStats s = RunQuiet(job, 1, /*resume=*/true);
  EXPECT_EQ(s.hogels_resumed, int64_t(done.size()) - 1);
  EXPECT_EQ(s.hogels + s.hogels_resumed, 30);
  EXPECT_EQ(Checksums(dir.File("out")), Checksums(dir.File("ref")));
  ExpectOutputMatchesManifest(dir.File("out"), 30);
  // Resuming a finished job renders nothing; resuming into another job's folder is refused.
  EXPECT_EQ(RunQuiet(job, 2, true).hogels, 0);
  Job other = ParseJob(MeshJob(kDuck, dir.File("out"), "bit_depth = 16\n"), "job.toml", dir.Path());
  EXPECT_THROW(RunQuiet(other, 2, true), RuntimeError);
}

TEST(EndToEnd, ProfileFlipWritesTheFlippedImage) {
  test::TempDir dir;
  std::string tiny = test::ReadText(test::SourcePath("printers/tiny.toml"));
  std::string flipped = tiny;
  flipped.replace(flipped.find("flip_x = false"), 14, "flip_x = true");
  test::WriteText(dir.File("flipped.toml"), flipped);
  std::string base = MeshJob(kDuck, "plain");
  std::string flip_job = base;
  flip_job.replace(flip_job.find("\"tiny\""), 6, "\"flipped.toml\"");
  flip_job.replace(flip_job.find("\"plain\""), 7, "\"flip\"");
  RunQuiet(ParseJob(base, "a.toml", dir.Path()), 2);
  RunQuiet(ParseJob(flip_job, "b.toml", dir.Path()), 2);
  auto read = [](const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    std::vector<uint8_t> px(64 * 48 * 3);
    in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, px.data());
    return px;
  };
  std::vector<uint8_t> a = read(dir.File("plain/02/03.png")), b = read(dir.File("flip/02/03.png"));
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 64; ++x)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(b[(y * 64 + x) * 3 + k], a[(y * 64 + 63 - x) * 3 + k]) << x << "," << y;
}

TEST(EndToEnd, PerRowLayoutAndSubRectangle) {
  test::TempDir dir;
  std::string job = MeshJob(kDuck, "out") +
                    "\n[printer]\nname = \"rows\"\nhogel_pitch_mm = 1.0\nmax_hogels = [16, 16]\n"
                    "slm_resolution_px = [40, 30]\nfov_deg = [90.0, 73.7397952917]\n"
                    "files = { layout = \"per_row\", pattern = \"row_{row:02}.{ext}\", "
                    "format = \"tiff\", compression = \"deflate\" }\n";
  job.replace(job.find("printer = \"tiny\"\n"), 17, "");
  job.replace(job.find("window = [32, 24]"), 17, "window = [20, 15]");
  Job parsed = ParseJob(job, "job.toml", dir.Path());
  RunOptions o;
  o.hogels = HogelRect{1, 1, 4, 3};
  o.show_progress = o.log = false;
  Progress progress;
  RunStats s = RunJob(parsed, o, &progress);
  EXPECT_EQ(s.hogels, 6);
  EXPECT_EQ(s.files, 2);
  // A rectangle is a shard: its manifest comes from `hogel merge` (partial: --allow-missing).
  EXPECT_FALSE(fs::exists(dir.File("out/manifest.json")));
  EXPECT_THROW(MergeShards(dir.File("out"), false), RuntimeError);
  EXPECT_EQ(MergeShards(dir.File("out"), true).hogels, 6);
  ExpectOutputMatchesManifest(dir.File("out"), 2);
  auto in = OIIO::ImageInput::open(dir.File("out/row_01.tif"));
  ASSERT_TRUE(in);
  int pages = 0;
  while (in->seek_subimage(pages, 0)) ++pages;
  EXPECT_EQ(pages, 3);
  o.hogels = HogelRect{0, 0, 7, 1};
  EXPECT_THROW(RunJob(parsed, o, &progress), InputError);
}

TEST(EndToEnd, FreshRunReplacesThePreviousRunsFiles) {
  test::TempDir dir;
  std::string out = dir.File("out");
  RunQuiet(ParseJob(MeshJob(kDuck, out), "job.toml", dir.Path()), 2);
  test::WriteText(out + "/notes.txt", "the user's own file");
  test::WriteText(out + "/00/00.png.partial", "a torn temporary file");
  // A smaller job into the same folder: the old hogel files must not look like part of it.
  std::string smaller = MeshJob(kDuck, out);
  smaller.replace(smaller.find("hogels = [6, 5]"), 15, "hogels = [2, 2]");
  RunQuiet(ParseJob(smaller, "job.toml", dir.Path()), 2);
  EXPECT_FALSE(fs::exists(out + "/04/05.png"));
  EXPECT_FALSE(fs::exists(out + "/00/00.png.partial"));
  EXPECT_TRUE(fs::exists(out + "/notes.txt"));
  fs::remove(out + "/notes.txt");
  ExpectOutputMatchesManifest(out, 4);
}

std::string DppJob(const std::string& out, const std::string& method_keys) {
  std::string job = MeshJob(kDuck, out);
  const std::string two_plane = "name = \"2pp\"\nwindow = [32, 24]\nfilter = \"lanczos3\"\n";
  job.replace(job.find(two_plane), two_plane.size(), "name = \"dpp\"\n" + method_keys);
  return job;
}

// The kept samples of hogel (3, 2), gathered again through a table built from the kept direction
// table's frequency, give exactly the printed hogel.
void ExpectKeptSamplesGiveThePrintedHogel(const std::string& out, const Job& job, const RunStats& s,
                                          uint32_t sample_file_version) {
  uint64_t checksum = 0;
  DirectionTable directions = ReadDirectionTable(out + "/lightfield/directions.hdt", &checksum);
  EXPECT_EQ(directions.frequency, s.dpp_frequency);
  ASSERT_EQ(int64_t(directions.triangles.size()), s.directions);
  const std::string bytes = test::ReadText(out + "/lightfield/0002/0003.hls");
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 8, 4);
  EXPECT_EQ(version, sample_file_version);
  HogelSamples samples = ReadHogelSamples(out + "/lightfield/0002/0003.hls");
  EXPECT_EQ(samples.table_checksum, checksum);
  EXPECT_EQ(samples.col, 3);
  const Window tiny = Window::FromFov(90.0, job.printer.fov_y_deg, 64, 48);
  DppTable table = BuildDppTable(DirectionSet::AtFrequency(directions.frequency), tiny,
                                 DppKernel::kLinear, DppSelection::kWindow, 0);
  ASSERT_EQ(table.triangles, directions.triangles);
  std::vector<float> pixels(64 * 48 * 3), scratch;
  const std::vector<float> values = samples.PerDirection(directions);
  ASSERT_EQ(int64_t(values.size()), 3 * s.directions);
  table.Gather(values.data(), &scratch, pixels.data(), 64 * 48);
  ImageF image(64, 48, 3);
  image.pixels = pixels;
  EncodedImage encoded = Encode(image, EncodeSpec{});
  auto in = OIIO::ImageInput::open(out + "/02/03.png");
  ASSERT_TRUE(in);
  std::vector<uint8_t> printed(64 * 48 * 3);
  in->read_image(0, 0, 0, 3, OIIO::TypeDesc::UINT8, printed.data());
  EXPECT_EQ(printed, encoded.bytes);
}

TEST(EndToEnd, DppKeepsALightFieldThatResamplesWithoutRendering) {
  test::TempDir dir;
  std::string out = dir.File("out");
  Job job =
      ParseJob(DppJob(out, "match_2pp = [32, 24]\nkernel = \"linear\"\nkeep_lightfield = true\n"),
               "job.toml", dir.Path());
  RunStats s = RunQuiet(job, 2);
  EXPECT_EQ(s.method, MethodKind::kDpp);
  EXPECT_GE(s.dpp_frequency, 8);
  EXPECT_EQ(s.directions, s.directions_inside_window + s.directions_margin);
  EXPECT_EQ(s.samples_per_hogel, s.directions);
  EXPECT_EQ(s.samples_traced + s.lines_culled, 30 * s.directions);
  EXPECT_GT(s.lightfield_bytes, 30 * s.directions * 12);
  ExpectOutputMatchesManifest(out, 30);
  EXPECT_EQ(Manifest(out)["lightfield"]["directions"], "lightfield/directions.hdt");
  ExpectKeptSamplesGiveThePrintedHogel(out, job, s, kSampleFileVersion);
}

// Adaptive DPP keeps each hogel's mixed-level leaves (sample files version 2); they give the
// printed hogel exactly, and the stats describe the refinement.
TEST(EndToEnd, AdaptiveDppKeepsMixedLevelLeaves) {
  test::TempDir dir;
  std::string out = dir.File("out");
  Job job = ParseJob(DppJob(out,
                            "adaptive = { max_level = 5, min_level = 3, tolerance = 0.03 }\n"
                            "kernel = \"linear\"\nkeep_lightfield = true\n"),
                     "job.toml", dir.Path());
  RunStats s = RunQuiet(job, 2);
  EXPECT_EQ(s.dpp_frequency, 32);
  EXPECT_EQ(s.dpp_level, 5);
  ASSERT_EQ(s.adaptive_samples_by_level.size(), 6u);
  EXPECT_EQ(s.adaptive_samples_by_level[2], 0);
  EXPECT_GT(s.adaptive_samples_by_level[3], 0);
  EXPECT_GT(s.adaptive_samples_by_level[5], 0)
      << "the duck's silhouette refines to the finest level";
  const int64_t traced = std::accumulate(s.adaptive_samples_by_level.begin(),
                                         s.adaptive_samples_by_level.end(), int64_t(0));
  EXPECT_EQ(traced, s.samples_traced + s.lines_culled);
  EXPECT_LT(traced, 30 * s.directions) << "fewer samples than uniform level 5";
  EXPECT_LE(s.adaptive_samples_min, s.adaptive_samples_max);
  EXPECT_LE(s.adaptive_samples_min * 30, traced);
  EXPECT_GE(s.adaptive_samples_max * 30, traced);
  EXPECT_GT(s.adaptive_leaves, 0);
  EXPECT_LE(s.adaptive_leaves, 30 * s.directions);
  ExpectOutputMatchesManifest(out, 30);
  ExpectKeptSamplesGiveThePrintedHogel(out, job, s, kLeafSampleFileVersion);
}

TEST(EndToEnd, DppIsDeterministicAndResumes) {
  test::TempDir dir;
  const std::string keys =
      "level = 4\nselection = \"cone\"\nkernel = \"constant\"\nsupersample = 2\n";
  Job one = ParseJob(DppJob(dir.File("one"), keys), "job.toml", dir.Path());
  Job two = ParseJob(DppJob(dir.File("two"), keys), "job.toml", dir.Path());
  RunStats s = RunQuiet(one, 1);
  EXPECT_EQ(s.samples_per_hogel, 4 * s.directions);
  EXPECT_GT(s.cone_half_angle_deg, 45.0);
  Progress progress;
  progress.StopAfter(8);
  EXPECT_THROW(RunQuiet(two, 2, false, &progress), RuntimeError);
  RunQuiet(two, 2, /*resume=*/true);
  EXPECT_EQ(Checksums(dir.File("one")), Checksums(dir.File("two")));
}

// The DPP table kept in the output folder's cache/: a second run reads it, and a corrupt,
// truncated or foreign file is never used — rebuilt with a warning — and none of it changes a byte
// of the output.
TEST(EndToEnd, DppTableCacheIsUsedOnlyWhenItIsThisConfigurations) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string keys = "match_2pp = [32, 24]\nkernel = \"linear\"\n";
  const Job job = ParseJob(DppJob(out, keys), "job.toml", dir.Path());
  auto cache_files = [&](const std::string& folder) {
    std::vector<std::string> files;
    if (!fs::exists(folder + "/cache")) return files;
    for (const auto& e : fs::directory_iterator(folder + "/cache"))
      files.push_back(e.path().string());
    return files;
  };
  auto has_warning = [](const RunStats& s, const std::string& fragment) {
    for (const std::string& w : s.warnings) {
      if (w.find(fragment) != std::string::npos && w.find("cache/dpp-") != std::string::npos)
        return true;
    }
    return false;
  };

  const RunStats first = RunQuiet(job, 2);
  EXPECT_EQ(first.table_source, TableSource::kBuilt);
  ASSERT_EQ(cache_files(out).size(), 1u);
  const std::string cached = cache_files(out)[0];
  const std::vector<std::string> expected = Checksums(out);
  const std::string manifest = test::ReadText(out + "/" + kManifestName);
  ExpectOutputMatchesManifest(out, 30);
  EXPECT_EQ(manifest.find("cache"), std::string::npos) << "the cache is not output";

  // Hit: a fresh run of the same job, and a resumed one.
  const RunStats second = RunQuiet(job, 1);
  EXPECT_EQ(second.table_source, TableSource::kCache);
  EXPECT_TRUE(second.warnings.empty());
  EXPECT_EQ(Checksums(out), expected);
  EXPECT_EQ(test::ReadText(out + "/" + kManifestName), manifest);
  Progress progress;
  progress.StopAfter(5);
  EXPECT_THROW(RunQuiet(job, 2, false, &progress), RuntimeError);
  EXPECT_EQ(RunQuiet(job, 2, /*resume=*/true).table_source, TableSource::kCache);
  EXPECT_EQ(Checksums(out), expected);

  // Corrupt: one flipped byte in the middle of the table.
  std::string bytes = test::ReadText(cached);
  bytes[bytes.size() / 2] ^= 0x10;
  test::WriteText(cached, bytes);
  const RunStats corrupt = RunQuiet(job, 2);
  EXPECT_EQ(corrupt.table_source, TableSource::kBuilt);
  EXPECT_TRUE(has_warning(corrupt, "checksum mismatch"))
      << ::testing::PrintToString(corrupt.warnings);
  EXPECT_EQ(Checksums(out), expected);
  EXPECT_EQ(test::ReadText(out + "/" + kManifestName), manifest)
      << "the warning is not in the manifest";
  EXPECT_EQ(RunQuiet(job, 2).table_source, TableSource::kCache)
      << "the rebuilt table replaced the corrupt file";

  // Truncated (a torn write).
  fs::resize_file(cached, fs::file_size(cached) - 1000);
  const RunStats torn = RunQuiet(job, 2);
  EXPECT_EQ(torn.table_source, TableSource::kBuilt);
  EXPECT_TRUE(has_warning(torn, "size mismatch")) << ::testing::PrintToString(torn.warnings);
  EXPECT_EQ(Checksums(out), expected);

  // Stale: another configuration's table (the constant kernel's) at this configuration's name.
  const std::string other = dir.File("other");
  RunQuiet(ParseJob(DppJob(other, "match_2pp = [32, 24]\nkernel = \"constant\"\n"), "job.toml",
                    dir.Path()),
           2);
  ASSERT_EQ(cache_files(other).size(), 1u);
  EXPECT_NE(fs::path(cache_files(other)[0]).filename(), fs::path(cached).filename());
  fs::copy_file(cache_files(other)[0], cached, fs::copy_options::overwrite_existing);
  const RunStats stale = RunQuiet(job, 2);
  EXPECT_EQ(stale.table_source, TableSource::kBuilt);
  EXPECT_TRUE(has_warning(stale, "kept for another configuration"))
      << ::testing::PrintToString(stale.warnings);
  EXPECT_EQ(Checksums(out), expected);
  EXPECT_EQ(cache_files(out).size(), 1u);

  // Not a file of ours: a link at the cache folder is refused like the other folders hogel owns.
  fs::remove_all(out + "/cache");
  fs::create_directory_symlink(other + "/cache", out + "/cache");
  EXPECT_THROW(RunQuiet(job, 2), RuntimeError);
  EXPECT_EQ(cache_files(other).size(), 1u);
}

// ---- the CLI ----------------------------------------------------------------------------------

void ExpectCliError(const std::string& args, int code, const std::string& fragment,
                    const std::string& out_dir = "") {
  test::CommandResult r = test::RunHogel(args);
  EXPECT_EQ(r.exit_code, code) << r.output;
  EXPECT_NE(r.output.find(fragment), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "one message: " << r.output;
  if (!out_dir.empty()) {
    EXPECT_FALSE(fs::exists(out_dir + "/" + kManifestName));
    EXPECT_FALSE(fs::exists(out_dir + "/" + kStatsName));
  }
}

TEST(Cli, BadInputGivesOneClearMessage) {
  test::TempDir dir;
  auto job_file = [&](const std::string& name, const std::string& text) {
    test::WriteText(dir.File(name), text);
    return dir.File(name);
  };
  std::string out = dir.File("out");
  // A corrupt mesh: an OBJ that is not one.
  test::WriteText(dir.File("corrupt.obj"), "v 1 2\nf 1 2 x\n\x01\x02 garbage\n");
  ExpectCliError("run --quiet " + job_file("corrupt.toml", MeshJob(dir.File("corrupt.obj"), out)),
                 2, "corrupt.obj", out);
  // An empty scene: a mesh file with points only.
  test::WriteText(dir.File("points.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1\np 2\n");
  ExpectCliError("run --quiet " + job_file("points.toml", MeshJob(dir.File("points.obj"), out)), 2,
                 "no triangles", out);
  // NaN vertices.
  test::WriteText(dir.File("nan.obj"), "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectCliError("run --quiet " + job_file("nan.toml", MeshJob(dir.File("nan.obj"), out)), 2,
                 "not finite", out);
  // A missing mesh is caught when the job is read, with its line.
  ExpectCliError("check " + job_file("missing.toml", MeshJob(dir.File("nope.glb"), out)), 2,
                 "missing.toml:2:");
  // A grid beyond the printer's maximum.
  std::string big = MeshJob(kDuck, out);
  big.replace(big.find("hogels = [6, 5]"), 15, "hogels = [65, 5]");
  ExpectCliError("plan " + job_file("big.toml", big), 2, "at most [64, 64]");
  // A printer profile with fov >= 180 and pitch <= 0: both reported, with the profile's lines.
  std::string tiny = test::ReadText(test::SourcePath("printers/tiny.toml"));
  tiny.replace(tiny.find("hogel_pitch_mm = 1.0"), 20, "hogel_pitch_mm = 0.0");
  tiny.replace(tiny.find("fov_deg = [90.0"), 15, "fov_deg = [180.0");
  test::WriteText(dir.File("badprinter.toml"), tiny);
  std::string job = MeshJob(kDuck, out);
  job.replace(job.find("\"tiny\""), 6, "\"badprinter.toml\"");
  test::CommandResult r = test::RunHogel("check " + job_file("bp.toml", job));
  EXPECT_EQ(r.exit_code, 2);
  auto line_of = [&](const std::string& needle) {
    size_t at = tiny.find(needle);
    return std::to_string(1 + std::count(tiny.begin(), tiny.begin() + at, '\n'));
  };
  EXPECT_NE(r.output.find("badprinter.toml:" + line_of("hogel_pitch_mm") + ":"), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("badprinter.toml:" + line_of("fov_deg") + ":"), std::string::npos)
      << r.output;
  // An unwritable output folder (a path below a regular file).
  test::WriteText(dir.File("file"), "x");
  ExpectCliError("run --quiet " + job_file("unwritable.toml", MeshJob(kDuck, dir.File("file/out"))),
                 1, "cannot create the output folder");
  // A bad --hogels rectangle.
  ExpectCliError("run --quiet --hogels 0,0,9,9 " + job_file("ok.toml", MeshJob(kDuck, out)), 2,
                 "--hogels");
  ExpectCliError("run --quiet " + dir.File("no-such-job.toml"), 2, "no-such-job.toml");
}

TEST(Cli, JobTooBigForMemoryIsRefusedUpFront) {
  test::TempDir dir;
  // Per-row files of 2000 hogels of 16384 x 16384 RGB: a row alone is 1.6 TB.
  std::string job =
      MeshJob(kDuck, dir.File("out")) +
      "\n[printer]\nname = \"huge\"\nhogel_pitch_mm = 0.1\nmax_hogels = [2000, 10]\n"
      "slm_resolution_px = [16384, 16384]\nfov_deg = [90.0, 90.0]\n"
      "files = { layout = \"per_row\", pattern = \"r{row}.{ext}\", format = \"tiff\", "
      "compression = \"lzw\" }\n";
  job.replace(job.find("printer = \"tiny\"\n"), 17, "");
  job.replace(job.find("hogels = [6, 5]"), 15, "hogels = [2000, 1]");
  job.replace(job.find("[output]\n"), 9, "[output]\nformat = \"tiff\"\n");
  test::WriteText(dir.File("huge.toml"), job);
  ExpectCliError("run --quiet " + dir.File("huge.toml"), 1, "working memory", dir.File("out"));
  EXPECT_FALSE(fs::exists(dir.File("out/r0.tif")));
}

TEST(Cli, FullDiskFailsCleanly) {
  test::TempDir dir;
  std::string mnt = dir.File("small");
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=64k") != 0) {
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  }
  // Uncompressed output that cannot fit is refused before rendering.
  test::WriteText(dir.File("none.toml"),
                  MeshJob(kDuck, mnt + "/out", "format = \"tiff\"\ncompression = \"none\"\n"));
  ExpectCliError("run --quiet " + dir.File("none.toml"), 1, "are free", mnt + "/out");
  // Compressed output runs until the disk fills, then stops with the file that failed.
  std::string job = MeshJob(kDuck, mnt + "/out", "format = \"tiff\"\ncompression = \"deflate\"\n");
  job.replace(job.find("hogels = [6, 5]"), 15, "hogels = [40, 40]");
  test::WriteText(dir.File("job.toml"), job);
  test::CommandResult r = test::RunHogel("run --quiet " + dir.File("job.toml"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no space left on device"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(mnt + "/out/manifest.json"));
  EXPECT_FALSE(fs::exists(mnt + "/out/stats.json"));
  for (const auto& e : fs::recursive_directory_iterator(mnt)) {
    EXPECT_EQ(e.path().string().find(".partial"), std::string::npos) << e.path();
  }
  umount(mnt.c_str());
}

TEST(Cli, OrthogonalPlanesStayWithinTheMemoryBudget) {
  // 40 x 40 hogels of a 64 x 48 window: a 2PP light field of 40*40*3072*12 bytes = 59 MB. Under an
  // 8 MB budget it is rendered in tiles, with the same files as one in-memory tile.
  test::TempDir dir;
  auto job = [&](const std::string& out, int budget_mb) {
    std::string text = MeshJob(kDuck, dir.File(out));
    text.replace(text.find("hogels = [6, 5]"), 15, "hogels = [40, 40]");
    text.replace(text.find("window = [32, 24]"), 17,
                 "window = [64, 48]\nplanes = \"orthogonal\"\nmemory_budget_mb = " +
                     std::to_string(budget_mb));
    test::WriteText(dir.File(out + ".toml"), text);
    return dir.File(out + ".toml");
  };
  test::CommandResult small = test::RunHogel("run --quiet " + job("small", 8));
  ASSERT_EQ(small.exit_code, 0) << small.output;
  test::CommandResult big = test::RunHogel("run --quiet " + job("big", 4096));
  ASSERT_EQ(big.exit_code, 0) << big.output;
  RunStats s = ReadStats(dir.File("small/stats.json")), b = ReadStats(dir.File("big/stats.json"));
  EXPECT_LE(s.ortho_tile_buffer_bytes, int64_t(8) << 20);
  EXPECT_GT(s.ortho_tiles, 7);
  EXPECT_EQ(b.ortho_tiles, 1);
  EXPECT_GT(b.ortho_tile_buffer_bytes, int64_t(50) << 20);
  // Peak RSS: the in-memory run holds the whole light field, the budgeted one does not.
  EXPECT_LT(s.peak_rss_bytes + (int64_t(40) << 20), b.peak_rss_bytes)
      << s.peak_rss_bytes << " vs " << b.peak_rss_bytes;
  EXPECT_EQ(Checksums(dir.File("small")), Checksums(dir.File("big")));
  // One tile saves samples; small tiles re-trace their margins and save less (or nothing).
  EXPECT_GT(b.PositionalSaving(), 0.05);
  EXPECT_LT(b.ortho_lattice_samples, b.ortho_per_hogel_samples);
  EXPECT_LT(s.PositionalSaving(), b.PositionalSaving());
  // A budget below one hogel's light field (a DPP level-9 cone: ~0.7 M directions) is refused.
  std::string fine =
      DppJob(dir.File("fine"),
             "level = 9\nselection = \"cone\"\nplanes = \"orthogonal\"\nmemory_budget_mb = 1\n");
  test::WriteText(dir.File("fine.toml"), fine);
  ExpectCliError("run --quiet " + dir.File("fine.toml"), 2, "memory_budget_mb is too small",
                 dir.File("fine"));
}

TEST(Cli, CommandsAndHelp) {
  test::TempDir dir;
  test::WriteText(dir.File("job.toml"), MeshJob(kDuck, dir.File("out")));
  test::CommandResult help = test::RunHogel("run --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("Examples:"), std::string::npos);
  test::CommandResult check = test::RunHogel("check " + dir.File("job.toml"));
  EXPECT_EQ(check.exit_code, 0) << check.output;
  test::CommandResult plan = test::RunHogel("plan " + dir.File("job.toml"));
  EXPECT_EQ(plan.exit_code, 0);
  EXPECT_NE(plan.output.find("768 samples per hogel"), std::string::npos) << plan.output;
  EXPECT_FALSE(fs::exists(dir.File("out")));  // plan renders nothing
  test::CommandResult run = test::RunHogel("run --hogels 0,0,2,2 " + dir.File("job.toml"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("done: 4 hogels"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("hogel merge"), std::string::npos) << run.output;
  test::CommandResult merge = test::RunHogel("merge " + dir.File("out"));
  EXPECT_EQ(merge.exit_code, 1) << merge.output;
  EXPECT_NE(merge.output.find("26 of the 30 hogels are in no shard"), std::string::npos)
      << merge.output;
  merge = test::RunHogel("merge --allow-missing " + dir.File("out"));
  EXPECT_EQ(merge.exit_code, 0) << merge.output;
  ExpectOutputMatchesManifest(dir.File("out"), 4);
  test::CommandResult verify = test::RunHogel("verify " + dir.File("out"));
  EXPECT_EQ(verify.exit_code, 1) << verify.output;
  EXPECT_NE(verify.output.find("26 hogels, the first (2, 0)"), std::string::npos) << verify.output;
}

}  // namespace
}  // namespace hogel
