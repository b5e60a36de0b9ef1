// Shards: rectangles of one job rendered into one shared folder, then merged. The merged output is
// byte for byte a single run's; a shard never touches what lies outside its rectangle; shards of
// other jobs, overlapping shards, gaps and unfinished shards are refused by name; `verify` finds
// every altered or missing file; --shard I/N and --shard slurm split rows as documented.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <map>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/merge.h"
#include "jobs/runner.h"
#include "jobs/shards.h"
#include "jobs/verify.h"
#include "tests/run_util.h"
#include "tests/test_util.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

const std::string kDuck = std::string(HOGEL_TEST_MODELS) + "/Collada/duck.dae";

// DPP with a kept light field (a direction table every shard writes) and depth files, 6 x 5 hogels.
std::string JobText(const std::string& out, const std::string& background = "0.05, 0.05, 0.1") {
  return "[scene]\nmesh = \"" + kDuck +
         "\"\nfit = { center_mm = [0.0, 0.0, -1.0], radius_mm = 4.0 }\n"
         "background = [" +
         background +
         "]\n\n[hologram]\nhogels = [6, 5]\nprinter = \"tiny\"\n\n"
         "[method]\nname = \"dpp\"\nmatch_2pp = [32, 24]\nkeep_lightfield = true\n\n"
         "[output]\ndir = \"" +
         out + "\"\ndepth = true\n";
}

RunStats RunShard(const std::string& text, const std::string& base, std::optional<HogelRect> rect,
                  bool resume = false, Progress* progress = nullptr, int threads = 2) {
  return test::RunQuietly(ParseJob(text, "job.toml", base), threads, resume, rect, progress);
}

HogelRect Shard(int i, int n) {
  return ShardRows(std::to_string(i) + "/" + std::to_string(n), 6, 5);
}

// path -> XXH3 of every file that is output (not the shards' records, the cache, the job file
// that names its folder, or the stats).
std::map<std::string, std::string> OutputFiles(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (!e.is_regular_file() || rel.rfind("shards/", 0) == 0 || rel.rfind("cache/", 0) == 0 ||
        rel == "job.resolved.toml" || rel == "stats.json") {
      continue;
    }
    out[rel] = HashHex(HashFile(e.path().string()));
  }
  return out;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Shards, RowsAndNames) {
  EXPECT_EQ(Shard(0, 2), (HogelRect{0, 0, 6, 2}));
  EXPECT_EQ(Shard(1, 2), (HogelRect{0, 2, 6, 5}));
  EXPECT_EQ(Shard(2, 3), (HogelRect{0, 3, 6, 5}));
  EXPECT_EQ(Shard(4, 5), (HogelRect{0, 4, 6, 5}));
  for (const char* bad : {"2/2", "0/6", "0/0", "1", "a/b", "-1/2", "1/2/3"}) {
    EXPECT_NE(ErrorOf([&] { ShardRows(bad, 6, 5); }).find("--shard"), std::string::npos) << bad;
  }
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  EXPECT_NE(ErrorOf([] { ShardRows("slurm", 6, 5); }).find("SLURM_ARRAY_TASK_ID"),
            std::string::npos);
  ::setenv("SLURM_ARRAY_TASK_ID", "4", 1);
  ::setenv("SLURM_ARRAY_TASK_MIN", "3", 1);
  ::setenv("SLURM_ARRAY_TASK_COUNT", "2", 1);
  EXPECT_EQ(ShardRows("slurm", 6, 5), Shard(1, 2));
  ::unsetenv("SLURM_ARRAY_TASK_ID");
  ::unsetenv("SLURM_ARRAY_TASK_MIN");
  ::unsetenv("SLURM_ARRAY_TASK_COUNT");

  EXPECT_EQ(ShardName::Of({0, 2, 6, 5}, 6), "0002-0005");
  EXPECT_EQ(ShardName::Of({1, 2, 4, 5}, 6), "0002-0005.0001-0004");
  EXPECT_EQ(ShardName::Parse("0002-0005.0001-0004", 6, 5), (HogelRect{1, 2, 4, 5}));
  EXPECT_EQ(ShardName::Parse("0002-0005", 6, 5), (HogelRect{0, 2, 6, 5}));
  for (const char* bad :
       {"0005-0002", "0000-0006", "2-5", "0002-0005.0000-0006", "0002-0005.0000-0007", "x",
        "0002-0005.", "0002-0005.0001-0004.0001-0002"}) {
    EXPECT_FALSE(ShardName::Parse(bad, 6, 5)) << bad;
  }
  EXPECT_TRUE(ShardsOverlap({0, 0, 3, 2}, {2, 1, 6, 5}, false));
  EXPECT_FALSE(ShardsOverlap({0, 0, 3, 2}, {3, 0, 6, 2}, false));
  EXPECT_TRUE(ShardsOverlap({0, 0, 3, 2}, {3, 0, 6, 2}, /*per_row=*/true));
  EXPECT_FALSE(ShardsOverlap({0, 0, 6, 2}, {0, 2, 6, 5}, true));
}

TEST(Shards, TwoShardsMergeToTheBytesOfOneRun) {
  test::TempDir dir;
  const std::string whole = dir.File("whole"), split = dir.File("split");
  RunShard(JobText(whole), dir.Path(), std::nullopt);
  const RunStats second = RunShard(JobText(split), dir.Path(), Shard(1, 2), false, nullptr, 1);
  EXPECT_FALSE(fs::exists(split + "/manifest.json"))
      << "a shard does not write the folder's manifest";
  const RunStats first = RunShard(JobText(split), dir.Path(), Shard(0, 2));
  EXPECT_EQ(second.table_source, TableSource::kBuilt);
  EXPECT_EQ(first.table_source, TableSource::kCache) << "the second shard reads the first's table";
  const MergeResult m = MergeShards(split, false);
  EXPECT_EQ(m.shards, 2);
  EXPECT_EQ(m.hogels, 30);
  EXPECT_TRUE(m.missing.empty());
  EXPECT_EQ(test::ReadText(split + "/manifest.json"), test::ReadText(whole + "/manifest.json"));
  EXPECT_EQ(OutputFiles(split), OutputFiles(whole));
  // The stats add the shards up and keep each.
  const nlohmann::json stats = nlohmann::json::parse(test::ReadText(split + "/stats.json"));
  EXPECT_EQ(stats["hogels"], 30);
  EXPECT_EQ(stats["files"].get<int64_t>(), first.files + second.files);
  ASSERT_EQ(stats["shards"].size(), 2u);
  EXPECT_EQ(stats["shards"][0]["name"], "0000-0002");
  EXPECT_EQ(stats["shards"][1]["stats"]["hogels"], 18);
  EXPECT_EQ(ReadStats(split + "/stats.json").hogels, 30);
  EXPECT_TRUE(fs::exists(split + "/job.resolved.toml"));
  EXPECT_EQ(VerifyOutput(split, false, std::make_unique<Progress>().get()).problems.size(), 0u);
  // A whole run into the merged folder afterwards replaces everything, the shards' records too.
  RunShard(JobText(split), dir.Path(), std::nullopt);
  EXPECT_FALSE(fs::exists(split + "/shards/0000-0002.journal"));
  EXPECT_EQ(OutputFiles(split), OutputFiles(whole));
}

// Adaptive DPP over shards: the same bytes (mixed-level light-field files too), and merged stats
// that take the fewest and most samples per hogel across shards and add the rest.
TEST(Shards, AdaptiveDppShardsMergeToTheBytesOfOneRun) {
  test::TempDir dir;
  auto text = [](const std::string& out) {
    std::string t = JobText(out);
    const std::string match = "match_2pp = [32, 24]";
    return t.replace(t.find(match), match.size(), "adaptive = { max_level = 5, tolerance = 0.02 }");
  };
  const std::string whole = dir.File("whole"), split = dir.File("split");
  const RunStats one = RunShard(text(whole), dir.Path(), std::nullopt, false, nullptr, 1);
  const RunStats a = RunShard(text(split), dir.Path(), Shard(0, 3));
  const RunStats b = RunShard(text(split), dir.Path(), Shard(1, 3));
  const RunStats c = RunShard(text(split), dir.Path(), Shard(2, 3));
  MergeShards(split, false);
  EXPECT_EQ(OutputFiles(split), OutputFiles(whole));
  const RunStats merged = ReadStats(split + "/stats.json");
  EXPECT_EQ(merged.adaptive_samples_min, one.adaptive_samples_min);
  EXPECT_EQ(merged.adaptive_samples_min,
            std::min({a.adaptive_samples_min, b.adaptive_samples_min, c.adaptive_samples_min}));
  EXPECT_EQ(merged.adaptive_samples_max, one.adaptive_samples_max);
  EXPECT_EQ(merged.adaptive_leaves, one.adaptive_leaves);
  EXPECT_EQ(merged.adaptive_leaves, a.adaptive_leaves + b.adaptive_leaves + c.adaptive_leaves);
  EXPECT_EQ(merged.adaptive_samples_by_level, one.adaptive_samples_by_level);
  EXPECT_LT(one.adaptive_samples_min, one.adaptive_samples_max);
}

TEST(Shards, PlannedShardsChooseAlikeAndMergeToTheBytesOfOneRun) {
  // name = "auto": every shard plans alone, on the whole grid's sample, and must choose what the
  // single run chooses, the simplification decision included (the duck has 4 212 triangles, so
  // it is considered; on this small grid it cannot pay and is not tried).
  test::TempDir dir;
  auto text = [](const std::string& out) {
    std::string t = JobText(out);
    const std::string method =
        "[method]\nname = \"dpp\"\nmatch_2pp = [32, 24]\nkeep_lightfield = true\n";
    return t.replace(t.find(method), method.size(), "[method]\nname = \"auto\"\n");
  };
  const std::string whole = dir.File("whole"), split = dir.File("split");
  const RunStats one = RunShard(text(whole), dir.Path(), std::nullopt, false, nullptr, 1);
  std::set<std::string> choices{one.planner_choice};
  for (int i = 0; i < 3; ++i)
    choices.insert(RunShard(text(split), dir.Path(), Shard(i, 3)).planner_choice);
  EXPECT_EQ(choices.size(), 1u) << *choices.begin() << " and " << *choices.rbegin();
  MergeShards(split, false);
  EXPECT_EQ(OutputFiles(split), OutputFiles(whole));
  EXPECT_EQ(one.planner.end()[-2].rfind("simplify: not tried", 0), 0u) << one.planner.end()[-2];
}

TEST(Shards, AShardTouchesNothingOutsideItsRectangle) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunShard(JobText(out), dir.Path(), Shard(1, 2));
  // Everything shard 1 wrote, with modification times: rendering shard 0 (fresh, again fresh,
  // interrupted, resumed) must leave all of it exactly as it is.
  // The row a file belongs to: ROW/COL.png, depth/ROW/COL.exr, lightfield/ROW/COL.hls,
  // pyramid/F/ROW/COL.tif.
  auto row_of = [](const std::string& rel) {
    std::vector<std::string> parts;
    for (size_t at = 0; at <= rel.size();) {
      const size_t slash = std::min(rel.find('/', at), rel.size());
      parts.push_back(rel.substr(at, slash - at));
      at = slash + 1;
    }
    const size_t i = parts[0] == "depth" || parts[0] == "lightfield" ? 1
                     : parts[0] == "pyramid"                         ? 2
                                                                     : 0;
    return parts.size() == i + 2 ? std::atoi(parts[i].c_str()) : -1;
  };
  auto snapshot = [&] {
    std::map<std::string, std::string> s;
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      const std::string rel = fs::relative(e.path(), out).string();
      const int row = row_of(rel);
      const bool of_shard_1 = (row >= 2 && row < 5) || rel.rfind("shards/0002-0005", 0) == 0;
      if (e.is_regular_file() && of_shard_1) {
        s[rel] = HashHex(HashFile(e.path().string())) + " " +
                 std::to_string(fs::last_write_time(e.path()).time_since_epoch().count());
      }
    }
    return s;
  };
  const auto before = snapshot();
  ASSERT_GT(before.size(), 18u * 3);
  RunShard(JobText(out), dir.Path(), Shard(0, 2));
  RunShard(JobText(out), dir.Path(), Shard(0, 2));
  Progress progress;
  progress.StopAfter(3);
  EXPECT_THROW(RunShard(JobText(out), dir.Path(), Shard(0, 2), false, &progress), RuntimeError);
  RunShard(JobText(out), dir.Path(), Shard(0, 2), /*resume=*/true);
  EXPECT_EQ(snapshot(), before);
  // A shard of another job into the same rows of shard 0: shard 1 is still untouched, and merge
  // names the two jobs.
  RunShard(JobText(out, "0.5, 0.5, 0.5"), dir.Path(), Shard(0, 2));
  EXPECT_EQ(snapshot(), before);
  EXPECT_NE(ErrorOf([&] { MergeShards(out, false); }).find("are different jobs"),
            std::string::npos);
}

TEST(Shards, MergeRefusesOverlapsGapsAndUnfinishedShards) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunShard(JobText(out), dir.Path(), Shard(0, 2));
  const std::string gap = ErrorOf([&] { MergeShards(out, false); });
  EXPECT_NE(gap.find("18 of the 30 hogels are in no shard (the first: column 0, row 2)"),
            std::string::npos)
      << gap;
  EXPECT_FALSE(fs::exists(out + "/manifest.json")) << "a refused merge writes nothing";
  // An unfinished shard (interrupted): refused by name; --allow-missing merges what it finished.
  Progress progress;
  progress.StopAfter(4);
  EXPECT_THROW(RunShard(JobText(out), dir.Path(), Shard(1, 2), false, &progress), RuntimeError);
  const std::string unfinished = ErrorOf([&] { MergeShards(out, false); });
  EXPECT_NE(unfinished.find("shard 0002-0005 (rows 2-4, columns 0-5) has not finished"),
            std::string::npos)
      << unfinished;
  const MergeResult partial = MergeShards(out, true);
  EXPECT_GE(partial.hogels, 12 + 4);
  EXPECT_EQ(partial.hogels + int64_t(partial.missing.size()), 30);
  EXPECT_EQ(partial.warnings.size(), 1u);
  const VerifyResult v = VerifyOutput(out, false, std::make_unique<Progress>().get());
  EXPECT_EQ(v.uncovered, int64_t(partial.missing.size()));
  EXPECT_EQ(v.missing + v.corrupt, 0);
  // Overlapping shards: rows 1-2 against shard 0's rows 0-1.
  RunShard(JobText(out), dir.Path(), Shard(1, 2), /*resume=*/true);
  RunShard(JobText(out), dir.Path(), HogelRect{0, 1, 6, 3});
  const std::string overlap = ErrorOf([&] { MergeShards(out, false); });
  EXPECT_NE(overlap.find("overlap"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find("0001-0003"), std::string::npos) << overlap;
}

TEST(Shards, LocksKeepShardsApartAndWholeRunsOut) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunShard(JobText(out), dir.Path(), Shard(0, 2));
  const OutputDir folder = OutputDir::Open(out, false);
  const std::optional<OutputDir> shards = folder.Subfolder("shards", false);
  ASSERT_TRUE(shards);
  {
    // Another process running rows 1-2 (its lock held): an overlapping shard is refused, a
    // disjoint one runs.
    FolderLock running(*shards, "0001-0003.lock");
    EXPECT_TRUE(FolderLock::Held(*shards, "0001-0003.lock"));
    EXPECT_FALSE(FolderLock::Held(*shards, "0002-0003.lock"));
    std::string refused;
    std::thread t(
        [&] { refused = ErrorOf([&] { RunShard(JobText(out), dir.Path(), Shard(0, 2)); }); });
    t.join();
    EXPECT_NE(refused.find("shard 0001-0003 is running and overlaps"), std::string::npos)
        << refused;
    RunShard(JobText(out), dir.Path(), HogelRect{0, 3, 6, 5});
  }
  {
    // A shard holds the folder shared: a whole run and a merge wait for none of it.
    FolderLock shard(folder, ".hogel.lock", LockMode::kShared);
    EXPECT_NE(ErrorOf([&] {
                RunShard(JobText(out), dir.Path(), std::nullopt);
              }).find("another hogel run"),
              std::string::npos);
    EXPECT_NE(ErrorOf([&] { MergeShards(out, true); }).find("another hogel run"),
              std::string::npos);
    RunShard(JobText(out), dir.Path(), HogelRect{0, 2, 6, 3});  // shards share it
  }
  EXPECT_EQ(MergeShards(out, false).hogels, 30);
}

TEST(Shards, AnInterruptedShardResumesWhileAnotherRuns) {
  test::TempDir dir;
  const std::string whole = dir.File("whole"), out = dir.File("out");
  RunShard(JobText(whole), dir.Path(), std::nullopt);
  Progress progress;
  progress.StopAfter(5);
  EXPECT_THROW(RunShard(JobText(out), dir.Path(), Shard(0, 2), false, &progress), RuntimeError);
  std::thread other([&] { RunShard(JobText(out), dir.Path(), Shard(1, 2), false, nullptr, 1); });
  const RunStats resumed =
      RunShard(JobText(out), dir.Path(), Shard(0, 2), /*resume=*/true, nullptr, 1);
  other.join();
  EXPECT_GE(resumed.hogels_resumed, 5);  // the hogels in flight when it stopped finish too
  EXPECT_LT(resumed.hogels_resumed, 12);
  MergeShards(out, false);
  EXPECT_EQ(test::ReadText(out + "/manifest.json"), test::ReadText(whole + "/manifest.json"));
  EXPECT_EQ(OutputFiles(out), OutputFiles(whole));
}

TEST(Shards, VerifyFindsAlteredAndMissingFiles) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  RunShard(JobText(out), dir.Path(), std::nullopt);
  Progress p1;
  VerifyResult ok = VerifyOutput(out, false, &p1);
  EXPECT_TRUE(ok.problems.empty());
  EXPECT_GT(ok.files, 30 * 3);
  EXPECT_GT(ok.bytes, 0);
  // One flipped byte in a printer file, one missing depth file.
  const std::string hogel = out + "/03/04.png", depth = out + "/depth/01/02.exr";
  std::string bytes = test::ReadText(hogel);
  bytes[bytes.size() / 2] ^= 0x01;
  test::WriteText(hogel, bytes);
  fs::remove(depth);
  Progress p2;
  VerifyResult bad = VerifyOutput(out, false, &p2);
  EXPECT_EQ(bad.corrupt, 1);
  EXPECT_EQ(bad.missing, 1);
  ASSERT_EQ(bad.problems.size(), 2u);
  const std::string all = bad.problems[0] + "\n" + bad.problems[1];
  EXPECT_NE(all.find("corrupt  " + hogel + " (hogel (4, 3))"), std::string::npos) << all;
  EXPECT_NE(all.find("missing  " + depth + " (hogel (2, 1))"), std::string::npos) << all;
  test::CommandResult cli = test::RunHogel("verify --quiet " + out);
  EXPECT_EQ(cli.exit_code, 1) << cli.output;
  EXPECT_NE(cli.output.find("1 missing, 1 corrupt"), std::string::npos) << cli.output;
}

// `plan --estimate`: a 3 x 3 sample rendered through the real writer, scaled to the grid, its
// temporary folder gone; bytes and time in the range of a real run's.
TEST(Shards, PlanEstimatesFromARenderedSample) {
  test::TempDir dir;
  const std::string out = dir.File("out");
  const Job job = ParseJob(JobText(out), "job.toml", dir.Path());
  auto temp_folders = [] {
    int n = 0;
    for (const auto& e : fs::directory_iterator("/tmp"))
      n += e.path().filename().string().rfind("hogel-estimate-", 0) == 0;
    return n;
  };
  const int before = temp_folders();
  const JobEstimate e = EstimateJob(job, {1, 2, 8}, 2);
  EXPECT_EQ(temp_folders(), before);
  EXPECT_FALSE(fs::exists(out)) << "an estimate writes nothing into the job's folder";
  EXPECT_EQ(e.sample_hogels, 9);
  EXPECT_GT(e.bytes_per_hogel, 0) << "the sample rendered and wrote its files";
  EXPECT_GT(e.free_bytes, 0);
  // The walls follow the stated rule (fixed + hogels x per hogel / nodes) for each node count,
  // whatever this machine's speed: so more nodes never take longer.
  ASSERT_EQ(e.walls.size(), 3u);
  const int64_t hogels = int64_t(job.hogels_x) * job.hogels_y;
  for (size_t i = 0; i < e.walls.size(); ++i) {
    EXPECT_EQ(e.walls[i].nodes, std::vector<int>({1, 2, 8})[i]);
    EXPECT_DOUBLE_EQ(e.walls[i].wall_s,
                     e.fixed_s + double(hogels) * e.per_hogel_s / e.walls[i].nodes);
  }
  const RunStats real = RunShard(JobText(out), dir.Path(), std::nullopt);
  const int64_t bytes =
      real.bytes_on_disk + real.depth_bytes + real.pyramid_bytes + real.lightfield_bytes;
  EXPECT_GT(e.output_bytes, bytes / 2);
  EXPECT_LT(e.output_bytes, bytes * 2);
  const std::string text = FormatEstimate(job, e);
  EXPECT_NE(text.find("8 nodes like this one"), std::string::npos) << text;
  test::WriteText(dir.File("job.toml"), JobText(out));
  const test::CommandResult cli =
      test::RunHogel("plan --estimate --nodes 3 --json " + dir.File("job.toml"));
  EXPECT_EQ(cli.exit_code, 0) << cli.output;
  EXPECT_NE(cli.output.find("\"nodes\": 3"), std::string::npos) << cli.output;
}

}  // namespace
}  // namespace hogel
