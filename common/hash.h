// Content checksums (XXH3-64) for manifests, resume checks and job hashes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace hogel {

uint64_t Hash64(const void* data, size_t size);
inline uint64_t Hash64(std::string_view s) {
  return Hash64(s.data(), s.size());
}
// 16 lowercase hex digits.
std::string HashHex(uint64_t hash);
// The checksum of a whole file; throws RuntimeError when it cannot be read.
uint64_t HashFile(const std::string& path);
// The checksum of the whole file open on `fd` (read with pread, so the offset is unchanged); `path`
// names it in messages.
uint64_t HashFd(int fd, const std::string& path);

// XXH3-64 of bytes given in pieces: equal to Hash64 of their concatenation.
class StreamHash {
 public:
  StreamHash();
  ~StreamHash();
  StreamHash(StreamHash&&) noexcept;
  StreamHash& operator=(StreamHash&&) noexcept;
  void Update(const void* data, size_t size);
  uint64_t Digest() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace hogel
