// The method planner (method.name = "auto") against the full measure: for each job, the planner's
// choice measured on the sample it planned with and on every hogel of the grid (the whole
// hologram's views from the same 9 eyes, as `report compare` measures), and — with
// --exhaustive — every candidate of its ladders measured on every hogel, so the cheapest
// configuration within the target is known and the choice's cost can be compared with it.
// --fit (implies --exhaustive) then fits the cost model's per-hogel coefficients
// (PlannerCoefficients) to what those renders took: least squares of the relative error between
// each candidate's counted work times the coefficients (HogelWork) and its trace + resample
// thread time per hogel, over every candidate of every job.
//
// --wall (implies --exhaustive) runs the job twice over, with name = "auto" (pre-pass included)
// and with the fastest configuration within the target written out, and prints the wall ratio.
//
// usage: hogel_bench_planner [--exhaustive] [--fit] [--wall] [--target DB] [JOB.toml ...]
//        (default: the shipped demo, duck, deep, fine and glossy jobs, and the heavy job when its
//        mesh exists: the scenes of the README's table)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/error.h"
#include "common/progress.h"
#include "common/stats.h"
#include "jobs/method_planner.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"

namespace hogel {
namespace {

void Line(const char* what, const PlannerMeasure& m) {
  std::printf(
      "  %-10s %-28s %.3f dB over the floor [eyes %.3f..%.3f], %.4g M samples, predicted %.3g s\n",
      what, m.candidate.name.c_str(), m.cost_db, m.eye_min_db, m.eye_max_db,
      m.predicted_samples / 1e6, m.predicted_s);
}

// One row of the fit: a candidate's counted work per hogel and the thread seconds it took.
struct FitRow {
  PlannerWork work;
  double seconds;
};

// Solves the normal equations of min sum ((work . c - s) / s)^2 over the coefficients that some
// row uses (the others keep their value), by Gaussian elimination with partial pivoting.
void Fit(const std::vector<FitRow>& rows) {
  if (rows.empty()) return;
  std::vector<size_t> used;
  for (size_t k = 0; k < kPlannerCoefficientCount; ++k) {
    bool any = false;
    for (const FitRow& r : rows) any = any || r.work[k] != 0;
    if (any) used.push_back(k);
  }
  const size_t n = used.size();
  std::vector<std::vector<double>> a(n, std::vector<double>(n + 1, 0.0));
  for (const FitRow& r : rows) {
    const double w = 1.0 / (r.seconds * r.seconds);
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) a[i][j] += w * r.work[used[i]] * r.work[used[j]];
      a[i][n] += w * r.work[used[i]] * r.seconds;
    }
  }
  for (size_t c = 0; c < n; ++c) {
    size_t pivot = c;
    for (size_t i = c + 1; i < n; ++i)
      if (std::fabs(a[i][c]) > std::fabs(a[pivot][c])) pivot = i;
    std::swap(a[c], a[pivot]);
    if (a[c][c] == 0) {
      std::printf("fit: the work counts cannot tell the coefficients apart\n");
      return;
    }
    for (size_t i = 0; i < n; ++i) {
      if (i == c) continue;
      const double f = a[i][c] / a[c][c];
      for (size_t j = c; j <= n; ++j) a[i][j] -= f * a[c][j];
    }
  }
  PlannerCoefficients fitted;
  for (size_t i = 0; i < n; ++i) fitted.*kPlannerCoefficients[used[i]].value = a[i][n] / a[i][i];
  std::printf("fit over %zu candidates (thread s per unit of work):\n", rows.size());
  for (const PlannerCoefficient& c : kPlannerCoefficients)
    std::printf("  %-22s %.3g  (was %.3g)\n", c.key, fitted.*c.value, PlannerCoefficients{}.*c.value);
  std::vector<double> errors;
  for (const FitRow& r : rows) errors.push_back(PlannerSeconds(r.work, fitted) / r.seconds);
  std::sort(errors.begin(), errors.end());
  std::printf("  predicted / measured: median %.2f, 10%%..90%% %.2f..%.2f, min %.2f, max %.2f\n",
              errors[errors.size() / 2], errors[errors.size() / 10],
              errors[errors.size() * 9 / 10], errors.front(), errors.back());
}

// Whole runs, as a user runs them, alternated over two rounds: the job with name = "auto" (its
// pre-pass included), the planner's choice written out (when it is not the fastest) and the
// fastest configuration within the target written out.
void CompareWalls(const Job& planned, const PlannerResult& r, const MethodOptions& fastest) {
  Job given = planned;
  given.method = fastest;
  Job chosen = planned;
  chosen.method = r.method;
  chosen.scene.simplify = r.simplify.chosen ? SimplifyMode::kAuto : SimplifyMode::kNone;
  const bool same = r.method == fastest && !r.simplify.chosen;
  const std::string dir = "/tmp/hogel_bench_planner_" + std::to_string(getpid());
  auto wall = [&](Job job) {
    job.output.dir = dir;
    RunOptions o;
    o.show_progress = o.log = false;
    Progress progress;
    const double s = RunJob(job, o, &progress).total_wall_s;
    std::filesystem::remove_all(dir);
    return s;
  };
  for (int round = 1; round <= 2; ++round) {
    const double a = wall(planned), c = same ? 0 : wall(chosen), b = wall(given);
    if (same) {
      std::printf("  wall, round %d: auto %.2f s, the choice (the fastest) written out %.2f s\n",
                  round, a, b);
    } else {
      std::printf(
          "  wall, round %d: auto %.2f s, the choice written out %.2f s, the fastest %.2f s: "
          "choice / fastest %.2f x\n",
          round, a, c, b, c / b);
    }
  }
}

void BenchJob(const std::string& path, double target, bool exhaustive, bool wall,
              std::vector<FitRow>* fit) {
  Job job = LoadJob(path);
  job.method.planner.enabled = true;
  if (target >= 0) job.method.planner.within_floor_db = target;
  const RayScene scene(BuildScene(job));
  Stopwatch plan_wall;
  const PlannerResult r = PlanMethod(scene, job);
  const double plan_s = plan_wall.Seconds();
  const PlannerMeasure& chosen = r.tried[size_t(r.chosen)];
  std::printf(
      "%s: %dx%d hogels, target %.3g dB; pre-pass %.2f s (%zu hogels sampled, %zu candidates "
      "rendered of %zu considered)\n",
      path.c_str(), job.hogels_x, job.hogels_y, r.target_db, plan_s, r.sample.size(),
      size_t(std::count_if(r.tried.begin(), r.tried.end(),
                           [](const PlannerMeasure& m) { return m.rendered; })),
      r.tried.size());
  Line("sample", chosen);
  const PlannerMeasure full =
      MeasureOnEveryHogel(scene, job, {chosen.candidate}, r).front();
  Line("full", full);
  std::printf("  the choice on the full hologram: %.3f dB, %s the target\n", full.cost_db,
              full.cost_db <= r.target_db ? "within" : "OVER");
  if (!exhaustive) return;
  const std::vector<PlannerMeasure> all =
      MeasureOnEveryHogel(scene, job, PlannerCandidates(job), r);
  for (size_t i = 0; fit && i < all.size(); ++i) {
    fit->push_back({HogelWork(all[i], job), all[i].measured_s_per_hogel});
    std::printf("  row %s", all[i].candidate.name.c_str());
    for (double w : fit->back().work) std::printf(" %.6g", w);
    std::printf(" %.6g\n", all[i].measured_s_per_hogel);
  }
  // The cheapest within the target on the full hologram: by samples, and by the render thread
  // time measured on every hogel (plus what is predicted once per run: DPP's table, the
  // simplification; encoding and writing are the same for every candidate).
  const double hogels = double(job.hogels_x) * job.hogels_y;
  auto measured_s = [&](const PlannerMeasure& m) {
    return m.measured_s_per_hogel * hogels +
           PlannerSeconds(RunWork(m, job, r.triangles), r.coefficients);
  };
  const PlannerMeasure *fewest = nullptr, *fastest = nullptr;
  for (const PlannerMeasure& m : all) {
    if (m.cost_db > r.target_db) continue;
    if (!fewest || m.predicted_samples < fewest->predicted_samples) fewest = &m;
    if (!fastest || measured_s(m) < measured_s(*fastest)) fastest = &m;
  }
  if (!fewest) {
    std::printf("  exhaustive: no candidate within the target on the full hologram\n");
    return;
  }
  Line("fewest", *fewest);
  Line("fastest", *fastest);
  std::printf(
      "  choice / fewest samples: %.2f x the samples; choice / fastest: %.2f x the measured render "
      "thread time (%.3g s / %.3g s)\n",
      full.predicted_samples / fewest->predicted_samples, measured_s(full) / measured_s(*fastest),
      measured_s(full), measured_s(*fastest));
  if (wall) CompareWalls(job, r, fastest->candidate.method);
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  bool exhaustive = false, fit = false, wall = false;
  double target = -1;
  std::vector<std::string> jobs;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--exhaustive") == 0) {
      exhaustive = true;
    } else if (std::strcmp(argv[i], "--fit") == 0) {
      fit = exhaustive = true;
    } else if (std::strcmp(argv[i], "--wall") == 0) {
      wall = exhaustive = true;
    } else if (std::strcmp(argv[i], "--target") == 0 && i + 1 < argc) {
      target = std::atof(argv[++i]);
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr,
                   "usage: %s [--exhaustive] [--fit] [--wall] [--target DB] [JOB.toml ...]\n",
                   argv[0]);
      return 2;
    } else {
      jobs.push_back(argv[i]);
    }
  }
  if (jobs.empty()) {
    for (const char* name : {"demo", "duck", "deep", "fine", "glossy", "heavy"})
      jobs.push_back(std::string(HOGEL_SOURCE_DIR) + "/jobs/" + name + ".toml");
  }
  std::vector<hogel::FitRow> rows;
  for (const std::string& job : jobs) {
    try {
      hogel::BenchJob(job, target, exhaustive, wall, fit ? &rows : nullptr);
    } catch (const std::exception& e) {  // the heavy job's mesh is made by a bench, not shipped
      std::fprintf(stderr, "%s: skipped: %s\n", job.c_str(), e.what());
    }
  }
  if (fit) hogel::Fit(rows);
  return 0;
}
