// Helpers for tests that run jobs in-process (those linking hogel_jobs): a quiet run, and a
// snapshot of a folder that shows anything written, removed or replaced in it.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include "common/hash.h"
#include "jobs/runner.h"

namespace hogel::test {

// Runs `job` with no progress display and no stage log; `threads` 0: all cores; `progress` (to
// stop the run) or a fresh one.
inline RunStats RunQuietly(const Job& job, int threads = 0, bool resume = false,
                           std::optional<HogelRect> rect = std::nullopt,
                           Progress* progress = nullptr) {
  RunOptions o;
  o.threads = threads;
  o.resume = resume;
  o.hogels = rect;
  o.show_progress = o.log = false;
  Progress local;
  return RunJob(job, o, progress ? progress : &local);
}

// Every entry below `dir` (not following links): path -> kind and contents (or link target)
// and modification time.
inline std::map<std::string, std::string> Snapshot(const std::string& dir) {
  namespace fs = std::filesystem;
  std::map<std::string, std::string> out;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator();
       ++it) {
    const std::string rel = fs::relative(it->path(), dir).string();
    if (it->is_symlink()) {
      out[rel] = "link " + fs::read_symlink(it->path()).string();
    } else if (it->is_directory()) {
      out[rel] = "dir";
    } else {
      out[rel] = "file " + HashHex(HashFile(it->path().string())) + " " +
                 std::to_string(fs::last_write_time(it->path()).time_since_epoch().count());
    }
  }
  return out;
}

}  // namespace hogel::test
