// The output folder of a run, as a map. Every name hogel keeps in a run folder for itself, the
// paths of the files it derives from a hogel index, and the rule that keeps a printer's file
// pattern out of them, in one place: every reader and writer of a run folder (the runner, shards,
// merge, verify, the preview, the table cache) takes its names from here.
//
//   manifest.json       what the folder holds, written last (formats/manifest.h)
//   manifest.journal    the files finished so far while a run goes on; --resume reads it
//   stats.json          what the run cost (formats/stats_file.h)
//   job.resolved.toml   the job as it ran, every default spelled out
//   .hogel.lock         held while a run or a merge writes the folder
//   lightfield/         a kept DPP light field: directions.hdt, ROW/COL.hls (formats/lightfield.h)
//   depth/              depth images, under the printer's own pattern
//   pyramid/            reduced copies for previews: F/ROW/COL.tif (formats/pyramid.h)
//   cache/              tables kept between runs: KIND-HASH.table (jobs/table_cache.h)
//   shards/             per shard NAME: NAME.lock, NAME.job.toml, NAME.journal, NAME.stats.json
//   preview/, preview.* what `hogel preview` writes: a sweep; one view and its metrics; hogels
// and every file's temporary twin NAME.partial while it is written. Everything else in the folder
// is the printer's files, named by its pattern — which may therefore not name any of the above.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "common/file_io.h"
#include "common/image.h"
#include "printers/profile.h"

namespace hogel {

inline constexpr const char* kManifestName = "manifest.json";
inline constexpr const char* kJournalName = "manifest.journal";
inline constexpr const char* kStatsName = "stats.json";
inline constexpr const char* kResolvedJobName = "job.resolved.toml";
inline constexpr const char* kLockName = ".hogel.lock";
inline constexpr const char* kLightFieldDir = "lightfield";
inline constexpr const char* kDepthDir = "depth";
inline constexpr const char* kPyramidDir = "pyramid";
inline constexpr const char* kCacheDir = "cache";
inline constexpr const char* kShardsDir = "shards";
inline constexpr const char* kPreviewDir = "preview";
// The suffix of a file being written (formats/output_dir.h).
inline constexpr const char* kTempSuffix = ".partial";

// lightfield/directions.hdt and lightfield/ROW/COL.hls (4-digit row and column).
inline constexpr const char* kDirectionTableName = "lightfield/directions.hdt";
std::string HogelSamplesPath(HogelIndex h);
// pyramid/F/ROW/COL.tif (4-digit row and column).
std::string PyramidPath(int factor, HogelIndex h);
// cache/KIND-HASH.table, HASH the XXH3-64 of `key`.
std::string CacheTablePath(const std::string& kind, const std::string& key);
// shards/NAME + suffix.
inline constexpr std::string_view kShardJournal = ".journal", kShardStats = ".stats.json",
                                  kShardLock = ".lock", kShardJob = ".job.toml";
std::string ShardPath(const std::string& name, std::string_view suffix);
// A shard's NAME is its rectangle: "R0-R1" for whole rows (4-digit, half-open), "R0-R1.C0-C1"
// otherwise.
struct ShardName {
  static std::string Of(const HogelRect& rect, int grid_nx);
  // The rectangle a name stands for; nullopt when `name` is not one (one spelling per
  // rectangle), or lies outside an nx x ny grid.
  static std::optional<HogelRect> Parse(std::string_view name, int grid_nx, int grid_ny);
};
// preview/hogel_COL_ROW: the stem of `hogel preview --hogel`'s images.
std::string HogelPreviewStem(HogelIndex h);

// How a run names its printer and depth files: the profile's pattern over the grid.
struct FileNaming {
  Layout layout = Layout::kPerHogel;
  std::string pattern;  // the printer profile's file pattern (printers/file_pattern.h)
  FileFormat format = FileFormat::kTiff;
  FileFormat depth_format = FileFormat::kExr;
  int grid_nx = 1;  // the whole hologram's columns, for {index}
  // The file of hogel h (per_hogel), or of its row (per_row: h is the row's first column).
  std::string Colour(HogelIndex h) const;
  // depth/ and the same pattern, with the depth format's extension.
  std::string Depth(HogelIndex h) const;
  bool operator==(const FileNaming&) const = default;
};

// Why the printer's files may not be at `rel` (a path below the folder): "" when they may. Names
// that are not plain relative paths (common/file_io.h), and names hogel keeps for itself (the list
// above, whatever follows them: "shards/x.tif", "pyramid/4/..."), are refused.
std::string ReservedPathProblem(std::string_view rel);

}  // namespace hogel
