// The method planner (method.name = "auto") against the full measure: for each job, the planner's
// choice measured on the sample it planned with and on every hogel of the grid (the whole
// hologram's views from the same 9 eyes, as `report compare` measures), and — with
// --exhaustive — every candidate of its ladders measured on every hogel, so the cheapest
// configuration within the target is known and the choice's cost can be compared with it.
//
// usage: hogel_bench_planner [--exhaustive] [--target DB] [JOB.toml ...]
//        (default: the shipped demo, duck, deep, fine and glossy jobs, and the heavy job when its
//        mesh exists: the scenes of the README's table)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/stats.h"
#include "jobs/method_planner.h"
#include "jobs/scene_setup.h"

namespace hogel {
namespace {

void Line(const char* what, const PlannerMeasure& m) {
  std::printf(
      "  %-10s %-28s %.3f dB over the floor [eyes %.3f..%.3f], %.4g M samples, predicted %.3g s\n",
      what, m.candidate.name.c_str(), m.cost_db, m.eye_min_db, m.eye_max_db,
      m.predicted_samples / 1e6, m.predicted_s);
}

void BenchJob(const std::string& path, double target, bool exhaustive) {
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
      MeasureOnEveryHogel(scene, job, {chosen.candidate}, r.traced_fraction).front();
  Line("full", full);
  std::printf("  the choice on the full hologram: %.3f dB, %s the target\n", full.cost_db,
              full.cost_db <= r.target_db ? "within" : "OVER");
  if (!exhaustive) return;
  const std::vector<PlannerMeasure> all =
      MeasureOnEveryHogel(scene, job, PlannerCandidates(job), r.traced_fraction);
  const PlannerMeasure* best = nullptr;
  for (const PlannerMeasure& m : all) {
    if (m.cost_db <= r.target_db && (!best || m.predicted_s < best->predicted_s)) best = &m;
  }
  if (!best) {
    std::printf("  exhaustive: no candidate within the target on the full hologram\n");
    return;
  }
  Line("best", *best);
  std::printf("  choice / best: %.2f x the predicted time, %.2f x the samples\n",
              full.predicted_s / best->predicted_s,
              full.predicted_samples / best->predicted_samples);
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  bool exhaustive = false;
  double target = -1;
  std::vector<std::string> jobs;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--exhaustive") == 0) {
      exhaustive = true;
    } else if (std::strcmp(argv[i], "--target") == 0 && i + 1 < argc) {
      target = std::atof(argv[++i]);
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: %s [--exhaustive] [--target DB] [JOB.toml ...]\n", argv[0]);
      return 2;
    } else {
      jobs.push_back(argv[i]);
    }
  }
  if (jobs.empty()) {
    for (const char* name : {"demo", "duck", "deep", "fine", "glossy", "heavy"})
      jobs.push_back(std::string(HOGEL_SOURCE_DIR) + "/jobs/" + name + ".toml");
  }
  for (const std::string& job : jobs) {
    try {
      hogel::BenchJob(job, target, exhaustive);
    } catch (const std::exception& e) {  // the heavy job's mesh is made by a bench, not shipped
      std::fprintf(stderr, "%s: skipped: %s\n", job.c_str(), e.what());
    }
  }
  return 0;
}
