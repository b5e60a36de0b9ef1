#include "formats/output_layout.h"

#include <algorithm>
#include <cstdio>

#include "common/file_io.h"
#include "common/hash.h"
#include "printers/file_pattern.h"

namespace hogel {

std::string HogelSamplesPath(HogelIndex h) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/%04d/%04d.hls", kLightFieldDir, h.row, h.col);
  return buf;
}

std::string PyramidPath(int factor, HogelIndex h) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s/%d/%04d/%04d.tif", kPyramidDir, factor, h.row, h.col);
  return buf;
}

std::string CacheTablePath(const std::string& kind, const std::string& key) {
  return std::string(kCacheDir) + "/" + kind + "-" + HashHex(Hash64(key)) + ".table";
}

std::string ShardPath(const std::string& name, std::string_view suffix) {
  return std::string(kShardsDir) + "/" + name + std::string(suffix);
}

namespace {

// A non-negative integer of at most 9 digits, else nullopt.
std::optional<int> Digits(std::string_view s) {
  if (s.empty() || s.size() > 9 ||
      !std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(std::string(s));
}

// "A-B" as [A, B), A < B.
std::optional<std::pair<int, int>> Range(std::string_view s) {
  const size_t dash = s.find('-');
  if (dash == std::string_view::npos) return std::nullopt;
  const std::optional<int> a = Digits(s.substr(0, dash)), b = Digits(s.substr(dash + 1));
  if (!a || !b || *a >= *b) return std::nullopt;
  return std::make_pair(*a, *b);
}

}  // namespace

std::string ShardName::Of(const HogelRect& r, int grid_nx) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%04d", r.row0, r.row1);
  std::string name = buf;
  if (r.col0 != 0 || r.col1 != grid_nx) {
    std::snprintf(buf, sizeof buf, ".%04d-%04d", r.col0, r.col1);
    name += buf;
  }
  return name;
}

std::optional<HogelRect> ShardName::Parse(std::string_view name, int nx, int ny) {
  const size_t dot = name.find('.');
  const std::optional<std::pair<int, int>> rows = Range(name.substr(0, dot));
  std::optional<std::pair<int, int>> cols = std::make_pair(0, nx);
  if (dot != std::string_view::npos) cols = Range(name.substr(dot + 1));
  if (!rows || !cols || rows->second > ny || cols->second > nx) return std::nullopt;
  const HogelRect r{cols->first, rows->first, cols->second, rows->second};
  if (Of(r, nx) != name) return std::nullopt;  // one spelling per rectangle
  return r;
}

std::string HogelPreviewStem(HogelIndex h) {
  return std::string(kPreviewDir) + "/hogel_" + std::to_string(h.col) + "_" + std::to_string(h.row);
}

std::string FileNaming::Colour(HogelIndex h) const {
  const long long index = (long long)h.row * grid_nx + h.col;
  return ExpandPattern(pattern, h.col, h.row, index, FormatExtension(format));
}

std::string FileNaming::Depth(HogelIndex h) const {
  const long long index = (long long)h.row * grid_nx + h.col;
  return std::string(kDepthDir) + "/" +
         ExpandPattern(pattern, h.col, h.row, index, FormatExtension(depth_format));
}

std::string ReservedPathProblem(std::string_view rel) {
  if (!IsPlainRelativePath(rel)) {
    return "is not a plain relative path (empty, \".\" or \"..\" components, a leading or "
           "trailing '/', or a control character)";
  }
  const std::string_view first = rel.substr(0, rel.find('/'));
  for (const char* name :
       {kManifestName, kJournalName, kStatsName, kResolvedJobName, kLockName, kLightFieldDir,
        kDepthDir, kPyramidDir, kCacheDir, kShardsDir, kPreviewDir}) {
    if (first == name) {
      return "names \"" + std::string(first) +
             "\", which hogel keeps for itself in the output folder";
    }
  }
  if (first.starts_with("preview.") || first.starts_with(".hogel")) {
    return "names \"" + std::string(first) +
           "\", which hogel keeps for itself in the output folder";
  }
  if (rel.ends_with(kTempSuffix)) {
    return "ends in \"" + std::string(kTempSuffix) + "\", hogel's suffix for files being written";
  }
  return "";
}

}  // namespace hogel
