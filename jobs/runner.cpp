#include "jobs/runner.h"

#include <cstdio>

#include "common/error.h"
#include "common/parallel.h"
#include "common/stats.h"
#include "formats/encode.h"
#include "formats/hogel_writer.h"
#include "jobs/cluster.h"
#include "jobs/lightfield_keeper.h"
#include "jobs/method_planner.h"
#include "jobs/output_folder.h"
#include "jobs/run_session.h"
#include "jobs/run_stats.h"
#include "jobs/scene_setup.h"
#include "jobs/table_cache.h"
#include "pipeline/ortho.h"
#include "pipeline/render.h"

namespace hogel {
namespace {

std::string Fixed(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

// The largest distance from the plate of anything in the box (0 for an empty scene).
double SceneDepthMm(const Bounds& box) {
  return box.Empty() ? 0.0 : std::max(std::abs(box.lo.z), std::abs(box.hi.z));
}

// Everything a run has before it touches its output folder.
struct PreparedRun {
  Job resolved;  // the job with "auto" resolved (the job as written keeps its hash and file)
  std::shared_ptr<const RayScene> scene;  // the planner's simplified scene, when it simplified
  std::unique_ptr<LightFieldKeeper> keeper;  // dpp keep_lightfield
  std::unique_ptr<FolderTableCache> cache;   // tables kept by earlier runs into the folder
  std::unique_ptr<Method> method;
  OrthoOptions ortho;
  ManifestHeader header;  // what the manifest will say
  RunStats stats;         // what is known before rendering
};

class StageLog {
 public:
  explicit StageLog(bool on) : on_(on) {}
  void operator()(const std::string& line) const {
    if (on_) std::fprintf(stderr, "hogel: %s\n", line.c_str());
  }

 private:
  bool on_;
};

// The scene (mesh import, placement, simplification) and its BVH; its hash goes into the stats.
std::unique_ptr<RayScene> LoadScene(const Job& job, const StageLog& log, RunStats* stats) {
  Stopwatch load;
  SceneDesc desc = BuildScene(job);
  stats->scene_load_s = load.Seconds();
  stats->job_hash = JobHash(job, desc.texture_sources);
  RecordScene(desc, stats);
  for (const std::string& w : desc.warnings) log("warning: " + w);
  log("scene: " + std::to_string(stats->triangles) + " triangles, " +
      std::to_string(stats->spheres) + " spheres, loaded in " + Fixed(stats->scene_load_s) + " s");
  if (desc.simplify.meshes_simplified > 0) {
    log("simplified " + std::to_string(desc.simplify.meshes_simplified) +
        " meshes: " + FormatSimplify(desc.simplify, stats->triangles));
  }
  auto scene = std::make_unique<RayScene>(std::move(desc));
  stats->bvh_build_s = scene->BuildSeconds();
  log("BVH built in " + Fixed(stats->bvh_build_s) + " s");
  return scene;
}

// The method, its tables (read from the folder's cache or built), and what it reports.
void CreateMethod(const Job& job, const StageLog& log, PreparedRun* run) {
  const MethodOptions& m = run->resolved.method;
  if (m.name == MethodKind::kDpp && m.keep_lightfield) {
    run->keeper = std::make_unique<LightFieldKeeper>();
  }
  try {
    run->method = Method::Create(m, *run->scene, PrinterWindow(job.printer), run->keeper.get(),
                                 run->cache.get());
  } catch (const std::invalid_argument& e) {
    throw InputError(job.file.path, std::string("[method]: ") + e.what());
  }
  const MethodReport report = run->method->Report();
  RecordMethod(report, m, &run->stats);
  if (report.dpp_frequency > 0) {
    log("DPP frequency " + std::to_string(report.dpp_frequency) + ": " +
        std::to_string(report.directions) + " directions (" +
        std::to_string(report.directions_inside_window) + " inside the window, " +
        std::to_string(report.directions_margin) + " margin), table " +
        FormatBytes(double(report.table_bytes)) +
        (report.table_source == TableSource::kCache ? " read from " + run->cache->Read().front()
                                                    : std::string(" built")) +
        " in " + Fixed(report.table_seconds) + " s");
  }
  if (m.planes != Planes::kOrthogonal) return;
  run->ortho.spacing_factor = m.ortho_spacing;
  run->ortho.nearest = m.ortho_reconstruction == OrthoReconstruction::kNearest;
  run->ortho.memory_budget_bytes = m.memory_budget_mb << 20;
  run->stats.positional_saving_predicted =
      PredictedPositionalSaving(WindowDirections(PrinterWindow(job.printer)));
  try {
    OrthoTileHogels(run->method->SampleDirections().size(), run->ortho);
  } catch (const std::invalid_argument& e) {
    throw InputError(job.file.path, std::string("[method]: ") + e.what());
  }
}

// Everything before the output folder: the scene, "auto" resolved, the method, the header.
PreparedRun Prepare(const Job& job, const HogelRect& rect, const StageLog& log) {
  PreparedRun run;
  RunStats& stats = run.stats;
  stats.printer = job.printer.name;
  stats.grid_nx = job.hogels_x;
  stats.grid_ny = job.hogels_y;
  stats.threads = ThreadsInUse();
  run.scene = LoadScene(job, log, &stats);
  run.resolved = job;
  // Tables kept by an earlier run into this folder are read now (nothing is written before the
  // folder is opened); a table built now is kept there once it is.
  run.cache = std::make_unique<FolderTableCache>(job.output.dir);
  const std::optional<PlannerResult> planned =
      ResolvePlannedMethod(*run.scene, &run.resolved, run.cache.get());
  if (planned) {
    RecordPlanner(*planned, &stats);
    for (const std::string& line : stats.planner) log("auto " + line);
    if (planned->simplified_scene) {
      run.scene = planned->simplified_scene;
      RecordScene(run.scene->Desc(), &stats);
      stats.bvh_build_s += run.scene->BuildSeconds();
    }
  }
  const std::optional<AutoResolution> chosen = ResolveAutoResolution(*run.scene, &run.resolved);
  if (chosen) {
    stats.auto_depth_mm = chosen->depth_mm;
    stats.resolution = chosen->Explain(AutoInputOf(job));
    for (const std::string& line : stats.resolution) log("auto " + line);
  }
  // What was chosen on the scene must fit the machine too (the job as written was checked).
  if (planned || chosen) CheckResources(run.resolved, PlanJob(run.resolved, rect));
  stats.method = run.resolved.method.name;
  CreateMethod(job, log, &run);
  const HogelGrid grid{job.hogels_x, job.hogels_y, job.printer.hogel_pitch_mm};
  const double depth_scale = DepthScaleMm(MaxLineDepth(run.scene->Box(), grid));
  run.header = HeaderOf(run.resolved, stats.job_hash, stats.warnings,
                        job.output.depth ? depth_scale : 0, SceneDepthMm(run.scene->Box()));
  return run;
}

// Renders every batch the session hands out: per hogel, or on orthogonal planes tile by tile.
OrthoTotals RenderBatches(const Job& job, PreparedRun& run, RunSession& session, HogelSink* sink,
                          Progress* progress) {
  const HogelGrid grid{job.hogels_x, job.hogels_y, job.printer.hogel_pitch_mm};
  const bool orthogonal = run.resolved.method.planes == Planes::kOrthogonal;
  OrthoTotals totals;
  int64_t finished = 0;
  while (std::optional<Batch> batch = session.Next(finished)) {
    if (progress->Cancelled()) break;
    OrthoTotals b;
    if (orthogonal) {
      b = RenderHogelsOrthogonal(*run.method, *run.scene, grid, batch->area, batch->hogels,
                                 run.ortho, sink, progress);
    } else {
      b.render = RenderHogels(*run.method, grid, batch->hogels, sink, progress, job.output.depth);
    }
    totals += b;
    finished = b.render.hogels;
  }
  return totals;
}

void LogOrthogonal(const RunStats& s, const StageLog& log) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "orthogonal planes: %lld lattice samples against %lld per hogel: saving %.1f%% "
                "(Table 6.2 predicts %.1f%%), %lld tiles of %dx%d hogels",
                (long long)s.ortho_lattice_samples, (long long)s.ortho_per_hogel_samples,
                100 * s.PositionalSaving(), 100 * s.positional_saving_predicted,
                (long long)s.ortho_tiles, s.ortho_tile_w, s.ortho_tile_h);
  log(buf);
}

}  // namespace

RunStats RunJob(const Job& job, const RunOptions& o, Progress* progress) {
  Stopwatch total;
  ThreadLimit threads(o.threads);
  const StageLog log(o.log);
  // 1. Everything that can refuse the job, before the output folder is touched.
  const HogelRect rect = ResolveRect(job, o.hogels);
  CheckResources(job, PlanJob(job, rect));
  PreparedRun run = Prepare(job, rect, log);
  // 2. The output folder, as this kind of run holds it (jobs/run_session.h).
  if (o.before_writing) o.before_writing();
  const SessionSetup setup{&job,      &run.header,     rect, o.hogels.has_value(), o.resume,
                           o.cluster, run.cache.get(), log};
  std::unique_ptr<RunSession> session = RunSession::Open(setup, progress);
  for (const std::string& w : run.cache->Warnings()) log("warning: " + w);
  if (run.keeper) run.keeper->Start(session->Dir(), session->Log(), session->WritesSharedFiles());
  HogelFileWriter writer(OutputSpec::For(run.header, rect), session->Dir(), session->Log());
  // 3. Render.
  const MethodOptions& method = run.resolved.method;
  log("rendering " + std::to_string(session->Left()) + " hogels with " + NameOf(method.name) +
      ", " + std::to_string(run.stats.samples_per_hogel) + " lines each, " +
      std::to_string(run.stats.threads) + " threads" +
      (o.cluster ? " on each of " + std::to_string(o.cluster->Size()) + " MPI ranks" : ""));
  progress->SetTotal(session->Left());
  OrthoTotals totals;
  {
    std::optional<ProgressDisplay> display;
    if (o.show_progress) display.emplace(*progress, "hogels", ProgressDisplay::StderrIsTerminal());
    totals = RenderBatches(job, run, *session, &writer, progress);
  }
  if (progress->Cancelled()) {
    throw RuntimeError("interrupted after " + std::to_string(totals.render.hogels) + " of " +
                       std::to_string(session->Left()) +
                       " hogels; the finished files are kept: run again with --resume to "
                       "continue");
  }
  // 4. Finish: the stats, and what this kind of run writes at the end.
  RunStats& stats = run.stats;
  const AdaptiveOptions& adaptive = method.adaptive;
  RecordRender(totals, adaptive.Enabled() ? size_t(adaptive.max_level) + 1 : 0, &stats);
  RecordOutput(writer.Totals(), &stats);
  if (method.planes == Planes::kOrthogonal) LogOrthogonal(stats, log);
  // The cache's warnings go to stats.json only: the manifest describes the output, which the
  // cache never changes.
  for (const std::string& w : run.cache->Warnings()) stats.warnings.push_back(w);
  stats.hogels_resumed = session->Resumed();
  stats.lightfield_bytes = run.keeper ? run.keeper->Bytes() : 0;
  stats.peak_rss_bytes = PeakRssBytes();
  stats.total_wall_s = total.Seconds();
  const RunStats reported = session->Finish(stats);
  log(RunSummary(reported, job.output.dir));
  return reported;
}

}  // namespace hogel
