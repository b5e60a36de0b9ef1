// hogel: the command line. Parses arguments, calls into jobs/, reports errors. Every error reaches
// the user as one clear message and a non-zero exit: 2 for bad input, 1 for runtime failures,
// 130 when interrupted.
#include <csignal>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "common/error.h"
#include "common/progress.h"
#include "jobs/job.h"
#include "jobs/runner.h"

namespace {

hogel::Progress* g_progress = nullptr;

extern "C" void OnInterrupt(int) {
  if (g_progress) g_progress->Cancel();
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once
}

std::optional<hogel::HogelRect> ParseRect(const std::string& text) {
  if (text.empty()) return std::nullopt;
  hogel::HogelRect r;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &r.col0, &r.row0, &r.col1, &r.row1, &tail) != 4) {
    throw hogel::InputError("--hogels", "is \"" + text + "\"; expected COL0,ROW0,COL1,ROW1 "
                                        "(half-open, e.g. 0,0,8,8)");
  }
  return r;
}

const char* kExamples = R"(
Examples:
  hogel run jobs/demo.toml                  render the demo job (built-in scene, seed printer)
  hogel run job.toml --hogels 0,0,8,8       render only hogels col 0-7, row 0-7
  hogel run job.toml --resume               continue an interrupted run
  hogel plan job.toml                       hogels, samples and bytes, without rendering
  hogel check job.toml                      validate the job and its printer profile
)";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"hogel: hogel images for one-step full-parallax holographic printers"};
  app.footer(kExamples);
  app.require_subcommand(1);
  std::string job_path, hogels_text;
  bool resume = false, quiet = false;
  int threads = 0;

  CLI::App* run = app.add_subcommand("run", "Render a job: hogel files, manifest.json, stats.json");
  run->add_option("JOB", job_path, "job file (TOML)")->required();
  run->add_flag("--resume", resume, "skip hogels whose files are complete and match the manifest");
  run->add_option("--hogels", hogels_text, "render only COL0,ROW0,COL1,ROW1 (half-open)");
  run->add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  run->add_flag("--quiet", quiet, "no progress display and no stage log");

  CLI::App* plan = app.add_subcommand("plan", "Show what a job would produce, without rendering");
  plan->add_option("JOB", job_path, "job file (TOML)")->required();
  plan->add_option("--hogels", hogels_text, "plan only COL0,ROW0,COL1,ROW1 (half-open)");

  CLI::App* check = app.add_subcommand("check", "Validate a job and its printer profile");
  check->add_option("JOB", job_path, "job file (TOML)")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    hogel::Job job = hogel::LoadJob(job_path);
    if (check->parsed()) {
      std::printf("%s: ok (printer %s, %dx%d hogels, method %s)\n", job_path.c_str(),
                  job.printer.name.c_str(), job.hogels_x, job.hogels_y, job.method.name.c_str());
      return 0;
    }
    std::optional<hogel::HogelRect> rect = ParseRect(hogels_text);
    if (plan->parsed()) {
      std::printf("%s\n", hogel::FormatPlan(job, hogel::PlanJob(job, rect, /*detailed=*/true)).c_str());
      return 0;
    }
    hogel::RunOptions options;
    options.resume = resume;
    options.hogels = rect;
    options.threads = threads;
    options.show_progress = !quiet;
    options.log = !quiet;
    hogel::Progress progress;
    g_progress = &progress;
    std::signal(SIGINT, OnInterrupt);
    std::signal(SIGTERM, OnInterrupt);
    hogel::RunJob(job, options, &progress);
    return 0;
  } catch (const hogel::InputError& e) {
    std::fprintf(stderr, "hogel: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hogel: error: %s\n", e.what());
    return g_progress && g_progress->Cancelled() ? 130 : 1;
  }
}
