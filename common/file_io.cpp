#include "common/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/error.h"

namespace hogel {
namespace {

std::string Bytes(int64_t n) {
  char buf[64];
  if (n >= (int64_t(1) << 30)) {
    std::snprintf(buf, sizeof buf, "%.1f GiB", double(n) / double(int64_t(1) << 30));
  } else if (n >= (int64_t(1) << 20)) {
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(n) / double(1 << 20));
  } else if (n >= (int64_t(1) << 10)) {
    std::snprintf(buf, sizeof buf, "%.1f KiB", double(n) / double(1 << 10));
  } else {
    std::snprintf(buf, sizeof buf, "%lld bytes", (long long)n);
  }
  return buf;
}

// Opens `path` for reading without blocking on FIFOs and checks it; returns the descriptor.
int OpenInput(const std::string& path, int64_t max_bytes, const std::string& what, int64_t* size) {
  int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    throw InputError(path, "cannot open the " + what + ": " + std::strerror(e) +
                               (e == ENOENT ? " (does it exist?)" : ""));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw InputError(path, "is not a regular file; expected a " + what +
                               " (devices, FIFOs and folders are refused)");
  }
  if (st.st_size > max_bytes) {
    ::close(fd);
    throw InputError(
        path, "is " + Bytes(st.st_size) + "; a " + what + " may be at most " + Bytes(max_bytes));
  }
  *size = int64_t(st.st_size);
  return fd;
}

}  // namespace

std::string IoHint(int error) {
  if (error == ENOSPC) return " (no space left on device)";
  if (error == EDQUOT) return " (disk quota exceeded)";
  if (error == EACCES || error == EROFS || error == EIO)
    return std::string(" (") + std::strerror(error) + ")";
  return "";
}

void WriteAll(int fd, const void* data, size_t size, const std::string& path) {
  const char* p = static_cast<const char*>(data);
  size_t done = 0;
  while (done < size) {
    ssize_t n = ::write(fd, p + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      throw RuntimeError(path + ": write failed: " + std::strerror(e) + IoHint(e));
    }
    done += size_t(n);
  }
}

namespace {

// Reads the regular file into `out` (any resizable container of char).
template <typename Buffer>
void ReadRegularFileInto(int fd, const std::string& path, int64_t max_bytes, Buffer* out) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    throw RuntimeError(path + ": is not a regular file");
  }
  if (st.st_size > max_bytes) {
    throw RuntimeError(path + ": is " + Bytes(st.st_size) + ", more than the " + Bytes(max_bytes) +
                       " it can hold");
  }
  out->resize(size_t(st.st_size));
  size_t done = 0;
  while (done < out->size()) {
    ssize_t n = ::pread(fd, out->data() + done, out->size() - done, off_t(done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw RuntimeError(path + ": read error: " + std::strerror(errno));
    if (n == 0) break;  // shrank while reading
    done += size_t(n);
  }
  out->resize(done);
}

}  // namespace

std::string ReadRegularFile(int fd, const std::string& path, int64_t max_bytes) {
  std::string out;
  ReadRegularFileInto(fd, path, max_bytes, &out);
  return out;
}

void ReadRegularFile(int fd, const std::string& path, int64_t max_bytes, LargeVector<char>* out) {
  ReadRegularFileInto(fd, path, max_bytes, out);
}

std::string ReadInputFile(const std::string& path, int64_t max_bytes, const std::string& what) {
  int64_t size = 0;
  int fd = OpenInput(path, max_bytes, what, &size);
  try {
    std::string text = ReadRegularFile(fd, path, max_bytes);
    ::close(fd);
    return text;
  } catch (const RuntimeError& e) {
    ::close(fd);
    throw InputError(path, std::string("cannot read the ") + what + ": " + e.what());
  }
}

int64_t CheckInputFile(const std::string& path, int64_t max_bytes, const std::string& what) {
  int64_t size = 0;
  ::close(OpenInput(path, max_bytes, what, &size));
  return size;
}

bool IsPlainRelativePath(std::string_view p) {
  if (p.empty() || p.size() > 4096 || p.front() == '/' || p.back() == '/') return false;
  size_t start = 0;
  while (start <= p.size()) {
    size_t slash = p.find('/', start);
    if (slash == std::string_view::npos) slash = p.size();
    const std::string_view part = p.substr(start, slash - start);
    if (part.empty() || part == "." || part == "..") return false;
    for (char c : part) {
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return false;
    }
    start = slash + 1;
  }
  return true;
}

}  // namespace hogel
