// manifest.json: every output file with its hogels, size and checksum, plus the geometry needed to
// interpret them, so an output folder explains itself. While a job runs, each finished file is
// appended to a journal (manifest.journal, JSON lines, flushed per line); `hogel run --resume`
// trusts only journal or manifest entries whose file still has the recorded size and checksum.
#pragma once

#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace hogel {

inline constexpr int kManifestVersion = 1;
inline constexpr const char* kManifestName = "manifest.json";
inline constexpr const char* kJournalName = "manifest.journal";

// One output file: hogels [col0, col1) of `row` (one hogel for per-hogel layouts, pages in column
// order for per-row TIFFs).
struct ManifestEntry {
  std::string path;  // relative to the output folder
  int row = 0;
  int col0 = 0;
  int col1 = 1;
  int64_t bytes = 0;
  std::string xxh3;  // XXH3-64 of the file, 16 hex digits
  bool operator==(const ManifestEntry&) const = default;
};

nlohmann::json EntryToJson(const ManifestEntry& e);
// Throws RuntimeError (naming `where`) when a field is missing or of the wrong type.
ManifestEntry EntryFromJson(const nlohmann::json& j, const std::string& where);

// Append-only, thread-safe log of finished files.
class Journal {
 public:
  // Creates (or, with `append`, continues) the journal; the first line records the job hash.
  Journal(const std::string& path, const std::string& job_hash, bool append);
  ~Journal();
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  void Append(const ManifestEntry& entry);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::mutex mutex_;
};

// Pass as job_hash to read the entries of whatever job wrote the file.
inline constexpr const char* kAnyJob = "*";

// Entries of a journal or manifest.json written for `job_hash`. A missing file gives no entries; a
// file written for another job throws RuntimeError; a torn last journal line (a crash mid-write) is
// ignored.
std::vector<ManifestEntry> ReadJournal(const std::string& path, const std::string& job_hash);
std::vector<ManifestEntry> ReadManifestEntries(const std::string& path,
                                               const std::string& job_hash);

// Writes manifest.json atomically: `info` (geometry, job) plus the entries sorted by (row, col0).
void WriteManifest(const std::string& path, nlohmann::json info,
                   std::vector<ManifestEntry> entries);

}  // namespace hogel
