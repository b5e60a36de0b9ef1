#include "jobs/shards.h"

#include <algorithm>
#include <cstdlib>
#include <set>

#include "common/error.h"
#include "jobs/output_folder.h"

namespace hogel {
namespace {

// A non-negative integer of at most 9 digits, else nullopt.
std::optional<int> Digits(const std::string& s) {
  if (s.empty() || s.size() > 9 ||
      !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(s);
}

// I and N of --shard slurm, from the array task's environment; `where` names them.
std::pair<int, int> SlurmTask(std::string* where) {
  auto env = [](const char* name) -> std::optional<int> {
    const char* v = std::getenv(name);
    return v ? Digits(v) : std::nullopt;
  };
  const std::optional<int> id = env("SLURM_ARRAY_TASK_ID"), min = env("SLURM_ARRAY_TASK_MIN"),
                           n = env("SLURM_ARRAY_TASK_COUNT");
  if (!id || !n) {
    throw InputError("--shard",
                     "is \"slurm\", but SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT "
                     "are not set (run it as a task of a Slurm array job: sbatch "
                     "--array=0-N)");
  }
  *where = "--shard slurm (SLURM_ARRAY_TASK_ID " + std::to_string(*id) + ", SLURM_ARRAY_TASK_MIN " +
           std::to_string(min.value_or(0)) + ", SLURM_ARRAY_TASK_COUNT " + std::to_string(*n) + ")";
  return {*id - min.value_or(0), *n};
}

// The whole-run lists in the folder (manifest.json, manifest.journal) whose job is not `hash`, or
// that cannot be read: another job's finished or interrupted run of the whole grid.
std::vector<std::string> ForeignLists(const OutputDir& dir, const std::string& hash) {
  std::vector<std::string> foreign;
  for (const std::string rel : {kManifestName, kJournalName}) {
    std::optional<std::string> text;
    try {
      text = dir.Read(rel, MaxManifestBytes(kAnyGrid));
    } catch (const RuntimeError&) {
      foreign.push_back(rel);
      continue;
    }
    if (!text) continue;
    // A journal's first line, or the manifest, holds the hash.
    const std::string head =
        rel == std::string(kManifestName) ? *text : text->substr(0, text->find('\n'));
    if (JobHashOf(head) != hash) foreign.push_back(rel);
  }
  return foreign;
}

}  // namespace

HogelRect ShardRows(const std::string& spec, int nx, int ny) {
  int index = 0, count = 0;
  std::string where = "--shard";
  if (spec == "slurm") {
    std::tie(index, count) = SlurmTask(&where);
  } else {
    const size_t slash = spec.find('/');
    const std::optional<int> i =
        slash == std::string::npos ? std::nullopt : Digits(spec.substr(0, slash));
    const std::optional<int> n =
        slash == std::string::npos ? std::nullopt : Digits(spec.substr(slash + 1));
    if (!i || !n) {
      throw InputError("--shard",
                       "is \"" + spec + "\"; expected I/N (shard I of N, 0 <= I < N) or slurm");
    }
    index = *i;
    count = *n;
  }
  if (count < 1 || count > ny || index < 0 || index >= count) {
    throw InputError(where, "is shard " + std::to_string(index) + " of " + std::to_string(count) +
                                "; expected 0 <= I < N <= " + std::to_string(ny) +
                                " (the grid's rows: a shard is a block of whole rows)");
  }
  const int row0 = int(int64_t(index) * ny / count), row1 = int(int64_t(index + 1) * ny / count);
  return HogelRect{0, row0, nx, row1};
}

bool ShardsOverlap(const HogelRect& a, const HogelRect& b, bool per_row) {
  const bool rows = a.row0 < b.row1 && b.row0 < a.row1;
  return rows && (per_row || (a.col0 < b.col1 && b.col0 < a.col1));
}

void CheckNoOverlappingShardRuns(const OutputDir& dir, const std::string& name,
                                 const HogelRect& rect, const GridBounds& grid, bool per_row) {
  const std::optional<OutputDir> shards = dir.Subfolder(kShardsDir, /*create=*/false);
  if (!shards) return;
  for (const std::string& other : ShardsWith(dir, kShardLock)) {
    if (other == name) continue;
    const std::string f = other + std::string(kShardLock);
    const std::optional<HogelRect> r = ShardName::Parse(other, grid.nx, grid.ny);
    if (r && ShardsOverlap(rect, *r, per_row) && FolderLock::Held(*shards, f)) {
      throw RuntimeError(shards->Display(f) + ": shard " + other +
                         " is running and overlaps this one (" + name +
                         (per_row ? "; a per-row printer's shards may not share a row" : "") +
                         "): wait for it, or render another rectangle");
    }
  }
}

void CheckFolderIsForShardsOf(const OutputDir& dir, const std::string& job_hash) {
  if (const std::vector<std::string> foreign = ForeignLists(dir, job_hash); !foreign.empty()) {
    throw RuntimeError(dir.Display(foreign.front()) +
                       " is another job's run of the whole grid (or cannot be read): a shard "
                       "owns only its rectangle and removes nothing of that run; write to another "
                       "folder, or run the whole job there (which replaces the other run)");
  }
}

int64_t PrepareFreshShard(const OutputDir& dir, const ManifestHeader& header, const HogelRect& rect,
                          const std::string& name) {
  // Other shards' lists may be of an earlier version of the job: their files inside this
  // rectangle are this shard's to replace, as they would be its own.
  const GridBounds bounds{header.grid_nx, header.grid_ny};
  std::vector<ManifestEntry> listed;
  try {
    listed = ListedEntries(dir, kAnyJob, bounds);
  } catch (const std::runtime_error&) {
    listed.clear();  // unreadable lists: remove nothing they name
  }
  auto inside = [&](const ManifestEntry& e) {
    return e.kind != FileKind::kDirectionTable && e.row >= rect.row0 && e.row < rect.row1 &&
           e.col0 >= rect.col0 && e.col1 <= rect.col1;
  };
  // The files this shard writes whose names do not depend on the column (per-row files).
  std::set<std::string> mine;
  const FileNaming naming = header.Naming();
  for (int r = rect.row0; r < rect.row1; ++r) {
    mine.insert(naming.Colour({rect.col0, r}));
    if (header.depth) mine.insert(naming.Depth({rect.col0, r}));
  }
  // A file holding hogels both inside and outside the rectangle (a per-row file of more or other
  // columns) would be rewritten with only this shard's: refused before anything is removed.
  for (const ManifestEntry& e : listed) {
    const bool touches = e.kind != FileKind::kDirectionTable && e.row >= rect.row0 &&
                         e.row < rect.row1 && e.col0 < rect.col1 && rect.col0 < e.col1;
    if (inside(e) || !(touches || mine.count(e.path)) || !Intact(dir, e)) continue;
    throw RuntimeError(dir.Display(e.path) + " holds columns " + std::to_string(e.col0) + "-" +
                       std::to_string(e.col1 - 1) + " of row " + std::to_string(e.row) +
                       "; this shard renders columns " + std::to_string(rect.col0) + "-" +
                       std::to_string(rect.col1 - 1) +
                       " and would rewrite it without the others: printer files hold whole rows "
                       "of a shard, so render the same columns (or whole rows)");
  }
  int64_t removed = 0;
  for (const ManifestEntry& e : listed) {
    if (inside(e)) removed += RemoveListed(dir, e);
  }
  for (std::string_view suffix : {kShardJournal, kShardStats})
    dir.RemoveFile(ShardPath(name, suffix));
  return removed;
}

}  // namespace hogel
