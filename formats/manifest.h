// manifest.json: every output file with its hogels, size and checksum, plus the geometry needed to
// interpret them, so an output folder explains itself. While a job runs, each finished file is
// appended to a journal (manifest.journal, JSON lines, written per line); `hogel run --resume`
// trusts only journal or manifest entries whose file still has the recorded size and checksum and
// is the file this job would write for those hogels.
//
// Readers trust nothing: every count, index and path read from a manifest or journal is checked
// against the grid it claims to describe before it is used (a journal line `cols: [0, 2e9]` is an
// error, not a loop of two billion).
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/enum_names.h"
#include "formats/manifest_header.h"
#include "formats/output_dir.h"
#include "formats/output_layout.h"

namespace hogel {

// What an output file is.
enum class FileKind {
  kHogelImage,         // a printer file: hogels [col0, col1) of `row`
  kLightFieldSamples,  // a kept DPP light field: the samples of hogel (col0, row)
  kDirectionTable,     // a kept DPP light field's direction table (row, cols unused)
  kDepth,              // output.depth: the depth images of hogels [col0, col1) of `row`
  kPyramid,            // output.preview_pyramid: a reduced image of hogel (col0, row), derived
                       // data for previews (formats/pyramid.h; the factor is in its path)
};
template <>
struct EnumNames<FileKind> {
  static constexpr std::array<std::pair<FileKind, std::string_view>, 5> kNames{
      {{FileKind::kHogelImage, "hogel"},
       {FileKind::kLightFieldSamples, "samples"},
       {FileKind::kDirectionTable, "directions"},
       {FileKind::kDepth, "depth"},
       {FileKind::kPyramid, "pyramid"}}};
};

// One output file: hogels [col0, col1) of `row` (one hogel for per-hogel layouts, pages in column
// order for per-row TIFFs).
struct ManifestEntry {
  std::string path;  // relative to the output folder
  int row = 0;
  int col0 = 0;
  int col1 = 1;
  int64_t bytes = 0;
  std::string xxh3;  // XXH3-64 of the file, 16 hex digits
  FileKind kind = FileKind::kHogelImage;
  bool operator==(const ManifestEntry&) const = default;
};

// The grid a manifest or journal may describe: every row and column read is checked against it.
struct GridBounds {
  int nx = 1, ny = 1;
};
// The largest grid any printer profile allows, for reading files of unknown jobs.
inline constexpr GridBounds kAnyGrid{100000, 100000};

nlohmann::json EntryToJson(const ManifestEntry& e);
// Throws RuntimeError (naming `where`) when a field is missing, of the wrong type, or outside
// `bounds`, or the path is not a plain relative path.
ManifestEntry EntryFromJson(const nlohmann::json& j, const std::string& where,
                            const GridBounds& bounds);

// Where finished files are recorded, from worker threads: the journal on disk, or (a rank of an
// MPI run) a list that goes to the rank that keeps the journal. Thread-safe.
class EntryLog {
 public:
  virtual ~EntryLog() = default;
  virtual void Append(const ManifestEntry& entry) = 0;
};

// Entries kept in memory until taken.
class EntryList : public EntryLog {
 public:
  void Append(const ManifestEntry& entry) override {
    std::lock_guard<std::mutex> lock(mutex_);
    entries_.push_back(entry);
  }
  std::vector<ManifestEntry> Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    return std::exchange(entries_, {});
  }

 private:
  std::mutex mutex_;
  std::vector<ManifestEntry> entries_;
};

// Append-only, thread-safe log of finished files, in an output folder.
class Journal : public EntryLog {
 public:
  // Creates (emptying) the journal `name` in `dir` — a regular file with no other link, else
  // RuntimeError — whose first line records the job hash and, when given, `header` (what the
  // manifest of these files will say beside them: a shard's journal carries it so that `hogel
  // merge` can write the manifest without the job).
  Journal(const OutputDir& dir, const std::string& name, const std::string& job_hash,
          const ManifestHeader* header = nullptr);
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;
  void Append(const ManifestEntry& entry) override;

 private:
  std::string path_;
  Fd fd_;
  std::mutex mutex_;
};

// Pass as job_hash to read the entries of whatever job wrote the file.
inline constexpr const char* kAnyJob = "*";

// The entries of journal text (`where` names it in messages) written for `job_hash`. A journal of
// another job throws RuntimeError; a torn last line (a crash mid-write) is ignored.
std::vector<ManifestEntry> ParseJournal(const std::string& text, const std::string& where,
                                        const std::string& job_hash, const GridBounds& bounds);
// The same, with the first line's hash and header (a shard's; none for a whole run's journal).
// The entries are checked against the header as ReadManifest checks them.
struct ParsedJournal {
  std::string job_hash;
  std::optional<ManifestHeader> header;
  std::vector<ManifestEntry> entries;
};
ParsedJournal ParseJournalWithHeader(const std::string& text, const std::string& where,
                                     const std::string& job_hash, const GridBounds& bounds);

// Why `e` cannot be one of the files `header` describes, or "": its kind must be a part the
// header has (depth, pyramid, light field), a per-hogel file must hold one hogel, and its path
// must be the one the header names for its hogels (printer and depth files from the pattern,
// when the header records it; the light field's and pyramid's fixed paths).
std::string EntryProblem(const ManifestHeader& header, const ManifestEntry& e);

// manifest.json, read: the header, and every listed file checked against the header's grid and
// by EntryProblem. Throws InputError for a header that is not one, RuntimeError for a manifest of
// another job than `job_hash` (kAnyJob: any) or a bad entry, naming `where`.
struct Manifest {
  ManifestHeader header;
  std::vector<ManifestEntry> entries;
};
Manifest ReadManifest(const std::string& text, const std::string& where,
                      const std::string& job_hash = kAnyJob);
// The job hash manifest or journal text was written for, or "" when it has none (a quick look
// that reads nothing else).
std::string JobHashOf(const std::string& manifest_text);

// The hogels the printer files among `entries` cover: {"hogels": N, "rectangles": [{"cols": [c0,
// c1], "rows": [r0, r1]}, ...]} (half-open, disjoint, sorted by row then column).
nlohmann::json Coverage(const std::vector<ManifestEntry>& entries);
// manifest.json text: the header plus the printer files sorted by (row, col0) under "files", the
// kept light-field files under "lightfield.files", the depth files under "depth.files", the
// preview pyramid under "pyramid.files", and "hogels_in_this_output" = Coverage(entries).
std::string ManifestText(const ManifestHeader& header, std::vector<ManifestEntry> entries);
// The largest manifest or journal text a grid can justify, in bytes (for bounded reads).
int64_t MaxManifestBytes(const GridBounds& bounds);

}  // namespace hogel
