// Little-endian binary files that end in their own checksum: the light-field files
// (formats/lightfield.h) and the table cache (jobs/table_cache.h) are built and read with these.
//
// A file is a sequence of fixed-size little-endian fields, then the XXH3-64 of every byte before
// the checksum. A reader checks the announced payload size against the file's size and the checksum
// before it trusts a single payload byte; every failure names the file and what was wrong.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "common/error.h"
#include "common/hash.h"

namespace hogel {

static_assert(std::endian::native == std::endian::little, "hogel's binary files are little-endian");

// `Bytes` is std::string or another container of char (LargeVector<char> for large files).
// (Grown by resize and filled by memcpy: GCC 12's -Wstringop-overflow misreads insert() here.)
template <typename Bytes>
void PutBinaryBytes(Bytes* out, const void* data, size_t n) {
  if (n == 0) return;
  const size_t at = out->size();
  out->resize(at + n);
  std::memcpy(out->data() + at, data, n);
}
template <typename Bytes, typename T>
void PutBinary(Bytes* out, T v) {
  PutBinaryBytes(out, &v, sizeof v);
}
template <typename Bytes, typename Array>
void PutBinaryArray(Bytes* out, const Array& v) {
  PutBinaryBytes(out, v.data(), v.size() * sizeof(v[0]));
}
// Appends the checksum of everything in `bytes`, and returns it.
inline uint64_t AppendChecksum(std::string* bytes) {
  const uint64_t sum = Hash64(bytes->data(), bytes->size());
  PutBinary(bytes, sum);
  return sum;
}

// Reads fields in order from bytes it does not own; every failure throws InputError(path, what).
class BinaryReader {
 public:
  BinaryReader(std::string path, std::string_view bytes) : path_(std::move(path)), bytes_(bytes) {}
  template <typename T>
  T Get(const char* what) {
    if (sizeof(T) > Left()) Fail(std::string("truncated: ends inside ") + what);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  // `count` values into `out` (a vector, replacing its contents).
  template <typename Vector>
  void GetArray(uint64_t count, const char* what, Vector* out) {
    using T = typename Vector::value_type;
    if (count > Left() / sizeof(T)) Fail(std::string("truncated: ends inside ") + what);
    out->resize(size_t(count));
    if (count > 0) std::memcpy(out->data(), bytes_.data() + pos_, size_t(count) * sizeof(T));
    pos_ += size_t(count) * sizeof(T);
  }
  std::string_view GetView(uint64_t size, const char* what) {
    if (size > Left()) Fail(std::string("truncated: ends inside ") + what);
    std::string_view s = bytes_.substr(pos_, size_t(size));
    pos_ += size_t(size);
    return s;
  }
  size_t Left() const { return bytes_.size() - pos_; }
  size_t Pos() const { return pos_; }
  std::string_view Bytes() const { return bytes_; }
  const std::string& Path() const { return path_; }
  [[noreturn]] void Fail(const std::string& what) const { throw InputError(path_, what); }

  // Reads the 8-byte magic and a uint32 version, which must be 1..`newest`; returns the version.
  uint32_t CheckMagic(const char (&magic)[8], const char* kind, uint32_t newest) {
    if (Left() < 8 || std::memcmp(bytes_.data() + pos_, magic, 8) != 0) {
      Fail(std::string("not a hogel ") + kind + " file (bad magic)");
    }
    pos_ += 8;
    const uint32_t version = Get<uint32_t>("the version");
    if (version < 1 || version > newest) {
      Fail("version " + std::to_string(version) +
           " is not supported (this build reads versions 1.." + std::to_string(newest) + ")");
    }
    return version;
  }

  // The rest must be exactly `payload` bytes and then the checksum of everything before it.
  // Returns the checksum.
  uint64_t CheckPayloadAndChecksum(uint64_t payload) const {
    if (Left() < 8 || Left() - 8 != payload) {
      Fail("size mismatch: the header announces " + std::to_string(payload) +
           " payload bytes, the file has " +
           (Left() >= 8 ? std::to_string(Left() - 8) : std::string("fewer")) +
           " (truncated or trailing bytes)");
    }
    const uint64_t expected = Hash64(bytes_.data(), bytes_.size() - 8);
    uint64_t stored;
    std::memcpy(&stored, bytes_.data() + bytes_.size() - 8, 8);
    if (stored != expected) Fail("corrupt: checksum mismatch");
    return stored;
  }

 private:
  std::string path_;
  std::string_view bytes_;
  size_t pos_ = 0;
};

}  // namespace hogel
