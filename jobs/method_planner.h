// method.name = "auto": the run chooses its sampling configuration by measurement.
//
// Candidates are the configurations hogel has, on ladders from coarse to fine: 2PP with Lanczos-3
// and with the depth filter, DPP (linear and depth kernels) matched to the same windows, at
// windows W/d x H/d for d = 32, 22.6, 16, ..., 1.41 (factors of sqrt 2); adaptive DPP at finest
// levels 4 .. 9 (kPlannerAdaptiveTolerance); and `direct` last (at 1, 2 x 2 and 4 x 4 lines per
// pixel), when nothing coarser is feasible. Then, where the job leaves `simplify` out, the choice
// again on the simplified meshes (PlannedSimplify). A
// pre-pass renders candidates for a sample of hogels only and measures each in the viewer model
// (pipeline/viewer_model.h), from the 9 probe eyes, against the printer floor on those hogels: its
// cost over the floor, 10 log10(1 + SE(print, floor) / SE(floor, truth)) with each squared error
// summed over the sample (weighted by the hogels each sampled one stands for), per eye, then the
// mean over the eyes. A candidate whose cost is within kPlannerSafety of the job's target is
// feasible.
//
// The sample is stratified by detail: a cheap proxy (a window of 1/16 of the printer's pixels per
// axis, read bilinearly where the views look, against the floor) is measured on a lattice of up to
// 16 x 16 hogels; the 12 hogels of largest proxy error are sampled, each standing for itself, and
// up to 16 spread over the rest stand for the rest. A handful of hogels carry most of what
// sampling loses (an object's silhouettes, fine texture); a plain lattice misses them (on the demo
// scene a sample of a 4 x 4 lattice and 6 hogels flagged by a depth pre-pass put 2PP at W/8 at
// 0.02 dB over the floor where all 256 hogels say 0.11).
//
// Within a family the error falls as the window grows, so each family is searched by bisection
// along its ladder for its coarsest feasible rung (a few renders, not every rung), and rungs whose
// predicted cost already exceeds the best feasible candidate found are not rendered at all.
//
// The cost is counted work times fixed per-stage coefficients (PlannerCoefficients): lines
// traced, apart by whether they meet a surface (and the hits weighted by the scene's triangles),
// adaptive DPP's lines and fills, printer pixels resampled per kernel, edge lines traced by the
// depth filter and kernel, DPP's table and the simplification. The counts are exact (a method's
// lines, the scene's triangles) or measured on the sample (the shares of lines that meet the
// scene and a surface, edge lines, adaptive DPP's lines), so the prediction is the same on every
// run: shards, MPI ranks and resumed runs of one job each plan alone and must make the same
// choice. Times measured in the pre-pass are recorded beside the prediction (plan, stats.json),
// not used by it. Tie rule: among feasible candidates whose predicted cost is within kPlannerTie
// of the least, unsimplified before simplified, then the one that traces the fewest lines; then
// the earlier family.
#pragma once

#include <array>
#include <cstdint>
#include <iterator>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/enum_names.h"
#include "jobs/job.h"
#include "pipeline/cached_tables.h"
#include "pipeline/method_options.h"
#include "pipeline/ray_scene.h"

namespace hogel {

// The families of candidates, in the order they are searched and tie-broken.
enum class PlannerFamily {
  kTwoPlaneLanczos,
  kDppLinear,
  kTwoPlaneDepth,
  kDppDepth,
  kDppAdaptive,
  kDirect
};
template <>
struct EnumNames<PlannerFamily> {
  static constexpr std::array<std::pair<PlannerFamily, std::string_view>, 6> kNames{
      {{PlannerFamily::kTwoPlaneLanczos, "2pp-lanczos3"},
       {PlannerFamily::kDppLinear, "dpp-linear"},
       {PlannerFamily::kTwoPlaneDepth, "2pp-depth"},
       {PlannerFamily::kDppDepth, "dpp-depth"},
       {PlannerFamily::kDppAdaptive, "dpp-adaptive"},
       {PlannerFamily::kDirect, "direct"}}};
};
// Adaptive DPP's rungs: finest levels 4 .. 9 (frequencies 16 .. 512), refined from two levels
// coarser at this tolerance (pipeline/adaptive_dpp.h).
inline constexpr double kPlannerAdaptiveTolerance = 0.04;

// Predicted thread seconds per unit of counted work. A line that meets a surface costs more than
// one that misses it (shading, and deeper traversal: fitted below, 75 ns plus 181 ns per million
// triangles against 48 ns), so lines are counted apart by whether they hit. Fitted by least squares (hogel_bench_planner --fit) to
// the trace + resample thread time of every candidate measured on every hogel of the demo, duck,
// deep, fine, glossy and heavy jobs (276 candidates; predicted / measured median 1.02, 10-90%
// 0.78-1.11), 2 threads on a 2-vCPU AMD EPYC (AVX-512), 2026-12-22; the table's and the
// simplification's from their build times. The same on every machine (see above); in the reasoning
// (stats.json `planner`, the run log) and in plan --json, beside what the pre-pass measured.
struct PlannerCoefficients {
  double hit_2pp_s = 77e-9;      // a 2PP or direct line that meets a surface
  double hit_dpp_s = 75e-9;      // a uniform DPP line that meets a surface
  double hit_mtriangle_s = 181e-9;    // more a line that hits, per million triangles in the scene
  double miss_s = 48e-9;         // a traced line that meets none
  double adaptive_line_s = 5e-9;    // more per line adaptive DPP traces (its plane's fit)
  double sample_fill_s = 19.7e-9;   // a finest sample adaptive DPP fills from its leaf
  double edge_line_s = 67e-9;    // a line the depth filter or kernel traces at an edge
  double pixel_lanczos_s = 2.4e-9;       // a printer pixel resampled with Lanczos-3
  double pixel_depth_filter_s = 11.7e-9;  // ... with the depth filter
  double pixel_dpp_linear_s = 2.4e-9;    // ... gathered by DPP's linear kernel
  double pixel_dpp_depth_s = 19.6e-9;    // ... by DPP's depth kernel
  double table_pixel_s = 220e-9;         // DPP's table, once per run, per printer pixel
  double simplify_triangle_s = 0.65e-6;  // simplification, once per run, per triangle before
};
// Each coefficient with its stats.json / plan --json key and its words in the reasoning: the one
// list both, the prediction and the fit are written from. `per_hogel`: it multiplies work done
// per hogel (all but the table's and the simplification's, which are once per run).
struct PlannerCoefficient {
  const char* key;
  const char* words;
  double PlannerCoefficients::*value;
  bool per_hogel;
};
inline constexpr PlannerCoefficient kPlannerCoefficients[] = {
    {"hit_2pp_s", "a 2PP line that hits", &PlannerCoefficients::hit_2pp_s, true},
    {"hit_dpp_s", "a DPP line that hits", &PlannerCoefficients::hit_dpp_s, true},
    {"hit_mtriangle_s", "more a hit per million triangles",
     &PlannerCoefficients::hit_mtriangle_s, true},
    {"miss_s", "a line that misses", &PlannerCoefficients::miss_s, true},
    {"adaptive_line_s", "more an adaptive DPP line", &PlannerCoefficients::adaptive_line_s, true},
    {"sample_fill_s", "a sample filled from its leaf", &PlannerCoefficients::sample_fill_s, true},
    {"edge_line_s", "an edge line", &PlannerCoefficients::edge_line_s, true},
    {"pixel_lanczos_s", "a printer pixel by Lanczos-3", &PlannerCoefficients::pixel_lanczos_s,
     true},
    {"pixel_depth_filter_s", "by the depth filter", &PlannerCoefficients::pixel_depth_filter_s,
     true},
    {"pixel_dpp_linear_s", "by DPP linear", &PlannerCoefficients::pixel_dpp_linear_s, true},
    {"pixel_dpp_depth_s", "by DPP depth", &PlannerCoefficients::pixel_dpp_depth_s, true},
    {"table_pixel_s", "of the DPP table", &PlannerCoefficients::table_pixel_s, false},
    {"simplify_triangle_s", "a triangle simplified", &PlannerCoefficients::simplify_triangle_s,
     false}};
inline constexpr size_t kPlannerCoefficientCount = std::size(kPlannerCoefficients);
inline constexpr double kPlannerTie = 0.05;
// A candidate is feasible when its cost over the floor measured on the sample is at most this
// share of the target: on five scenes of hogel_bench_planner the sample's estimate ran 0.75-1.4 x
// the cost measured on every hogel, most often below it (0.62 for adaptive DPP on the heavy
// mesh, seen after: README, "Choosing the configuration").
inline constexpr double kPlannerSafety = 0.8;

struct PlannerCandidate {
  std::string name;
  PlannerFamily family = PlannerFamily::kTwoPlaneLanczos;
  int rung = 0;  // on the family's ladder, coarse to fine
  MethodOptions method;
  bool simplify = false;  // traced on the scene simplified as simplify = "auto" would
};

// One candidate, measured on the sample (or only priced, when it was not worth rendering).
struct PlannerMeasure {
  PlannerCandidate candidate;
  bool rendered = false;
  double cost_db = 0;                         // mean over the eyes of the cost over the floor
  double eye_min_db = 0, eye_max_db = 0;      // its spread over the eyes
  double hogel_min_db = 0, hogel_max_db = 0;  // and over the sampled hogels (all eyes)
  bool feasible = false;                      // cost_db <= the target
  int64_t lines_per_hogel = 0;                // footprint, before culling
  double traced_lines_per_hogel = 0;          // of those, the share traced (traced_fraction)
  double hit_lines_per_hogel = 0;             // and of those, the share that hits (hit_fraction)
  double edge_lines_per_hogel = 0;            // measured on the sample
  int64_t triangles = 0;                      // in the scene it is traced on
  double predicted_s = 0;                     // whole grid, thread seconds (coefficients)
  double predicted_samples = 0;               // whole grid: traced lines + edge lines
  double measured_s_per_hogel = 0;            // trace + resample thread time on the sample
};

// Why a hogel is in the sample: one of most detail, one spread over the rest, or (checking the
// planner) every hogel of the grid.
enum class SampleStratum { kDetail, kSpread, kEvery };
template <>
struct EnumNames<SampleStratum> {
  static constexpr std::array<std::pair<SampleStratum, std::string_view>, 3> kNames{
      {{SampleStratum::kDetail, "detail"},
       {SampleStratum::kSpread, "spread"},
       {SampleStratum::kEvery, "every"}}};
};

struct SampledHogel {
  HogelIndex hogel;
  SampleStratum why = SampleStratum::kDetail;
  // Per eye, what its squared errors count for in the estimate of the lattice's (print against
  // floor, floor against truth): 1 for a detail hogel, the ratio estimate's factor for one spread
  // over the rest.
  std::vector<double> weight_pf, weight_ft;
  double weight_count = 1;  // the lattice hogels it stands for
};

// Whether the planner simplified the meshes (PlannerDecidesSimplify): the choice is rendered
// again on the scene simplified as simplify = "auto" would, against the same floor (the
// unsimplified scene's), and taken simplified when that is within the target and its predicted
// cost, simplification included, is more than kPlannerTie below the unsimplified one's.
struct PlannedSimplify {
  bool tried = false, chosen = false;
  std::string why;           // one line: what was decided and why
  SimplifySummary summary;   // when tried
  int64_t triangles_after = 0;
};

struct PlannerResult {
  double target_db = kDefaultWithinFloorDb;
  int64_t triangles = 0;  // the scene's, as the file has it
  std::vector<SampledHogel> sample;
  int eyes = 0, view_pixels = 0;  // the viewer model: probe eyes, view pixels per hogel axis
  int floor_supersample = 1;
  bool floor_converged = false;
  // Of the lines the detail proxy cast over its lattice, those that met the scene's bounds (the
  // rest cost next to nothing) and those that met a surface: what the prediction counts of each
  // uniform candidate's lines.
  double traced_fraction = 1, hit_fraction = 1;
  std::vector<PlannerMeasure> tried;  // in the order they were considered
  int chosen = -1;                    // index into `tried`
  MethodOptions method;               // the choice
  PlannedSimplify simplify;
  std::shared_ptr<const RayScene> simplified_scene;  // when simplify.chosen: what the run traces
  PlannerCoefficients coefficients;
  double prepass_s = 0;       // wall
  int64_t prepass_lines = 0;  // lines the pre-pass traced (depth, truth, floor, renders)
  // One line per candidate and one for the choice.
  std::vector<std::string> Explain() const;
  nlohmann::json ToJson() const;
};

// Plans `job` (whose method is "auto") on `scene`. Tables the candidates build go to `cache`
// (optional), where the run then finds the chosen one's.
PlannerResult PlanMethod(const RayScene& scene, const Job& job, TableCache* cache = nullptr);

// For a job with name = "auto": plans it and puts the choice into job->method (and, when the
// planner simplified, simplify = "auto" into job->scene: trace result.simplified_scene). nullopt,
// and no change, for other jobs. `plan` and `run` both use it, so they agree.
std::optional<PlannerResult> ResolvePlannedMethod(const RayScene& scene, Job* job,
                                                  TableCache* cache = nullptr);

// For checking the planner (bench/planner_vs_full.cpp): every candidate it may consider (the
// ladders, without direct), and candidates measured as it measures them but on every hogel of
// the grid, each standing for itself — the full hologram's views from the same 9 eyes.
std::vector<PlannerCandidate> PlannerCandidates(const Job& job);
// `fractions`: the planner's (PlannerResult traced_fraction, hit_fraction, triangles), so that
// predictions agree; a simplified candidate is traced on its simplified_scene.
std::vector<PlannerMeasure> MeasureOnEveryHogel(const RayScene& scene, const Job& job,
                                                const std::vector<PlannerCandidate>& candidates,
                                                const PlannerResult& fractions);
// Counted work, per coefficient of kPlannerCoefficients the count it multiplies. HogelWork: one
// hogel of measure `m` on `job`'s printer (0 for the per-run coefficients); RunWork: what the run
// does once (DPP's table, the simplification of a scene of `triangles`). The prediction is
// hogels x PlannerSeconds(HogelWork) + PlannerSeconds(RunWork); hogel_bench_planner --fit fits
// the per-hogel coefficients to HogelWork.
using PlannerWork = std::array<double, kPlannerCoefficientCount>;
PlannerWork HogelWork(const PlannerMeasure& m, const Job& job);
PlannerWork RunWork(const PlannerMeasure& m, const Job& job, int64_t triangles);
double PlannerSeconds(const PlannerWork& work, const PlannerCoefficients& k);

}  // namespace hogel
