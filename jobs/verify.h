// `hogel verify OUTDIR`: every file the manifest lists — printer files, kept light fields, depth
// files, the preview pyramid — read again and checked against its recorded size and XXH3-64, in
// parallel, with progress on a terminal. Problems name the file and its hogels.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/progress.h"

namespace hogel {

struct VerifyResult {
  int64_t files = 0, bytes = 0;  // listed, and the bytes read
  int64_t missing = 0, corrupt = 0;
  int64_t uncovered = 0;              // hogels of the grid no printer file holds (a partial merge)
  std::vector<std::string> problems;  // one line each, in the manifest's order
};
// Throws InputError / RuntimeError when there is no readable manifest.
VerifyResult VerifyOutput(const std::string& dir, bool show_progress, Progress* progress);

}  // namespace hogel
