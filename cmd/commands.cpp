#include "cmd/commands.h"

#include <cmath>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <memory>
#include <optional>

#include <glm/vec3.hpp>

#include "common/error.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "preview/preview_command.h"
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

std::optional<HogelRect> ParseRect(const std::string& text) {
  if (text.empty()) return std::nullopt;
  HogelRect r;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d%c", &r.col0, &r.row0, &r.col1, &r.row1, &tail) != 4) {
    throw InputError("--hogels", "is \"" + text + "\"; expected COL0,ROW0,COL1,ROW1 "
                                        "(half-open, e.g. 0,0,8,8)");
  }
  return r;
}

// "X,Y,Z" -> numbers; throws InputError naming the option.
std::vector<double> ParseNumbers(const std::string& option, const std::string& text, size_t count) {
  std::vector<double> v;
  size_t start = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    std::string part = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    double x = std::strtod(part.c_str(), &end);
    if (part.empty() || *end != 0 || !std::isfinite(x)) break;
    v.push_back(x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (v.size() != count) {
    throw InputError(option, "is \"" + text + "\"; expected " + std::to_string(count) +
                                        " comma-separated numbers");
  }
  return v;
}


}  // namespace

Progress* RunningProgress() { return g_progress; }

std::vector<Command> AddJobCommands(CLI::App& app) {
  struct Args {
    std::string job, hogels;
    bool resume = false, quiet = false;
    int threads = 0;
  };
  auto a = std::make_shared<Args>();
  CLI::App* run = app.add_subcommand("run", "Render a job: hogel files, manifest.json, stats.json");
  run->add_option("JOB", a->job, "job file (TOML)")->required();
  run->add_flag("--resume", a->resume, "skip hogels whose files are complete and match the manifest");
  run->add_option("--hogels", a->hogels, "render only COL0,ROW0,COL1,ROW1 (half-open)");
  run->add_option("--threads", a->threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
  run->add_flag("--quiet", a->quiet, "no progress display and no stage log");
  CLI::App* plan = app.add_subcommand("plan", "Show what a job would produce, without rendering");
  plan->add_option("JOB", a->job, "job file (TOML)")->required();
  plan->add_option("--hogels", a->hogels, "plan only COL0,ROW0,COL1,ROW1 (half-open)");
  CLI::App* check = app.add_subcommand("check", "Validate a job and its printer profile");
  check->add_option("JOB", a->job, "job file (TOML)")->required();
  return {
      {run,
       [a] {
         std::signal(SIGINT, OnInterrupt);
         std::signal(SIGTERM, OnInterrupt);
         Job job = LoadJob(a->job);
         RunOptions options;
         options.resume = a->resume;
         options.hogels = ParseRect(a->hogels);
         options.threads = a->threads;
         options.show_progress = options.log = !a->quiet;
         options.before_writing = [] { g_writing = 1; };
         static Progress progress;
         g_progress = &progress;
         RunJob(job, options, &progress);
         return 0;
       }},
      {plan,
       [a] {
         Job job = LoadJob(a->job);
         std::printf("%s\n", FormatPlan(job, PlanJob(job, ParseRect(a->hogels), /*detailed=*/true)).c_str());
         return 0;
       }},
      {check, [a] {
         Job job = LoadJob(a->job);
         std::printf("%s: ok (printer %s, %dx%d hogels, method %s)\n", a->job.c_str(),
                     job.printer.name.c_str(), job.hogels_x, job.hogels_y, job.method.name.c_str());
         return 0;
       }}};
}

Command AddPreviewCommand(CLI::App& app) {
  struct Args {
    PreviewOptions o;
    std::string eye, hogel, grid = "7x5";
    bool no_truth = false, quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* p = app.add_subcommand("preview", "What a viewer sees, and how far it is from ground truth");
  p->add_option("OUTDIR", a->o.dir, "output folder of a finished run")->required();
  p->add_option("--eye", a->eye, "eye position X,Y,Z in mm (default on axis, 4 plate widths away)");
  p->add_option("--pupil", a->o.pupil_mm, "pupil diameter, mm (default 0: a pinhole)")->check(CLI::Range(0.0, 100.0));
  p->add_option("--pupil-samples", a->o.pupil_samples, "points over the pupil")->check(CLI::Range(1, 1024));
  p->add_option("--scale", a->o.scale, "image pixels per hogel (default: ~512 px wide)")->check(CLI::Range(0, 64));
  p->add_option("-o,--output", a->o.output, "view image (default OUTDIR/preview.png)");
  p->add_flag("--no-truth", a->no_truth, "skip ground truth and metrics");
  p->add_flag("--sweep", a->o.sweep, "a grid of eye positions across the viewing zone");
  p->add_option("--distance", a->o.distance_mm, "sweep distance, mm")->check(CLI::Range(1.0, 1e7));
  p->add_option("--grid", a->grid, "sweep grid COLSxROWS (default 7x5)");
  p->add_option("--out-dir", a->o.sweep_dir, "sweep folder (default OUTDIR/preview)");
  p->add_option("--hogel", a->hogel, "show hogel COL,ROW instead of a view");
  p->add_flag("--quiet", a->quiet, "no progress display");
  return {p, [a] {
            PreviewOptions o = a->o;
            if (!a->eye.empty()) {
              auto e = ParseNumbers("--eye", a->eye, 3);
              o.eye = glm::dvec3(e[0], e[1], e[2]);
            }
            if (!a->hogel.empty()) {
              auto h = ParseNumbers("--hogel", a->hogel, 2);
              o.hogel = HogelIndex{int(h[0]), int(h[1])};
            }
            char tail = 0;
            if (std::sscanf(a->grid.c_str(), "%dx%d%c", &o.sweep_columns, &o.sweep_rows, &tail) != 2 ||
                o.sweep_columns < 1 || o.sweep_rows < 1 || o.sweep_columns * o.sweep_rows > 400) {
              throw InputError("--grid", "is \"" + a->grid + "\"; expected COLSxROWS, e.g. 7x5");
            }
            o.truth = !a->no_truth;
            o.show_progress = !a->quiet;
            RunPreview(o);
            return 0;
          }};
}

std::vector<Command> AddReportCommands(CLI::App& app) {
  struct Args {
    std::string dir, printer, job;
    bool quiet = false;
  };
  auto a = std::make_shared<Args>();
  CLI::App* report = app.add_subcommand("report", "Tables and charts comparing the sampling methods");
  report->require_subcommand(1);
  CLI::App* counts = report->add_subcommand("sample-counts", "Seed Tables 6.1 and 6.2, analytic and measured");
  counts->add_option("--printer", a->printer, "also a printer profile's own window");
  counts->add_option("--out", a->dir, "report folder (default out/report-sample-counts)");
  CLI::App* compare = report->add_subcommand("compare", "Run a job under many configurations: accuracy against cost");
  compare->add_option("JOB", a->job, "job file (TOML)")->required();
  compare->add_option("--out", a->dir, "report folder (default OUTPUT_DIR-compare)");
  compare->add_flag("--quiet", a->quiet, "no progress display");
  CLI::App* stability = report->add_subcommand("stability", "Sweep the parameters where methods break down");
  stability->add_option("--out", a->dir, "report folder (default out/report-stability)");
  return {
      {counts,
       [a] {
         std::optional<PrinterProfile> printer;
         if (!a->printer.empty()) {
           std::string path = FindPrinterFile(a->printer, ".");
           if (path.empty()) throw InputError("--printer", "names \"" + a->printer + "\", which is no profile");
           printer = LoadPrinter(path);
         }
         std::string dir = a->dir.empty() ? "out/report-sample-counts" : a->dir;
         WriteSampleCountsReport(dir, printer);
         std::printf("sample counts report: %s/index.html (table61.csv, table62.csv, sample_counts.json)\n", dir.c_str());
         return 0;
       }},
      {compare,
       [a] {
         Job job = LoadJob(a->job);
         std::string dir = a->dir.empty() ? job.output.dir + "-compare" : a->dir;
         auto rows = RunCompareReport(job, dir, !a->quiet);
         std::printf("%-34s %12s %8s %12s %9s %9s %s\n", "configuration", "samples", "wall s", "bytes",
                     "view dB", "hogel dB", "Pareto");
         for (const auto& r : rows) {
           std::printf("%-34s %12lld %8.2f %12lld %9.2f %9.2f %s\n", r.name.c_str(), (long long)r.samples,
                       r.stats.total_wall_s, (long long)r.stats.bytes_on_disk, r.view_psnr_db,
                       r.hogel_psnr_db, r.pareto ? "*" : "");
         }
         std::printf("compare report: %s/index.html\n", dir.c_str());
         return 0;
       }},
      {stability, [a] {
         std::string dir = a->dir.empty() ? "out/report-stability" : a->dir;
         auto rows = RunStabilityReport(dir);
         int refused = 0;
         for (const auto& r : rows) refused += r.refused;
         std::printf("stability report: %zu configurations, %d refused: %s/index.html\n", rows.size(),
                     refused, dir.c_str());
         return 0;
       }}};
}

}  // namespace hogel::cmd
