#include "formats/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "common/error.h"

namespace hogel {

AtomicPath::AtomicPath(std::string final_path)
    : final_(std::move(final_path)), temp_(final_ + kTempSuffix) {
  std::filesystem::path parent = std::filesystem::path(final_).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) {
      throw RuntimeError(parent.string() + ": cannot create directory: " + ec.message());
    }
  }
}

AtomicPath::~AtomicPath() {
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicPath::Commit() {
  if (std::rename(temp_.c_str(), final_.c_str()) != 0) {
    throw RuntimeError(final_ + ": cannot rename the finished file into place: " +
                       std::strerror(errno));
  }
  committed_ = true;
}

void WriteFileAtomically(const std::string& path, const std::string& content) {
  AtomicPath out(path);
  int fd = ::open(out.Temp().c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw RuntimeError(out.Temp() + ": cannot create: " + std::strerror(errno));
  size_t done = 0;
  while (done < content.size()) {
    ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      int e = errno;
      ::close(fd);
      throw RuntimeError(path + ": write failed: " + std::strerror(e));
    }
    done += size_t(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    throw RuntimeError(path + ": write failed: " + std::strerror(errno));
  }
  out.Commit();
}

}  // namespace hogel
