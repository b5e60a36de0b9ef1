#include "common/hash.h"

#include <unistd.h>
#define XXH_STATIC_LINKING_ONLY  // XXH3_state_t held by value in StreamHash
#include <xxhash.h>

#include <cerrno>
#include <cstring>

#include <cstdio>
#include <memory>
#include <vector>

#include "common/error.h"

namespace hogel {

uint64_t Hash64(const void* data, size_t size) {
  return XXH3_64bits(data, size);
}

std::string HashHex(uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

struct StreamHash::State {
  XXH3_state_t xxh;
};

StreamHash::StreamHash() : state_(std::make_unique<State>()) {
  XXH3_64bits_reset(&state_->xxh);
}
StreamHash::~StreamHash() = default;
StreamHash::StreamHash(StreamHash&&) noexcept = default;
StreamHash& StreamHash::operator=(StreamHash&&) noexcept = default;

void StreamHash::Update(const void* data, size_t size) {
  XXH3_64bits_update(&state_->xxh, data, size);
}

uint64_t StreamHash::Digest() const {
  return XXH3_64bits_digest(&state_->xxh);
}

uint64_t HashFile(const std::string& path) {
  std::unique_ptr<FILE, int (*)(FILE*)> f(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!f) throw RuntimeError(path + ": cannot open for reading");
  StreamHash hash;
  std::vector<char> buf(1 << 20);
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f.get())) > 0) hash.Update(buf.data(), n);
  if (std::ferror(f.get())) throw RuntimeError(path + ": read error");
  return hash.Digest();
}

uint64_t HashFd(int fd, const std::string& path) {
  StreamHash hash;
  // A small buffer that stays hot in the cache; the file itself is in the page cache.
  std::vector<char> buf(256 << 10);
  off_t offset = 0;
  for (;;) {
    ssize_t n = ::pread(fd, buf.data(), buf.size(), offset);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw RuntimeError(path + ": read error: " + std::strerror(errno));
    if (n == 0) break;
    hash.Update(buf.data(), size_t(n));
    offset += n;
  }
  return hash.Digest();
}

}  // namespace hogel
