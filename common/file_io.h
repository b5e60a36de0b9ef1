// Plain file I/O with the checks every reader and writer needs: whole writes with the OS's reason
// on failure (a full disk above all), and reads that refuse what is not a regular file (a FIFO or
// /dev/zero would be read forever) or is larger than the caller can justify.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "common/large_alloc.h"

namespace hogel {

// Writes all `size` bytes to `fd`; throws RuntimeError naming `path` (and "no space left on
// device" when that is why).
void WriteAll(int fd, const void* data, size_t size, const std::string& path);
// The rest of the regular file open on `fd`. Throws RuntimeError naming `path` when it is not a
// regular file or holds more than `max_bytes`.
std::string ReadRegularFile(int fd, const std::string& path, int64_t max_bytes);
// The same into `out` (a large file on huge pages, common/large_alloc.h).
void ReadRegularFile(int fd, const std::string& path, int64_t max_bytes, LargeVector<char>* out);
// Reads an input file (job, profile, mesh header, texture): a regular file of at most `max_bytes`.
// Throws InputError naming the file and saying what it is (`what`, e.g. "job file").
std::string ReadInputFile(const std::string& path, int64_t max_bytes, const std::string& what);
// Checks that `path` is a regular file of at most `max_bytes` without reading it; throws
// InputError as ReadInputFile does. Returns its size.
int64_t CheckInputFile(const std::string& path, int64_t max_bytes, const std::string& what);
// A short reason for the last failed write (" (no space left on device)" and the like), or "".
std::string IoHint(int error);

// Whether `rel` is a plain relative path: components that are not empty, "." or "..", no
// leading or trailing slash, no control characters (NUL among them), at most 4096 characters.
bool IsPlainRelativePath(std::string_view rel);

}  // namespace hogel
