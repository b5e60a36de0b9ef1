#include "jobs/shards.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>

#include "common/error.h"
#include "common/text.h"
#include "jobs/output_folder.h"
#include "pipeline/ortho.h"

namespace hogel {
namespace {

std::string Rows(const HogelRect& r) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%04d", r.row0, r.row1);
  return buf;
}

// A non-negative integer of at most 9 digits, else nullopt.
std::optional<int> Digits(const std::string& s) {
  if (s.empty() || s.size() > 9 ||
      !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(s);
}

// "A-B" as [A, B), A < B.
std::optional<std::pair<int, int>> Range(const std::string& s) {
  const size_t dash = s.find('-');
  if (dash == std::string::npos) return std::nullopt;
  const std::optional<int> a = Digits(s.substr(0, dash)), b = Digits(s.substr(dash + 1));
  if (!a || !b || *a >= *b) return std::nullopt;
  return std::make_pair(*a, *b);
}

std::string RectText(const HogelRect& r) {
  return "rows " + std::to_string(r.row0) + "-" + std::to_string(r.row1 - 1) + ", columns " +
         std::to_string(r.col0) + "-" + std::to_string(r.col1 - 1);
}

}  // namespace

std::string ShardName::Of(const HogelRect& r, int grid_nx) {
  std::string name = Rows(r);
  if (r.col0 != 0 || r.col1 != grid_nx) {
    char buf[64];
    std::snprintf(buf, sizeof buf, ".%04d-%04d", r.col0, r.col1);
    name += buf;
  }
  return name;
}

std::optional<HogelRect> ShardName::Parse(const std::string& name, int nx, int ny) {
  const size_t dot = name.find('.');
  const std::optional<std::pair<int, int>> rows = Range(name.substr(0, dot));
  std::optional<std::pair<int, int>> cols = std::make_pair(0, nx);
  if (dot != std::string::npos) cols = Range(name.substr(dot + 1));
  if (!rows || !cols || rows->second > ny || cols->second > nx) return std::nullopt;
  const HogelRect r{cols->first, rows->first, cols->second, rows->second};
  if (Of(r, nx) != name) return std::nullopt;  // one spelling per rectangle
  return r;
}

HogelRect ShardRows(const std::string& spec, int nx, int ny) {
  int index = 0, count = 0;
  std::string where = "--shard";
  if (spec == "slurm") {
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
    index = *id - min.value_or(0);
    count = *n;
    where = "--shard slurm (SLURM_ARRAY_TASK_ID " + std::to_string(*id) +
            ", SLURM_ARRAY_TASK_MIN " + std::to_string(min.value_or(0)) +
            ", SLURM_ARRAY_TASK_COUNT " + std::to_string(*n) + ")";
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

std::vector<std::string> ShardsWith(const OutputDir& shards, std::string_view suffix) {
  std::vector<std::string> names;
  for (const std::string& f : shards.RegularFiles()) {
    if (f.size() > suffix.size() && f.ends_with(suffix))
      names.push_back(f.substr(0, f.size() - suffix.size()));
  }
  return names;
}

bool ShardsOverlap(const HogelRect& a, const HogelRect& b, bool per_row) {
  const bool rows = a.row0 < b.row1 && b.row0 < a.row1;
  return rows && (per_row || (a.col0 < b.col1 && b.col0 < a.col1));
}

namespace {

struct FoundShard {
  std::string name;
  HogelRect rect;
  bool finished = false;
  ParsedJournal journal;
  RunStats stats;
};

}  // namespace

AdaptiveCounts AdaptiveCountsOf(const RunStats& s) {
  AdaptiveCounts c;
  if (s.adaptive_samples_by_level.empty()) return c;  // uniform, or nothing rendered
  c.hogels = s.hogels;
  c.traced_min = s.adaptive_samples_min;
  c.traced_max = s.adaptive_samples_max;
  c.leaves = s.adaptive_leaves;
  for (size_t l = 0; l < std::min(c.traced_by_level.size(), s.adaptive_samples_by_level.size());
       ++l) {
    c.traced_by_level[l] = s.adaptive_samples_by_level[l];
  }
  return c;
}

void SetAdaptiveStats(const AdaptiveCounts& c, size_t levels, RunStats* s) {
  s->adaptive_samples_by_level.clear();
  if (c.hogels == 0) return;
  s->adaptive_samples_min = c.traced_min;
  s->adaptive_samples_max = c.traced_max;
  s->adaptive_leaves = c.leaves;
  s->adaptive_samples_by_level.assign(
      c.traced_by_level.begin(),
      c.traced_by_level.begin() + std::min(levels, c.traced_by_level.size()));
}

RunStats SumRunStats(const std::vector<RunStats>& runs) {
  RunStats total = runs.front();
  total.threads = 0;
  AdaptiveCounts adaptive;
  size_t levels = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const RunStats& s = runs[i];
    adaptive.Add(AdaptiveCountsOf(s));
    levels = std::max(levels, s.adaptive_samples_by_level.size());
    if (i > 0) {
#define HOGEL_SUM(f) total.f += s.f;
      HOGEL_SUM(hogels)
      HOGEL_SUM(hogels_resumed) HOGEL_SUM(samples_traced) HOGEL_SUM(lines_culled)
          HOGEL_SUM(printer_pixels) HOGEL_SUM(files) HOGEL_SUM(bytes_uncompressed)
              HOGEL_SUM(bytes_on_disk) HOGEL_SUM(lightfield_bytes) HOGEL_SUM(depth_files)
                  HOGEL_SUM(depth_bytes) HOGEL_SUM(pyramid_files) HOGEL_SUM(pyramid_bytes)
                      HOGEL_SUM(pyramid_thread_s) HOGEL_SUM(edge_pixels)
                          HOGEL_SUM(ortho_lattice_samples) HOGEL_SUM(ortho_per_hogel_samples)
                              HOGEL_SUM(ortho_tiles) HOGEL_SUM(scene_load_s) HOGEL_SUM(simplify_s)
                                  HOGEL_SUM(bvh_build_s) HOGEL_SUM(table_build_s)
                                      HOGEL_SUM(trace_thread_s) HOGEL_SUM(resample_thread_s)
                                          HOGEL_SUM(encode_write_thread_s)
#undef HOGEL_SUM
                                              total.render_wall_s =
          std::max(total.render_wall_s, s.render_wall_s);
      total.total_wall_s = std::max(total.total_wall_s, s.total_wall_s);
      total.peak_rss_bytes = std::max(total.peak_rss_bytes, s.peak_rss_bytes);
      total.ortho_tile_buffer_bytes =
          std::max(total.ortho_tile_buffer_bytes, s.ortho_tile_buffer_bytes);
      if (s.table_source == "built") total.table_source = "built";
      for (const std::string& w : s.warnings) {
        if (std::find(total.warnings.begin(), total.warnings.end(), w) == total.warnings.end()) {
          total.warnings.push_back(w);
        }
      }
    }
    total.threads += s.threads;
  }
  SetAdaptiveStats(adaptive, levels, &total);
  total.positional_saving =
      MeasuredPositionalSaving(total.ortho_lattice_samples, total.ortho_per_hogel_samples);
  return total;
}

MergeResult MergeShards(const std::string& path, bool allow_missing) {
  const OutputDir dir = OutputDir::Open(path, /*create=*/false);
  FolderLock lock(dir);
  CheckReservedNames(dir);
  const std::optional<OutputDir> shards_dir = dir.Subfolder(kShardsDir, /*create=*/false);
  if (!shards_dir)
    throw RuntimeError(dir.Display(kShardsDir) +
                       ": no shards to merge (render with --shard I/N or --hogels first)");
  const std::vector<std::string> names = shards_dir->RegularFiles();
  auto has = [&](const std::string& n) {
    return std::binary_search(names.begin(), names.end(), n);
  };

  // The grid: from the first journal's header (every shard's must agree).
  MergeResult result;
  std::vector<FoundShard> shards;
  int nx = 0, ny = 0;
  for (const std::string& name : ShardsWith(*shards_dir, kShardJournal)) {
    const std::string file = ShardJournal(name);
    FoundShard s;
    s.name = name;
    const std::string where = shards_dir->Display(file);
    std::optional<std::string> text = shards_dir->Read(file, MaxManifestBytes(kAnyGrid));
    if (!text) continue;
    s.journal = ParseJournalWithHeader(*text, where, kAnyJob, kAnyGrid);
    if (!s.journal.info.is_object())
      throw RuntimeError(where + ": has no manifest header (written by a whole-grid run?)");
    try {
      const auto& grid = s.journal.info.at("geometry").at("hogel_grid");
      const int gx = grid.at(0).get<int>(), gy = grid.at(1).get<int>();
      if (gx < 1 || gy < 1 || gx > kAnyGrid.nx || gy > kAnyGrid.ny)
        throw RuntimeError("impossible grid");
      if (nx == 0) {
        nx = gx;
        ny = gy;
      } else if (gx != nx || gy != ny) {
        throw RuntimeError(where + ": a " + std::to_string(gx) + "x" + std::to_string(gy) +
                           " grid; the other shards are " + std::to_string(nx) + "x" +
                           std::to_string(ny));
      }
    } catch (const nlohmann::json::exception&) {
      throw RuntimeError(where +
                         ": the header's geometry.hogel_grid is missing or not two integers");
    }
    const std::optional<HogelRect> rect = ShardName::Parse(s.name, nx, ny);
    if (!rect)
      throw RuntimeError(where + ": \"" + s.name + "\" is not a shard of the " +
                         std::to_string(nx) + "x" + std::to_string(ny) + " grid");
    s.rect = *rect;
    s.finished = has(ShardStats(s.name));
    if (s.finished) s.stats = ReadStats(shards_dir->Display(ShardStats(s.name)));
    shards.push_back(std::move(s));
  }
  if (shards.empty()) throw RuntimeError(shards_dir->Path() + ": no shard journals to merge");

  // One job, one header.
  const FoundShard& first = shards.front();
  for (const FoundShard& s : shards) {
    if (s.journal.job_hash != first.journal.job_hash) {
      throw RuntimeError("shards " + first.name + " and " + s.name + " are different jobs (hash " +
                         first.journal.job_hash.substr(0, 16) + "... and " +
                         s.journal.job_hash.substr(0, 16) +
                         "...): merge only the shards of one job (remove the other's files under " +
                         shards_dir->Path() + ", or render it again)");
    }
    if (s.journal.info != first.journal.info) {
      throw RuntimeError("shards " + first.name + " and " + s.name +
                         " describe their output differently (another build or other warnings); "
                         "render them again with the same hogel");
    }
  }
  const bool per_row = [&] {
    const auto& f = first.journal.info;
    return f.contains("pixels") && f["pixels"].value("layout", "") == "per_row";
  }();
  for (size_t i = 0; i < shards.size(); ++i) {
    for (size_t j = i + 1; j < shards.size(); ++j) {
      if (ShardsOverlap(shards[i].rect, shards[j].rect, false)) {
        throw RuntimeError("shards " + shards[i].name + " (" + RectText(shards[i].rect) + ") and " +
                           shards[j].name + " (" + RectText(shards[j].rect) +
                           ") overlap: remove the one that is not part of this render (its files "
                           "under " +
                           shards_dir->Path() + ")");
      }
    }
  }
  for (const FoundShard& s : shards) {
    if (!s.finished) {
      if (!allow_missing) {
        throw RuntimeError(
            "shard " + s.name + " (" + RectText(s.rect) + ") has not finished (" +
            shards_dir->Display(ShardStats(s.name)) +
            " is missing): run it again with --resume, or merge with --allow-missing");
      }
      result.warnings.push_back("shard " + s.name +
                                " had not finished: its finished files are merged");
    }
  }

  // The files: each inside its shard, each path listed once (the same entry where shards share a
  // file, as a kept light field's direction table), each still on disk with its size.
  std::map<std::string, std::pair<ManifestEntry, std::string>> by_path;  // entry, shard
  std::set<std::pair<int, int>> covered;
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
      if (!inserted && !(it->second.first == e)) {
        throw RuntimeError(
            "shards " + it->second.second + " and " + s.name + " both list " + p +
            ", with different contents" +
            (per_row ? " (a per-row printer file holds every column a shard renders)" : "") +
            ": render one of them again");
      }
    }
  }
  std::vector<ManifestEntry> entries;
  for (auto& [p, listed] : by_path) {
    const ManifestEntry& e = listed.first;
    // Sizes only (a stat per file); `hogel verify` reads every file and checks its checksum.
    const std::optional<int64_t> size = dir.SizeOf(p);
    if (!size || *size != e.bytes) {
      if (!allow_missing) {
        throw RuntimeError(
            dir.Display(p) + ": listed by a shard but " + (size ? "of another size" : "missing") +
            ": render its shard again with --resume (or merge with --allow-missing)");
      }
      result.warnings.push_back(dir.Display(p) + (size ? " changed size" : " is missing") +
                                ": left out");
      continue;
    }
    if (e.kind == FileKind::kHogelImage) {
      for (int c = e.col0; c < e.col1; ++c) covered.insert({c, e.row});
    }
    entries.push_back(e);
  }
  for (int r = 0; r < ny; ++r) {
    for (int c = 0; c < nx; ++c) {
      if (!covered.count({c, r})) result.missing.push_back({c, r});
    }
  }
  if (!result.missing.empty() && !allow_missing) {
    const HogelIndex m = result.missing.front();
    throw RuntimeError(
        std::to_string(result.missing.size()) + " of the " + std::to_string(int64_t(nx) * ny) +
        " hogels are in no shard (the first: column " + std::to_string(m.col) + ", row " +
        std::to_string(m.row) + "): render the missing rows, or merge with --allow-missing");
  }

  // Written last, each atomically: a refused merge leaves the folder as it was.
  std::vector<FoundShard> finished;
  for (const FoundShard& s : shards)
    if (s.finished) finished.push_back(s);
  nlohmann::json stats = nlohmann::json::object();
  if (!finished.empty()) {
    std::vector<RunStats> runs;
    for (const FoundShard& s : finished) runs.push_back(s.stats);
    stats = StatsToJson(SumRunStats(runs));
    nlohmann::json each = nlohmann::json::array();
    for (const FoundShard& s : finished) {
      each.push_back({{"name", s.name},
                      {"rows", {s.rect.row0, s.rect.row1}},
                      {"cols", {s.rect.col0, s.rect.col1}},
                      {"stats", StatsToJson(s.stats)}});
    }
    stats["shards"] = each;
  }
  if (std::optional<std::string> job = shards_dir->Read(ShardJob(first.name), 1 << 20)) {
    dir.WriteAtomically(kResolvedJobName, *job);
  }
  dir.WriteAtomically(kManifestName, ManifestText(first.journal.info, entries));
  if (!finished.empty()) dir.WriteAtomically(kStatsName, stats.dump(1) + "\n");
  result.shards = int(shards.size());
  result.hogels = int64_t(covered.size());
  return result;
}

}  // namespace hogel
