#include "jobs/output_folder.h"

#include <map>
#include <set>

#include "common/error.h"
#include "common/hash.h"
#include "formats/pyramid.h"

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

// A per-row file this run rewrites must hold exactly this run's columns.
void CheckRowFilesMatch(const OutputDir& dir, const std::map<std::string, ManifestEntry>& listed,
                        const HogelRect& rect) {
  for (const auto& [path, e] : listed) {
    const bool row_file = e.kind == FileKind::kHogelImage || e.kind == FileKind::kDepth;
    if (!row_file || e.row < rect.row0 || e.row >= rect.row1) continue;
    if (e.col0 == rect.col0 && e.col1 == rect.col1) continue;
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

}  // namespace

std::vector<int> PyramidFactorsOf(const Job& job) {
  if (!job.output.preview_pyramid) return {};
  return PyramidFactors(job.printer.slm_width_px, job.printer.slm_height_px);
}

ManifestHeader HeaderOf(const Job& job, const std::string& job_hash,
                        const std::vector<std::string>& warnings, double depth_scale_mm,
                        double scene_depth_mm) {
  const PrinterProfile& p = job.printer;
  ManifestHeader h;
  h.provenance = {job_hash, HOGEL_VERSION};
  h.warnings = warnings;
  h.printer = p.name;
  h.method = job.method.name;
  h.grid_nx = job.hogels_x;
  h.grid_ny = job.hogels_y;
  h.hogel_pitch_mm = p.hogel_pitch_mm;
  h.fov_x_deg = p.fov_x_deg;
  h.fov_y_deg = p.fov_y_deg;
  h.window = PrinterWindow(p);
  h.orientation = p.orientation;
  h.format = job.output.format;
  h.channels = p.pixel_format;
  h.bit_depth = job.output.bit_depth;
  h.compression = job.output.compression;
  h.layout = p.layout;
  h.pattern = p.file_pattern;
  if (job.output.depth) h.depth = ManifestHeader::Depth{job.output.depth_format, depth_scale_mm};
  if (std::vector<int> factors = PyramidFactorsOf(job); !factors.empty()) {
    h.pyramid = ManifestHeader::Pyramid{std::move(factors), scene_depth_mm};
  }
  h.lightfield = job.method.name == MethodKind::kDpp && job.method.keep_lightfield;
  return h;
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
  for (const char* folder : {kLightFieldDir, kDepthDir, kPyramidDir, kCacheDir, kShardsDir}) {
    EntryKind k = dir.Kind(folder);
    if (k != EntryKind::kMissing && k != EntryKind::kDirectory) {
      throw RuntimeError(dir.Display(folder) +
                         " is not a folder (a link?); hogel keeps its own files there and never "
                         "follows links: remove it, or write to another folder");
    }
  }
}

void CheckCanWrite(const OutputDir& dir, const std::string& rel) {
  std::string prefix;
  for (size_t slash = rel.find('/'); slash != std::string::npos; slash = rel.find('/', slash + 1)) {
    prefix = rel.substr(0, slash);
    const EntryKind k = dir.Kind(prefix);
    if (k == EntryKind::kMissing) return;
    if (k != EntryKind::kDirectory) {
      throw RuntimeError(dir.Display(prefix) + " is " +
                         (k == EntryKind::kSymlink ? "a symbolic link" : "not a folder") +
                         ", and this run writes " + dir.Display(rel) +
                         " below it: remove it, or write to another folder (nothing was removed)");
    }
  }
}

bool Intact(const OutputDir& dir, const ManifestEntry& e) {
  std::optional<OutputDir::FileInfo> info = dir.Inspect(e.path);
  return info && info->bytes == e.bytes && HashHex(info->xxh3) == e.xxh3;
}

bool RemoveListed(const OutputDir& dir, const ManifestEntry& e) {
  return HasOutputExtension(e.path) && Intact(dir, e) && dir.RemoveFile(e.path);
}

std::vector<std::string> ShardsWith(const OutputDir& dir, std::string_view suffix) {
  std::vector<std::string> names;
  const std::optional<OutputDir> shards = dir.Subfolder(kShardsDir, /*create=*/false);
  if (!shards) return names;
  for (const std::string& f : shards->RegularFiles()) {
    if (f.size() > suffix.size() && f.ends_with(suffix)) {
      names.push_back(f.substr(0, f.size() - suffix.size()));
    }
  }
  return names;
}

std::vector<ManifestEntry> ListedEntries(const OutputDir& dir, const std::string& hash,
                                         const GridBounds& bounds) {
  std::vector<ManifestEntry> all;
  const int64_t max_bytes = MaxManifestBytes(bounds);
  if (auto text = dir.Read(kManifestName, max_bytes)) {
    all = ReadManifest(*text, dir.Display(kManifestName), hash).entries;
  }
  std::vector<std::string> journals{kJournalName};
  for (const std::string& name : ShardsWith(dir, kShardJournal)) {
    journals.push_back(ShardPath(name, kShardJournal));
  }
  for (const std::string& journal : journals) {
    if (auto text = dir.Read(journal, max_bytes)) {
      for (ManifestEntry& e : ParseJournal(*text, dir.Display(journal), hash, bounds)) {
        all.push_back(std::move(e));
      }
    }
  }
  return all;
}

int64_t RemovePreviousRun(const OutputDir& dir) {
  std::vector<ManifestEntry> old;
  try {
    old = ListedEntries(dir, kAnyJob, kAnyGrid);
  } catch (const std::runtime_error&) {
    old.clear();  // unreadable lists: remove nothing they name
  }
  int64_t removed = 0;
  for (const ManifestEntry& e : old) removed += RemoveListed(dir, e);
  for (const char* name : {kManifestName, kStatsName, kJournalName}) dir.RemoveFile(name);
  RemoveShardLists(dir);
  return removed;
}

void RemoveShardLists(const OutputDir& dir) {
  for (std::string_view suffix : {kShardJournal, kShardStats, kShardJob}) {
    for (const std::string& name : ShardsWith(dir, suffix)) {
      if (ShardName::Parse(name, kAnyGrid.nx, kAnyGrid.ny)) dir.RemoveFile(ShardPath(name, suffix));
    }
  }
}

std::vector<ManifestEntry> ResumableEntries(const OutputDir& dir, const ManifestHeader& header,
                                            const HogelRect& rect) {
  const GridBounds bounds{header.grid_nx, header.grid_ny};
  std::map<std::string, ManifestEntry> by_path;  // later entries (the journal) win
  for (ManifestEntry& e : ListedEntries(dir, header.provenance.job_hash, bounds)) {
    // The direction table is written again; files the header does not name are not ours to keep.
    if (e.kind == FileKind::kDirectionTable || !EntryProblem(header, e).empty()) continue;
    if (!Intact(dir, e)) continue;
    by_path[e.path] = std::move(e);
  }
  if (header.layout == Layout::kPerRow) CheckRowFilesMatch(dir, by_path, rect);
  // A hogel is kept only with all its files (one of each kind, each pyramid level); the files of
  // the others are written again.
  std::map<std::pair<int, int>, std::set<std::pair<FileKind, std::string>>> files;
  for (const auto& [path, e] : by_path) {
    const std::string level = e.kind == FileKind::kPyramid ? path : std::string();
    for (int c = e.col0; c < e.col1; ++c) files[{c, e.row}].insert({e.kind, level});
  }
  const size_t wanted = 1 + header.lightfield + header.depth.has_value() +
                        (header.pyramid ? header.pyramid->factors.size() : 0);
  std::vector<ManifestEntry> kept;
  for (auto& [path, e] : by_path) {
    bool all = true;
    for (int c = e.col0; c < e.col1 && all; ++c) all = files[{c, e.row}].size() == wanted;
    if (all) kept.push_back(std::move(e));
  }
  return kept;
}

}  // namespace hogel
