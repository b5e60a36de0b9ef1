#include "jobs/table_cache.h"

#include <unistd.h>

#include "common/binary.h"
#include "common/error.h"
#include "common/hash.h"

namespace hogel {
namespace {

constexpr char kCacheMagic[8] = {'H', 'G', 'L', 'C', 'A', 'C', 'H', 'E'};
constexpr uint32_t kCacheFileVersion = 1;
constexpr uint32_t kMaxKeyBytes = 4096;
// The largest table kept: a linear-kernel table of an 8192 x 8192 printer is about 1.6 GB.
constexpr int64_t kMaxCacheBytes = int64_t(4) << 30;

}  // namespace

std::string FolderTableCache::FileHeader(const std::string& key, uint64_t payload_bytes) {
  std::string out(kCacheMagic, 8);
  PutBinary(&out, kCacheFileVersion);
  PutBinary(&out, uint32_t(key.size()));
  PutBinary(&out, payload_bytes);
  return out + key;
}

std::string_view FolderTableCache::Payload(std::string_view file, const std::string& path,
                                           const std::string& key) {
  BinaryReader r(path, file);
  r.CheckMagic(kCacheMagic, "table cache", kCacheFileVersion);
  const uint32_t key_bytes = r.Get<uint32_t>("the key size");
  const uint64_t payload = r.Get<uint64_t>("the table size");
  if (key_bytes > kMaxKeyBytes)
    r.Fail("a key of " + std::to_string(key_bytes) + " bytes is impossible");
  r.CheckPayloadAndChecksum(uint64_t(key_bytes) + payload);
  const std::string_view kept_for = r.GetView(key_bytes, "the key");
  if (kept_for != key) {
    r.Fail("kept for another configuration (\"" + std::string(kept_for) + "\", this run needs \"" +
           key + "\")");
  }
  return r.GetView(payload, "the table");
}

void FolderTableCache::CheckHead(std::string_view head, int64_t file_size, const std::string& path,
                                 const std::string& key) {
  BinaryReader r(path, head);
  r.CheckMagic(kCacheMagic, "table cache", kCacheFileVersion);
  const uint32_t key_bytes = r.Get<uint32_t>("the key size");
  const uint64_t payload = r.Get<uint64_t>("the table size");
  if (key_bytes > kMaxKeyBytes) {
    r.Fail("a key of " + std::to_string(key_bytes) + " bytes is impossible");
  }
  // Header, key, payload and the 8-byte checksum: exactly the file.
  const uint64_t expected = uint64_t(r.Pos()) + key_bytes + payload + 8;
  if (payload > uint64_t(kMaxCacheBytes) || expected != uint64_t(file_size)) {
    r.Fail("size mismatch: the header announces a file of " + std::to_string(expected) +
           " bytes, the file has " + std::to_string(file_size) + " (truncated or trailing bytes)");
  }
  const std::string_view kept_for = r.GetView(key_bytes, "the key");
  if (kept_for != key) {
    r.Fail("kept for another configuration (\"" + std::string(kept_for) + "\", this run needs \"" +
           key + "\")");
  }
}

std::optional<CachedBytes> FolderTableCache::Find(const std::string& kind, const std::string& key) {
  const std::string rel = CacheTablePath(kind, key);
  CachedBytes cached;
  std::string display = rel;
  try {
    if (::access(folder_.c_str(), F_OK) != 0) return std::nullopt;  // a first run: no folder yet
    const OutputDir dir = OutputDir::Open(folder_, /*create=*/false);
    display = dir.Display(rel);
    int64_t size = 0;
    const std::optional<std::string> head = dir.ReadHead(rel, 24 + kMaxKeyBytes, &size);
    if (!head) return std::nullopt;
    CheckHead(*head, size, display, key);
    if (!dir.Read(rel, kMaxCacheBytes, &cached.storage)) return std::nullopt;
  } catch (const RuntimeError& e) {
    warnings_.push_back(std::string(e.what()) + "; the " + kind + " table is built instead");
    return std::nullopt;
  } catch (const InputError& e) {
    warnings_.push_back(std::string(e.what()) + "; the " + kind + " table is built instead");
    return std::nullopt;
  }
  try {
    cached.bytes = Payload({cached.storage.data(), cached.storage.size()}, display, key);
  } catch (const InputError& e) {
    warnings_.push_back(std::string(e.what()) + "; the " + kind + " table is built instead");
    return std::nullopt;
  }
  read_.push_back(rel);
  return cached;
}

void FolderTableCache::Reject(const std::string& kind, const std::string& key,
                              const std::string& why) {
  const std::string rel = CacheTablePath(kind, key);
  std::erase(read_, rel);
  warnings_.push_back(rel + ": not a usable table: " + why + "; the " + kind +
                      " table is built instead");
}

void FolderTableCache::Keep(const std::string& kind, const std::string& key,
                            LargeVector<char> bytes) {
  if (int64_t(bytes.size()) > kMaxCacheBytes - 8192) return;  // too large to keep: built every run
  pending_.push_back({CacheTablePath(kind, key), key, std::move(bytes)});
}

void FolderTableCache::Store(const OutputDir& dir) {
  for (Pending& p : pending_) {
    try {
      const EntryKind k = dir.Kind(p.rel);
      if (k != EntryKind::kMissing && k != EntryKind::kRegular) {
        warnings_.push_back(dir.Display(p.rel) + " is not a regular file; the table was not kept");
        continue;
      }
      const std::string header = FileHeader(p.key, p.payload.size());
      PendingFile file = dir.Create(p.rel);
      file.Write(header.data(), header.size());
      file.Write(p.payload.data(), p.payload.size());
      const uint64_t checksum = file.Hash();  // of the bytes written so far, taken on the way out
      file.Write(&checksum, sizeof checksum);
      file.Commit(/*durable=*/false);  // a torn cache file fails its checksum and is rebuilt
      written_.push_back(p.rel);
    } catch (const RuntimeError& e) {
      warnings_.push_back(std::string(e.what()) + "; the table was not kept");
    }
  }
  pending_.clear();
}

}  // namespace hogel
