// The run's side of the output folder, whatever kind of run it is: the header its manifest will
// carry, what a fresh run removes, what a resumed run keeps, and the checks on hogel's own names.
// Everything goes through OutputDir (no link below the folder is followed) and is called only
// after the job, its scene and its resources have been checked, so that a run refused for bad
// input leaves the folder exactly as it was. The kinds of run that use these are in
// jobs/run_session.h; shards' own rules in jobs/shards.h.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "jobs/job.h"

namespace hogel {

// The preview-pyramid levels a job writes (formats/pyramid.h): none when output.preview_pyramid
// is off.
std::vector<int> PyramidFactorsOf(const Job& job);
// What the manifest of `job`'s files says beside them. `depth_scale_mm`: mm per 16-bit depth
// code (formats/encode.h DepthScaleMm); `scene_depth_mm`: the largest |z| of the scene's box.
ManifestHeader HeaderOf(const Job& job, const std::string& job_hash,
                        const std::vector<std::string>& warnings, double depth_scale_mm,
                        double scene_depth_mm);

// Throws RuntimeError when a name hogel writes in the folder (manifest.json, stats.json, the
// journal, job.resolved.toml; lightfield/, depth/, pyramid/, cache/, shards/) is a link or of the
// wrong kind.
void CheckReservedNames(const OutputDir& dir);
// Throws RuntimeError, before anything is removed, when a folder on the path of `rel` (a file the
// run will write) is a file or a link: the run could not write its files there.
void CheckCanWrite(const OutputDir& dir, const std::string& rel);

// Whether the regular file at e.path still has the size and checksum `e` records.
bool Intact(const OutputDir& dir, const ManifestEntry& e);
// Removes the file `e` lists when it is one hogel would have written (a regular file of hogel's
// formats, intact); true when it did.
bool RemoveListed(const OutputDir& dir, const ManifestEntry& e);

// The names NAME of the regular files shards/NAME + `suffix` (sorted; none without shards/).
std::vector<std::string> ShardsWith(const OutputDir& dir, std::string_view suffix);
// The entries of every list in the folder — manifest.json, manifest.journal, the shards' journals —
// of job `hash` (kAnyJob: any). Throws RuntimeError for a list of another job, or unreadable.
std::vector<ManifestEntry> ListedEntries(const OutputDir& dir, const std::string& hash,
                                         const GridBounds& bounds);

// A fresh run of the whole grid: removes the files the folder's lists name (RemoveListed), then
// the manifest, stats and journal, and the shards' lists. Unreadable lists remove nothing.
// Returns the number of files removed.
int64_t RemovePreviousRun(const OutputDir& dir);
// The shards' journals, stats and job files (a whole-grid run, which holds the folder).
void RemoveShardLists(const OutputDir& dir);

// A resumed run of the hogels of `rect`: the entries of the folder's lists (of this job) that are
// intact and are exactly the files `header` names for their hogels (formats/manifest.h
// EntryProblem), for hogels whose every file is there. Throws RuntimeError when the folder holds
// another job, or when a per-row file this run would rewrite holds other columns than `rect`'s.
std::vector<ManifestEntry> ResumableEntries(const OutputDir& dir, const ManifestHeader& header,
                                            const HogelRect& rect);

}  // namespace hogel
