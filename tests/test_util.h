// Shared test helpers: temporary folders, writing small files, running the hogel binary.
#pragma once

#include <string>

namespace hogel::test {

// A fresh empty folder, removed when the object goes away.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::string& Path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

void WriteText(const std::string& path, const std::string& text);
std::string ReadText(const std::string& path);

struct CommandResult {
  int exit_code = 0;
  std::string output;  // stdout and stderr together
};
// Runs the hogel binary with `args` (a shell-quoted string).
CommandResult RunHogel(const std::string& args);

// The shipped printers/ and jobs/ folders.
std::string SourcePath(const std::string& relative);

}  // namespace hogel::test
