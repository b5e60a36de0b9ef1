// What a job would produce and cost, without rendering it: `hogel plan` (counts, bytes, memory,
// DPP and orthogonal-plane figures, and with --estimate a measured sample), `hogel check`, the
// resources `run` refuses a job for, and the "auto" resolution `plan` and `run` both choose.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include "common/image.h"
#include "jobs/job.h"
#include "jobs/method_planner.h"
#include "pipeline/auto_resolution.h"
#include "scene/scene.h"

namespace hogel {

class RayScene;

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
// Throws RuntimeError with ResourceProblem's reason, when there is one.
void CheckResources(const Job& job, const JobPlan& plan);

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

// `hogel plan` in full: the plan of the job as `run` would render it — window / level "auto" and
// scene.simplify decided on the scene, as `run` decides them — with why `run` would refuse it and,
// when asked, an estimate measured on a sample.
struct PlanReport {
  Job job;              // the job, "auto" resolved
  JobPlan plan;         // detailed when `run` would accept the job (the tables are built only then)
  std::string refused;  // why `run` would refuse the job for this machine, or ""
  std::vector<std::string> resolution;  // window / level "auto": the reasoning, a line each
  std::optional<PlannerResult> planner;  // name = "auto": what it measured and chose
  double auto_depth_mm = 0;
  std::optional<SimplifySummary> simplify;  // scene.simplify: what it did
  int64_t triangles_after_simplify = 0;
  std::optional<JobEstimate> estimate;
};
// `estimate_nodes`: the node counts for --estimate, or none. Throws InputError / RuntimeError.
PlanReport MakePlanReport(Job job, const std::optional<HogelRect>& hogels,
                          const std::optional<std::vector<int>>& estimate_nodes, int threads);
std::string FormatPlanReport(const PlanReport& report);
// The report as JSON with stable keys (README "Command line").
nlohmann::json PlanReportJson(const PlanReport& report);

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
