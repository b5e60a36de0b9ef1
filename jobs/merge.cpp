#include "jobs/merge.h"

#include <map>
#include <set>

#include "common/error.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "formats/stats_file.h"
#include "jobs/output_folder.h"
#include "jobs/shards.h"

namespace hogel {
namespace {

struct FoundShard {
  std::string name;
  HogelRect rect;
  bool finished = false;
  ParsedJournal journal;
  RunStats stats;
};

std::string RectText(const HogelRect& r) {
  return "rows " + std::to_string(r.row0) + "-" + std::to_string(r.row1 - 1) + ", columns " +
         std::to_string(r.col0) + "-" + std::to_string(r.col1 - 1);
}

// Every shard with a journal: its header, entries (checked against the header) and stats.
std::vector<FoundShard> ReadShards(const OutputDir& dir, const OutputDir& shards_dir) {
  std::vector<FoundShard> shards;
  for (const std::string& name : ShardsWith(dir, kShardJournal)) {
    const std::string file = name + std::string(kShardJournal);
    const std::string where = shards_dir.Display(file);
    std::optional<std::string> text = shards_dir.Read(file, MaxManifestBytes(kAnyGrid));
    if (!text) continue;
    FoundShard s;
    s.name = name;
    s.journal = ParseJournalWithHeader(*text, where, kAnyJob, kAnyGrid);
    if (!s.journal.header) {
      throw RuntimeError(where + ": has no manifest header (written by a whole-grid run?)");
    }
    const ManifestHeader& h = *s.journal.header;
    const std::optional<HogelRect> rect = ShardName::Parse(name, h.grid_nx, h.grid_ny);
    if (!rect) {
      throw RuntimeError(where + ": \"" + name + "\" is not a shard of the " +
                         std::to_string(h.grid_nx) + "x" + std::to_string(h.grid_ny) + " grid");
    }
    s.rect = *rect;
    const std::string stats = name + std::string(kShardStats);
    if (std::optional<std::string> stats_text = shards_dir.Read(stats, 64 << 20)) {
      s.finished = true;
      s.stats = StatsFromText(*stats_text, shards_dir.Display(stats));
    }
    shards.push_back(std::move(s));
  }
  if (shards.empty()) throw RuntimeError(shards_dir.Path() + ": no shard journals to merge");
  return shards;
}

// One job, one header, no overlaps, no shard unfinished (unless allowed); and a manifest already
// in the folder is this job's.
void CheckShards(const OutputDir& dir, const std::vector<FoundShard>& shards, bool allow_missing,
                 MergeResult* result) {
  const FoundShard& first = shards.front();
  for (const FoundShard& s : shards) {
    if (s.journal.job_hash != first.journal.job_hash) {
      throw RuntimeError("shards " + first.name + " and " + s.name + " are different jobs (hash " +
                         first.journal.job_hash.substr(0, 16) + "... and " +
                         s.journal.job_hash.substr(0, 16) +
                         "...): merge only the shards of one job (remove the other's files under " +
                         dir.Display(kShardsDir) + ", or render it again)");
    }
    if (!(*s.journal.header == *first.journal.header)) {
      throw RuntimeError("shards " + first.name + " and " + s.name +
                         " describe their output differently (another build or other warnings); "
                         "render them again with the same hogel");
    }
  }
  if (std::optional<std::string> text = dir.Read(kManifestName, MaxManifestBytes(kAnyGrid))) {
    if (JobHashOf(*text) != first.journal.job_hash) {
      throw RuntimeError(dir.Display(kManifestName) +
                         " is the manifest of another job than the shards': merging would replace "
                         "it; merge into the folder the shards were rendered for, or remove it");
    }
  }
  for (size_t i = 0; i < shards.size(); ++i) {
    for (size_t j = i + 1; j < shards.size(); ++j) {
      if (!ShardsOverlap(shards[i].rect, shards[j].rect, false)) continue;
      throw RuntimeError("shards " + shards[i].name + " (" + RectText(shards[i].rect) + ") and " +
                         shards[j].name + " (" + RectText(shards[j].rect) +
                         ") overlap: remove the one that is not part of this render (its files "
                         "under " +
                         dir.Display(kShardsDir) + ")");
    }
  }
  for (const FoundShard& s : shards) {
    if (s.finished) continue;
    if (!allow_missing) {
      throw RuntimeError("shard " + s.name + " (" + RectText(s.rect) + ") has not finished (" +
                         dir.Display(ShardPath(s.name, kShardStats)) +
                         " is missing): run it again with --resume, or merge with --allow-missing");
    }
    result->warnings.push_back("shard " + s.name +
                               " had not finished: its finished files are merged");
  }
}

// Each path listed once (the same entry where shards share a file, as a kept light field's
// direction table), each inside its shard.
std::map<std::string, ManifestEntry> EntriesByPath(const std::vector<FoundShard>& shards,
                                                   bool per_row) {
  std::map<std::string, std::pair<ManifestEntry, std::string>> by_path;  // entry, shard
  for (const FoundShard& s : shards) {
    std::map<std::string, ManifestEntry> own;  // a resumed shard lists a file again: the last wins
    for (const ManifestEntry& e : s.journal.entries) {
      const bool shared = e.kind == FileKind::kDirectionTable;
      if (!shared && (e.row < s.rect.row0 || e.row >= s.rect.row1 || e.col0 < s.rect.col0 ||
                      e.col1 > s.rect.col1)) {
        throw RuntimeError("shard " + s.name + " lists " + e.path + " (row " +
                           std::to_string(e.row) + ") outside its rectangle (" + RectText(s.rect) +
                           ")");
      }
      own[e.path] = e;
    }
    for (auto& [p, e] : own) {
      auto [it, inserted] = by_path.try_emplace(p, e, s.name);
      if (inserted || it->second.first == e) continue;
      throw RuntimeError(
          "shards " + it->second.second + " and " + s.name + " both list " + p +
          ", with different contents" +
          (per_row ? " (a per-row printer file holds every column a shard renders)" : "") +
          ": render one of them again");
    }
  }
  std::map<std::string, ManifestEntry> out;
  for (auto& [p, listed] : by_path) out.emplace(p, std::move(listed.first));
  return out;
}

// The listed files still on disk with their size (`hogel verify` reads every one), and the
// hogels no printer file covers.
std::vector<ManifestEntry> PresentEntries(const OutputDir& dir,
                                          const std::map<std::string, ManifestEntry>& by_path,
                                          const ManifestHeader& header, bool allow_missing,
                                          MergeResult* result) {
  std::vector<ManifestEntry> entries;
  std::set<std::pair<int, int>> covered;
  for (const auto& [p, e] : by_path) {
    const std::optional<int64_t> size = dir.SizeOf(p);
    if (!size || *size != e.bytes) {
      if (!allow_missing) {
        throw RuntimeError(
            dir.Display(p) + ": listed by a shard but " + (size ? "of another size" : "missing") +
            ": render its shard again with --resume (or merge with --allow-missing)");
      }
      result->warnings.push_back(dir.Display(p) + (size ? " changed size" : " is missing") +
                                 ": left out");
      continue;
    }
    if (e.kind == FileKind::kHogelImage) {
      for (int c = e.col0; c < e.col1; ++c) covered.insert({c, e.row});
    }
    entries.push_back(e);
  }
  for (int r = 0; r < header.grid_ny; ++r) {
    for (int c = 0; c < header.grid_nx; ++c) {
      if (!covered.count({c, r})) result->missing.push_back({c, r});
    }
  }
  result->hogels = int64_t(covered.size());
  if (!result->missing.empty() && !allow_missing) {
    const HogelIndex m = result->missing.front();
    throw RuntimeError(std::to_string(result->missing.size()) + " of the " +
                       std::to_string(int64_t(header.grid_nx) * header.grid_ny) +
                       " hogels are in no shard (the first: column " + std::to_string(m.col) +
                       ", row " + std::to_string(m.row) +
                       "): render the missing rows, or merge with --allow-missing");
  }
  return entries;
}

// stats.json of the finished shards: combined, and each shard's own under "shards".
nlohmann::json MergedStats(const std::vector<FoundShard>& shards) {
  std::vector<RunStats> runs;
  nlohmann::json each = nlohmann::json::array();
  for (const FoundShard& s : shards) {
    if (!s.finished) continue;
    runs.push_back(s.stats);
    each.push_back({{"name", s.name},
                    {"rows", {s.rect.row0, s.rect.row1}},
                    {"cols", {s.rect.col0, s.rect.col1}},
                    {"stats", StatsToJson(s.stats)}});
  }
  if (runs.empty()) return nullptr;
  nlohmann::json stats;
  try {
    stats = StatsToJson(MergeRunStats(runs));
  } catch (const RuntimeError& e) {
    throw RuntimeError(std::string("merge: ") + e.what());
  }
  stats["shards"] = each;
  return stats;
}

}  // namespace

MergeResult MergeShards(const std::string& path, bool allow_missing) {
  const OutputDir dir = OutputDir::Open(path, /*create=*/false);
  FolderLock lock(dir);
  CheckReservedNames(dir);
  const std::optional<OutputDir> shards_dir = dir.Subfolder(kShardsDir, /*create=*/false);
  if (!shards_dir) {
    throw RuntimeError(dir.Display(kShardsDir) +
                       ": no shards to merge (render with --shard I/N or --hogels first)");
  }
  MergeResult result;
  const std::vector<FoundShard> shards = ReadShards(dir, *shards_dir);
  CheckShards(dir, shards, allow_missing, &result);
  const ManifestHeader& header = *shards.front().journal.header;
  const std::vector<ManifestEntry> entries = PresentEntries(
      dir, EntriesByPath(shards, header.layout == Layout::kPerRow), header, allow_missing, &result);
  const nlohmann::json stats = MergedStats(shards);
  // Written last, each atomically: a refused merge leaves the folder as it was.
  const std::string job_file = shards.front().name + std::string(kShardJob);
  if (std::optional<std::string> job = shards_dir->Read(job_file, 1 << 20)) {
    dir.WriteAtomically(kResolvedJobName, *job);
  }
  dir.WriteAtomically(kManifestName, ManifestText(header, entries));
  if (!stats.is_null()) dir.WriteAtomically(kStatsName, stats.dump(1) + "\n");
  result.shards = int(shards.size());
  return result;
}

}  // namespace hogel
