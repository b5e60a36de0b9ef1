// `hogel merge OUTDIR`: one manifest for a folder rendered in shards (jobs/shards.h).
#pragma once

#include <string>
#include <vector>

#include "common/image.h"

namespace hogel {

// What `hogel merge` did.
struct MergeResult {
  int shards = 0;
  int64_t hogels = 0;                 // covered by the merged manifest
  std::vector<HogelIndex> missing;    // with allow_missing: hogels no shard finished
  std::vector<std::string> warnings;  // shards that had not finished, taken as far as they got
};
// Writes OUTDIR/manifest.json from the shard journals, and OUTDIR/stats.json combining the
// shards' stats (formats/stats_file.h MergeRunStats; each shard's own under "shards"), and
// job.resolved.toml. Refuses — RuntimeError naming the shards, with the folder left as it was —
// shards of different jobs, or of another job than a manifest.json already there; overlapping
// shards; two shards listing one file differently; a listed file that is not the file its
// header names for its hogels (a journal edited or of another build); a shard that has not
// finished; hogels no shard covers; stats whose sums overflow. With `allow_missing` the
// unfinished shards' finished files are merged and the missing hogels listed. Holds the folder's
// exclusive lock: no shard may be running.
MergeResult MergeShards(const std::string& dir, bool allow_missing);

}  // namespace hogel
