// Atomic output: every file is written under a temporary name in the same directory and renamed
// over its final name only once complete, so a final name never holds a partial file.
#pragma once

#include <string>

namespace hogel {

class AtomicPath {
 public:
  // Creates the parent directories of `final_path` (throws RuntimeError when it cannot).
  explicit AtomicPath(std::string final_path);
  // Removes the temporary file unless Commit() succeeded.
  ~AtomicPath();
  AtomicPath(const AtomicPath&) = delete;
  AtomicPath& operator=(const AtomicPath&) = delete;

  const std::string& Temp() const { return temp_; }
  const std::string& Final() const { return final_; }
  // Renames the temporary file to the final name; throws RuntimeError on failure.
  void Commit();

 private:
  std::string final_;
  std::string temp_;
  bool committed_ = false;
};

// Writes `content` to `path` atomically (with fsync: used for manifests and stats).
void WriteFileAtomically(const std::string& path, const std::string& content);
// The suffix of temporary files, so that cleanup and resume recognise them.
inline constexpr const char* kTempSuffix = ".partial";

}  // namespace hogel
