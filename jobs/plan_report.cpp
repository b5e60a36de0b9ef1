// `hogel plan`'s report: the plan, what the scene decides, the measured estimate; as text or JSON.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <stdlib.h>

#include "common/error.h"
#include "common/parallel.h"
#include "common/text.h"
#include "jobs/method_planner.h"
#include "jobs/plan.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "pipeline/direction_set.h"
#include "scene/mesh_simplify.h"
#include "pipeline/ray_scene.h"

namespace hogel {
namespace {

nlohmann::json DppJson(const JobPlan::Dpp& d) {
  nlohmann::json j = {
      {"frequency", d.frequency},
      {"level", DirectionSet::LevelOf(d.frequency)},
      {"directions", d.directions},
      {"inside_window", d.inside_window},
      {"margin", d.margin},
      {"max_sample_sr", d.max_sample_sr},
      {"n2", d.n2},
      {"ratio", d.ratio},
      {"predicted_seed", d.predicted_seed},
      {"predicted_exact", d.predicted_exact},
      {"table_seconds", d.table_seconds},
      {"table_source", NameOf(d.table_cached ? TableSource::kCache : TableSource::kBuilt)},
      {"table_file", d.table_file}};
  return j;
}

nlohmann::json PlanJson(const Job& job, const JobPlan& plan, const std::string& refused) {
  nlohmann::json j = {
      {"printer", job.printer.name},
      {"hogel_grid", {job.hogels_x, job.hogels_y}},
      {"method", NameOf(job.method.name)},
      {"planes", NameOf(job.method.planes)},
      {"hogels", plan.hogels},
      {"samples_per_hogel", plan.samples_per_hogel},
      {"samples_total", plan.samples_total},
      {"printer_pixels", plan.printer_pixels},
      {"files", plan.files},
      {"bytes_uncompressed", plan.bytes_uncompressed},
      {"working_memory_bytes", plan.working_memory_bytes},
      {"output_dir", job.output.dir},
      {"refused", refused.empty() ? nlohmann::json(nullptr) : nlohmann::json(refused)}};
  if (job.method.name == MethodKind::kTwoPlane) {
    j["window"] = {job.method.window_x, job.method.window_y};
  }
  if (job.output.depth) {
    j["depth"] = {{"format", NameOf(job.output.depth_format)},
                  {"bytes_uncompressed", plan.depth_bytes_uncompressed}};
  }
  if (!plan.pyramid_factors.empty()) {
    j["pyramid"] = {{"factors", plan.pyramid_factors},
                    {"bytes_uncompressed", plan.pyramid_bytes_uncompressed}};
  }
  if (plan.dpp) {
    j["dpp"] = DppJson(*plan.dpp);
    const AdaptiveOptions& a = job.method.adaptive;
    if (a.Enabled()) {
      j["adaptive"] = {{"min_level", a.CoarseLevel()},
                       {"max_level", a.max_level},
                       {"tolerance", a.tolerance},
                       {"coarse_samples", plan.dpp->adaptive_coarse},
                       {"max_samples", plan.dpp->directions}};
    }
  }
  if (plan.ortho) {
    const JobPlan::Ortho& o = *plan.ortho;
    j["orthogonal"] = {{"lattice_samples", o.lattice_samples},
                       {"per_hogel_samples", o.per_hogel_samples},
                       {"saving", o.saving},
                       {"predicted", o.predicted},
                       {"tile_hogels", o.tile_hogels}};
  }
  return j;
}

nlohmann::json EstimateJson(const JobEstimate& e) {
  nlohmann::json walls = nlohmann::json::array();
  for (const JobEstimate::Nodes& n : e.walls)
    walls.push_back({{"nodes", n.nodes}, {"wall_s", n.wall_s}});
  return {{"sample_hogels", e.sample_hogels},
          {"per_hogel_s", e.per_hogel_s},
          {"fixed_s", e.fixed_s},
          {"bytes_per_hogel", e.bytes_per_hogel},
          {"output_bytes", e.output_bytes},
          {"free_bytes", e.free_bytes},
          {"walls", walls}};
}

// "auto" and simplification need the scene: the same choices `run` makes.
void DecideOnTheScene(PlanReport* r, const std::optional<HogelRect>& hogels) {
  Job& job = r->job;
  const bool needs_scene = job.method.auto_resolution || job.method.planner.enabled ||
                           job.scene.SimplifyRequested();
  if (!needs_scene || !ResourceProblem(job, PlanJob(job, hogels)).empty()) return;
  SceneDesc desc = BuildScene(job);
  if (job.scene.SimplifyRequested()) {
    r->simplify = desc.simplify;
    r->triangles_after_simplify = TriangleCount(desc);
  }
  if (!job.method.auto_resolution && !job.method.planner.enabled) return;
  const RayScene scene(std::move(desc));
  r->planner = ResolvePlannedMethod(scene, &job);
  if (r->planner && r->planner->simplify.chosen) {
    r->simplify = r->planner->simplify.summary;
    r->triangles_after_simplify = r->planner->simplify.triangles_after;
  }
  if (!job.method.auto_resolution) return;
  const Job written = job;
  const std::optional<AutoResolution> chosen = ResolveAutoResolution(scene, &job);
  r->resolution = chosen->Explain(AutoInputOf(written));
  r->auto_depth_mm = chosen->depth_mm;
}

std::string SimplifyLine(const PlanReport& r) {
  if (r.simplify->meshes_simplified > 0)
    return FormatSimplify(*r.simplify, r.triangles_after_simplify);
  return "nothing to simplify: no mesh has " + std::to_string(kMinTrianglesToSimplify) +
         " triangles";
}

}  // namespace

PlanReport MakePlanReport(Job job, const std::optional<HogelRect>& hogels,
                          const std::optional<std::vector<int>>& estimate_nodes, int threads) {
  PlanReport r;
  r.job = std::move(job);
  DecideOnTheScene(&r, hogels);
  // The tables are built only for a job `run` would accept: planning must not allocate what
  // running refuses.
  r.refused = ResourceProblem(r.job, PlanJob(r.job, hogels));
  r.plan = PlanJob(r.job, hogels, /*detailed=*/r.refused.empty());
  if (estimate_nodes && r.refused.empty())
    r.estimate = EstimateJob(r.job, *estimate_nodes, threads);
  return r;
}

std::string FormatPlanReport(const PlanReport& r) {
  std::string out;
  if (r.simplify) out += "simplify     " + SimplifyLine(r) + "\n";
  if (r.planner)
    for (const std::string& line : r.planner->Explain()) out += "auto " + line + "\n";
  for (const std::string& line : r.resolution) out += "auto " + line + "\n";
  out += FormatPlan(r.job, r.plan);
  if (r.estimate) out += "\n" + FormatEstimate(r.job, *r.estimate);
  return out;
}

nlohmann::json PlanReportJson(const PlanReport& r) {
  nlohmann::json j = PlanJson(r.job, r.plan, r.refused);
  if (!r.resolution.empty()) {
    j["auto"] = {{"depth_mm", r.auto_depth_mm}, {"reasoning", r.resolution}};
  }
  j["planner"] = r.planner ? r.planner->ToJson() : nlohmann::json(nullptr);
  if (r.simplify) {
    const SimplifySummary& s = *r.simplify;
    j["simplify"] = {{"meshes_simplified", s.meshes_simplified},
                     {"triangles_before", s.triangles_before},
                     {"triangles_after", r.triangles_after_simplify},
                     {"bound_min_mm", s.bound_min_mm},
                     {"bound_max_mm", s.bound_max_mm},
                     {"error_mm", s.error_max_mm},
                     {"seconds", s.seconds}};
  }
  if (r.estimate) j["estimate"] = EstimateJson(*r.estimate);
  return j;
}

JobEstimate EstimateJob(const Job& job, const std::vector<int>& nodes, int threads) {
  const int w = std::min(3, job.hogels_x), h = std::min(3, job.hogels_y);
  const int c0 = (job.hogels_x - w) / 2, r0 = (job.hogels_y - h) / 2;
  char pattern[] = "/tmp/hogel-estimate-XXXXXX";
  if (!::mkdtemp(pattern))
    throw RuntimeError(std::string("cannot create a temporary folder: ") + std::strerror(errno));
  const std::string temp = pattern;
  Job sample = job;
  sample.output.dir = temp;
  RunOptions o;
  o.hogels = HogelRect{c0, r0, c0 + w, r0 + h};
  o.threads = threads;
  o.show_progress = o.log = false;
  Progress progress;
  RunStats s;
  try {
    s = RunJob(sample, o, &progress);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(temp, ec);
    throw;
  }
  std::error_code ec;
  std::filesystem::remove_all(temp, ec);
  JobEstimate e;
  e.sample_hogels = s.hogels;
  e.fixed_s = std::max(0.0, s.total_wall_s - s.render_wall_s);
  e.per_hogel_s = s.hogels > 0 ? s.render_wall_s / double(s.hogels) : 0;
  e.bytes_per_hogel =
      s.hogels > 0
          ? (s.bytes_on_disk + s.depth_bytes + s.pyramid_bytes + s.lightfield_bytes) / s.hogels
          : 0;
  const int64_t hogels = int64_t(job.hogels_x) * job.hogels_y;
  e.output_bytes = e.bytes_per_hogel * hogels;
  e.free_bytes = FreeBytesAt(job.output.dir);
  for (int k : nodes)
    e.walls.push_back({k, e.fixed_s + double(hogels) * e.per_hogel_s / double(k)});
  return e;
}

std::string FormatEstimate(const Job& job, const JobEstimate& e) {
  char buf[512];
  std::snprintf(
      buf, sizeof buf,
      "estimate     from %lld sample hogels rendered here: %.3f s per hogel (all threads), "
      "%.2f s per process for scene, BVH and tables\n"
      "             output about %s (%s per hogel, sampled compression)",
      (long long)e.sample_hogels, e.per_hogel_s, e.fixed_s,
      FormatBytes(double(e.output_bytes)).c_str(), FormatBytes(double(e.bytes_per_hogel)).c_str());
  std::string out = buf;
  for (const JobEstimate::Nodes& n : e.walls) {
    std::snprintf(buf, sizeof buf, "\n             %3d node%s like this one: about %s", n.nodes,
                  n.nodes == 1 ? " " : "s", FormatDuration(n.wall_s).c_str());
    out += buf;
  }
  if (e.free_bytes >= 0 && e.output_bytes > e.free_bytes) {
    out += "\n             warning: " + job.output.dir + " has " +
           FormatBytes(double(e.free_bytes)) + " free, less than the estimated output";
  }
  return out;
}

}  // namespace hogel
