#include "reports/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/progress.h"
#include "formats/output_dir.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "pipeline/auto_resolution.h"
#include "pipeline/ray_scene.h"
#include "preview/hologram.h"
#include "preview/views.h"
#include "reports/compare_pages.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

RunStats RunOrReuse(Job job, const std::string& out, bool show_progress) {
  job.output.dir = out;
  const std::string stats_path = out + "/" + kStatsName;
  if (fs::exists(stats_path)) {
    try {
      RunStats s = ReadStats(stats_path);
      if (s.job_hash == JobHashWithScene(job)) return s;
    } catch (const std::exception&) {
      // Unreadable: run again.
    }
  }
  RunOptions o;
  o.show_progress = show_progress;
  o.log = false;
  Progress progress;
  return RunJob(job, o, &progress);
}

std::vector<HogelIndex> ProbeHogels(int nx, int ny) {
  std::vector<HogelIndex> probes;
  for (int r : {ny / 4, ny / 2, (3 * ny) / 4})
    for (int c : {nx / 4, nx / 2, (3 * nx) / 4}) probes.push_back({c, r});
  return probes;
}

// 2 -> "2", 0.5 -> "0.5", 1.25 -> "1.25": for configuration names.
std::string ShortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

std::vector<CompareConfig> CompareConfigurations(const Job& job,
                                                 const std::vector<double>& details) {
  const int w = job.printer.slm_width_px, h = job.printer.slm_height_px;
  std::vector<CompareConfig> out;
  auto two = [&](int div, Filter filter, Planes planes) {
    MethodOptions m;
    m.name = MethodKind::kTwoPlane;
    m.window_x = std::max(1, w / div);
    m.window_y = std::max(1, h / div);
    m.filter = filter;
    m.planes = planes;
    out.push_back({"2pp-" + std::to_string(m.window_x) + "x" + std::to_string(m.window_y) + "-" +
                       NameOf(filter) + (planes == Planes::kOrthogonal ? "-ortho" : ""),
                   m, std::nullopt});
  };
  auto dpp = [&](int div, DppKernel kernel, Planes planes) {
    MethodOptions m;
    m.name = MethodKind::kDpp;
    m.match_2pp_x = std::max(1, w / div);
    m.match_2pp_y = std::max(1, h / div);
    m.kernel = kernel;
    m.planes = planes;
    out.push_back({"dpp-match" + std::to_string(m.match_2pp_x) + "x" +
                       std::to_string(m.match_2pp_y) + "-" + NameOf(kernel) +
                       (planes == Planes::kOrthogonal ? "-ortho" : ""),
                   m, std::nullopt});
  };
  for (int div : {8, 4, 2}) two(div, Filter::kLanczos3, Planes::kPerHogel);
  two(4, Filter::kBilinear, Planes::kPerHogel);
  two(4, Filter::kNearest, Planes::kPerHogel);
  for (int div : {8, 4, 2}) dpp(div, DppKernel::kLinear, Planes::kPerHogel);
  dpp(4, DppKernel::kConstant, Planes::kPerHogel);
  two(4, Filter::kLanczos3, Planes::kOrthogonal);
  dpp(4, DppKernel::kLinear, Planes::kOrthogonal);
  // Depth-corrected reconstruction (pipeline/resample.h): the coarse windows where it matters.
  for (int div : {8, 4}) two(div, Filter::kDepth, Planes::kPerHogel);
  dpp(8, DppKernel::kDepth, Planes::kPerHogel);
  // The resolution chosen from the scene's depth (pipeline/auto_resolution.h), at the default
  // detail and at half and twice it, and with depth-corrected reconstruction.
  auto automatic = [&](MethodKind name, double detail, Filter filter, DppKernel kernel) {
    MethodOptions m;
    m.name = name;
    m.auto_resolution = true;
    m.detail = detail;
    m.filter = filter;
    m.kernel = kernel;
    out.push_back({std::string(NameOf(name)) + "-auto-detail" + ShortNumber(detail) + "-" +
                       (name == MethodKind::kDpp ? NameOf(kernel) : NameOf(filter)),
                   m, std::nullopt});
  };
  const std::vector<double> auto_details =
      details.empty()
          ? std::vector<double>{kDefaultDetail, 0.5 * kDefaultDetail, 2 * kDefaultDetail}
          : details;
  for (double detail : auto_details)
    automatic(MethodKind::kTwoPlane, detail, Filter::kLanczos3, DppKernel::kLinear);
  automatic(MethodKind::kTwoPlane, 0.5 * kDefaultDetail, Filter::kDepth, DppKernel::kLinear);
  automatic(MethodKind::kDpp, kDefaultDetail, Filter::kLanczos3, DppKernel::kLinear);
  // Adaptive DPP (pipeline/adaptive_dpp.h) at two tolerances, beside uniform DPP at the same
  // finest level: the seed's level for the W/4 window (the smallest as fine as its pixels).
  const int level = MatchLevel(Window::FromFov(job.printer.fov_x_deg, job.printer.fov_y_deg,
                                               std::max(1, w / 4), std::max(1, h / 4)));
  if (level > 0) {
    MethodOptions m;
    m.name = MethodKind::kDpp;
    m.frequency = 1 << level;
    m.kernel = DppKernel::kLinear;
    const std::string uniform = "dpp-level" + std::to_string(level) + "-linear";
    out.push_back({uniform, m, std::nullopt});
    for (double tolerance : {0.01, 0.04}) {
      m.adaptive.max_level = level;
      m.adaptive.min_level = m.adaptive.CoarseLevel();
      m.adaptive.tolerance = tolerance;
      out.push_back({uniform + "-adaptive" + ShortNumber(tolerance), m, std::nullopt});
    }
  }
  // What name = "auto" runs: the method planner's choice at its default target
  // (jobs/method_planner.h), so the page shows it against what the exhaustive list finds.
  MethodOptions planned;
  planned.planner.enabled = true;
  out.push_back(
      {"auto-planner-" + ShortNumber(kDefaultWithinFloorDb) + "dB", planned, std::nullopt});
  if (!job.scene.mesh.empty()) {
    // The 2PP W/4 Lanczos-3 configuration on a simplified mesh.
    const auto base = std::find_if(out.begin(), out.end(), [&](const CompareConfig& c) {
      return c.method.name == MethodKind::kTwoPlane && c.method.filter == Filter::kLanczos3 &&
             c.method.planes == Planes::kPerHogel && !c.method.auto_resolution &&
             c.method.window_x == std::max(1, w / 4);
    });
    const CompareConfig quarter = *base;
    for (double detail : {1.0, 0.25}) {
      out.push_back(
          {quarter.name + "-simplify-detail" + ShortNumber(detail), quarter.method, detail});
    }
  }
  return out;
}

namespace {

// What every configuration is measured against: ground truth, the printer floor, and the
// direct reference's probe hogels.
struct Baseline {
  std::string ref_dir;
  RunStats ref_stats;
  MethodOptions ref_method;
  std::vector<HogelIndex> probes;
  std::vector<ImageF> ref_hogels;  // decoded once, compared with every configuration
  ViewOptions vo;
  std::vector<ImageF> truths;
  PrinterFloor floor;
};

// The job on its full mesh: ground truth, the reference and every configuration but the
// simplified ones see it.
Job FullMesh(const Job& job) {
  Job full = job;
  full.scene = job.scene.Unsimplified();
  return full;
}

Baseline MeasureBaseline(const Job& full, const std::string& dir, bool show_progress,
                         CompareReport* report) {
  Baseline b;
  Job reference_job = full;
  reference_job.method = MethodOptions{};
  reference_job.method.name = MethodKind::kDirect;
  b.ref_method = reference_job.method;
  b.ref_dir = (fs::path(dir) / "runs" / "direct").string();
  b.ref_stats = RunOrReuse(reference_job, b.ref_dir, show_progress);
  PrintedHologram reference = PrintedHologram::Open(b.ref_dir);
  b.probes = ProbeHogels(full.hogels_x, full.hogels_y);
  report->eyes = ProbeEyes(reference.Grid(), reference.CanonicalWindow());
  b.vo.subsamples = report->subsamples = kDefaultSubsamples;
  const RayScene scene(BuildScene(full));
  b.truths =
      GroundTruthViews(scene, reference.Grid(), reference.CanonicalWindow(), report->eyes, b.vo);
  b.floor = ComputePrinterFloor(scene, reference.Grid(), reference.CanonicalWindow(), report->eyes,
                                b.vo, b.truths, reference.QuantizationLevels());
  for (size_t e = 0; e < report->eyes.size(); ++e) {
    const ViewMetrics m = CompareViews(b.floor.views[e], b.truths[e]);
    report->floor_psnr_db.push_back(m.psnr_db);
    report->floor_ssim.push_back(m.ssim);
  }
  report->floor_psnr = Spread::Of(report->floor_psnr_db);
  report->floor_ssim_spread = Spread::Of(report->floor_ssim);
  report->floor_supersample = b.floor.supersample;
  report->floor_converged = b.floor.converged;
  for (HogelIndex p : b.probes) b.ref_hogels.push_back(reference.DecodeHogel(p));
  return b;
}

// A row's views against ground truth and the floor, and its probe hogels against the reference.
void MeasureRow(const Baseline& b, const CompareReport& report, const std::string& out,
                CompareRow* row) {
  row->samples = row->method.planes == Planes::kOrthogonal
                     ? row->stats.ortho_lattice_samples
                     : row->stats.samples_traced + row->stats.lines_culled;
  PrintedHologram h = PrintedHologram::Open(out);
  const std::vector<ImageF> views = SynthesizeViews(h, report.eyes, b.vo, nullptr);
  std::vector<double> vs_floor, over_floor;
  for (size_t e = 0; e < report.eyes.size(); ++e) {
    const ViewMetrics m = CompareViews(views[e], b.truths[e]);
    row->eye_psnr_db.push_back(m.psnr_db);
    row->eye_ssim.push_back(m.ssim);
    vs_floor.push_back(SrgbPsnr(views[e], b.floor.views[e]));
    over_floor.push_back(CostOverFloorFromPsnr(vs_floor.back(), report.floor_psnr_db[e]));
  }
  row->psnr_vs_floor = Spread::Of(vs_floor);
  row->eye_over_floor_db = over_floor;
  row->over_floor_db = Spread::Of(over_floor);
  row->psnr = Spread::Of(row->eye_psnr_db);
  row->ssim = Spread::Of(row->eye_ssim);
  row->view_psnr_db = row->psnr.mean;
  row->floor_gap_db = row->over_floor_db.mean;
  for (size_t i = 0; i < b.probes.size(); ++i) {
    row->hogel_psnr_db += SrgbPsnr(h.DecodeHogel(b.probes[i]), b.ref_hogels[i]);
  }
  row->hogel_psnr_db /= double(b.probes.size());
}

// One configuration run (or reused) and measured; nullopt, and a line in report->refused, when
// the printer cannot take it (an auto window finer than DPP level 9): the rest goes on.
std::optional<CompareRow> MeasureConfiguration(const Job& full, const CompareConfig& config,
                                               const std::string& dir, bool show_progress,
                                               const Baseline& b, CompareReport* report) {
  Job j = full;
  j.method = config.method;
  if (config.simplify_detail) {
    j.scene.simplify = SimplifyMode::kAuto;
    j.scene.simplify_detail = *config.simplify_detail;
  }
  const std::string out = (fs::path(dir) / "runs" / config.name).string();
  CompareRow row;
  row.name = config.name;
  row.method = config.method;
  row.simplify_detail = config.simplify_detail;
  try {
    row.stats = RunOrReuse(j, out, show_progress);
  } catch (const InputError& e) {
    report->refused.emplace_back(config.name, e.what());
    return std::nullopt;
  }
  MeasureRow(b, *report, out, &row);
  return row;
}

// The table's Pareto column: no other row has as few samples and is as close to the floor.
void MarkParetoFront(std::vector<CompareRow>* rows) {
  for (CompareRow& a : *rows) {
    a.pareto = true;
    for (const CompareRow& b : *rows) {
      if (&a != &b && b.samples <= a.samples && b.floor_gap_db <= a.floor_gap_db &&
          (b.samples < a.samples || b.floor_gap_db < a.floor_gap_db)) {
        a.pareto = false;
      }
    }
  }
}

}  // namespace

CompareReport RunCompareReport(const Job& job, const std::string& dir, bool show_progress,
                               const std::vector<double>& details) {
  fs::create_directories(dir);
  CompareReport report;
  const Job full = FullMesh(job);
  const Baseline baseline = MeasureBaseline(full, dir, show_progress, &report);
  for (const CompareConfig& config : CompareConfigurations(full, details)) {
    std::optional<CompareRow> row =
        MeasureConfiguration(full, config, dir, show_progress, baseline, &report);
    if (row) report.rows.push_back(std::move(*row));
  }
  CompareRow reference;
  reference.name = "direct";
  reference.method = baseline.ref_method;
  reference.stats = baseline.ref_stats;
  MeasureRow(baseline, report, baseline.ref_dir, &reference);
  report.rows.push_back(reference);
  MarkParetoFront(&report.rows);
  report.cheapest_near_floor = CheapestWithin(report.rows, kNearFloorDb);
  report.cheapest_close_to_floor = CheapestWithin(report.rows, kCloseToFloorDb);
  WriteCompareOutputs(job, report, baseline.probes.size(), dir);
  return report;
}

}  // namespace hogel
