#include "jobs/output_folder.h"

#include <map>
#include <set>

#include "common/error.h"
#include "common/hash.h"
#include "formats/pyramid.h"
#include "formats/stats_file.h"
#include "jobs/lightfield_keeper.h"
#include "jobs/shards.h"
#include "jobs/table_cache.h"

namespace hogel {
namespace {

// Only files of these kinds were ever written by hogel into an output folder.
bool HasOutputExtension(const std::string& path) {
  for (const char* ext : {".tif", ".png", ".exr", ".hls", ".hdt"}) {
    const size_t n = std::char_traits<char>::length(ext);
    if (path.size() > n && path.compare(path.size() - n, n, ext) == 0) return true;
  }
  return false;
}

bool Intact(const OutputDir& dir, const ManifestEntry& e) {
  std::optional<OutputDir::FileInfo> info = dir.Inspect(e.path);
  return info && info->bytes == e.bytes && HashHex(info->xxh3) == e.xxh3;
}

// The shards' journals (shards/*.journal), by name.
std::vector<std::string> ShardJournals(const OutputDir& dir) {
  std::vector<std::string> out;
  const std::optional<OutputDir> shards = dir.Subfolder(kShardsDir, /*create=*/false);
  if (!shards) return out;
  for (const std::string& name : ShardsWith(*shards, kShardJournal)) {
    out.push_back(std::string(kShardsDir) + "/" + ShardJournal(name));
  }
  return out;
}

}  // namespace

std::vector<ManifestEntry> ListedEntries(const OutputDir& dir, const std::string& hash,
                                         const GridBounds& bounds) {
  std::vector<ManifestEntry> all;
  const int64_t max_bytes = MaxManifestBytes(bounds);
  if (auto text = dir.Read(kManifestName, max_bytes)) {
    all = ParseManifest(*text, dir.Display(kManifestName), hash, bounds);
  }
  std::vector<std::string> journals = ShardJournals(dir);
  journals.insert(journals.begin(), kJournalName);
  for (const std::string& journal : journals) {
    if (auto text = dir.Read(journal, max_bytes)) {
      for (ManifestEntry& e : ParseJournal(*text, dir.Display(journal), hash, bounds)) {
        all.push_back(std::move(e));
      }
    }
  }
  return all;
}

namespace {}  // namespace

std::vector<int> PyramidFactorsOf(const Job& job) {
  if (!job.output.preview_pyramid) return {};
  return PyramidFactors(job.printer.slm_width_px, job.printer.slm_height_px);
}

OutputSpec MakeOutputSpec(const Job& job, const HogelRect& rect, const std::string& job_hash) {
  OutputSpec spec;
  spec.layout = job.printer.layout;
  spec.pattern = job.printer.file_pattern;
  spec.format = job.output.format;
  spec.compression = job.output.compression;
  spec.encode.orientation = job.printer.orientation;
  spec.encode.gray = job.printer.pixel_format == PixelFormat::kGray;
  spec.encode.bit_depth = job.output.bit_depth;
  spec.encode.half_float = job.output.format == FileFormat::kExr;
  spec.grid_nx = job.hogels_x;
  spec.rect = rect;
  spec.software = std::string("hogel ") + HOGEL_VERSION;
  spec.job_hash = job_hash;
  spec.depth.enabled = job.output.depth;
  spec.depth.format = job.output.depth_format;
  spec.depth.compression = CompressionsFor(job.output.depth_format).back();  // lossless, smallest
  spec.pyramid_factors = PyramidFactorsOf(job);
  return spec;
}

void CheckReservedNames(const OutputDir& dir) {
  for (const char* name : {kManifestName, kStatsName, kJournalName, kResolvedJobName}) {
    EntryKind k = dir.Kind(name);
    if (k != EntryKind::kMissing && k != EntryKind::kRegular) {
      throw RuntimeError(
          dir.Display(name) +
          (k == EntryKind::kSymlink ? " is a symbolic link" : " is not a regular file") +
          "; hogel writes this name itself and never follows links in its output "
          "folder: remove it, or write to another folder");
    }
  }
  for (const char* folder : {kLightFieldDir, kDepthDir, kCacheDir, kShardsDir}) {
    EntryKind k = dir.Kind(folder);
    if (k != EntryKind::kMissing && k != EntryKind::kDirectory) {
      throw RuntimeError(dir.Display(folder) + " is not a folder (a link?); hogel keeps " +
                         (folder == kDepthDir    ? "depth images"
                          : folder == kCacheDir  ? "tables"
                          : folder == kShardsDir ? "the shards' journals"
                                                 : "light fields") +
                         " there and never follows links: remove it, or write to another folder");
    }
  }
}

int64_t RemovePreviousRun(const OutputDir& dir) {
  std::vector<ManifestEntry> old;
  try {
    old = ListedEntries(dir, kAnyJob, kAnyGrid);
  } catch (const RuntimeError&) {
    old.clear();  // unreadable lists: remove nothing they name
  }
  int64_t removed = 0;
  for (const ManifestEntry& e : old) {
    if (HasOutputExtension(e.path) && Intact(dir, e) && dir.RemoveFile(e.path)) ++removed;
  }
  for (const char* name : {kManifestName, kStatsName, kJournalName}) dir.RemoveFile(name);
  RemoveShardLists(dir);
  return removed;
}

void RemoveShardLists(const OutputDir& dir) {
  const std::optional<OutputDir> shards = dir.Subfolder(kShardsDir, /*create=*/false);
  if (!shards) return;
  for (std::string_view suffix : {kShardJournal, kShardStats, kShardJob}) {
    for (const std::string& name : ShardsWith(*shards, suffix)) {
      if (ShardName::Parse(name, kAnyGrid.nx, kAnyGrid.ny)) {
        dir.RemoveFile(std::string(kShardsDir) + "/" + name + std::string(suffix));
      }
    }
  }
}

void CheckNoOverlappingShardRuns(const OutputDir& shards, const std::string& name,
                                 const HogelRect& rect, const Job& job, bool per_row) {
  for (const std::string& other : ShardsWith(shards, kShardLock)) {
    if (other == name) continue;
    const std::string f = ShardLock(other);
    const std::optional<HogelRect> r = ShardName::Parse(other, job.hogels_x, job.hogels_y);
    if (r && ShardsOverlap(rect, *r, per_row) && FolderLock::Held(shards, f)) {
      throw RuntimeError(shards.Display(f) + ": shard " + other +
                         " is running and overlaps this one (" + name +
                         (per_row ? "; a per-row printer's shards may not share a row" : "") +
                         "): wait for it, or render another rectangle");
    }
  }
}

void RemoveListsOfAnotherJob(const OutputDir& dir, const std::string& hash,
                             const GridBounds& bounds) {
  std::optional<std::string> text;
  try {
    text = dir.Read(kManifestName, MaxManifestBytes(bounds));
  } catch (const RuntimeError&) {
    return;
  }
  if (!text) return;
  const nlohmann::json j = nlohmann::json::parse(*text, nullptr, false);
  if (!j.is_discarded() && ParsedJobHash(j) == hash) return;
  dir.RemoveFile(kManifestName);
  dir.RemoveFile(kStatsName);
}

int64_t RemoveShardRect(const OutputDir& dir, const HogelRect& rect, const std::string& shard,
                        const GridBounds& bounds) {
  std::vector<ManifestEntry> old;
  try {
    old = ListedEntries(dir, kAnyJob, bounds);
  } catch (const RuntimeError&) {
    old.clear();  // unreadable lists: remove nothing they name
  }
  auto inside = [&](const ManifestEntry& e) {
    return e.kind != FileKind::kDirectionTable && e.row >= rect.row0 && e.row < rect.row1 &&
           e.col0 >= rect.col0 && e.col1 <= rect.col1;
  };
  // A file that holds hogels both inside and outside the rectangle (a per-row file of more
  // columns) would be rewritten with only this shard's: refused before anything is removed.
  for (const ManifestEntry& e : old) {
    const bool touches = e.kind != FileKind::kDirectionTable && e.row >= rect.row0 &&
                         e.row < rect.row1 && e.col0 < rect.col1 && rect.col0 < e.col1;
    if (touches && !inside(e) && Intact(dir, e)) {
      throw RuntimeError(dir.Display(e.path) + " holds columns " + std::to_string(e.col0) + "-" +
                         std::to_string(e.col1 - 1) + " of row " + std::to_string(e.row) +
                         "; this shard renders columns " + std::to_string(rect.col0) + "-" +
                         std::to_string(rect.col1 - 1) +
                         " and would rewrite it without the others: printer files hold whole rows "
                         "of a shard, so render the same columns");
    }
  }
  int64_t removed = 0;
  for (const ManifestEntry& e : old) {
    if (inside(e) && HasOutputExtension(e.path) && Intact(dir, e) && dir.RemoveFile(e.path))
      ++removed;
  }
  for (const std::string& f : {ShardJournal(shard), ShardStats(shard)}) {
    dir.RemoveFile(std::string(kShardsDir) + "/" + f);
  }
  return removed;
}

std::vector<ManifestEntry> ResumableEntries(const OutputDir& dir, const Job& job,
                                            const OutputSpec& spec, const std::string& job_hash) {
  const GridBounds bounds{job.hogels_x, job.hogels_y};
  const bool per_row = spec.layout == Layout::kPerRow;
  const bool samples = job.method.name == MethodKind::kDpp && job.method.keep_lightfield;
  std::map<std::string, ManifestEntry> by_path;  // later entries (the journal) win
  for (ManifestEntry& e : ListedEntries(dir, job_hash, bounds)) {
    std::string expected;
    if (e.kind == FileKind::kHogelImage) {
      if (!per_row && e.col1 != e.col0 + 1) continue;
      expected = HogelFilePath(spec, {e.col0, e.row});
    } else if (e.kind == FileKind::kLightFieldSamples && samples) {
      expected = HogelSamplesPath({e.col0, e.row});
    } else if (e.kind == FileKind::kDepth && spec.depth.enabled) {
      if (!per_row && e.col1 != e.col0 + 1) continue;
      expected = DepthFilePath(spec, {e.col0, e.row});
    } else if (e.kind == FileKind::kPyramid) {
      // One of this run's levels, at its own path (a level no longer written is not kept).
      if (e.col1 != e.col0 + 1) continue;
      for (int f : spec.pyramid_factors) {
        if (e.path == PyramidPath(f, {e.col0, e.row})) expected = e.path;
      }
      if (expected.empty()) continue;
    } else {
      continue;  // the direction table is written again; foreign kinds are not ours to keep
    }
    if (e.path != expected || !Intact(dir, e)) continue;
    by_path[e.path] = std::move(e);
  }
  // A per-row file this run rewrites must hold exactly this run's columns.
  const HogelRect& rect = spec.rect;
  for (const auto& [path, e] : by_path) {
    if (per_row && e.kind != FileKind::kLightFieldSamples && e.kind != FileKind::kPyramid &&
        e.row >= rect.row0 && e.row < rect.row1 && (e.col0 != rect.col0 || e.col1 != rect.col1)) {
      throw RuntimeError(dir.Display(path) + " holds columns " + std::to_string(e.col0) + "-" +
                         std::to_string(e.col1 - 1) + " of row " + std::to_string(e.row) +
                         "; this run would rewrite it with columns " + std::to_string(rect.col0) +
                         "-" + std::to_string(rect.col1 - 1) +
                         ": printer files hold whole rows of a run, so resume with the same "
                         "columns (--hogels " +
                         std::to_string(e.col0) + "," + std::to_string(rect.row0) + "," +
                         std::to_string(e.col1) + "," + std::to_string(rect.row1) + ")");
    }
  }
  // A hogel is kept only with all its files; the files of the others are written again.
  std::set<std::pair<int, int>> images, sampled, depths;
  std::map<std::pair<int, int>, size_t> levels;  // pyramid files per hogel
  for (const auto& [path, e] : by_path) {
    if (e.kind == FileKind::kPyramid) {
      ++levels[{e.col0, e.row}];
      continue;
    }
    for (int c = e.col0; c < e.col1; ++c) {
      (e.kind == FileKind::kHogelImage ? images
       : e.kind == FileKind::kDepth    ? depths
                                       : sampled)
          .insert({c, e.row});
    }
  }
  auto complete = [&](int c, int r) {
    const auto l = levels.find({c, r});
    return images.count({c, r}) && (!samples || sampled.count({c, r})) &&
           (!spec.depth.enabled || depths.count({c, r})) &&
           (l == levels.end() ? 0 : l->second) == spec.pyramid_factors.size();
  };
  std::vector<ManifestEntry> kept;
  for (auto& [path, e] : by_path) {
    bool all = true;
    for (int c = e.col0; c < e.col1 && all; ++c) all = complete(c, e.row);
    if (all) kept.push_back(std::move(e));
  }
  return kept;
}

}  // namespace hogel
