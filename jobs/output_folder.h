// The run's side of the output folder: what a fresh run removes, what a resumed run keeps, and the
// names hogel reserves. Everything goes through OutputDir (no link below the folder is followed)
// and is called only after the job, its scene and its resources have been checked, so that a run
// refused for bad input leaves the folder exactly as it was.
#pragma once

#include <string>
#include <vector>

#include "formats/hogel_writer.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "jobs/job.h"

namespace hogel {

inline constexpr const char* kResolvedJobName = "job.resolved.toml";

// What this run writes, and where.
// The preview-pyramid levels a job writes (formats/pyramid.h): none when output.preview_pyramid
// is off.
std::vector<int> PyramidFactorsOf(const Job& job);
OutputSpec MakeOutputSpec(const Job& job, const HogelRect& rect, const std::string& job_hash);

// Throws RuntimeError when a name hogel writes in the folder (manifest.json, stats.json, the
// journal, job.resolved.toml, lightfield/, depth/) is a link or of the wrong kind.
void CheckReservedNames(const OutputDir& dir);

// The entries of every list in the folder — manifest.json, manifest.journal, the shards' journals —
// of job `hash` (kAnyJob: any). Throws RuntimeError for a list of another job, or unreadable.
std::vector<ManifestEntry> ListedEntries(const OutputDir& dir, const std::string& hash,
                                         const GridBounds& bounds);

// A fresh run of the whole grid: removes the files the folder's lists name — only regular files
// of hogel's formats whose size and checksum still match, never through a link — then the
// manifest, stats and journal, and the shards' journals and stats. Unreadable lists remove
// nothing. Returns the number removed.
int64_t RemovePreviousRun(const OutputDir& dir);
// A fresh shard (jobs/shards.h): the same for the listed files inside `rect` only, and the
// shard's own journal and stats. Throws RuntimeError, before removing anything, when a listed
// file holds hogels inside and outside `rect` (a per-row file of other columns).
int64_t RemoveShardRect(const OutputDir& dir, const HogelRect& rect, const std::string& shard,
                        const GridBounds& bounds);
// A fresh shard in a folder whose manifest.json is another job's (or unreadable): that manifest
// and stats.json no longer describe the folder, and go.
void RemoveListsOfAnotherJob(const OutputDir& dir, const std::string& hash,
                             const GridBounds& bounds);
// The shards' journals, stats and job files (a whole-grid run, which holds the folder).
void RemoveShardLists(const OutputDir& dir);
// Throws RuntimeError when another shard whose rectangle overlaps `rect` (a row of it, `per_row`)
// is running: its lock in `shards` is held.
void CheckNoOverlappingShardRuns(const OutputDir& shards, const std::string& name,
                                 const HogelRect& rect, const Job& job, bool per_row);

// A resumed run: the journal and manifest entries (of this job hash) that are still intact and are
// exactly the files this job would write for their hogels (path, row, columns). Throws
// RuntimeError when the folder holds another job, or when a per-row file this run would rewrite
// holds other columns than this run's.
std::vector<ManifestEntry> ResumableEntries(const OutputDir& dir, const Job& job,
                                            const OutputSpec& spec, const std::string& job_hash);

}  // namespace hogel
