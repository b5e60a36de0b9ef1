#include "jobs/verify.h"

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/hash.h"
#include "common/parallel.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"

namespace hogel {
namespace {

std::string Hogels(const ManifestEntry& e) {
  if (e.kind == FileKind::kDirectionTable) return "the direction table";
  if (e.col1 == e.col0 + 1)
    return "hogel (" + std::to_string(e.col0) + ", " + std::to_string(e.row) + ")";
  return "hogels " + std::to_string(e.col0) + "-" + std::to_string(e.col1 - 1) + " of row " +
         std::to_string(e.row);
}

}  // namespace

VerifyResult VerifyOutput(const std::string& path, bool show_progress, Progress* progress) {
  const OutputDir dir = OutputDir::Open(path, /*create=*/false);
  const std::string where = dir.Display(kManifestName);
  const std::optional<std::string> text = dir.Read(kManifestName, MaxManifestBytes(kAnyGrid));
  if (!text)
    throw InputError(
        where,
        "missing: nothing to verify (a folder rendered in shards needs `hogel merge` first)");
  const Manifest manifest = ReadManifest(*text, where);
  const std::vector<ManifestEntry>& entries = manifest.entries;
  const GridBounds bounds{manifest.header.grid_nx, manifest.header.grid_ny};

  VerifyResult r;
  r.files = int64_t(entries.size());
  std::vector<std::string> problem(entries.size());
  std::vector<int64_t> read(entries.size(), 0);
  std::vector<uint8_t> kind(entries.size(), 0);  // 1 missing, 2 corrupt
  progress->SetTotal(r.files);
  {
    std::optional<ProgressDisplay> display;
    if (show_progress) display.emplace(*progress, "files", ProgressDisplay::StderrIsTerminal());
    ParallelFor(entries.size(), 16, [&](size_t begin, size_t end, int) {
      for (size_t i = begin; i < end && !progress->Cancelled(); ++i) {
        const ManifestEntry& e = entries[i];
        const std::optional<OutputDir::FileInfo> info = dir.Inspect(e.path);
        if (!info) {
          kind[i] = 1;
          problem[i] = "missing  " + dir.Display(e.path) + " (" + Hogels(e) + ")";
        } else {
          read[i] = info->bytes;
          if (info->bytes != e.bytes || HashHex(info->xxh3) != e.xxh3) {
            kind[i] = 2;
            problem[i] = "corrupt  " + dir.Display(e.path) + " (" + Hogels(e) +
                         "): " + std::to_string(info->bytes) + " bytes, XXH3 " +
                         HashHex(info->xxh3) + "; the manifest says " + std::to_string(e.bytes) +
                         " bytes, XXH3 " + e.xxh3;
          }
        }
        progress->Advance();
      }
    });
  }
  if (progress->Cancelled())
    throw RuntimeError("interrupted: " + std::to_string(progress->Done()) + " of " +
                       std::to_string(r.files) + " files checked");
  for (size_t i = 0; i < entries.size(); ++i) {
    r.bytes += read[i];
    r.missing += kind[i] == 1;
    r.corrupt += kind[i] == 2;
    if (kind[i]) r.problems.push_back(problem[i]);
  }
  std::vector<uint8_t> held(size_t(bounds.nx) * bounds.ny, 0);
  for (const ManifestEntry& e : entries) {
    if (e.kind != FileKind::kHogelImage) continue;
    for (int c = e.col0; c < e.col1; ++c) held[size_t(e.row) * bounds.nx + c] = 1;
  }
  size_t first = held.size();
  for (size_t i = 0; i < held.size(); ++i) {
    if (held[i]) continue;
    if (r.uncovered++ == 0) first = i;
  }
  if (r.uncovered > 0) {
    r.problems.push_back("no file  " + std::to_string(r.uncovered) + " hogels, the first (" +
                         std::to_string(first % bounds.nx) + ", " +
                         std::to_string(first / bounds.nx) +
                         "): no printer file holds them (a partial merge)");
  }
  return r;
}

}  // namespace hogel
