// Shards: runs that render a rectangle of a job's hogels into a folder shared with other shards
// (`hogel run --shard I/N`, `--hogels`, and the ranks of an MPI run), and `hogel merge`, which
// writes the folder's manifest.json and stats.json once every shard has finished.
//
// A shard owns its rectangle: it writes the hogel files of that rectangle and its own files under
// shards/ — NAME.lock while it runs, NAME.job.toml, NAME.journal (the files it finished, with the
// job hash and the manifest's header on the first line), and NAME.stats.json when it is done.
// NAME is the rectangle: "R0-R1" for whole rows (4-digit, half-open), "R0-R1.C0-C1" otherwise.
// A shard never removes or rewrites a file outside its rectangle, and two shards whose rectangles
// (whole rows, for printers that write a file per row) overlap never run at the same time.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "pipeline/adaptive_dpp.h"

namespace hogel {

inline constexpr const char* kShardsDir = "shards";

struct ShardName {
  static std::string Of(const HogelRect& rect, int grid_nx);
  // The rectangle a name stands for; nullopt when `name` is not one, or lies outside the grid.
  static std::optional<HogelRect> Parse(const std::string& name, int grid_nx, int grid_ny);
};
inline constexpr std::string_view kShardJournal = ".journal", kShardStats = ".stats.json",
                                  kShardLock = ".lock", kShardJob = ".job.toml";
inline std::string ShardJournal(const std::string& name) {
  return name + std::string(kShardJournal);
}
inline std::string ShardStats(const std::string& name) {
  return name + std::string(kShardStats);
}
inline std::string ShardLock(const std::string& name) {
  return name + std::string(kShardLock);
}
inline std::string ShardJob(const std::string& name) {
  return name + std::string(kShardJob);
}
// The names NAME of the regular files NAME + `suffix` in `shards` (the shards/ folder), sorted.
std::vector<std::string> ShardsWith(const OutputDir& shards, std::string_view suffix);

// --shard I/N: rows split into N contiguous blocks as equal as can be (block i is rows
// [floor(i ny / N), floor((i + 1) ny / N))). --shard slurm: I and N from the Slurm array job's
// SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT. Throws InputError
// naming --shard (or the variable) and what was expected.
HogelRect ShardRows(const std::string& spec, int grid_nx, int grid_ny);

// Whether two shards' rectangles share a hogel, or (`per_row`) a row.
bool ShardsOverlap(const HogelRect& a, const HogelRect& b, bool per_row);

// The stats of runs of one job's parts (shards, MPI ranks): counts and thread times summed, wall
// times and peak RSS the largest (they ran side by side), warnings once each.
RunStats SumRunStats(const std::vector<RunStats>& runs);
// Adaptive DPP's counts as a run's stats hold them, and back (`levels`: how many levels to
// record, 0 .. max_level). Merging goes through AdaptiveCounts::Add, the one rule for it.
AdaptiveCounts AdaptiveCountsOf(const RunStats& s);
void SetAdaptiveStats(const AdaptiveCounts& counts, size_t levels, RunStats* s);

// What `hogel merge` did.
struct MergeResult {
  int shards = 0;
  int64_t hogels = 0;                 // covered by the merged manifest
  std::vector<HogelIndex> missing;    // with allow_missing: hogels no shard finished
  std::vector<std::string> warnings;  // shards that had not finished, taken as far as they got
};
// Writes OUTDIR/manifest.json from the shard journals, and OUTDIR/stats.json summing the shards'
// stats (counts and thread times summed, walls the largest, each shard's own under "shards"), and
// job.resolved.toml. Refuses — RuntimeError naming the shards — shards of different jobs,
// overlapping shards, two shards listing one file, a shard that has not finished, and hogels no
// shard covers; with `allow_missing` the last two are accepted (an unfinished shard's finished
// files are merged) and listed. Holds the folder's exclusive lock: no shard may be running.
MergeResult MergeShards(const std::string& dir, bool allow_missing);

}  // namespace hogel
