// The output folder's rules (formats/output_layout.h): hogel's own names are reserved, nothing is
// written through a link planted at a name hogel rewrites, a run that cannot be the folder's is
// refused before it removes anything, and every list a reader trusts (journals, manifests, stats,
// cached tables) is checked against what it claims. Each case is a way an earlier hogel lost data
// or wrote outside its folder, tried here through the command line as a user would.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include <nlohmann/json.hpp>

#include "common/binary.h"
#include "common/hash.h"
#include "formats/manifest.h"
#include "jobs/table_cache.h"
#include "pipeline/dpp_table.h"
#include "tests/run_util.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

// The built-in demo scene on a small inline printer, 4 x 3 hogels; `files` is its [files] table.
std::string JobText(const std::string& out, const std::string& files,
                    const std::string& method = "name = \"2pp\"\nwindow = [8, 6]\n",
                    const std::string& background = "0.0, 0.0, 0.0") {
  return "[scene]\nbuiltin = \"demo\"\nbackground = [" + background +
         "]\n[hologram]\nhogels = [4, 3]\n[printer]\nname = \"p\"\nhogel_pitch_mm = 1.0\n"
         "max_hogels = [8, 8]\nslm_resolution_px = [16, 12]\nfov_deg = [90.0, 73.7397952917]\n"
         "files = " +
         files + "\n[method]\n" + method + "[output]\ndir = \"" + out + "\"\n";
}

const std::string kPerHogel =
    "{ layout = \"per_hogel\", pattern = \"{row:02}/{col:02}.{ext}\", format = \"png\", "
    "compression = \"deflate\" }";
const std::string kPerRow =
    "{ layout = \"per_row\", pattern = \"row_{row:02}.{ext}\", format = \"tiff\", "
    "compression = \"lzw\" }";

// A job file in `dir` for `text`; returns its path.
std::string WriteJob(const test::TempDir& dir, const std::string& name, const std::string& text) {
  test::WriteText(dir.File(name), text);
  return dir.File(name);
}

test::CommandResult Hogel(const std::string& args) {
  return test::RunHogel(args + " -q");
}

// `hogel ARGS` exits with `exit_code` saying `says`, and the folder `out` is as it was.
void ExpectRefused(const std::string& args, int exit_code, const std::string& says,
                   const std::string& out) {
  const auto before = test::Snapshot(out);
  const test::CommandResult r = Hogel(args);
  EXPECT_EQ(r.exit_code, exit_code) << r.output;
  EXPECT_NE(r.output.find(says), std::string::npos) << r.output;
  EXPECT_EQ(test::Snapshot(out), before);
}

// A file outside the output folder, and what must stay true of it: `text`, its bytes.
struct Precious {
  std::string path, text;
  Precious(const test::TempDir& dir, std::string bytes)
      : path(dir.File("precious.txt")), text(std::move(bytes)) {
    test::WriteText(path, text);
  }
  bool Untouched() const { return test::ReadText(path) == text; }
};

TEST(FolderRules, NothingIsWrittenThroughAHardLinkAtANameHogelRewrites) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string job = WriteJob(dir, "job.toml", JobText(out, kPerHogel));
  // The linked file reads as a journal of this job (so that --resume reads it and goes on to
  // rewrite it): what stops the run is the link itself.
  const nlohmann::json check = nlohmann::json::parse(test::RunHogel("check --json " + job).output);
  const Precious precious(dir, nlohmann::json{{"job_hash", check["job_hash"]}}.dump() + "\n");
  fs::create_directories(out + "/shards");
  for (const std::string name :
       {".hogel.lock", "manifest.journal", "shards/0000-0003.lock", "shards/0000-0003.journal"}) {
    SCOPED_TRACE(name);
    fs::create_hard_link(precious.path, out + "/" + name);
    const bool shard = name.rfind("shards/", 0) == 0;
    // A fresh run removes the journal's name as its own (the linked file keeps its bytes); a
    // resumed one reads it and refuses it.
    const bool resume = name.ends_with(".journal");
    const test::CommandResult r =
        Hogel("run " + job + (shard ? " --shard 0/1" : "") + (resume ? " --resume" : ""));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("link"), std::string::npos) << r.output;
    EXPECT_TRUE(precious.Untouched());
    EXPECT_EQ(fs::hard_link_count(precious.path), 2u) << "a refused run removes nothing";
    fs::remove(out + "/" + name);
  }
  EXPECT_EQ(Hogel("run " + job).exit_code, 0) << "the folder is usable once the links are gone";
}

TEST(FolderRules, ThePreviewNeverFollowsALinkAtItsOwnFolder) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  ASSERT_EQ(Hogel("run " + WriteJob(dir, "job.toml", JobText(out, kPerHogel))).exit_code, 0);
  fs::create_directories(dir.File("elsewhere"));
  test::WriteText(dir.File("elsewhere/contact.png"), "not a preview\n");
  fs::create_directory_symlink(dir.File("elsewhere"), out + "/preview");
  const auto before = test::Snapshot(dir.File("elsewhere"));
  const test::CommandResult sweep = Hogel("preview " + out + " --sweep --grid 2x1 --no-truth");
  EXPECT_EQ(sweep.exit_code, 1) << sweep.output;
  EXPECT_NE(sweep.output.find("symbolic link"), std::string::npos) << sweep.output;
  const test::CommandResult hogel = Hogel("preview " + out + " --hogel 1,1");
  EXPECT_EQ(hogel.exit_code, 1) << hogel.output;
  EXPECT_EQ(test::Snapshot(dir.File("elsewhere")), before);
  // Without the link, the sweep lands in OUT/preview and the hogel view in OUT/preview/hogel_C_R.
  fs::remove(out + "/preview");
  ASSERT_EQ(Hogel("preview " + out + " --sweep --grid 2x1 --no-truth").exit_code, 0);
  ASSERT_EQ(Hogel("preview " + out + " --hogel 1,2").exit_code, 0);
  EXPECT_TRUE(fs::is_regular_file(out + "/preview/contact.png"));
  EXPECT_TRUE(fs::is_regular_file(out + "/preview/hogel_1_2.png"));
}

TEST(FolderRules, PatternsThatAreNotPlainOrNameHogelsOwnFilesAreRefusedBeforeAnything) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  ASSERT_EQ(Hogel("run " + WriteJob(dir, "good.toml", JobText(out, kPerHogel))).exit_code, 0);
  const auto before = test::Snapshot(out);
  for (const std::string pattern :
       {"{row}//{col}.{ext}", "{row}/{col}.{ext}/", "./{row}/{col}.{ext}",
        "manifest.journal/{row}_{col}.{ext}", "shards/{row:04}-{col:04}.journal",
        "pyramid/4/{row:04}/{col:04}.{ext}", "preview/{row}_{col}.{ext}", "cache/{row}{col}.{ext}",
        "depth/{row}_{col}.{ext}", "lightfield/{row}_{col}.{ext}", "stats.json/{row}_{col}.{ext}",
        ".hogel.lock/{row}_{col}.{ext}", "{row}/{col}.{ext}.partial", "{row}/\\u0000{col}.{ext}",
        "{row}/\\t{col}.{ext}"}) {
    SCOPED_TRACE(pattern);
    const std::string files = "{ layout = \"per_hogel\", pattern = \"" + pattern +
                              "\", format = \"png\", compression = \"deflate\" }";
    const std::string job = WriteJob(dir, "bad.toml", JobText(out, files));
    const test::CommandResult check = Hogel("check " + job);
    EXPECT_EQ(check.exit_code, 2) << check.output;
    EXPECT_NE(check.output.find("bad.toml:"), std::string::npos) << check.output;
    const test::CommandResult run = Hogel("run " + job);
    EXPECT_EQ(run.exit_code, 2) << run.output;
    EXPECT_EQ(test::Snapshot(out), before);
  }
}

TEST(FolderRules, AFreshRunWhoseFilesCannotBeWrittenRemovesNothing) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  ASSERT_EQ(Hogel("run " + WriteJob(dir, "a.toml", JobText(out, kPerHogel))).exit_code, 0);
  // Another pattern whose first folder is a file of the user's.
  test::WriteText(out + "/hogels", "the user's notes\n");
  const std::string other =
      "{ layout = \"per_hogel\", pattern = \"hogels/{row:02}_{col:02}.{ext}\", "
      "format = \"png\", compression = \"deflate\" }";
  ExpectRefused("run " + WriteJob(dir, "b.toml", JobText(out, other)), 1, "nothing was removed",
                out);
}

TEST(FolderRules, PerRowShardsThatShareARowFileAreRefused) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string job = WriteJob(dir, "job.toml", JobText(out, kPerRow));
  ASSERT_EQ(Hogel("run " + job + " --hogels 0,0,2,3").exit_code, 0);
  ExpectRefused("run " + job + " --hogels 2,0,4,3", 1, ".tif holds columns 0-1 of row ",
                out);
}

TEST(FolderRules, EmptyRectangleAndShardValuesAreUsageErrors) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string job = WriteJob(dir, "job.toml", JobText(out, kPerHogel));
  ASSERT_EQ(Hogel("run " + job + " --shard 0/2").exit_code, 0);
  const auto before = test::Snapshot(out);
  for (const std::string args :
       {"--hogels ''", "--shard ''", "--hogels=", "--threads=0x10", "--threads 1e3", "--out ''"}) {
    SCOPED_TRACE(args);
    const test::CommandResult r = Hogel("run " + job + " " + args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(test::Snapshot(out), before) << "the finished shard's files are kept";
  }
}

// The journal of shard `name`: its lines.
std::vector<std::string> Lines(const std::string& path) {
  std::vector<std::string> lines;
  std::string text = test::ReadText(path);
  for (size_t at = 0; at < text.size();) {
    const size_t end = text.find('\n', at);
    lines.push_back(text.substr(at, end - at));
    at = end + 1;
  }
  return lines;
}

TEST(FolderRules, ListsWhoseEntriesAreNotTheirHogelsFilesAreRefused) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string job = WriteJob(dir, "job.toml", JobText(out, kPerHogel));
  ASSERT_EQ(Hogel("run " + job + " --shard 0/1").exit_code, 0);
  // Row and column swapped in one entry of the shard's journal: hogel (1, 0) now claims 00/01.png.
  const std::string journal = out + "/shards/0000-0003.journal";
  std::vector<std::string> lines = Lines(journal);
  bool swapped = false;
  for (std::string& line : lines) {
    nlohmann::json j = nlohmann::json::parse(line);
    if (j.value("path", "") == "00/01.png") {
      j["row"] = 1;
      j["col"] = 0;
      line = j.dump();
      swapped = true;
    }
  }
  ASSERT_TRUE(swapped);
  std::string text;
  for (const std::string& line : lines) text += line + "\n";
  test::WriteText(journal, text);
  const test::CommandResult merge = Hogel("merge " + out);
  EXPECT_NE(merge.exit_code, 0) << merge.output;
  EXPECT_NE(merge.output.find("is not the file of hogel (0, 1)"), std::string::npos)
      << merge.output;
  EXPECT_FALSE(fs::exists(out + "/manifest.json"));
  // The same swap in a whole run's manifest: verify and preview refuse it.
  const std::string whole = dir.File("whole");
  ASSERT_EQ(Hogel("run " + WriteJob(dir, "w.toml", JobText(whole, kPerHogel))).exit_code, 0);
  nlohmann::json m = nlohmann::json::parse(test::ReadText(whole + "/manifest.json"));
  for (auto& f : m["files"]) {
    if (f["path"] == "00/01.png") f["row"] = 1, f.erase("col"), f["col"] = 0;
  }
  test::WriteText(whole + "/manifest.json", m.dump(1));
  for (const std::string command : {"verify ", "preview --no-truth "}) {
    const test::CommandResult r = Hogel(command + whole);
    EXPECT_NE(r.exit_code, 0) << command << r.output;
    EXPECT_NE(r.output.find("is not the file of"), std::string::npos) << command << r.output;
  }
}

TEST(FolderRules, AShardOfAnotherJobLeavesAFinishedRunAsItIs) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  ASSERT_EQ(Hogel("run " + WriteJob(dir, "a.toml", JobText(out, kPerHogel))).exit_code, 0);
  const auto before = test::Snapshot(out);
  const std::string other =
      JobText(out, kPerHogel, "name = \"2pp\"\nwindow = [8, 6]\n", "0.5, 0.5, 0.5");
  const test::CommandResult r = Hogel("run " + WriteJob(dir, "b.toml", other) + " --shard 0/3");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("another job's run of the whole grid"), std::string::npos) << r.output;
  EXPECT_EQ(test::Snapshot(out), before);
  // Merge does not replace another job's manifest either.
  const std::string shards = dir.File("shards");
  const std::string job_b =
      WriteJob(dir, "c.toml",
               JobText(shards, kPerHogel, "name = \"2pp\"\nwindow = [8, 6]\n", "0.5, 0.5, 0.5"));
  ASSERT_EQ(Hogel("run " + job_b + " --shard 0/1").exit_code, 0);
  fs::copy_file(out + "/manifest.json", shards + "/manifest.json");
  const test::CommandResult merge = Hogel("merge " + shards);
  EXPECT_EQ(merge.exit_code, 1) << merge.output;
  EXPECT_NE(merge.output.find("the manifest of another job"), std::string::npos) << merge.output;
  EXPECT_EQ(test::ReadText(shards + "/manifest.json"), test::ReadText(out + "/manifest.json"));
}

TEST(FolderRules, MergeRefusesStatsThatDoNotAddUp) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string job = WriteJob(dir, "job.toml", JobText(out, kPerHogel));
  ASSERT_EQ(Hogel("run " + job + " --shard 0/2").exit_code, 0);
  ASSERT_EQ(Hogel("run " + job + " --shard 1/2").exit_code, 0);
  for (const std::string name : {"0000-0001", "0001-0003"}) {
    const std::string path = out + "/shards/" + name + ".stats.json";
    nlohmann::json s = nlohmann::json::parse(test::ReadText(path));
    s["bytes_on_disk"] = int64_t(1) << 62;  // twice that is beyond 2^63
    test::WriteText(path, s.dump(1));
  }
  const test::CommandResult r = Hogel("merge " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("bytes_on_disk do not fit in 64 bits"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out + "/manifest.json"));
}

// The cached DPP table's file, re-encoded from `table` with a valid header and checksum.
std::string CacheFile(const std::string& key, const DppTable& table) {
  const LargeVector<char> payload = EncodeDppTable(table);
  std::string file = FolderTableCache::FileHeader(key, payload.size());
  file.append(payload.data(), payload.size());
  AppendChecksum(&file);
  return file;
}

TEST(FolderRules, AForgedCacheTableIsRebuiltNotUsed) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const std::string job =
      WriteJob(dir, "job.toml", JobText(out, kPerHogel, "name = \"dpp\"\nlevel = 3\n"));
  ASSERT_EQ(Hogel("run " + job).exit_code, 0);
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    if (e.path().extension() == ".png")
      files[e.path().string()] = HashHex(HashFile(e.path().string()));
  }
  std::vector<fs::path> cached;
  for (const auto& e : fs::directory_iterator(out + "/cache")) cached.push_back(e.path());
  ASSERT_EQ(cached.size(), 1u);
  // The same configuration's key, a table whose taps are another pixel's: intact by its checksum
  // and structure, wrong in every pixel.
  const Window printer = Window::FromFov(90.0, 73.7397952917, 16, 12);
  const std::string key = DppTableKey(8, printer, DppKernel::kLinear, DppSelection::kWindow, 0);
  DppTable table = BuildDppTable(DirectionSet::AtFrequency(8), printer, DppKernel::kLinear,
                                 DppSelection::kWindow, 0);
  std::rotate(table.taps.begin(), table.taps.begin() + 3, table.taps.end());
  std::rotate(table.weights.begin(), table.weights.begin() + 3, table.weights.end());
  test::WriteText(cached[0].string(), CacheFile(key, table));
  const test::CommandResult r = test::RunHogel("run " + job);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("not the table this configuration gives"), std::string::npos) << r.output;
  for (const auto& [path, sum] : files) EXPECT_EQ(HashHex(HashFile(path)), sum) << path;
  nlohmann::json stats = nlohmann::json::parse(test::ReadText(out + "/stats.json"));
  EXPECT_EQ(stats["table_source"], "built");
}

TEST(FolderRules, AJunkCacheFileIsJudgedByItsHeaderNotReadWhole) {
  test::TempDir dir;
  const Window printer = Window::FromFov(90.0, 73.7397952917, 16, 12);
  const std::string key = DppTableKey(8, printer, DppKernel::kLinear, DppSelection::kWindow, 0);
  const std::string path = dir.File(CacheTablePath("dpp", key));
  fs::create_directories(fs::path(path).parent_path());
  test::WriteText(path, "junk, not a table");
  fs::resize_file(path, int64_t(3) << 30);  // 3 GB, sparse
  rusage before{}, after{};
  getrusage(RUSAGE_SELF, &before);
  FolderTableCache cache(dir.Path());
  EXPECT_FALSE(cache.Find("dpp", key));
  getrusage(RUSAGE_SELF, &after);
  EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "kilobytes: the file was read";
  ASSERT_EQ(cache.Warnings().size(), 1u);
  EXPECT_NE(cache.Warnings()[0].find("bad magic"), std::string::npos) << cache.Warnings()[0];
}

}  // namespace
}  // namespace hogel
