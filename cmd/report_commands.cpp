// report sample-counts | compare | stability: tables and charts comparing the sampling methods.
#include <cstdio>
#include <memory>

#include "cmd/cli.h"
#include "common/error.h"
#include "common/parallel.h"
#include "common/text.h"
#include "jobs/job.h"
#include "printers/profile.h"
#include "reports/compare.h"
#include "reports/sample_counts.h"
#include "reports/stability.h"

namespace hogel::cmd {
namespace {

struct ReportArgs {
  std::string dir, printer, job, details;
  Common common;
};

int RunSampleCounts(const ReportArgs& a) {
  ThreadLimit limit(a.common.threads);
  std::optional<PrinterProfile> printer;
  if (!a.printer.empty()) {
    const std::string path = FindPrinterFile(a.printer, ".");
    if (path.empty()) {
      throw InputError("--printer", "names \"" + a.printer + "\", which is no profile");
    }
    printer = LoadPrinter(path);
  }
  const std::string dir = a.dir.empty() ? "out/report-sample-counts" : a.dir;
  WriteSampleCountsReport(dir, printer);
  if (!a.common.quiet) {
    std::printf(
        "sample counts report: %s/index.html (table61.csv, table62.csv, sample_counts.json)\n",
        dir.c_str());
  }
  return 0;
}

void PrintCompare(const CompareReport& result, const std::string& dir) {
  std::printf(
      "views: %dx%d pixels per hogel from %zu eyes, against ground truth; printer floor "
      "%.2f dB [%.2f, %.2f]\n",
      result.subsamples, result.subsamples, result.eyes.size(), result.floor_psnr.mean,
      result.floor_psnr.min, result.floor_psnr.max);
  std::printf("%-34s %12s %8s %12s %21s %9s %9s %s\n", "configuration", "samples", "wall s",
              "bytes", "view dB [min, max]", "> floor", "hogel dB", "Pareto");
  for (const auto& r : result.rows) {
    std::printf("%-34s %12lld %8.2f %12lld %7.2f [%5.2f, %5.2f] %9.2f %9.2f %s\n", r.name.c_str(),
                (long long)r.samples, r.stats.total_wall_s, (long long)r.stats.bytes_on_disk,
                r.psnr.mean, r.psnr.min, r.psnr.max, r.floor_gap_db, r.hogel_psnr_db,
                r.pareto ? "*" : "");
  }
  for (const auto& [name, why] : result.refused) {
    std::printf("not run: %s: %s\n", name.c_str(), why.c_str());
  }
  for (const auto& [db, index] : {std::pair{kNearFloorDb, result.cheapest_near_floor},
                                  std::pair{kCloseToFloorDb, result.cheapest_close_to_floor}}) {
    if (index >= 0) {
      std::printf("cheapest within %.1f dB of the floor: %s\n", db,
                  result.rows[size_t(index)].name.c_str());
    } else {
      std::printf("no configuration within %.1f dB of the floor\n", db);
    }
  }
  std::printf("compare report: %s/index.html\n", dir.c_str());
}

int RunCompare(const ReportArgs& a) {
  ThreadLimit limit(a.common.threads);
  const Job job = LoadJob(a.job);
  const std::string dir = a.dir.empty() ? job.output.dir + "-compare" : a.dir;
  std::vector<double> details;
  if (!a.details.empty()) details = ParseNumbers("--details", a.details, 0);
  for (double d : details) {
    if (!(d > 0 && d < 64)) {
      throw InputError("--details", "has " + Fmt(d, 3) + "; expected detail factors in (0, 64)");
    }
  }
  PrintCompare(RunCompareReport(job, dir, !a.common.quiet, details), dir);
  return 0;
}

int RunStability(const ReportArgs& a) {
  ThreadLimit limit(a.common.threads);
  const std::string dir = a.dir.empty() ? "out/report-stability" : a.dir;
  const auto rows = RunStabilityReport(dir);
  int refused = 0;
  for (const auto& r : rows) refused += r.refused;
  if (!a.common.quiet) {
    std::printf("stability report: %zu configurations, %d refused: %s/index.html\n", rows.size(),
                refused, dir.c_str());
  }
  return 0;
}

CLI::App* AddReport(CLI::App& app) {
  CLI::App* report =
      app.add_subcommand("report", "Tables and charts comparing the sampling methods");
  report->require_subcommand(1);
  report->footer(Footer(
      "  hogel report sample-counts --printer seed-2mm  Tables 6.1 and 6.2, analytic and measured\n"
      "  hogel report compare jobs/duck.toml       2PP vs DPP configurations: accuracy against "
      "cost\n"
      "  hogel report stability                    where the methods break down, and the "
      "refusals\n"));
  return report;
}

}  // namespace

std::vector<Command> AddReportCommands(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  CLI::App* report = AddReport(app);
  CLI::App* counts =
      report->add_subcommand("sample-counts", "Seed Tables 6.1 and 6.2, analytic and measured");
  AddText(counts, "--printer", &a->printer, "also a printer profile's own window");
  AddText(counts, "--out", &a->dir, "report folder (default out/report-sample-counts)");
  AddThreads(counts, &a->common);
  AddQuiet(counts, &a->common, "print nothing but errors");
  counts->footer(Footer("  hogel report sample-counts --printer seed-2mm --out /tmp/counts\n"));
  CLI::App* compare = report->add_subcommand(
      "compare", "Run a job under many configurations: accuracy against cost");
  compare->add_option("JOB", a->job, "job file (TOML)")->required();
  AddText(compare, "--out", &a->dir, "report folder (default OUTPUT_DIR-compare)");
  AddText(compare, "--details", &a->details,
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
  AddText(stability, "--out", &a->dir, "report folder (default out/report-stability)");
  AddThreads(stability, &a->common);
  AddQuiet(stability, &a->common, "print nothing but errors");
  stability->footer(Footer("  hogel report stability --out /tmp/stability\n"));
  return {{counts, [a] { return RunSampleCounts(*a); }},
          {compare, [a] { return RunCompare(*a); }},
          {stability, [a] { return RunStability(*a); }}};
}

}  // namespace hogel::cmd
