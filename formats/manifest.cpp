#include "formats/manifest.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>
#include <sstream>

#include "common/error.h"
#include "common/file_io.h"

namespace hogel {
namespace {

// An integer field in [lo, hi]; anything else (a float such as 2e9, a string, out of range)
// throws naming the field.
int64_t IntField(const nlohmann::json& j, const char* key, int64_t lo, int64_t hi,
                 const std::string& where) {
  const nlohmann::json& v = j.at(key);
  if (!v.is_number_integer()) {
    throw RuntimeError(where + ": '" + key + "' is " + v.dump().substr(0, 40) +
                       "; expected an integer");
  }
  const int64_t x = v.get<int64_t>();
  if (x < lo || x > hi) {
    throw RuntimeError(where + ": '" + key + "' is " + std::to_string(x) + "; expected " +
                       std::to_string(lo) + ".." + std::to_string(hi));
  }
  return x;
}

}  // namespace

nlohmann::json EntryToJson(const ManifestEntry& e) {
  nlohmann::json j = {{"path", e.path}};
  if (e.kind != FileKind::kHogelImage) j["kind"] = NameOf(e.kind);
  if (e.kind != FileKind::kDirectionTable) {
    j["row"] = e.row;
    if (e.col1 == e.col0 + 1) {
      j["col"] = e.col0;
    } else {
      j["cols"] = {e.col0, e.col1};
    }
  }
  j["bytes"] = e.bytes;
  j["xxh3"] = e.xxh3;
  return j;
}

ManifestEntry EntryFromJson(const nlohmann::json& j, const std::string& where,
                            const GridBounds& b) {
  try {
    if (!j.is_object()) throw RuntimeError(where + ": a file entry must be a JSON object");
    ManifestEntry e;
    e.path = j.at("path").get<std::string>();
    if (!IsPlainRelativePath(e.path)) {
      throw RuntimeError(where + ": path \"" + e.path.substr(0, 80) +
                         "\" is not a plain relative path inside the output folder");
    }
    const std::string kind = j.value("kind", NameOf(FileKind::kHogelImage));
    const std::optional<FileKind> parsed = FromName<FileKind>(kind);
    if (!parsed) {
      throw RuntimeError(where + ": kind \"" + kind.substr(0, 40) +
                         "\" is not hogel, samples, directions, depth or pyramid");
    }
    e.kind = *parsed;
    if (e.kind != FileKind::kDirectionTable) {
      e.row = int(IntField(j, "row", 0, b.ny - 1, where));
      if (j.contains("col")) {
        e.col0 = int(IntField(j, "col", 0, b.nx - 1, where));
        e.col1 = e.col0 + 1;
      } else {
        const nlohmann::json& cols = j.at("cols");
        if (!cols.is_array() || cols.size() != 2) {
          throw RuntimeError(where + ": 'cols' must be [first, end]");
        }
        nlohmann::json pair = {{"first", cols[0]}, {"end", cols[1]}};
        e.col0 = int(IntField(pair, "first", 0, b.nx - 1, where + " cols"));
        e.col1 = int(IntField(pair, "end", e.col0 + 1, b.nx, where + " cols"));
      }
      if (e.kind == FileKind::kLightFieldSamples && e.col1 != e.col0 + 1) {
        throw RuntimeError(where + ": a sample file holds one hogel");
      }
    }
    e.bytes = IntField(j, "bytes", 0, int64_t(1) << 50, where);
    e.xxh3 = j.at("xxh3").get<std::string>();
    if (e.xxh3.size() != 16 || e.xxh3.find_first_not_of("0123456789abcdef") != std::string::npos) {
      throw RuntimeError(where + ": xxh3 \"" + e.xxh3.substr(0, 40) + "\" is not 16 hex digits");
    }
    return e;
  } catch (const nlohmann::json::exception& ex) {
    throw RuntimeError(where + ": bad file entry: " + ex.what());
  }
}

Journal::Journal(const OutputDir& dir, const std::string& name, const std::string& job_hash,
                 const ManifestHeader* header)
    : path_(dir.Display(name)), fd_(dir.OpenForAppend(name, /*truncate=*/true)) {
  nlohmann::json first = {{"job_hash", job_hash}};
  if (header) first["info"] = HeaderToJson(*header);
  const std::string line = first.dump() + "\n";
  WriteAll(fd_.Get(), line.data(), line.size(), path_);
}

void Journal::Append(const ManifestEntry& entry) {
  const std::string line = EntryToJson(entry).dump() + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  WriteAll(fd_.Get(), line.data(), line.size(), path_);
}

namespace {

// The job hash of a manifest, or of a journal's first line ("" when it has none).
std::string HashIn(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("job_hash") || !j["job_hash"].is_string()) return "";
  return j["job_hash"].get<std::string>();
}

void CheckHash(const std::string& found, const std::string& wanted, const std::string& where) {
  if (wanted != kAnyJob && found != wanted) {
    throw RuntimeError(where + ": this output folder holds a different job (hash " +
                       (found.empty() ? std::string("none") : found.substr(0, 40)) +
                       ", this job is " + wanted +
                       "); write to another folder, or run without --resume");
  }
}

}  // namespace

std::vector<ManifestEntry> ParseJournal(const std::string& text, const std::string& where,
                                        const std::string& job_hash, const GridBounds& bounds) {
  return ParseJournalWithHeader(text, where, job_hash, bounds).entries;
}

ParsedJournal ParseJournalWithHeader(const std::string& text, const std::string& where,
                                     const std::string& job_hash, const GridBounds& bounds) {
  ParsedJournal parsed;
  std::vector<ManifestEntry>& entries = parsed.entries;
  size_t start = 0;
  int number = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    const bool complete = end != std::string::npos;
    if (!complete) end = text.size();
    const std::string line = text.substr(start, end - start);
    start = end + 1;
    ++number;
    nlohmann::json j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) {
      if (!complete) break;  // torn last line from an interrupted write
      throw RuntimeError(where + ":" + std::to_string(number) + ": not a journal line (corrupt?)");
    }
    if (number == 1) {
      const std::string hash = HashIn(j);
      if (hash.empty()) throw RuntimeError(where + ": not a hogel journal (no job hash on line 1)");
      CheckHash(hash, job_hash, where);
      parsed.job_hash = hash;
      if (j.contains("info")) parsed.header = HeaderFromJson(j["info"], where + ":1");
      continue;
    }
    const std::string at = where + ":" + std::to_string(number);
    ManifestEntry e = EntryFromJson(j, at, bounds);
    if (parsed.header) {
      if (const std::string problem = EntryProblem(*parsed.header, e); !problem.empty()) {
        throw RuntimeError(at + ": " + problem);
      }
    }
    entries.push_back(std::move(e));
  }
  return parsed;
}

std::string JobHashOf(const std::string& text) {
  return HashIn(nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false));
}

Manifest ReadManifest(const std::string& text, const std::string& where,
                      const std::string& job_hash) {
  nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw InputError(where, "not valid JSON");
  CheckHash(HashIn(j), job_hash, where);
  Manifest m;
  m.header = HeaderFromJson(j, where);
  const GridBounds bounds{m.header.grid_nx, m.header.grid_ny};
  auto read_list = [&](const nlohmann::json& list, const std::string& at) {
    if (!list.is_array()) throw RuntimeError(where + ": '" + at + "' must be a list");
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string item = where + ": " + at + "[" + std::to_string(i) + "]";
      ManifestEntry e = EntryFromJson(list[i], item, bounds);
      if (const std::string problem = EntryProblem(m.header, e); !problem.empty()) {
        throw RuntimeError(item + ": " + problem);
      }
      m.entries.push_back(std::move(e));
    }
  };
  if (j.contains("files")) read_list(j["files"], "files");
  // A part's "files" is its list, or (when none is listed) the text that says how they are named.
  for (const char* section : {"lightfield", "depth", "pyramid"}) {
    if (j.contains(section) && j[section].is_object() && j[section].contains("files") &&
        !j[section]["files"].is_string()) {
      read_list(j[section]["files"], std::string(section) + ".files");
    }
  }
  return m;
}

std::string EntryProblem(const ManifestHeader& h, const ManifestEntry& e) {
  const bool one = e.col1 == e.col0 + 1;
  const FileNaming naming = h.Naming();
  const bool named = !h.pattern.empty();
  auto hogels = [&] {
    if (one) return "hogel (" + std::to_string(e.col0) + ", " + std::to_string(e.row) + ")";
    return "hogels " + std::to_string(e.col0) + "-" + std::to_string(e.col1 - 1) + " of row " +
           std::to_string(e.row);
  };
  auto expect = [&](const std::string& path) -> std::string {
    if (e.path == path) return "";
    return "\"" + e.path.substr(0, 80) + "\" is not the file of " + hogels() + " (that is \"" +
           path + "\")";
  };
  switch (e.kind) {
    case FileKind::kHogelImage:
    case FileKind::kDepth:
      if (e.kind == FileKind::kDepth && !h.depth)
        return "a depth file, but the output has no depth";
      if (h.layout == Layout::kPerHogel && !one) return "a per-hogel file listed for " + hogels();
      if (!named) return "";
      return expect(e.kind == FileKind::kDepth ? naming.Depth({e.col0, e.row})
                                               : naming.Colour({e.col0, e.row}));
    case FileKind::kLightFieldSamples:
      if (!h.lightfield) return "a light-field file, but the output keeps no light field";
      return expect(HogelSamplesPath({e.col0, e.row}));
    case FileKind::kDirectionTable:
      if (!h.lightfield) return "a direction table, but the output keeps no light field";
      return e.path == kDirectionTableName
                 ? ""
                 : "\"" + e.path.substr(0, 80) + "\" is not the direction table's path";
    case FileKind::kPyramid:
      if (!h.pyramid) return "a pyramid file, but the output has no preview pyramid";
      if (!one) return "a pyramid file listed for " + hogels();
      for (int f : h.pyramid->factors) {
        if (e.path == PyramidPath(f, {e.col0, e.row})) return "";
      }
      return "\"" + e.path.substr(0, 80) + "\" is no pyramid level of hogel (" +
             std::to_string(e.col0) + ", " + std::to_string(e.row) + ")";
  }
  return "an unknown kind of file";
}

nlohmann::json Coverage(const std::vector<ManifestEntry>& entries) {
  // Runs of columns per row, then runs of rows with the same columns: the rectangles the files
  // cover, derived from the files themselves so that the description cannot disagree with them.
  std::map<int, std::vector<std::pair<int, int>>> rows;
  int64_t count = 0;
  for (const ManifestEntry& e : entries) {
    if (e.kind != FileKind::kHogelImage) continue;
    rows[e.row].emplace_back(e.col0, e.col1);
    count += e.col1 - e.col0;
  }
  struct Rect {
    int c0, c1, r0, r1;
  };
  std::vector<Rect> done, open;
  for (auto& entry : rows) {
    // (No structured bindings here: lambdas may not capture them before clang 16.)
    const int row = entry.first;
    std::vector<std::pair<int, int>>& runs = entry.second;
    std::sort(runs.begin(), runs.end());
    std::vector<std::pair<int, int>> merged;
    for (const auto& run : runs) {
      if (!merged.empty() && merged.back().second >= run.first) {
        merged.back().second = std::max(merged.back().second, run.second);
      } else {
        merged.push_back(run);
      }
    }
    std::vector<Rect> next;
    for (const auto& run : merged) {
      const int c0 = run.first, c1 = run.second;
      auto it = std::find_if(open.begin(), open.end(), [&](const Rect& r) {
        return r.c0 == c0 && r.c1 == c1 && r.r1 == row;
      });
      if (it != open.end()) {
        next.push_back({c0, c1, it->r0, row + 1});
        open.erase(it);
      } else {
        next.push_back({c0, c1, row, row + 1});
      }
    }
    for (const Rect& r : open) done.push_back(r);
    open = std::move(next);
  }
  for (const Rect& r : open) done.push_back(r);
  std::sort(done.begin(), done.end(), [](const Rect& a, const Rect& b) {
    return std::tie(a.r0, a.c0) < std::tie(b.r0, b.c0);
  });
  nlohmann::json rects = nlohmann::json::array();
  for (const Rect& r : done) rects.push_back({{"cols", {r.c0, r.c1}}, {"rows", {r.r0, r.r1}}});
  return {{"hogels", count}, {"rectangles", rects}};
}

std::string ManifestText(const ManifestHeader& header, std::vector<ManifestEntry> entries) {
  nlohmann::json info = HeaderToJson(header);
  std::sort(entries.begin(), entries.end(), [](const ManifestEntry& a, const ManifestEntry& b) {
    return std::tie(a.kind, a.row, a.col0, a.path) < std::tie(b.kind, b.row, b.col0, b.path);
  });
  info["manifest_version"] = kManifestVersion;
  info["hogels_in_this_output"] = Coverage(entries);
  nlohmann::json files = nlohmann::json::array(), kept = nlohmann::json::array(),
                 depth = nlohmann::json::array(), pyramid = nlohmann::json::array();
  for (const ManifestEntry& e : entries) {
    (e.kind == FileKind::kHogelImage ? files
     : e.kind == FileKind::kDepth    ? depth
     : e.kind == FileKind::kPyramid  ? pyramid
                                     : kept)
        .push_back(EntryToJson(e));
  }
  info["files"] = std::move(files);
  if (!kept.empty()) info["lightfield"]["files"] = std::move(kept);
  if (!depth.empty()) info["depth"]["files"] = std::move(depth);
  if (!pyramid.empty()) info["pyramid"]["files"] = std::move(pyramid);
  return info.dump(1) + "\n";
}

int64_t MaxManifestBytes(const GridBounds& b) {
  // Five files per hogel at most (image, samples, depth, two pyramid levels), each entry well
  // under 8 kB, plus the header.
  return (int64_t(b.nx) * b.ny * 5 + 64) * 8192;
}

}  // namespace hogel
