// The output folder of a run, reached only through file descriptors.
//
// Why: an output folder is shared with the user, and whatever is below it may have been put there
// by someone else — a symbolic link at a row folder, at a temporary name, or a manifest listing
// files elsewhere. Resolving "dir/row_003/hogel.tif" by path would follow such links and write or
// delete outside the folder. So the folder is opened once, and every path below it is walked one
// component at a time with openat(O_NOFOLLOW): a link anywhere below the folder is an error, never
// followed (the folder's own path, which the user named, may go through links).
//
// Files are written under "NAME.partial" (created exclusively, O_EXCL | O_NOFOLLOW) and renamed
// over NAME only when complete, so a final name never holds a partial file. A regular file already
// at a temporary name is a leftover of an interrupted write and is replaced; anything else there
// (a link, a folder) stops the write with a message. Thread-safe: descriptors are not shared
// between calls.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/hash.h"
#include "common/large_alloc.h"
#include "formats/output_layout.h"

namespace hogel {

// An owned file descriptor.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd();
  Fd(Fd&& o) noexcept : fd_(o.Release()) {}
  Fd& operator=(Fd&& o) noexcept;
  int Get() const { return fd_; }
  int Release();
  explicit operator bool() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

// A file being written: a temporary file in its final folder. Commit() renames it into place;
// destroying it uncommitted removes the temporary file.
class PendingFile {
 public:
  PendingFile(Fd folder, std::string leaf, std::string display_path);
  ~PendingFile();
  PendingFile(PendingFile&&) = default;
  PendingFile(const PendingFile&) = delete;

  // Appends `size` bytes, checksumming them as they go out. Throws RuntimeError naming the file.
  void Write(const void* data, size_t size);
  // The descriptor, for a library that writes (and seeks) itself (libtiff's multi-page files).
  // Once it is taken, Size() and Hash() read the file back instead.
  int RawFd();
  // The final path, for messages.
  const std::string& Path() const { return path_; }
  // Size and XXH3-64 of what was written so far: from the bytes as Write() passed them, or read
  // back through the descriptor once RawFd() was taken.
  int64_t Size() const;
  uint64_t Hash() const;
  // Renames the temporary file over the final name (after fsync when `durable`). Throws
  // RuntimeError naming the file.
  void Commit(bool durable = false);

 private:
  Fd folder_;
  Fd file_;
  std::string leaf_, temp_leaf_, path_;
  bool committed_ = false;
  bool raw_ = false;     // RawFd() was taken: the stream below does not hold every byte
  int64_t written_ = 0;  // bytes passed to Write()
  StreamHash hash_;      // of the bytes passed to Write()
};

// What is at a name, without following a link there.
enum class EntryKind { kMissing, kRegular, kDirectory, kSymlink, kOther };

class OutputDir {
 public:
  // Opens `path`, creating it (and its parents) when `create`. Throws RuntimeError.
  static OutputDir Open(const std::string& path, bool create);
  // A plain folder, for writers that take a path (previews, reports): `path`'s parent is opened
  // (created when missing) and PendingFile created there.
  static PendingFile CreateAtPath(const std::string& path);

  const std::string& Path() const { return path_; }
  // `rel` (a relative path below the folder) joined to the folder's path, for messages.
  std::string Display(const std::string& rel) const;

  // Creates the temporary file for `rel`, with its parent folders. Throws RuntimeError when a
  // component is a link or not a folder, or the file cannot be created.
  PendingFile Create(const std::string& rel) const;
  // Writes `content` to `rel` atomically (durable: fsync before the rename).
  void WriteAtomically(const std::string& rel, const std::string& content) const;

  EntryKind Kind(const std::string& rel) const;
  // Size and checksum of the regular file at `rel`; nullopt when it is missing, not a regular
  // file, or reached through a link.
  struct FileInfo {
    int64_t bytes = 0;
    uint64_t xxh3 = 0;
  };
  std::optional<FileInfo> Inspect(const std::string& rel) const;
  // The size of the regular file at `rel` (no read); nullopt as for Inspect.
  std::optional<int64_t> SizeOf(const std::string& rel) const;
  // The contents of the regular file at `rel`; nullopt when missing. Throws RuntimeError when it
  // is not a regular file or larger than `max_bytes`.
  std::optional<std::string> Read(const std::string& rel, int64_t max_bytes) const;
  // The first `bytes` bytes (fewer when the file is shorter) of the regular file at `rel`, and its
  // size in `file_size`; nullopt when missing. Throws as Read does. For files whose header says
  // whether the rest is worth reading.
  std::optional<std::string> ReadHead(const std::string& rel, size_t bytes,
                                      int64_t* file_size) const;
  // The same into `out` (large files, on huge pages); false when missing.
  bool Read(const std::string& rel, int64_t max_bytes, LargeVector<char>* out) const;
  // Removes the regular file at `rel` (never a link's target, never a folder); false when there
  // was nothing to remove. Then removes the folders on its path that became empty.
  bool RemoveFile(const std::string& rel) const;
  // Opens (for append, creating) the regular file `rel`; truncates it when `truncate`.
  Fd OpenForAppend(const std::string& rel, bool truncate) const;

  // The folder `rel` below this one, as an OutputDir (created when `create`; nullopt when missing).
  // Throws RuntimeError on a link or a non-folder on the way.
  std::optional<OutputDir> Subfolder(const std::string& rel, bool create) const;
  // The names of the regular files directly in this folder, sorted.
  std::vector<std::string> RegularFiles() const;

  int FolderFd() const { return fd_.Get(); }

 private:
  OutputDir(std::string path, Fd fd) : path_(std::move(path)), fd_(std::move(fd)) {}
  // The folder holding `rel`'s last component; nullopt when a component is missing (and not
  // `create`). Throws RuntimeError on links and non-folders.
  std::optional<Fd> Parent(const std::string& rel, bool create, std::string* leaf) const;
  Fd OpenToRead(const std::string& rel) const;
  Fd OpenRegular(const std::string& rel, int64_t* size) const;

  std::string path_;
  Fd fd_;
};

// A lock on an output folder (flock on a lock file that exists only while someone holds it).
// kExclusive: a run of the whole grid, a merge — nobody else writes. kShared: a shard, which
// writes only its own rectangle and also holds its own exclusive lock (shards/NAME.lock), so that
// shards run side by side while a whole run or a merge waits for none of them. `name` is the lock
// file in `dir`. Throws RuntimeError, naming the holder's pid where known, when it cannot be had.
enum class LockMode { kExclusive, kShared };
class FolderLock {
 public:
  FolderLock(const OutputDir& dir, const std::string& name = kLockName,
             LockMode mode = LockMode::kExclusive);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  // Whether `name` in `dir` is locked through another open file (a shard that is running, in
  // another process or this one), without waiting.
  static bool Held(const OutputDir& dir, const std::string& name);

 private:
  const OutputDir& dir_;
  std::string name_;
  LockMode mode_;
  Fd fd_;
};

// Serialises writers of files that every shard may write (the table cache, a kept light field's
// direction table): an exclusive flock on the folder itself, waited for, held for one write.
class BriefWriteLock {
 public:
  explicit BriefWriteLock(const OutputDir& dir);
  BriefWriteLock(const BriefWriteLock&) = delete;

 private:
  Fd fd_;
};

// Writes `content` to `path` atomically and durably (fsync), for outputs named by path (previews,
// reports). Throws RuntimeError naming the file.
void WriteFileAtomically(const std::string& path, const std::string& content);

}  // namespace hogel
