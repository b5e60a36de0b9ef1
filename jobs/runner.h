// The pipeline, top to bottom in one function (RunJob): load the scene, build the BVH, create the
// method, render every hogel into the file writer, then write manifest, stats and summary. Also
// `plan` (what a job would produce, without rendering).
#pragma once

#include <functional>
#include <optional>
#include <string>

#include "common/image.h"
#include "common/progress.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "pipeline/auto_resolution.h"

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

// For a job with window / level = "auto": chooses the resolution from the scene's depth
// (pipeline/auto_resolution.h) and fills it into job->method (window_x/y for 2pp, match_2pp for
// dpp). nullopt, and no change, for other jobs. `plan` and `run` both use it, so they agree.
std::optional<AutoResolution> ResolveAutoResolution(const RayScene& scene, Job* job);
// What the job gives auto resolution (its grid, printer window, detail and minimum window).
AutoResolutionInput AutoInputOf(const Job& job);

struct JobPlan {
  // dpp, when planned in detail: the frequency, the selection and the seed's Table 6.1 comparison.
  struct Dpp {
    int frequency = -1;
    int64_t directions = 0, inside_window = 0, margin = 0;
    double max_sample_sr = 0;    // the set's largest sample solid angle
    int64_t n2 = 0;              // the 2PP window it is compared with (M x N)
    double ratio = 0;            // directions / n2
    double predicted_seed = 0;   // Table 6.1 with the seed's 2 fov sin(fov/2)
    double predicted_exact = 0;  // Table 6.1 with the exact planar-window solid angle
    double table_seconds = 0;    // to build the resampling table, or to read it
    bool table_cached = false;   // read from the output folder's cache (jobs/table_cache.h)
    std::string table_file;      // where a run keeps it, relative to the output folder
    std::vector<std::string> table_warnings;  // cache files found unusable
    int64_t adaptive_coarse = 0;  // adaptive: the coarse level's triangles, the fewest samples
                                  // a hogel traces (directions: the most, at the finest level)
  };
  std::optional<Dpp> dpp;
  // orthogonal planes, when planned in detail: lattice samples against per-hogel samples.
  struct Ortho {
    int64_t lattice_samples = 0, per_hogel_samples = 0;
    double saving = 0, predicted = 0;  // measured on this grid; Table 6.2 for the printer window
    int64_t tile_hogels = 0;           // hogels per tile under the memory budget
  };
  std::optional<Ortho> ortho;
  int64_t hogels = 0;
  int64_t samples_per_hogel = 0;
  int64_t samples_total = 0;
  int64_t printer_pixels = 0;
  int64_t bytes_uncompressed = 0;
  int64_t files = 0;
  int64_t depth_bytes_uncompressed = 0;    // output.depth: the depth files' pixels
  std::vector<int> pyramid_factors;        // output.preview_pyramid: the levels (formats/pyramid.h)
  int64_t pyramid_bytes_uncompressed = 0;  // their 8-bit RGB pixels
  int64_t working_memory_bytes = 0;        // estimate of the render's peak working set
};

// `detailed` also builds DPP tables to count the selected directions exactly (a second or two).
JobPlan PlanJob(const Job& job, const std::optional<HogelRect>& hogels, bool detailed = false);
std::string FormatPlan(const Job& job, const JobPlan& plan);
// Free bytes for an unprivileged writer on the file system `dir` is (or will be) on; -1 unknown.
int64_t FreeBytesAt(const std::string& dir);
// Why `run` would refuse the job for this machine (working memory, free disk), or "".
std::string ResourceProblem(const Job& job, const JobPlan& plan);

// `hogel plan --estimate`: the job's cost on this machine, measured by rendering a sample of its
// hogels (the central block of up to 3 x 3, where the scene usually is) through the real writer
// into a temporary folder that is removed afterwards, then scaled to the grid.
struct JobEstimate {
  int64_t sample_hogels = 0;
  double fixed_s = 0;           // per process: scene load, BVH, tables (paid once per node)
  double per_hogel_s = 0;       // render wall per hogel on this machine, all threads
  int64_t bytes_per_hogel = 0;  // on disk: printer, depth, light-field and pyramid files
  int64_t output_bytes = 0;     // for the job's hogels
  int64_t free_bytes = -1;      // where the output folder is (-1 when unknown)
  struct Nodes {
    int nodes = 1;
    double wall_s = 0;  // fixed + hogels x per hogel / nodes
  };
  std::vector<Nodes> walls;
};
JobEstimate EstimateJob(const Job& job, const std::vector<int>& nodes, int threads);
std::string FormatEstimate(const Job& job, const JobEstimate& e);

// `hogel check`: what a run checks before it writes — the plan against this machine's resources,
// the mesh and its textures loaded and validated. Throws InputError / RuntimeError.
struct JobCheck {
  int64_t triangles = 0, spheres = 0;
  std::vector<std::string> textures;  // the external texture files the mesh uses
  std::vector<std::string> warnings;
  std::string job_hash;
};
JobCheck CheckJob(const Job& job);

// Checks a --hogels rectangle against the grid; throws InputError.
HogelRect ResolveRect(const Job& job, const std::optional<HogelRect>& hogels);

}  // namespace hogel
