#include "cmd/commands.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/parallel.h"
#include "common/text.h"
#include "formats/texture.h"
#include "jobs/job.h"
#include "jobs/merge.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "jobs/shards.h"
#include "jobs/verify.h"
#ifdef HOGEL_HAVE_MPI
#include "jobs/mpi_cluster.h"
#endif
#include "pipeline/direction_set.h"
#include "pipeline/mesh_import.h"
#include "pipeline/mesh_simplify.h"
#include "pipeline/ray_scene.h"
#include "preview/preview_command.h"
#include "preview/views.h"
#include "printers/profile.h"
#include "reports/compare.h"
#include "reports/sample_counts.h"
#include "reports/stability.h"

namespace hogel::cmd {
namespace {

Progress* g_progress = nullptr;
volatile std::sig_atomic_t g_writing = 0;

// Before a run touches its output folder there is nothing to keep: stop at once, even inside a
// mesh importer's loop. Once it writes, stop after the hogels in flight so that every file on
// disk is complete and the run can be resumed; a second Ctrl-C kills at once.
extern "C" void OnInterrupt(int) {
  if (!g_writing) {
    static const char kMessage[] = "hogel: interrupted before writing anything\n";
    ssize_t ignored = ::write(2, kMessage, sizeof kMessage - 1);
    (void)ignored;
    ::_exit(130);
  }
  if (g_progress) g_progress->Cancel();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

// "A,B,C" -> integers in [min, max], exactly `count` of them (0: one or more); throws InputError
// naming the option.
// Parsed with from_chars: "99999999999" is out of range, never wrapped around.
std::vector<int64_t> ParseInts(const std::string& option, const std::string& text, size_t count,
                               int64_t min, int64_t max, const std::string& expected) {
  std::vector<int64_t> v;
  const char* p = text.data();
  const char* end = text.data() + text.size();
  while (p <= end) {
    int64_t x = 0;
    auto [next, ec] = std::from_chars(p, end, x);
    if (ec != std::errc() || x < min || x > max) {
      throw InputError(option, "is \"" + ShortValue(text) + "\"; expected " + expected +
                                   " (whole numbers in " + std::to_string(min) + ".." +
                                   std::to_string(max) + ")");
    }
    v.push_back(x);
    if (next == end) break;
    if (*next != ',') break;
    p = next + 1;
  }
  if ((count > 0 && v.size() != count) || v.empty() || text.empty() || text.back() == ',') {
    throw InputError(option, "is \"" + ShortValue(text) + "\"; expected " + expected);
  }
  return v;
}

std::optional<HogelRect> ParseRect(const std::string& text) {
  if (text.empty()) return std::nullopt;
  auto v =
      ParseInts("--hogels", text, 4, 0, 100000, "COL0,ROW0,COL1,ROW1 (half-open, e.g. 0,0,8,8)");
  return HogelRect{int(v[0]), int(v[1]), int(v[2]), int(v[3])};
}

// "X,Y,Z" -> numbers (`count` of them; 0: one or more); throws InputError naming the option.
std::vector<double> ParseNumbers(const std::string& option, const std::string& text, size_t count) {
  std::vector<double> v;
  size_t start = 0;
  bool bad = false;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    std::string part =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    double x = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != 0 || !std::isfinite(x)) {
      bad = true;
      break;
    }
    v.push_back(x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (bad || (count == 0 ? v.empty() : v.size() != count)) {
    throw InputError(option, "is \"" + ShortValue(text) + "\"; expected " +
                                 (count == 0 ? std::string("one or more") : std::to_string(count)) +
                                 " comma-separated numbers");
  }
  return v;
}

// -j/--threads and -q/--quiet, the same on every command that does work.
struct Common {
  int threads = 0;
  bool quiet = false;
};

void AddThreads(CLI::App* app, Common* c) {
  app->add_option("-j,--threads", c->threads, "worker threads (default: all cores)")
      ->check(CLI::Range(0, 1024));
}
void AddQuiet(CLI::App* app, Common* c, const char* what = "no progress display and no stage log") {
  app->add_flag("-q,--quiet", c->quiet, what);
}

std::string Footer(const std::string& examples) {
  return "\nExamples:\n" + examples + "\nhogel " + HOGEL_VERSION + "\n";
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
  if (job.method.name == MethodKind::kTwoPlane)
    j["window"] = {job.method.window_x, job.method.window_y};
  if (job.output.depth) {
    j["depth"] = {{"format", NameOf(job.output.depth_format)},
                  {"bytes_uncompressed", plan.depth_bytes_uncompressed}};
  }
  if (!plan.pyramid_factors.empty()) {
    j["pyramid"] = {{"factors", plan.pyramid_factors},
                    {"bytes_uncompressed", plan.pyramid_bytes_uncompressed}};
  }
  if (plan.dpp) {
    const JobPlan::Dpp& d = *plan.dpp;
    j["dpp"] = {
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
    if (job.method.adaptive.Enabled()) {
      j["adaptive"] = {{"min_level", job.method.adaptive.CoarseLevel()},
                       {"max_level", job.method.adaptive.max_level},
                       {"tolerance", job.method.adaptive.tolerance},
                       {"coarse_samples", d.adaptive_coarse},
                       {"max_samples", d.directions}};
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

nlohmann::json ErrorsJson(const std::exception& e) {
  nlohmann::json errors = nlohmann::json::array();
  if (const auto* input = dynamic_cast<const InputError*>(&e)) {
    for (const Diagnostic& d : input->Items()) {
      errors.push_back(
          {{"file", d.file}, {"line", d.line}, {"column", d.column}, {"message", d.message}});
    }
  } else {
    errors.push_back({{"file", ""}, {"line", 0}, {"column", 0}, {"message", e.what()}});
  }
  return errors;
}

}  // namespace

Progress* RunningProgress() {
  return g_progress;
}

std::vector<Command> AddJobCommands(CLI::App& app) {
  struct Args {
    std::string job, hogels, out, shard, dir;
    std::string nodes = "1,4,16";
    bool resume = false, json = false, allow_missing = false, estimate = false;
    Common common;
  };
  auto a = std::make_shared<Args>();
  CLI::App* run = app.add_subcommand("run", "Render a job: hogel files, manifest.json, stats.json");
  run->add_option("JOB", a->job, "job file (TOML)")->required();
  run->add_flag("--resume", a->resume,
                "keep the files that are complete and are this job's; render the rest");
  CLI::Option* hogels = run->add_option("--hogels", a->hogels,
                                        "render only COL0,ROW0,COL1,ROW1 (half-open), as a shard");
  run->add_option(
         "--shard", a->shard,
         "render shard I of N (I/N: a block of whole rows), or `slurm` (the Slurm array task's), "
         "into a folder other shards share; then `hogel merge`")
      ->excludes(hogels);
  run->add_option("--out", a->out, "output folder (instead of the job's [output] dir)");
  AddThreads(run, &a->common);
  AddQuiet(run, &a->common);
  run->footer(
      Footer("  hogel run jobs/demo.toml                  render the demo job (built-in scene, "
             "seed printer)\n"
             "  hogel run job.toml --hogels 0,0,8,8       render only hogels col 0-7, row 0-7\n"
             "  hogel run job.toml --resume               continue an interrupted run\n"
             "  hogel run job.toml --shard 0/4            the first of four blocks of rows (then: "
             "hogel merge)\n"
             "  hogel run job.toml --out /data/print1 -j 8 -q\n"));
  CLI::App* merge = app.add_subcommand(
      "merge", "Write the manifest and stats of an output folder rendered in shards");
  merge->add_option("OUTDIR", a->dir, "the shared output folder")->required();
  merge->add_flag("--allow-missing", a->allow_missing,
                  "merge what the shards finished even if hogels are missing (they are listed)");
  AddQuiet(merge, &a->common);
  merge->footer(Footer(
      "  hogel merge out/duck                      after every `hogel run --shard I/N` has "
      "finished\n"
      "  hogel merge out/duck --allow-missing      a partial merge, to preview what is there\n"));
  CLI::App* verify =
      app.add_subcommand("verify", "Check every file of an output folder against its manifest");
  verify->add_option("OUTDIR", a->dir, "an output folder with manifest.json")->required();
  AddThreads(verify, &a->common);
  AddQuiet(verify, &a->common, "print only the problems");
  verify->footer(
      Footer("  hogel verify out/duck                     sizes and XXH3 checksums of every listed "
             "file\n"));
  CLI::App* plan = app.add_subcommand("plan", "Show what a job would produce, without rendering");
  plan->add_option("JOB", a->job, "job file (TOML)")->required();
  plan->add_option("--hogels", a->hogels, "plan only COL0,ROW0,COL1,ROW1 (half-open)");
  plan->add_flag("--json", a->json, "print the plan as JSON (stable keys)");
  plan->add_flag(
      "--estimate", a->estimate,
      "render a sample of hogels (in a temporary folder) to estimate wall time and output bytes");
  plan->add_option("--nodes", a->nodes,
                   "with --estimate: node counts to estimate for, e.g. 1,4,16 (the default)");
  AddThreads(plan, &a->common);
  plan->footer(Footer(
      "  hogel plan jobs/duck.toml                 hogels, samples, bytes, memory\n"
      "  hogel plan jobs/duck-dpp.toml             DPP level, D, N^2, D/N^2 and Table 6.1\n"
      "  hogel plan jobs/duck-ortho.toml --json    orthogonal-plane savings, machine-readable\n"));
  CLI::App* check =
      app.add_subcommand("check", "Validate a job, its printer profile, its mesh and textures");
  check->add_option("JOB", a->job, "job file (TOML)")->required();
  check->add_flag("--json", a->json, "print the result as JSON (stable keys)");
  AddQuiet(check, &a->common, "print nothing when the job is fine");
  check->footer(Footer(
      "  hogel check my-job.toml                   every problem at once, with file:line:column\n"
      "  hogel check my-job.toml --json            {\"ok\": ..., \"errors\": [...], ...}\n"));
  return {
      {run,
       [a] {
         std::signal(SIGINT, OnInterrupt);
         std::signal(SIGTERM, OnInterrupt);
         Job job = LoadJob(a->job);
         if (!a->out.empty())
           job.output.dir = std::filesystem::absolute(a->out).lexically_normal().string();
         RunOptions options;
         options.resume = a->resume;
         options.hogels = ParseRect(a->hogels);
         if (!a->shard.empty()) options.hogels = ShardRows(a->shard, job.hogels_x, job.hogels_y);
         options.threads = a->common.threads;
         options.show_progress = options.log = !a->common.quiet;
         options.before_writing = [] { g_writing = 1; };
         static Progress progress;
         g_progress = &progress;
#ifdef HOGEL_HAVE_MPI
         // Started by mpirun with several ranks: one job over all of them (jobs/cluster.h). An
         // error on any rank ends every rank (MPI_Abort) with the finished files kept.
         if (StartedByMpirun()) {
           std::unique_ptr<Cluster> cluster = StartMpi();
           options.cluster = cluster.get();
           if (cluster->Rank() > 0) options.show_progress = options.log = false;
           const std::string rank =
               cluster->Rank() > 0 ? "MPI rank " + std::to_string(cluster->Rank()) + ": " : "";
           try {
             RunJob(job, options, &progress);
           } catch (const InputError& e) {
             std::fprintf(stderr, "hogel: error: %s%s\n", rank.c_str(), e.what());
             AbortMpi(2);
           } catch (const std::exception& e) {
             std::fprintf(stderr, "hogel: error: %s%s\n", rank.c_str(), OneLine(e.what()).c_str());
             AbortMpi(progress.Cancelled() ? 130 : 1);
           }
           return 0;
         }
#endif
         RunJob(job, options, &progress);
         return 0;
       }},
      {merge,
       [a] {
         const MergeResult r = MergeShards(a->dir, a->allow_missing);
         for (const std::string& w : r.warnings)
           std::fprintf(stderr, "hogel: warning: %s\n", w.c_str());
         if (!r.missing.empty()) {
           std::string list;
           for (size_t i = 0; i < r.missing.size() && i < 10; ++i) {
             list += (i ? ", " : "") + std::string("(") + std::to_string(r.missing[i].col) + ", " +
                     std::to_string(r.missing[i].row) + ")";
           }
           std::fprintf(stderr, "hogel: %zu hogels missing (column, row): %s%s\n", r.missing.size(),
                        list.c_str(), r.missing.size() > 10 ? ", ..." : "");
         }
         if (!a->common.quiet) {
           std::fprintf(stderr, "hogel: merged %d shards: %lld hogels -> %s/manifest.json\n",
                        r.shards, (long long)r.hogels, a->dir.c_str());
         }
         return 0;
       }},
      {verify,
       [a] {
         ThreadLimit limit(a->common.threads);
         static Progress progress;
         g_progress = &progress;
         std::signal(SIGINT, OnInterrupt);
         const VerifyResult r = VerifyOutput(a->dir, !a->common.quiet, &progress);
         for (const std::string& p : r.problems) std::printf("%s\n", p.c_str());
         if (!a->common.quiet || !r.problems.empty()) {
           std::fprintf(stderr, "hogel: %lld files, %s checked: %lld missing, %lld corrupt%s\n",
                        (long long)r.files, FormatBytes(double(r.bytes)).c_str(),
                        (long long)r.missing, (long long)r.corrupt,
                        r.uncovered > 0
                            ? (", " + std::to_string(r.uncovered) + " hogels in no file").c_str()
                            : "");
         }
         return r.problems.empty() ? 0 : 1;
       }},
      {plan,
       [a] {
         ThreadLimit limit(a->common.threads);
         Job job = LoadJob(a->job);
         const std::optional<HogelRect> rect = ParseRect(a->hogels);
         // "auto" needs the scene: the same choice `run` makes, explained line by line.
         std::vector<std::string> resolution;
         double auto_depth_mm = 0;
         // Simplification too: it runs on the imported mesh, as `run` runs it.
         std::string simplified;
         nlohmann::json simplify_json;
         const bool needs_scene = job.method.auto_resolution || job.scene.SimplifyRequested();
         if (needs_scene && ResourceProblem(job, PlanJob(job, rect)).empty()) {
           SceneDesc desc = BuildScene(job);
           if (job.scene.SimplifyRequested()) {
             const SimplifySummary& s = desc.simplify;
             const int64_t after = TriangleCount(desc);
             simplified = s.meshes_simplified > 0
                              ? FormatSimplify(s, after)
                              : "nothing to simplify: no mesh has " +
                                    std::to_string(kMinTrianglesToSimplify) + " triangles";
             simplify_json = {{"meshes_simplified", s.meshes_simplified},
                              {"triangles_before", s.triangles_before},
                              {"triangles_after", after},
                              {"bound_min_mm", s.bound_min_mm},
                              {"bound_max_mm", s.bound_max_mm},
                              {"error_mm", s.error_max_mm},
                              {"seconds", s.seconds}};
           }
           if (job.method.auto_resolution) {
             const RayScene scene(std::move(desc));
             const Job written = job;
             const std::optional<AutoResolution> chosen = ResolveAutoResolution(scene, &job);
             resolution = chosen->Explain(AutoInputOf(written));
             auto_depth_mm = chosen->depth_mm;
           }
         }
         // The tables are built only for a job `run` would accept: planning must not allocate
         // what running refuses.
         const std::string refused = ResourceProblem(job, PlanJob(job, rect));
         const JobPlan job_plan = PlanJob(job, rect, /*detailed=*/refused.empty());
         std::optional<JobEstimate> estimate;
         if (a->estimate && refused.empty()) {
           std::vector<int> nodes;
           for (int64_t k :
                ParseInts("--nodes", a->nodes, 0, 1, 100000, "node counts, e.g. 1,4,16"))
             nodes.push_back(int(k));
           estimate = EstimateJob(job, nodes, a->common.threads);
         }
         if (a->json) {
           nlohmann::json j = PlanJson(job, job_plan, refused);
           if (!resolution.empty())
             j["auto"] = {{"depth_mm", auto_depth_mm}, {"reasoning", resolution}};
           if (!simplify_json.is_null()) j["simplify"] = simplify_json;
           if (estimate) {
             nlohmann::json walls = nlohmann::json::array();
             for (const JobEstimate::Nodes& n : estimate->walls)
               walls.push_back({{"nodes", n.nodes}, {"wall_s", n.wall_s}});
             j["estimate"] = {{"sample_hogels", estimate->sample_hogels},
                              {"per_hogel_s", estimate->per_hogel_s},
                              {"fixed_s", estimate->fixed_s},
                              {"bytes_per_hogel", estimate->bytes_per_hogel},
                              {"output_bytes", estimate->output_bytes},
                              {"free_bytes", estimate->free_bytes},
                              {"walls", walls}};
           }
           std::printf("%s\n", j.dump(1).c_str());
         } else {
           if (!simplified.empty()) std::printf("simplify     %s\n", simplified.c_str());
           for (const std::string& line : resolution) std::printf("auto %s\n", line.c_str());
           std::printf("%s\n", FormatPlan(job, job_plan).c_str());
           if (estimate) std::printf("%s\n", FormatEstimate(job, *estimate).c_str());
         }
         if (!refused.empty()) throw RuntimeError("`hogel run` would refuse this job: " + refused);
         return 0;
       }},
      {check, [a] {
         nlohmann::json j = {{"job", a->job}};
         try {
           Job job = LoadJob(a->job);
           const JobCheck c = CheckJob(job);
           j.update({{"ok", true},
                     {"errors", nlohmann::json::array()},
                     {"printer", job.printer.name},
                     {"hogel_grid", {job.hogels_x, job.hogels_y}},
                     {"method", NameOf(job.method.name)},
                     {"triangles", c.triangles},
                     {"spheres", c.spheres},
                     {"textures", c.textures},
                     {"warnings", c.warnings},
                     {"job_hash", c.job_hash},
                     {"output_dir", job.output.dir}});
           if (a->json) {
             std::printf("%s\n", j.dump(1).c_str());
           } else if (!a->common.quiet) {
             std::printf(
                 "%s: ok (printer %s, %dx%d hogels, method %s; %lld triangles, %lld spheres, "
                 "%zu texture files)\n",
                 a->job.c_str(), job.printer.name.c_str(), job.hogels_x, job.hogels_y,
                 Name(job.method.name).data(), (long long)c.triangles, (long long)c.spheres,
                 c.textures.size());
             for (const std::string& w : c.warnings) std::printf("  warning: %s\n", w.c_str());
           }
         } catch (const std::exception& e) {
           if (!a->json) throw;
           j.update({{"ok", false}, {"errors", ErrorsJson(e)}});
           std::printf("%s\n", j.dump(1).c_str());
           return dynamic_cast<const InputError*>(&e) ? 2 : 1;
         }
         return 0;
       }}};
}

Command AddPreviewCommand(CLI::App& app) {
  struct Args {
    PreviewOptions o;
    std::string eye, hogel, grid = "7x5";
    bool no_truth = false, no_verify = false, no_floor = false;
    Common common;
  };
  auto a = std::make_shared<Args>();
  CLI::App* p =
      app.add_subcommand("preview", "What a viewer sees, and how far it is from ground truth");
  p->add_option("OUTDIR", a->o.dir, "output folder of a finished run")->required();
  p->add_option("--eye", a->eye, "eye position X,Y,Z in mm (default on axis, 4 plate widths away)");
  p->add_option("--pupil", a->o.pupil_mm, "pupil diameter, mm (default 0: a pinhole)")
      ->check(CLI::Range(0.0, 100.0));
  p->add_option("--pupil-samples", a->o.pupil_samples, "points over the pupil")
      ->check(CLI::Range(1, 1024));
  p->add_option(
       "--subsamples", a->o.subsamples,
       "view pixels per hogel along each axis: the eye resolves inside hogels (1 = one per hogel)")
      ->check(CLI::Range(1, kMaxSubsamples));
  p->add_option("--scale", a->o.scale, "image pixels per view pixel (default: ~512 px wide)")
      ->check(CLI::Range(0, 64));
  p->add_option("-o,--output", a->o.output, "view image (default OUTDIR/preview.png)");
  p->add_flag("--no-truth", a->no_truth, "skip ground truth and metrics");
  p->add_flag("--no-floor", a->no_floor,
              "skip the printer floor (the same view of an ideal print)");
  p->add_flag("--no-verify", a->no_verify,
              "do not check the hogel files' checksums against the manifest");
  p->add_flag(
      "--allow-missing", a->o.allow_missing,
      "preview a partial output (hogel merge --allow-missing): hogels without files are dark");
  CLI::Option* exact =
      p->add_flag("--exact", a->o.exact,
                  "read the full hogel files, not the run's preview pyramid (by default a reduced "
                  "level is read where its blur stays within a view pixel)");
  p->add_option("--pyramid", a->o.pyramid,
                "read the run's 1/F preview-pyramid level whatever the rule says (a quick coarse "
                "look; 1 = the full files)")
      ->check(CLI::Range(1, 16384))
      ->excludes(exact);
  p->add_flag("--sweep", a->o.sweep, "a grid of eye positions across the viewing zone");
  p->add_option("--distance", a->o.distance_mm, "sweep distance, mm")->check(CLI::Range(1.0, 1e7));
  p->add_option("--grid", a->grid, "sweep grid COLSxROWS (default 7x5)");
  p->add_option("--out-dir", a->o.sweep_dir, "sweep folder (default OUTDIR/preview)");
  p->add_option("--hogel", a->hogel, "show hogel COL,ROW instead of a view");
  AddThreads(p, &a->common);
  AddQuiet(p, &a->common, "no progress display");
  p->footer(
      Footer("  hogel preview out/demo                    the view from on axis, with ground truth "
             "and error\n"
             "  hogel preview out/demo --eye 40,0,300 --pupil 4 -o left.png\n"
             "  hogel preview out/demo --sweep            views across the viewing zone: sheet, "
             "GIF, page, table\n"
             "  hogel preview out/demo --hogel 8,8 --scale 1   one hogel image (DPP: with pencil "
             "boundaries)\n"));
  return {p, [a] {
            ThreadLimit limit(a->common.threads);
            PreviewOptions o = a->o;
            if (!a->eye.empty()) {
              auto e = ParseNumbers("--eye", a->eye, 3);
              o.eye = glm::dvec3(e[0], e[1], e[2]);
            }
            if (!a->hogel.empty()) {
              auto h = ParseInts("--hogel", a->hogel, 2, 0, 100000, "COL,ROW");
              o.hogel = HogelIndex{int(h[0]), int(h[1])};
            }
            const size_t x = a->grid.find('x');
            if (x == std::string::npos) {
              throw InputError("--grid",
                               "is \"" + ShortValue(a->grid) + "\"; expected COLSxROWS, e.g. 7x5");
            }
            auto cols = ParseInts("--grid", a->grid.substr(0, x), 1, 1, 400, "COLSxROWS, e.g. 7x5");
            auto rows =
                ParseInts("--grid", a->grid.substr(x + 1), 1, 1, 400, "COLSxROWS, e.g. 7x5");
            if (cols[0] * rows[0] > 400) {
              throw InputError("--grid", "is \"" + a->grid + "\"; at most 400 eye positions");
            }
            o.sweep_columns = int(cols[0]);
            o.sweep_rows = int(rows[0]);
            o.truth = !a->no_truth;
            o.floor = !a->no_floor;
            o.verify = !a->no_verify;
            o.show_progress = !a->common.quiet;
            RunPreview(o);
            return 0;
          }};
}

std::vector<Command> AddReportCommands(CLI::App& app) {
  struct Args {
    std::string dir, printer, job, details;
    Common common;
  };
  auto a = std::make_shared<Args>();
  CLI::App* report =
      app.add_subcommand("report", "Tables and charts comparing the sampling methods");
  report->require_subcommand(1);
  report->footer(Footer(
      "  hogel report sample-counts --printer seed-2mm  Tables 6.1 and 6.2, analytic and measured\n"
      "  hogel report compare jobs/duck.toml       2PP vs DPP configurations: accuracy against "
      "cost\n"
      "  hogel report stability                    where the methods break down, and the "
      "refusals\n"));
  CLI::App* counts =
      report->add_subcommand("sample-counts", "Seed Tables 6.1 and 6.2, analytic and measured");
  counts->add_option("--printer", a->printer, "also a printer profile's own window");
  counts->add_option("--out", a->dir, "report folder (default out/report-sample-counts)");
  AddThreads(counts, &a->common);
  AddQuiet(counts, &a->common, "print nothing but errors");
  counts->footer(Footer("  hogel report sample-counts --printer seed-2mm --out /tmp/counts\n"));
  CLI::App* compare = report->add_subcommand(
      "compare", "Run a job under many configurations: accuracy against cost");
  compare->add_option("JOB", a->job, "job file (TOML)")->required();
  compare->add_option("--out", a->dir, "report folder (default OUTPUT_DIR-compare)");
  compare->add_option("--details", a->details,
                      "the detail factors of the window = \"auto\" configurations, e.g. 2,4,8 "
                      "(default: the default detail, half and twice it)");
  AddThreads(compare, &a->common);
  AddQuiet(compare, &a->common, "no progress display");
  compare->footer(
      Footer("  hogel report compare jobs/duck.toml       fixed and auto configurations and the "
             "direct reference\n"
             "  hogel report compare jobs/deep.toml --details 1,2,4,8,16   calibrating `detail` on "
             "a scene\n"));
  CLI::App* stability =
      report->add_subcommand("stability", "Sweep the parameters where methods break down");
  stability->add_option("--out", a->dir, "report folder (default out/report-stability)");
  AddThreads(stability, &a->common);
  AddQuiet(stability, &a->common, "print nothing but errors");
  stability->footer(Footer("  hogel report stability --out /tmp/stability\n"));
  return {{counts,
           [a] {
             ThreadLimit limit(a->common.threads);
             std::optional<PrinterProfile> printer;
             if (!a->printer.empty()) {
               std::string path = FindPrinterFile(a->printer, ".");
               if (path.empty())
                 throw InputError("--printer", "names \"" + a->printer + "\", which is no profile");
               printer = LoadPrinter(path);
             }
             std::string dir = a->dir.empty() ? "out/report-sample-counts" : a->dir;
             WriteSampleCountsReport(dir, printer);
             if (!a->common.quiet) {
               std::printf(
                   "sample counts report: %s/index.html (table61.csv, table62.csv, "
                   "sample_counts.json)\n",
                   dir.c_str());
             }
             return 0;
           }},
          {compare,
           [a] {
             ThreadLimit limit(a->common.threads);
             Job job = LoadJob(a->job);
             std::string dir = a->dir.empty() ? job.output.dir + "-compare" : a->dir;
             std::vector<double> details;
             if (!a->details.empty()) details = ParseNumbers("--details", a->details, 0);
             for (double d : details) {
               if (!(d > 0 && d < 64)) {
                 throw InputError("--details",
                                  "has " + Fmt(d, 3) + "; expected detail factors in (0, 64)");
               }
             }
             const CompareReport result = RunCompareReport(job, dir, !a->common.quiet, details);
             std::printf(
                 "views: %dx%d pixels per hogel from %zu eyes, against ground truth; printer floor "
                 "%.2f dB [%.2f, %.2f]\n",
                 result.subsamples, result.subsamples, result.eyes.size(), result.floor_psnr.mean,
                 result.floor_psnr.min, result.floor_psnr.max);
             std::printf("%-34s %12s %8s %12s %21s %9s %9s %s\n", "configuration", "samples",
                         "wall s", "bytes", "view dB [min, max]", "> floor", "hogel dB", "Pareto");
             for (const auto& r : result.rows) {
               std::printf("%-34s %12lld %8.2f %12lld %7.2f [%5.2f, %5.2f] %9.2f %9.2f %s\n",
                           r.name.c_str(), (long long)r.samples, r.stats.total_wall_s,
                           (long long)r.stats.bytes_on_disk, r.psnr.mean, r.psnr.min, r.psnr.max,
                           r.floor_gap_db, r.hogel_psnr_db, r.pareto ? "*" : "");
             }
             for (const auto& [name, why] : result.refused)
               std::printf("not run: %s: %s\n", name.c_str(), why.c_str());
             for (const auto& [db, index] :
                  {std::pair{kNearFloorDb, result.cheapest_near_floor},
                   std::pair{kCloseToFloorDb, result.cheapest_close_to_floor}}) {
               if (index >= 0) {
                 std::printf("cheapest within %.1f dB of the floor: %s\n", db,
                             result.rows[size_t(index)].name.c_str());
               } else {
                 std::printf("no configuration within %.1f dB of the floor\n", db);
               }
             }
             std::printf("compare report: %s/index.html\n", dir.c_str());
             return 0;
           }},
          {stability, [a] {
             ThreadLimit limit(a->common.threads);
             std::string dir = a->dir.empty() ? "out/report-stability" : a->dir;
             auto rows = RunStabilityReport(dir);
             int refused = 0;
             for (const auto& r : rows) refused += r.refused;
             if (!a->common.quiet) {
               std::printf("stability report: %zu configurations, %d refused: %s/index.html\n",
                           rows.size(), refused, dir.c_str());
             }
             return 0;
           }}};
}

Command AddFormatsCommand(CLI::App& app) {
  auto mesh_only = std::make_shared<bool>(false);
  CLI::App* f = app.add_subcommand(
      "formats", "The mesh, texture and hogel file formats hogel reads and writes");
  f->add_flag("--mesh-extensions", *mesh_only, "only the mesh file extensions, one per line");
  f->footer(Footer("  hogel formats\n  hogel formats --mesh-extensions | grep -x obj\n"));
  return {f, [mesh_only] {
            const std::vector<std::string> meshes = MeshExtensions();
            if (*mesh_only) {
              for (const std::string& e : meshes) std::printf("%s\n", e.c_str());
              return 0;
            }
            std::string list;
            for (const std::string& e : meshes) list += (list.empty() ? "" : " ") + e;
            std::printf("meshes (Assimp %s):\n  %s\n", AssimpVersion().c_str(), list.c_str());
            std::printf("textures (OpenImageIO):\n  %s\n", TextureFormats().c_str());
            std::printf(
                "hogel files: tiff (none, lzw, deflate; 8/16-bit; per hogel or one multi-page "
                "file per row), png (deflate; 8/16-bit), exr (none, zip; half float)\n");
            return 0;
          }};
}

}  // namespace hogel::cmd
