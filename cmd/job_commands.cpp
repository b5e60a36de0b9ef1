// run, merge, verify, check: the commands that render a job or look after its output folder.
#include <cstdio>
#include <filesystem>
#include <memory>

#include <nlohmann/json.hpp>

#include "cmd/cli.h"
#include "common/error.h"
#include "common/parallel.h"
#include "common/text.h"
#include "jobs/job.h"
#include "jobs/merge.h"
#include "jobs/runner.h"
#include "jobs/shards.h"
#include "jobs/verify.h"
#ifdef HOGEL_HAVE_MPI
#include "jobs/mpi_cluster.h"
#endif

namespace hogel::cmd {
namespace {

struct RunArgs {
  std::string job, hogels, shard, out;
  bool resume = false;
  Common common;
};

#ifdef HOGEL_HAVE_MPI
// One job over all ranks of mpirun (jobs/cluster.h). An error on any rank ends every rank
// (MPI_Abort) with the finished files kept.
int RunOnMpi(const Job& job, RunOptions options, Progress* progress) {
  std::unique_ptr<Cluster> cluster = StartMpi();
  options.cluster = cluster.get();
  if (cluster->Rank() > 0) options.show_progress = options.log = false;
  const std::string rank =
      cluster->Rank() > 0 ? "MPI rank " + std::to_string(cluster->Rank()) + ": " : "";
  try {
    RunJob(job, options, progress);
  } catch (const InputError& e) {
    std::fprintf(stderr, "hogel: error: %s%s\n", rank.c_str(), e.what());
    AbortMpi(2);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hogel: error: %s%s\n", rank.c_str(), OneLine(e.what()).c_str());
    AbortMpi(progress->Cancelled() ? 130 : 1);
  }
  return 0;
}
#endif

int RunRun(const RunArgs& a) {
  static Progress progress;
  CatchInterrupts(&progress);
  Job job = LoadJob(a.job);
  if (!a.out.empty()) job.output.dir = std::filesystem::absolute(a.out).lexically_normal().string();
  RunOptions options;
  options.resume = a.resume;
  options.hogels = ParseRect(a.hogels);
  if (!a.shard.empty()) options.hogels = ShardRows(a.shard, job.hogels_x, job.hogels_y);
  options.threads = a.common.threads;
  options.show_progress = options.log = !a.common.quiet;
  options.before_writing = WritingStarted;
#ifdef HOGEL_HAVE_MPI
  if (StartedByMpirun()) return RunOnMpi(job, options, &progress);
#endif
  RunJob(job, options, &progress);
  return 0;
}

struct FolderArgs {
  std::string dir;
  bool allow_missing = false;
  Common common;
};

int RunMerge(const FolderArgs& a) {
  const MergeResult r = MergeShards(a.dir, a.allow_missing);
  for (const std::string& w : r.warnings) std::fprintf(stderr, "hogel: warning: %s\n", w.c_str());
  if (!r.missing.empty()) {
    std::string list;
    for (size_t i = 0; i < r.missing.size() && i < 10; ++i) {
      list += (i ? ", " : "") + std::string("(") + std::to_string(r.missing[i].col) + ", " +
              std::to_string(r.missing[i].row) + ")";
    }
    std::fprintf(stderr, "hogel: %zu hogels missing (column, row): %s%s\n", r.missing.size(),
                 list.c_str(), r.missing.size() > 10 ? ", ..." : "");
  }
  if (!a.common.quiet) {
    std::fprintf(stderr, "hogel: merged %d shards: %lld hogels -> %s/manifest.json\n", r.shards,
                 (long long)r.hogels, a.dir.c_str());
  }
  return 0;
}

int RunVerify(const FolderArgs& a) {
  ThreadLimit limit(a.common.threads);
  static Progress progress;
  CatchInterrupts(&progress);
  const VerifyResult r = VerifyOutput(a.dir, !a.common.quiet, &progress);
  for (const std::string& p : r.problems) std::printf("%s\n", p.c_str());
  if (!a.common.quiet || !r.problems.empty()) {
    const std::string uncovered =
        r.uncovered > 0 ? ", " + std::to_string(r.uncovered) + " hogels in no file" : "";
    std::fprintf(stderr, "hogel: %lld files, %s checked: %lld missing, %lld corrupt%s\n",
                 (long long)r.files, FormatBytes(double(r.bytes)).c_str(), (long long)r.missing,
                 (long long)r.corrupt, uncovered.c_str());
  }
  return r.problems.empty() ? 0 : 1;
}

struct CheckArgs {
  std::string job;
  bool json = false;
  Common common;
};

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

void PrintCheck(const CheckArgs& a, const Job& job, const JobCheck& c, nlohmann::json j) {
  j.update({{"ok", true},
            {"errors", nlohmann::json::array()},
            {"printer", job.printer.name},
            {"hogel_grid", {job.hogels_x, job.hogels_y}},
            {"method", std::string(MethodNameOf(job.method))},
            {"triangles", c.triangles},
            {"spheres", c.spheres},
            {"textures", c.textures},
            {"warnings", c.warnings},
            {"job_hash", c.job_hash},
            {"output_dir", job.output.dir}});
  if (a.json) {
    std::printf("%s\n", j.dump(1).c_str());
  } else if (!a.common.quiet) {
    std::printf(
        "%s: ok (printer %s, %dx%d hogels, method %s; %lld triangles, %lld spheres, "
        "%zu texture files)\n",
        a.job.c_str(), job.printer.name.c_str(), job.hogels_x, job.hogels_y,
        std::string(MethodNameOf(job.method)).c_str(), (long long)c.triangles, (long long)c.spheres,
        c.textures.size());
    for (const std::string& w : c.warnings) std::printf("  warning: %s\n", w.c_str());
  }
}

int RunCheck(const CheckArgs& a) {
  nlohmann::json j = {{"job", a.job}};
  try {
    const Job job = LoadJob(a.job);
    PrintCheck(a, job, CheckJob(job), j);
  } catch (const std::exception& e) {
    if (!a.json) throw;
    j.update({{"ok", false}, {"errors", ErrorsJson(e)}});
    std::printf("%s\n", j.dump(1).c_str());
    return dynamic_cast<const InputError*>(&e) ? 2 : 1;
  }
  return 0;
}

Command AddRun(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand("run", "Render a job: hogel files, manifest.json, stats.json");
  run->add_option("JOB", a->job, "job file (TOML)")->required();
  run->add_flag("--resume", a->resume,
                "keep the files that are complete and are this job's; render the rest");
  CLI::Option* hogels = AddText(run, "--hogels", &a->hogels,
                                "render only COL0,ROW0,COL1,ROW1 (half-open), as a shard");
  AddText(run, "--shard", &a->shard,
          "render shard I of N (I/N: a block of whole rows), or `slurm` (the Slurm array task's), "
          "into a folder other shards share; then `hogel merge`")
      ->excludes(hogels);
  AddText(run, "--out", &a->out, "output folder (instead of the job's [output] dir)");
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
  return {run, [a] { return RunRun(*a); }};
}

Command AddMerge(CLI::App& app) {
  auto a = std::make_shared<FolderArgs>();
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
  return {merge, [a] { return RunMerge(*a); }};
}

Command AddVerify(CLI::App& app) {
  auto a = std::make_shared<FolderArgs>();
  CLI::App* verify =
      app.add_subcommand("verify", "Check every file of an output folder against its manifest");
  verify->add_option("OUTDIR", a->dir, "an output folder with manifest.json")->required();
  AddThreads(verify, &a->common);
  AddQuiet(verify, &a->common, "print only the problems");
  verify->footer(
      Footer("  hogel verify out/duck                     sizes and XXH3 checksums of every listed "
             "file\n"));
  return {verify, [a] { return RunVerify(*a); }};
}

Command AddCheck(CLI::App& app) {
  auto a = std::make_shared<CheckArgs>();
  CLI::App* check =
      app.add_subcommand("check", "Validate a job, its printer profile, its mesh and textures");
  check->add_option("JOB", a->job, "job file (TOML)")->required();
  check->add_flag("--json", a->json, "print the result as JSON (stable keys)");
  AddQuiet(check, &a->common, "print nothing when the job is fine");
  check->footer(Footer(
      "  hogel check my-job.toml                   every problem at once, with file:line:column\n"
      "  hogel check my-job.toml --json            {\"ok\": ..., \"errors\": [...], ...}\n"));
  return {check, [a] { return RunCheck(*a); }};
}

}  // namespace

std::vector<Command> AddJobCommands(CLI::App& app) {
  // In the order `hogel --help` lists them.
  std::vector<Command> commands{AddRun(app), AddMerge(app), AddVerify(app)};
  commands.push_back(AddPlanCommand(app));
  commands.push_back(AddCheck(app));
  return commands;
}

}  // namespace hogel::cmd
