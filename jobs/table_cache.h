// The table cache: what a method precomputes (the DPP resampling table) kept in the output folder's
// cache/, so that another run of the same configuration into that folder — a resumed run, a fresh
// run of the same job, a shard — reads it instead of building it again.
//
// One file per table, cache/KIND-HASH.table, HASH the XXH3-64 of the key (the full text of what
// determines the table, pipeline/dpp_table.h DppTableKey). The file holds the key itself and a
// checksum of everything: a file is used only when it is intact and its key is exactly this
// configuration's, and the method then checks the table's own structure. Anything else — missing,
// truncated, corrupt, another configuration's, another format version — is a miss: the table is
// built, the run says why in its warnings (not for a plain miss), and the rebuilt table replaces
// the file. The cache never changes what a run outputs (tests compare outputs with and without it);
// deleting cache/ is always safe.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "formats/output_dir.h"
#include "pipeline/method.h"

namespace hogel {

class FolderTableCache : public TableCache {
 public:
  // Tables are looked up in `folder`'s cache/ (nothing is found when the folder does not exist
  // yet); nothing is written before Store().
  explicit FolderTableCache(std::string folder) : folder_(std::move(folder)) {}

  std::optional<CachedBytes> Find(const std::string& kind, const std::string& key) override;
  void Reject(const std::string& kind, const std::string& key, const std::string& why) override;
  void Keep(const std::string& kind, const std::string& key, LargeVector<char> bytes) override;

  // Writes the tables kept since construction into `dir`'s cache/ (atomically; the run holds the
  // folder's lock). A table that cannot be written is a warning, not a failure.
  void Store(const OutputDir& dir);
  // Unusable files found, tables that could not be written: one line each, naming the file.
  const std::vector<std::string>& Warnings() const { return warnings_; }
  // The files read (hits) and written, relative to the folder.
  const std::vector<std::string>& Read() const { return read_; }
  const std::vector<std::string>& Written() const { return written_; }

  // A file is FileHeader(key, payload size), the key, the payload, and the XXH3-64 of all that.
  // Payload returns the payload of a file read back when it is intact and was kept under exactly
  // `key`; else throws InputError(path, why).
  static std::string FileHeader(const std::string& key, uint64_t payload_bytes);
  static std::string_view Payload(std::string_view file, const std::string& path,
                                  const std::string& key);
  // The same checks on a file's first bytes (its header and key) and its size, before the rest
  // is read: a large file that is not this configuration's table is never read whole.
  static void CheckHead(std::string_view head, int64_t file_size, const std::string& path,
                        const std::string& key);

 private:
  struct Pending {
    std::string rel, key;
    LargeVector<char> payload;
  };
  std::string folder_;
  std::vector<Pending> pending_;
  std::vector<std::string> warnings_, read_, written_;
};

}  // namespace hogel
