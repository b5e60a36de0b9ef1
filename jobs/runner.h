// The pipeline, top to bottom in one function (RunJob): load the scene, build the BVH, create the
// method, open the output folder as this kind of run does (jobs/run_session.h), render every
// hogel into the file writer, then finish: manifest, stats and summary. What a job would produce
// without rendering it — `plan`, `check`, the resources a job needs — is in jobs/plan.h.
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "common/image.h"
#include "common/progress.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/plan.h"

namespace hogel {

struct RunOptions {
  bool resume = false;              // skip hogels whose files match the journal/manifest
  std::optional<HogelRect> hogels;  // render only this sub-rectangle (default: the whole grid)
  int threads = 0;                  // 0 = all cores
  bool show_progress = true;        // progress display on stderr
  bool log = true;                  // a line per stage on stderr
  // Called once everything has been checked, just before the output folder is first touched
  // (the CLI stops exiting at once on Ctrl-C from then on).
  std::function<void()> before_writing;
  // An MPI run's processes (jobs/cluster.h); null for a single process.
  class Cluster* cluster = nullptr;
};

// Runs the job. Throws InputError / RuntimeError; on failure the output folder holds only
// complete hogel files and the journal (so --resume continues), never manifest.json or stats.json.
// If `progress` is cancelled (Ctrl-C), stops after the hogels in flight and throws RuntimeError.
RunStats RunJob(const Job& job, const RunOptions& options, Progress* progress);

}  // namespace hogel
