// Nothing lost: a run that is refused leaves its output folder exactly as it was; a run writes and
// removes only its own files, never through a link below the folder; one run per folder at a
// time; the manifest describes exactly the files it lists; resume trusts only what it verifies.
// Every case here was a way to lose or corrupt data before the output folder was handled through
// descriptors (formats/output_dir.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "jobs/job.h"
#include "jobs/merge.h"
#include "jobs/runner.h"
#include "jobs/shards.h"
#include "printers/file_pattern.h"
#include "tests/run_util.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

const std::string kDuck = std::string(HOGEL_TEST_MODELS) + "/Collada/duck.dae";

std::string JobText(const std::string& out, const std::string& extra_method = "",
                    const std::string& hologram = "hogels = [4, 3]\nprinter = \"tiny\"\n") {
  return "[scene]\nmesh = \"" + kDuck +
         "\"\nfit = { center_mm = [0.0, 0.0, -1.0], radius_mm = 3.0 }\n"
         "\n[hologram]\n" +
         hologram + "\n[method]\nname = \"2pp\"\nwindow = [16, 12]\nfilter = \"bilinear\"\n" +
         extra_method + "\n[output]\ndir = \"" + out + "\"\n";
}

std::string Replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

RunStats RunText(const std::string& text, const std::string& base, bool resume = false,
                 std::optional<HogelRect> rect = std::nullopt) {
  return test::RunQuietly(ParseJob(text, "job.toml", base), 0, resume, rect);
}

nlohmann::json Manifest(const std::string& dir) {
  return nlohmann::json::parse(test::ReadText(dir + "/" + kManifestName));
}

TEST(OutputSafety, RefusedRunsLeaveTheFolderExactlyAsItWas) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(JobText(out), dir.Path());
  test::WriteText(out + "/notes.txt", "the user's own file");
  const auto before = test::Snapshot(out);
  ASSERT_EQ(Manifest(out)["files"].size(), 12u);
  // A corrupt mesh, found only when the scene is loaded: refused with its own message.
  test::WriteText(dir.File("corrupt.obj"), "v 1 2\nf 1 2 x\n\x01\x02 garbage\n");
  test::WriteText(dir.File("corrupt.toml"), Replaced(JobText(out), kDuck, dir.File("corrupt.obj")));
  test::CommandResult r = test::RunHogel("run --quiet " + dir.File("corrupt.toml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("corrupt.obj"), std::string::npos) << r.output;
  EXPECT_EQ(test::Snapshot(out), before);
  // A job too big for any machine's memory (a per-row file of 2000 hogels of 16384 x 16384), and
  // an orthogonal-planes budget below one hogel's light field.
  const std::string huge = JobText(out, "",
                                   "hogels = [2000, 1]\n[printer]\nname = \"huge\"\n"
                                   "hogel_pitch_mm = 0.1\nmax_hogels = [2000, 10]\n"
                                   "slm_resolution_px = [16384, 16384]\nfov_deg = [90.0, 90.0]\n"
                                   "files = { layout = \"per_row\", pattern = \"r{row}.{ext}\", "
                                   "format = \"tiff\", compression = \"lzw\" }\n");
  EXPECT_THROW(RunText(huge, dir.Path()), RuntimeError);
  EXPECT_EQ(test::Snapshot(out), before);
  const std::string big_window =
      "hogels = [4, 3]\n[printer]\nname = \"wide\"\nhogel_pitch_mm = 1.0\nmax_hogels = [8, 8]\n"
      "slm_resolution_px = [512, 512]\nfov_deg = [90.0, 90.0]\n"
      "files = { pattern = \"{row:02}/{col:02}.{ext}\", format = \"png\", compression = "
      "\"deflate\" }\n";
  EXPECT_THROW(
      RunText(Replaced(JobText(out, "planes = \"orthogonal\"\nmemory_budget_mb = 1\n", big_window),
                       "window = [16, 12]", "window = [512, 512]"),
              dir.Path()),
      InputError);
  EXPECT_EQ(test::Snapshot(out), before);
  // A resume into the folder of another job.
  EXPECT_THROW(RunText(Replaced(JobText(out), "bilinear", "nearest"), dir.Path(), /*resume=*/true),
               RuntimeError);
  EXPECT_EQ(test::Snapshot(out), before);
}

TEST(OutputSafety, TwoRectanglesKeepBothAndTheMergedManifestSaysSo) {
  test::TempDir dir;
  const std::string out = dir.File("out"), ref = dir.File("ref");
  RunText(JobText(ref), dir.Path());
  RunText(JobText(out), dir.Path(), false, HogelRect{0, 0, 4, 1});
  RunStats s = RunText(JobText(out), dir.Path(), /*resume=*/true, HogelRect{0, 1, 4, 3});
  EXPECT_EQ(s.hogels, 8);
  EXPECT_EQ(MergeShards(out, false).hogels, 12);
  nlohmann::json m = Manifest(out);
  ASSERT_EQ(m["files"].size(), 12u);
  EXPECT_EQ(m["hogels_in_this_output"]["hogels"], 12);
  ASSERT_EQ(m["hogels_in_this_output"]["rectangles"].size(), 1u);
  EXPECT_EQ(m["hogels_in_this_output"]["rectangles"][0]["rows"], nlohmann::json({0, 3}));
  EXPECT_EQ(m["hogels_in_this_output"]["rectangles"][0]["cols"], nlohmann::json({0, 4}));
  EXPECT_EQ(m["files"], Manifest(ref)["files"]);
  // Two rectangles that do not make one: the manifest lists both, and says so.
  const std::string part = dir.File("part");
  RunText(JobText(part), dir.Path(), false, HogelRect{0, 0, 2, 1});
  RunText(JobText(part), dir.Path(), true, HogelRect{2, 2, 4, 3});
  EXPECT_THROW(MergeShards(part, false), RuntimeError);
  EXPECT_EQ(MergeShards(part, true).missing.size(), 8u);
  m = Manifest(part);
  EXPECT_EQ(m["files"].size(), 4u);
  EXPECT_EQ(m["hogels_in_this_output"]["hogels"], 4);
  EXPECT_EQ(m["hogels_in_this_output"]["rectangles"].size(), 2u);
}

TEST(OutputSafety, PerRowFilesAreNeverRewrittenWithOtherColumns) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string rows =
      JobText(out, "",
              "hogels = [4, 3]\n[printer]\nname = \"rows\"\nhogel_pitch_mm = 1.0\n"
              "max_hogels = [8, 8]\nslm_resolution_px = [16, 12]\n"
              "fov_deg = [90.0, 73.7397952917]\nfiles = { layout = \"per_row\", "
              "pattern = \"row_{row:02}.{ext}\", format = \"tiff\", "
              "compression = \"lzw\" }\n");
  RunText(rows, dir.Path(), false, HogelRect{0, 0, 4, 2});
  const auto before = test::Snapshot(out);
  try {
    RunText(rows, dir.Path(), true, HogelRect{0, 1, 2, 3});
    ADD_FAILURE() << "rewrote a row file with other columns";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("row_01.tif holds columns 0-3"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(test::Snapshot(out), before);
}

TEST(OutputSafety, NothingOutsideTheFolderIsRemovedOrWritten) {
  test::TempDir dir;
  const std::string out = dir.File("out"), victim = dir.File("victim");
  fs::create_directories(victim);
  test::WriteText(victim + "/00.png", "precious");
  test::WriteText(victim + "/keep.txt", "precious too");
  const auto victim_before = test::Snapshot(victim);
  // A planted manifest and journal listing files through a linked folder, with their true sizes
  // and checksums: a fresh run must not delete them.
  fs::create_directories(out);
  fs::create_directory_symlink(victim, out + "/elsewhere");
  nlohmann::json planted = {{"job_hash", "x"},
                            {"files",
                             {{{"path", "elsewhere/00.png"},
                               {"row", 0},
                               {"col", 0},
                               {"bytes", 8},
                               {"xxh3", HashHex(HashFile(victim + "/00.png"))}}}}};
  test::WriteText(out + "/manifest.json", planted.dump());
  test::WriteText(out + "/manifest.journal",
                  "{\"job_hash\": \"x\"}\n" + planted["files"][0].dump() + "\n");
  RunText(JobText(out), dir.Path());
  EXPECT_EQ(test::Snapshot(victim), victim_before);
  EXPECT_EQ(Manifest(out)["files"].size(), 12u);
  // A row folder that is a link: the run stops with a message and writes nothing through it.
  const std::string linked = dir.File("linked");
  fs::create_directories(linked);
  fs::create_directory_symlink(victim, linked + "/00");
  try {
    RunText(JobText(linked), dir.Path());
    ADD_FAILURE() << "wrote through a linked row folder";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
  }
  EXPECT_EQ(test::Snapshot(victim), victim_before);
  // A link at a temporary name, dangling or to a file outside: never written through.
  const std::string temp = dir.File("temp");
  fs::create_directories(temp + "/00");
  fs::create_symlink(victim + "/created.png", temp + "/00/00.png.partial");
  fs::create_symlink(victim + "/00.png", temp + "/00/01.png.partial");
  EXPECT_THROW(RunText(JobText(temp), dir.Path()), RuntimeError);
  EXPECT_EQ(test::Snapshot(victim), victim_before);
  // Links at the names hogel writes itself: refused before anything is written.
  const std::string names = dir.File("names");
  fs::create_directories(names);
  fs::create_symlink(victim + "/keep.txt", names + "/stats.json");
  EXPECT_THROW(RunText(JobText(names), dir.Path()), RuntimeError);
  EXPECT_EQ(test::Snapshot(victim), victim_before);
}

TEST(OutputSafety, OnlyThisRunsTemporaryNamesAreRemoved) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  fs::create_directories(out + "/00");
  test::WriteText(out + "/00/00.png.partial", "left by an interrupted write");
  test::WriteText(out + "/mine.partial", "the user's");
  test::WriteText(out + "/00/notes.tif.partial", "the user's too");
  RunText(JobText(out), dir.Path());
  EXPECT_FALSE(fs::exists(out + "/00/00.png.partial"));
  EXPECT_EQ(test::ReadText(out + "/mine.partial"), "the user's");
  EXPECT_EQ(test::ReadText(out + "/00/notes.tif.partial"), "the user's too");
}

TEST(OutputSafety, ASecondRunIntoTheSameFolderIsRefused) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunText(JobText(out), dir.Path());
  const auto before = test::Snapshot(out);
  {
    OutputDir folder = OutputDir::Open(out, false);
    FolderLock running(folder);  // as a run in progress holds it
    test::CommandResult r = test::RunHogel("run --quiet " + [&] {
      test::WriteText(dir.File("job.toml"), JobText(out));
      return dir.File("job.toml");
    }());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("another hogel run"), std::string::npos) << r.output;
  }
  auto after = test::Snapshot(out);
  EXPECT_EQ(after, before);
  RunText(JobText(out), dir.Path());  // free again once the first has finished
}

TEST(OutputSafety, PatternsThatShareFilesOrAreTooLongAreRefused) {
  test::TempDir dir;
  auto with_pattern = [&](const std::string& pattern, const std::string& grid) {
    return JobText(
        dir.File("out"), "",
        "hogels = " + grid +
            "\n[printer]\nname = \"p\"\nhogel_pitch_mm = 1.0\n"
            "max_hogels = [64, 64]\nslm_resolution_px = [16, 12]\nfov_deg = [90.0, 73.7397952917]\n"
            "files = { pattern = \"" +
            pattern + "\", format = \"png\", compression = \"deflate\" }\n");
  };
  auto refused = [&](const std::string& pattern, const std::string& grid,
                     const std::string& fragment) {
    try {
      ParseJob(with_pattern(pattern, grid), "job.toml", dir.Path());
      ADD_FAILURE() << "accepted " << pattern;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("job.toml:"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  refused("{col}{row}.{ext}", "[12, 12]",
          "hogels (col 11, row 0) and (col 1, row 10) the same file \"110.png\"");
  // Wide fields once expanded to 31 zeros each (a fixed buffer), so every hogel shared one file.
  const std::string wide = "{col:040}_{row:040}.{ext}";
  EXPECT_NO_THROW(ParseJob(with_pattern(wide, "[4, 4]"), "job.toml", dir.Path()));
  EXPECT_NE(ExpandPattern(wide, 1, 2, 0, "png"), ExpandPattern(wide, 2, 1, 0, "png"));
  EXPECT_EQ(ExpandPattern(wide, 1, 2, 0, "png").size(), 85u);
  refused("{col:099}{col:099}{row:099}.{ext}", "[4, 4]", "this file system allows 255");
  refused("lightfield/{row}_{col}.{ext}", "[4, 4]", "lightfield/");
  // Fine: separated, padded, or identified by the index.
  for (const char* ok :
       {"{col}_{row}.{ext}", "{row:02}{col:02}.{ext}", "{index}.{ext}", "{col}{row}.{ext}"}) {
    EXPECT_NO_THROW(
        ParseJob(with_pattern(ok, std::string(ok) == "{col}{row}.{ext}" ? "[9, 9]" : "[12, 12]"),
                 "job.toml", dir.Path()))
        << ok;
  }
}

TEST(OutputSafety, ResumeTrustsOnlyTheFilesThisJobWouldWrite) {
  test::TempDir dir;
  const std::string out = dir.File("out"), ref = dir.File("ref");
  RunText(JobText(ref), dir.Path());
  RunText(JobText(out), dir.Path());
  const auto expected = Manifest(ref)["files"];
  // A journal that says hogel (0, 0) is the intact file of hogel (1, 0): size and checksum match,
  // the path does not. Resume must render hogel (0, 0).
  nlohmann::json m = Manifest(out);
  nlohmann::json lie = m["files"][1];
  lie["col"] = 0;
  std::string hash = m["job_hash"];
  fs::remove(out + "/manifest.json");
  fs::remove(out + "/00/00.png");
  std::string pyramid;  // every hogel's pyramid files, intact: only the printer files decide
  for (const auto& f : m["pyramid"]["files"]) pyramid += f.dump() + "\n";
  test::WriteText(out + "/manifest.journal", "{\"job_hash\": \"" + hash + "\"}\n" + lie.dump() +
                                                 "\n" + m["files"][1].dump() + "\n" + pyramid);
  RunStats s = RunText(JobText(out), dir.Path(), /*resume=*/true);
  EXPECT_EQ(s.hogels, 11);
  EXPECT_EQ(Manifest(out)["files"], expected);
  // A journal line with an impossible count stops the resume at once, naming the line.
  test::WriteText(out + "/manifest.journal",
                  "{\"job_hash\": \"" + hash +
                      "\"}\n{\"path\": \"00/00.png\", \"row\": 0, \"cols\": [0, 2e9], "
                      "\"bytes\": 1, \"xxh3\": \"0123456789abcdef\"}\n");
  try {
    RunText(JobText(out), dir.Path(), true);
    ADD_FAILURE() << "accepted cols [0, 2e9]";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.journal:2"), std::string::npos) << e.what();
  }
}

TEST(OutputSafety, KeptLightFieldsAreVerifiedAndListed) {
  test::TempDir dir;
  const std::string out = dir.File("out"), ref = dir.File("ref");
  const std::string two_plane = "name = \"2pp\"\nwindow = [16, 12]\nfilter = \"bilinear\"\n";
  const std::string dpp_method = "name = \"dpp\"\nlevel = 4\nkeep_lightfield = true\n";
  const std::string dpp = Replaced(JobText(out), two_plane, dpp_method);
  const std::string dpp_ref = Replaced(dpp, out, ref);
  RunText(dpp_ref, dir.Path());
  RunText(dpp, dir.Path());
  nlohmann::json m = Manifest(out);
  ASSERT_EQ(m["lightfield"]["files"].size(), 13u);  // 12 sample files and the direction table
  // A damaged sample file: its hogel is rendered again on resume.
  std::string damaged = test::ReadText(out + "/lightfield/0001/0002.hls");
  damaged[30] ^= 1;
  test::WriteText(out + "/lightfield/0001/0002.hls", damaged);
  const std::string hash = m["job_hash"];
  std::string journal = "{\"job_hash\": \"" + hash + "\"}\n";
  for (const auto& f : m["files"]) journal += f.dump() + "\n";
  for (const auto& f : m["pyramid"]["files"]) journal += f.dump() + "\n";
  for (const auto& f : m["lightfield"]["files"]) {
    nlohmann::json e = f;
    journal += e.dump() + "\n";
  }
  fs::remove(out + "/manifest.json");
  test::WriteText(out + "/manifest.journal", journal);
  RunStats s = RunText(dpp, dir.Path(), true);
  EXPECT_EQ(s.hogels, 1);
  EXPECT_EQ(Manifest(out)["lightfield"]["files"], Manifest(ref)["lightfield"]["files"]);
  // A fresh run removes exactly the listed light-field files.
  test::WriteText(out + "/lightfield/notes.txt", "mine");
  RunText(Replaced(dpp, dpp_method, two_plane), dir.Path());
  EXPECT_FALSE(fs::exists(out + "/lightfield/0001"));
  EXPECT_EQ(test::ReadText(out + "/lightfield/notes.txt"), "mine");
}

}  // namespace
}  // namespace hogel
