// hogel: the command line. Parses arguments, calls into jobs/, reports errors. Every error reaches
// the user as one clear message and a non-zero exit: 2 for bad input, 1 for runtime failures,
// 130 when interrupted.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <glm/vec3.hpp>

#include "common/error.h"
#include "common/progress.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "preview/preview_command.h"
#include "printers/profile.h"
#include "reports/compare.h"
#include "reports/sample_counts.h"
#include "reports/stability.h"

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
  hogel preview out/demo                    the view from on axis, with ground truth and error
  hogel preview out/demo --eye 40,0,300 --pupil 4 -o left.png
  hogel preview out/demo --sweep            views across the viewing zone: sheet, GIF, page, table
  hogel preview out/demo --hogel 8,8 --scale 1   one hogel image (DPP: with pencil boundaries)
  hogel report sample-counts --printer seed-2mm  Tables 6.1 and 6.2, analytic and measured
  hogel report compare jobs/duck.toml       2PP vs DPP configurations: accuracy against cost
  hogel report stability                    where the methods break down, and the refusals
)";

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
    throw hogel::InputError(option, "is \"" + text + "\"; expected " + std::to_string(count) +
                                        " comma-separated numbers");
  }
  return v;
}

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

  CLI::App* preview = app.add_subcommand("preview", "What a viewer sees, and how far it is from ground truth");
  std::string out_dir, eye_text, hogel_text, grid_text = "7x5", output, sweep_dir;
  double pupil = 0, distance = 0;
  int pupil_samples = 16, scale = 0;
  bool sweep = false, no_truth = false;
  preview->add_option("OUTDIR", out_dir, "output folder of a finished run")->required();
  preview->add_option("--eye", eye_text, "eye position X,Y,Z in mm (default on axis, 4 plate widths away)");
  preview->add_option("--pupil", pupil, "pupil diameter, mm (default 0: a pinhole)")->check(CLI::Range(0.0, 100.0));
  preview->add_option("--pupil-samples", pupil_samples, "points over the pupil")->check(CLI::Range(1, 1024));
  preview->add_option("--scale", scale, "image pixels per hogel (default: ~512 px wide)")->check(CLI::Range(0, 64));
  preview->add_option("-o,--output", output, "view image (default OUTDIR/preview.png)");
  preview->add_flag("--no-truth", no_truth, "skip ground truth and metrics");
  preview->add_flag("--sweep", sweep, "a grid of eye positions across the viewing zone");
  preview->add_option("--distance", distance, "sweep distance, mm")->check(CLI::Range(1.0, 1e7));
  preview->add_option("--grid", grid_text, "sweep grid COLSxROWS (default 7x5)");
  preview->add_option("--out-dir", sweep_dir, "sweep folder (default OUTDIR/preview)");
  preview->add_option("--hogel", hogel_text, "show hogel COL,ROW instead of a view");
  preview->add_flag("--quiet", quiet, "no progress display");

  CLI::App* report = app.add_subcommand("report", "Tables and charts comparing the sampling methods");
  report->require_subcommand(1);
  std::string report_dir, printer_name;
  CLI::App* counts = report->add_subcommand("sample-counts", "Seed Tables 6.1 and 6.2, analytic and measured");
  counts->add_option("--printer", printer_name, "also a printer profile's own window");
  counts->add_option("--out", report_dir, "report folder (default out/report-sample-counts)");
  CLI::App* compare = report->add_subcommand("compare", "Run a job under many configurations: accuracy against cost");
  compare->add_option("JOB", job_path, "job file (TOML)")->required();
  compare->add_option("--out", report_dir, "report folder (default OUTPUT_DIR-compare)");
  compare->add_flag("--quiet", quiet, "no progress display");
  CLI::App* stability = report->add_subcommand("stability", "Sweep the parameters where methods break down");
  stability->add_option("--out", report_dir, "report folder (default out/report-stability)");

  CLI11_PARSE(app, argc, argv);
  try {
    if (counts->parsed()) {
      std::optional<hogel::PrinterProfile> printer;
      if (!printer_name.empty()) {
        std::string path = hogel::FindPrinterFile(printer_name, ".");
        if (path.empty()) throw hogel::InputError("--printer", "names \"" + printer_name + "\", which is no profile");
        printer = hogel::LoadPrinter(path);
      }
      std::string dir = report_dir.empty() ? "out/report-sample-counts" : report_dir;
      hogel::WriteSampleCountsReport(dir, printer);
      std::printf("sample counts report: %s/index.html (table61.csv, table62.csv, sample_counts.json)\n", dir.c_str());
      return 0;
    }
    if (stability->parsed()) {
      std::string dir = report_dir.empty() ? "out/report-stability" : report_dir;
      auto rows = hogel::RunStabilityReport(dir);
      int refused = 0;
      for (const auto& r : rows) refused += r.refused;
      std::printf("stability report: %zu configurations, %d refused: %s/index.html\n", rows.size(), refused, dir.c_str());
      return 0;
    }
    if (compare->parsed()) {
      hogel::Job job = hogel::LoadJob(job_path);
      std::string dir = report_dir.empty() ? job.output.dir + "-compare" : report_dir;
      auto rows = hogel::RunCompareReport(job, dir, !quiet);
      std::printf("%-34s %12s %8s %12s %9s %9s %s\n", "configuration", "samples", "wall s", "bytes", "view dB", "hogel dB", "Pareto");
      for (const auto& r : rows) {
        std::printf("%-34s %12lld %8.2f %12lld %9.2f %9.2f %s\n", r.name.c_str(), (long long)r.samples,
                    r.stats.total_wall_s, (long long)r.stats.bytes_on_disk, r.view_psnr_db, r.hogel_psnr_db,
                    r.pareto ? "*" : "");
      }
      std::printf("compare report: %s/index.html\n", dir.c_str());
      return 0;
    }
    if (preview->parsed()) {
      hogel::PreviewOptions po;
      po.dir = out_dir;
      if (!eye_text.empty()) {
        auto e = ParseNumbers("--eye", eye_text, 3);
        po.eye = glm::dvec3(e[0], e[1], e[2]);
      }
      if (!hogel_text.empty()) {
        auto h = ParseNumbers("--hogel", hogel_text, 2);
        po.hogel = hogel::HogelIndex{int(h[0]), int(h[1])};
      }
      int cols = 0, rows = 0;
      char tail = 0;
      if (std::sscanf(grid_text.c_str(), "%dx%d%c", &cols, &rows, &tail) != 2 || cols < 1 ||
          rows < 1 || cols * rows > 400) {
        throw hogel::InputError("--grid", "is \"" + grid_text + "\"; expected COLSxROWS, e.g. 7x5");
      }
      po.sweep_columns = cols;
      po.sweep_rows = rows;
      po.pupil_mm = pupil;
      po.pupil_samples = pupil_samples;
      po.scale = scale;
      po.output = output;
      po.truth = !no_truth;
      po.sweep = sweep;
      po.distance_mm = distance;
      po.sweep_dir = sweep_dir;
      po.show_progress = !quiet;
      hogel::RunPreview(po);
      return 0;
    }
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
