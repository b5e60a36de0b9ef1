// Shards: runs that render a rectangle of a job's hogels into a folder shared with other shards
// (`hogel run --shard I/N`, `--hogels`); `hogel merge` (jobs/merge.h) then writes the folder's
// manifest.json and stats.json once every shard has finished.
//
// A shard owns its rectangle: it writes the hogel files of that rectangle and its own files under
// shards/ (formats/output_layout.h) — NAME.lock while it runs, NAME.job.toml, NAME.journal (the
// files it finished, with the job hash and the manifest's header on the first line), and
// NAME.stats.json when it is done. A shard never removes or rewrites a file outside its
// rectangle, never shares a folder with another job's files, and two shards whose rectangles
// overlap (whole rows, for printers that write a file per row) never run at the same time.
#pragma once

#include <string>
#include <vector>

#include "formats/manifest.h"
#include "formats/output_dir.h"

namespace hogel {

// --shard I/N: rows split into N contiguous blocks as equal as can be (block i is rows
// [floor(i ny / N), floor((i + 1) ny / N))). --shard slurm: I and N from the Slurm array job's
// SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT. Throws InputError
// naming --shard (or the variable) and what was expected.
HogelRect ShardRows(const std::string& spec, int grid_nx, int grid_ny);

// Whether two shards' rectangles share a hogel, or (`per_row`) a row.
bool ShardsOverlap(const HogelRect& a, const HogelRect& b, bool per_row);

// Throws RuntimeError when another shard whose rectangle overlaps `rect` (a row of it, `per_row`)
// is running: its lock in the folder's shards/ is held.
void CheckNoOverlappingShardRuns(const OutputDir& dir, const std::string& name,
                                 const HogelRect& rect, const GridBounds& grid, bool per_row);

// Throws RuntimeError when the folder holds another job's run of the whole grid (its
// manifest.json or manifest.journal, or one that cannot be read): a shard of this job would mix
// its files with that run's. Called before the shard creates anything in the folder.
void CheckFolderIsForShardsOf(const OutputDir& dir, const std::string& job_hash);
// A fresh shard of the job `header` describes, for the hogels of `rect`: refuses (RuntimeError,
// before anything is removed) a listed file this shard would rewrite that holds hogels outside
// `rect` (a per-row file of other columns, or another shard's file of the same row); then removes
// the listed files inside `rect` (of any version of the job) and the shard's own journal and
// stats. Returns the number of files removed.
int64_t PrepareFreshShard(const OutputDir& dir, const ManifestHeader& header, const HogelRect& rect,
                          const std::string& name);

}  // namespace hogel
