#include "formats/output_dir.h"

#include <dirent.h>

#include <algorithm>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <vector>

#include "common/error.h"
#include "common/file_io.h"
#include "common/hash.h"

namespace hogel {
namespace {

std::string Errno(int e) {
  return std::strerror(e);
}

// "a/b/c" -> {"a", "b", "c"}; throws on absolute paths and on "", "." or ".." components.
std::vector<std::string> Components(const std::string& rel, const std::string& root) {
  if (rel.empty() || rel.front() == '/') {
    throw RuntimeError(root + ": \"" + rel + "\" is not a relative path below the output folder");
  }
  std::vector<std::string> parts;
  size_t start = 0;
  while (start <= rel.size()) {
    size_t slash = rel.find('/', start);
    if (slash == std::string::npos) slash = rel.size();
    std::string part = rel.substr(start, slash - start);
    if (part.empty() || part == "." || part == "..") {
      throw RuntimeError(root + ": \"" + rel +
                         "\" is not a plain relative path (empty, . or .. "
                         "components)");
    }
    parts.push_back(std::move(part));
    start = slash + 1;
  }
  return parts;
}

EntryKind KindAt(int folder, const std::string& leaf) {
  struct stat st {};
  if (fstatat(folder, leaf.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) return EntryKind::kMissing;
  if (S_ISREG(st.st_mode)) return EntryKind::kRegular;
  if (S_ISDIR(st.st_mode)) return EntryKind::kDirectory;
  if (S_ISLNK(st.st_mode)) return EntryKind::kSymlink;
  return EntryKind::kOther;
}

// Refuses to write into `fd` (opened at `shown`) unless it is a regular file with no other link:
// a hard link planted at a name hogel rewrites would make it write into a file elsewhere.
void CheckOwnFile(int fd, const std::string& shown) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw RuntimeError(shown + ": cannot stat: " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw RuntimeError(shown + " is not a regular file; remove it");
  if (st.st_nlink != 1) {
    throw RuntimeError(shown + " has " + std::to_string(st.st_nlink) +
                       " links (a hard link to a file elsewhere?); hogel rewrites this file and "
                       "never writes through a link: remove it, or write to another folder");
  }
}

[[noreturn]] void ThrowNotAFolder(int folder, const std::string& leaf, const std::string& shown) {
  if (KindAt(folder, leaf) == EntryKind::kSymlink) {
    throw RuntimeError(shown +
                       " is a symbolic link; hogel never follows links inside its output "
                       "folder (remove it, or write to another folder)");
  }
  throw RuntimeError(shown + " exists and is not a folder");
}

}  // namespace

Fd::~Fd() {
  if (fd_ >= 0) ::close(fd_);
}

Fd& Fd::operator=(Fd&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.Release();
  }
  return *this;
}

int Fd::Release() {
  int fd = fd_;
  fd_ = -1;
  return fd;
}

PendingFile::PendingFile(Fd folder, std::string leaf, std::string display_path)
    : folder_(std::move(folder)),
      leaf_(std::move(leaf)),
      temp_leaf_(leaf_ + kTempSuffix),
      path_(std::move(display_path)) {
  for (int attempt = 0; attempt < 2; ++attempt) {
    int fd = ::openat(folder_.Get(), temp_leaf_.c_str(),
                      O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) {
      file_ = Fd(fd);
      return;
    }
    const int e = errno;
    if (e != EEXIST) throw RuntimeError(path_ + kTempSuffix + ": cannot create: " + Errno(e));
    // A regular file at the temporary name is what an interrupted write leaves: replace it.
    if (attempt > 0 || KindAt(folder_.Get(), temp_leaf_) != EntryKind::kRegular) break;
    ::unlinkat(folder_.Get(), temp_leaf_.c_str(), 0);
  }
  throw RuntimeError(path_ + kTempSuffix +
                     " exists and is not a file hogel left behind (a link "
                     "or a folder at the name of a temporary file); remove it");
}

PendingFile::~PendingFile() {
  if (!committed_ && folder_) ::unlinkat(folder_.Get(), temp_leaf_.c_str(), 0);
}

void PendingFile::Write(const void* data, size_t size) {
  WriteAll(file_.Get(), data, size, path_);
  hash_.Update(data, size);
  written_ += int64_t(size);
}

int PendingFile::RawFd() {
  raw_ = true;
  return file_.Get();
}

int64_t PendingFile::Size() const {
  if (!raw_) return written_;
  struct stat st {};
  if (::fstat(file_.Get(), &st) != 0) throw RuntimeError(path_ + ": cannot stat: " + Errno(errno));
  return int64_t(st.st_size);
}

uint64_t PendingFile::Hash() const {
  return raw_ ? HashFd(file_.Get(), path_) : hash_.Digest();
}

void PendingFile::Commit(bool durable) {
  if (durable && ::fsync(file_.Get()) != 0) {
    throw RuntimeError(path_ + ": write failed: " + Errno(errno));
  }
  if (::renameat(folder_.Get(), temp_leaf_.c_str(), folder_.Get(), leaf_.c_str()) != 0) {
    throw RuntimeError(path_ + ": cannot rename the finished file into place: " + Errno(errno));
  }
  committed_ = true;
  file_ = Fd();
}

OutputDir OutputDir::Open(const std::string& path, bool create) {
  if (create) {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec) throw RuntimeError(path + ": cannot create the output folder: " + ec.message());
  }
  int fd = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    throw RuntimeError(path + ": cannot open the folder: " +
                       (e == ENOTDIR ? std::string("a file of that name exists") : Errno(e)));
  }
  return OutputDir(path, Fd(fd));
}

PendingFile OutputDir::CreateAtPath(const std::string& path) {
  std::filesystem::path p(path);
  std::string parent = p.parent_path().empty() ? "." : p.parent_path().string();
  OutputDir folder = Open(parent, /*create=*/true);
  return PendingFile(std::move(folder.fd_), p.filename().string(), path);
}

std::string OutputDir::Display(const std::string& rel) const {
  return (std::filesystem::path(path_) / rel).string();
}

std::optional<Fd> OutputDir::Parent(const std::string& rel, bool create, std::string* leaf) const {
  std::vector<std::string> parts = Components(rel, path_);
  *leaf = parts.back();
  Fd current(::dup(fd_.Get()));
  if (!current) throw RuntimeError(path_ + ": cannot duplicate a descriptor: " + Errno(errno));
  std::string shown = path_;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    shown += "/" + parts[i];
    for (int attempt = 0;; ++attempt) {
      int next = ::openat(current.Get(), parts[i].c_str(),
                          O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
      if (next >= 0) {
        current = Fd(next);
        break;
      }
      const int e = errno;
      if (e == ENOENT && create && attempt == 0) {
        if (::mkdirat(current.Get(), parts[i].c_str(), 0755) != 0 && errno != EEXIST) {
          throw RuntimeError(shown + ": cannot create the folder: " + Errno(errno));
        }
        continue;
      }
      if (e == ENOENT) return std::nullopt;
      if (e == ELOOP || e == ENOTDIR) ThrowNotAFolder(current.Get(), parts[i], shown);
      throw RuntimeError(shown + ": cannot open the folder: " + Errno(e));
    }
  }
  return current;
}

PendingFile OutputDir::Create(const std::string& rel) const {
  std::string leaf;
  std::optional<Fd> parent = Parent(rel, /*create=*/true, &leaf);
  return PendingFile(std::move(*parent), leaf, Display(rel));
}

void OutputDir::WriteAtomically(const std::string& rel, const std::string& content) const {
  PendingFile file = Create(rel);
  file.Write(content.data(), content.size());
  file.Commit(/*durable=*/true);
}

EntryKind OutputDir::Kind(const std::string& rel) const {
  std::string leaf;
  std::optional<Fd> parent = Parent(rel, false, &leaf);
  return parent ? KindAt(parent->Get(), leaf) : EntryKind::kMissing;
}

// The regular file at `rel` and its size; an invalid Fd when there is none (or a link on the way).
Fd OutputDir::OpenRegular(const std::string& rel, int64_t* size) const {
  std::string leaf;
  std::optional<Fd> parent;
  try {
    parent = Parent(rel, false, &leaf);
  } catch (const RuntimeError&) {
    return Fd();  // a link or a file on the way: nothing of ours is there
  }
  if (!parent) return Fd();
  Fd file(::openat(parent->Get(), leaf.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
  struct stat st {};
  if (!file || ::fstat(file.Get(), &st) != 0 || !S_ISREG(st.st_mode)) return Fd();
  *size = int64_t(st.st_size);
  return file;
}

std::optional<OutputDir::FileInfo> OutputDir::Inspect(const std::string& rel) const {
  int64_t size = 0;
  Fd file = OpenRegular(rel, &size);
  if (!file) return std::nullopt;
  return FileInfo{size, HashFd(file.Get(), Display(rel))};
}

std::optional<int64_t> OutputDir::SizeOf(const std::string& rel) const {
  int64_t size = 0;
  if (!OpenRegular(rel, &size)) return std::nullopt;
  return size;
}

// The regular file at `rel`, opened without following a link; an invalid Fd when missing.
Fd OutputDir::OpenToRead(const std::string& rel) const {
  std::string leaf;
  std::optional<Fd> parent = Parent(rel, false, &leaf);
  if (!parent) return Fd();
  Fd file(::openat(parent->Get(), leaf.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
  if (!file) {
    if (errno == ENOENT) return Fd();
    if (errno == ELOOP) ThrowNotAFolder(parent->Get(), leaf, Display(rel));
    throw RuntimeError(Display(rel) + ": cannot open: " + Errno(errno));
  }
  return file;
}

std::optional<std::string> OutputDir::Read(const std::string& rel, int64_t max_bytes) const {
  Fd file = OpenToRead(rel);
  if (!file) return std::nullopt;
  return ReadRegularFile(file.Get(), Display(rel), max_bytes);
}

std::optional<std::string> OutputDir::ReadHead(const std::string& rel, size_t bytes,
                                               int64_t* file_size) const {
  Fd file = OpenToRead(rel);
  if (!file) return std::nullopt;
  struct stat st {};
  if (::fstat(file.Get(), &st) != 0 || !S_ISREG(st.st_mode)) {
    throw RuntimeError(Display(rel) + " is not a regular file");
  }
  *file_size = int64_t(st.st_size);
  std::string head(std::min<size_t>(bytes, size_t(st.st_size)), '\0');
  size_t got = 0;
  while (got < head.size()) {
    const ssize_t n = ::pread(file.Get(), head.data() + got, head.size() - got, off_t(got));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += size_t(n);
  }
  head.resize(got);
  return head;
}

bool OutputDir::Read(const std::string& rel, int64_t max_bytes, LargeVector<char>* out) const {
  Fd file = OpenToRead(rel);
  if (!file) return false;
  ReadRegularFile(file.Get(), Display(rel), max_bytes, out);
  return true;
}

bool OutputDir::RemoveFile(const std::string& rel) const {
  std::string leaf;
  std::optional<Fd> parent = Parent(rel, false, &leaf);
  if (!parent || KindAt(parent->Get(), leaf) != EntryKind::kRegular) return false;
  if (::unlinkat(parent->Get(), leaf.c_str(), 0) != 0) {
    throw RuntimeError(Display(rel) + ": cannot remove: " + Errno(errno));
  }
  // Folders that held only this file go too (a folder with anything else in it stays).
  std::vector<std::string> parts = Components(rel, path_);
  for (size_t n = parts.size() - 1; n > 0; --n) {
    std::string prefix;
    for (size_t i = 0; i < n; ++i) prefix += (i ? "/" : "") + parts[i];
    std::optional<Fd> up = Parent(prefix, false, &leaf);
    if (!up || ::unlinkat(up->Get(), leaf.c_str(), AT_REMOVEDIR) != 0) break;
  }
  return true;
}

Fd OutputDir::OpenForAppend(const std::string& rel, bool truncate) const {
  std::string leaf;
  std::optional<Fd> parent = Parent(rel, true, &leaf);
  // Not O_TRUNC: the file is emptied only once it is known to be this folder's own.
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC;
  Fd file(::openat(parent->Get(), leaf.c_str(), flags, 0644));
  if (!file) {
    if (errno == ELOOP) ThrowNotAFolder(parent->Get(), leaf, Display(rel));
    throw RuntimeError(Display(rel) + ": cannot open for writing: " + Errno(errno));
  }
  CheckOwnFile(file.Get(), Display(rel));
  if (truncate && ::ftruncate(file.Get(), 0) != 0) {
    throw RuntimeError(Display(rel) + ": cannot empty: " + Errno(errno));
  }
  return file;
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  PendingFile file = OutputDir::CreateAtPath(path);
  file.Write(content.data(), content.size());
  file.Commit(/*durable=*/true);
}

FolderLock::FolderLock(const OutputDir& dir, const std::string& name, LockMode mode)
    : dir_(dir), name_(name), mode_(mode) {
  const int folder = dir.FolderFd();
  const bool shared = mode == LockMode::kShared;
  for (int attempt = 0; attempt < 8; ++attempt) {
    Fd fd(::openat(folder, name.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC,
                   0644));
    if (!fd) {
      if (errno == ELOOP) ThrowNotAFolder(folder, name, dir.Display(name));
      throw RuntimeError(dir.Display(name) + ": cannot create the lock file: " + Errno(errno));
    }
    CheckOwnFile(fd.Get(), dir.Display(name));
    if (::flock(fd.Get(), (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
      if (errno != EWOULDBLOCK) {
        throw RuntimeError(dir.Display(name) + ": cannot lock: " + Errno(errno));
      }
      char pid[32] = {};
      ssize_t n = ::pread(fd.Get(), pid, sizeof pid - 1, 0);
      std::string who =
          n > 0 ? " (pid " + std::string(pid, size_t(n) - (pid[n - 1] == '\n')) + ")" : "";
      throw RuntimeError(dir.Path() + ": another hogel run" + who +
                         (shared ? " holds this folder for itself (a run of the whole grid, or a "
                                   "merge); wait for it to finish, or write to another folder"
                                 : " is writing into this folder; wait for it to finish, or write "
                                   "to another folder"));
    }
    // The previous holder removes the file before unlocking: make sure we hold the file that is
    // there now, not an unlinked one.
    struct stat held {
    }, now{};
    if (::fstat(fd.Get(), &held) == 0 &&
        ::fstatat(folder, name.c_str(), &now, AT_SYMLINK_NOFOLLOW) == 0 &&
        held.st_ino == now.st_ino && held.st_dev == now.st_dev) {
      // Shared holders leave the file as it is: it may name an earlier exclusive holder's pid,
      // which is harmless (the lock, not the text, decides).
      if (!shared) {
        std::string pid = std::to_string(::getpid()) + "\n";
        if (::ftruncate(fd.Get(), 0) == 0) WriteAll(fd.Get(), pid.data(), pid.size(), name);
      }
      fd_ = std::move(fd);
      return;
    }
  }
  throw RuntimeError(dir.Display(name) + ": cannot take the lock (the lock file keeps changing)");
}

FolderLock::~FolderLock() {
  if (!fd_) return;
  // The last holder removes the file. A shared holder is the last when it can have the lock to
  // itself; a process that opened the file meanwhile finds it unlinked and opens a new one.
  if (mode_ == LockMode::kExclusive || ::flock(fd_.Get(), LOCK_EX | LOCK_NB) == 0) {
    ::unlinkat(dir_.FolderFd(), name_.c_str(), 0);
  }
}

bool FolderLock::Held(const OutputDir& dir, const std::string& name) {
  Fd fd(::openat(dir.FolderFd(), name.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC));
  if (!fd) return false;
  return ::flock(fd.Get(), LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
}

BriefWriteLock::BriefWriteLock(const OutputDir& dir)
    : fd_(::openat(dir.FolderFd(), ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC)) {
  if (!fd_) throw RuntimeError(dir.Path() + ": cannot open the folder: " + Errno(errno));
  while (::flock(fd_.Get(), LOCK_EX) != 0) {
    if (errno != EINTR)
      throw RuntimeError(dir.Path() + ": cannot lock the folder: " + Errno(errno));
  }
}

std::optional<OutputDir> OutputDir::Subfolder(const std::string& rel, bool create) const {
  std::string leaf;
  std::optional<Fd> folder = Parent(rel + "/x", create, &leaf);  // the folder holding "x"
  if (!folder) return std::nullopt;
  return OutputDir(Display(rel), std::move(*folder));
}

std::vector<std::string> OutputDir::RegularFiles() const {
  Fd copy(::openat(fd_.Get(), ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (!copy) throw RuntimeError(path_ + ": cannot open the folder: " + Errno(errno));
  DIR* d = ::fdopendir(copy.Release());
  if (!d) throw RuntimeError(path_ + ": cannot list the folder: " + Errno(errno));
  std::vector<std::string> names;
  while (dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name != "." && name != ".." && KindAt(fd_.Get(), name) == EntryKind::kRegular)
      names.push_back(name);
  }
  ::closedir(d);
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace hogel
