// A growable byte buffer that keeps its storage across uses: Clear() forgets the contents but not
// the memory, so a writer that builds one file per hogel in it touches no fresh pages after the
// first hogel (a fresh std::vector per file would be zero-filled and page-faulted every time).
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace hogel {

class ByteBuffer {
 public:
  void Clear() { size_ = 0; }
  size_t Size() const { return size_; }
  const uint8_t* Data() const { return bytes_.data(); }
  // Writes `n` bytes at `at`, growing the contents to at least at + n; a gap between the old end
  // and `at` reads as zeros (never as bytes of an earlier use).
  void WriteAt(size_t at, const void* data, size_t n) {
    const size_t end = at + n;
    if (end > bytes_.size()) bytes_.resize(std::max(end, bytes_.size() + bytes_.size() / 2));
    if (at > size_) std::memset(bytes_.data() + size_, 0, at - size_);
    if (n > 0) std::memcpy(bytes_.data() + at, data, n);
    size_ = std::max(size_, end);
  }
  void Append(const void* data, size_t n) { WriteAt(size_, data, n); }
  // Reads up to `n` bytes at `at` into `out`; returns how many there were.
  size_t ReadAt(size_t at, void* out, size_t n) const {
    if (at >= size_) return 0;
    n = std::min(n, size_ - at);
    std::memcpy(out, bytes_.data() + at, n);
    return n;
  }

 private:
  std::vector<uint8_t> bytes_;  // capacity kept; only [0, size_) is contents
  size_t size_ = 0;
};

}  // namespace hogel
