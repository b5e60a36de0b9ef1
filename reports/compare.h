// `hogel report compare JOB`: one job under a set of sampling configurations — 2PP at several
// window sizes and filters, DPP at several levels and kernels, per-hogel and orthogonal planes —
// against the `direct` reference: accuracy (view PSNR, hogel-image PSNR) against cost (samples,
// time, bytes), with the Pareto front, and the seed's chapter-6 storage/time table.
#pragma once

#include <string>
#include <vector>

#include "formats/stats_file.h"
#include "jobs/job.h"

namespace hogel {

struct CompareRow {
  std::string name;
  MethodOptions method;
  RunStats stats;
  double view_psnr_db = 0, hogel_psnr_db = 0;
  int64_t samples = 0;  // lines set up (traced + culled), or lattice samples for orthogonal planes
  bool pareto = false;  // no other configuration is at least as accurate (view PSNR) and cheaper in samples
};

// The configurations for a job's printer (W x H): 2PP at W/8, W/4, W/2 (Lanczos-3) and W/4
// (bilinear, nearest); DPP matched to the same three windows (linear) and W/4 (constant);
// orthogonal planes for 2PP and DPP at W/4.
std::vector<std::pair<std::string, MethodOptions>> CompareConfigurations(const Job& job);

// Runs (or reuses, when a finished run of the same job hash is there) every configuration and
// the reference into dir/runs/NAME, measures, and writes dir/index.html with CSV/JSON/SVG.
std::vector<CompareRow> RunCompareReport(const Job& job, const std::string& dir, bool show_progress);

}  // namespace hogel
