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
#include "reports/charts.h"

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

std::string Interval(const Spread& s, int digits) {
  return Fmt(s.mean, digits) + " [" + Fmt(s.min, digits) + ", " + Fmt(s.max, digits) + "]";
}

}  // namespace

std::vector<glm::dvec3> ProbeEyes(const PrintedHologram& h) {
  const Window& w = h.CanonicalWindow();
  const double d = std::max(300.0, 4 * std::max(h.Grid().nx, h.Grid().ny) * h.Grid().pitch_mm);
  std::vector<glm::dvec3> eyes;
  for (int fy : {0, 1, -1})
    for (int fx : {0, 1, -1}) {
      eyes.push_back(d * Window::Direction({0.7 * fx * w.tan_half_x, 0.7 * fy * w.tan_half_y}));
    }
  return eyes;
}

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

Spread Spread::Of(const std::vector<double>& v) {
  Spread s;
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= double(v.size());
  return s;
}

PairedDifference ComparePaired(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> d;
  for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) d.push_back(a[i] - b[i]);
  PairedDifference p;
  p.db = Spread::Of(d);
  p.beyond_spread = !d.empty() && (p.db.min > 0 || p.db.max < 0);
  return p;
}

int CheapestWithin(const std::vector<CompareRow>& rows, double db) {
  int best = -1;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (rows[i].floor_gap_db <= db && (best < 0 || rows[i].samples < rows[size_t(best)].samples))
      best = int(i);
  }
  return best;
}

double CostOverFloorDb(double psnr_vs_floor_db, double floor_psnr_db) {
  return 10 * std::log10(1 + std::pow(10.0, (floor_psnr_db - psnr_vs_floor_db) / 10));
}

CompareReport RunCompareReport(const Job& job, const std::string& dir, bool show_progress,
                               const std::vector<double>& details) {
  fs::create_directories(dir);
  CompareReport report;
  // Ground truth, the reference and every configuration but the simplified ones see the full mesh.
  Job full = job;
  full.scene.simplify = SimplifyMode::kNone;
  full.scene.simplify_target_error_mm.reset();
  full.scene.simplify_detail = 1.0;
  Job reference_job = full;
  reference_job.method = MethodOptions{};
  reference_job.method.name = MethodKind::kDirect;
  const std::string ref_dir = (fs::path(dir) / "runs" / "direct").string();
  const RunStats ref_stats = RunOrReuse(reference_job, ref_dir, show_progress);
  PrintedHologram reference = PrintedHologram::Open(ref_dir);
  const std::vector<HogelIndex> probes = ProbeHogels(job.hogels_x, job.hogels_y);
  report.eyes = ProbeEyes(reference);
  ViewOptions vo;
  vo.subsamples = report.subsamples = kDefaultSubsamples;
  const RayScene scene(BuildScene(full));
  const std::vector<ImageF> truths =
      GroundTruthViews(scene, reference.Grid(), reference.CanonicalWindow(), report.eyes, vo);
  const PrinterFloor floor =
      ComputePrinterFloor(scene, reference.Grid(), reference.CanonicalWindow(), report.eyes, vo,
                          truths, reference.QuantizationLevels());
  {
    for (size_t e = 0; e < report.eyes.size(); ++e) {
      const ViewMetrics m = CompareViews(floor.views[e], truths[e]);
      report.floor_psnr_db.push_back(m.psnr_db);
      report.floor_ssim.push_back(m.ssim);
    }
    report.floor_psnr = Spread::Of(report.floor_psnr_db);
    report.floor_ssim_spread = Spread::Of(report.floor_ssim);
    report.floor_supersample = floor.supersample;
    report.floor_converged = floor.converged;
  }
  std::vector<ImageF> ref_hogels;  // decoded once, compared with every configuration
  for (HogelIndex p : probes) ref_hogels.push_back(reference.DecodeHogel(p));
  auto measure_row = [&](CompareRow& row, const std::string& out) {
    row.samples = row.method.planes == Planes::kOrthogonal
                      ? row.stats.ortho_lattice_samples
                      : row.stats.samples_traced + row.stats.lines_culled;
    PrintedHologram h = PrintedHologram::Open(out);
    const std::vector<ImageF> views = SynthesizeViews(h, report.eyes, vo, nullptr);
    for (size_t e = 0; e < report.eyes.size(); ++e) {
      const ViewMetrics m = CompareViews(views[e], truths[e]);
      row.eye_psnr_db.push_back(m.psnr_db);
      row.eye_ssim.push_back(m.ssim);
    }
    std::vector<double> vs_floor, over_floor;
    for (size_t e = 0; e < report.eyes.size(); ++e) {
      vs_floor.push_back(SrgbPsnr(views[e], floor.views[e]));
      over_floor.push_back(CostOverFloorDb(vs_floor.back(), report.floor_psnr_db[e]));
    }
    row.psnr_vs_floor = Spread::Of(vs_floor);
    row.eye_over_floor_db = over_floor;
    row.over_floor_db = Spread::Of(over_floor);
    row.psnr = Spread::Of(row.eye_psnr_db);
    row.ssim = Spread::Of(row.eye_ssim);
    row.view_psnr_db = row.psnr.mean;
    row.floor_gap_db = row.over_floor_db.mean;
    for (size_t i = 0; i < probes.size(); ++i) {
      row.hogel_psnr_db += SrgbPsnr(h.DecodeHogel(probes[i]), ref_hogels[i]);
    }
    row.hogel_psnr_db /= double(probes.size());
  };
  std::vector<CompareRow>& rows = report.rows;
  for (const CompareConfig& config : CompareConfigurations(full, details)) {
    Job j = full;
    j.method = config.method;
    if (config.simplify_detail) {
      j.scene.simplify = SimplifyMode::kAuto;
      j.scene.simplify_detail = *config.simplify_detail;
    }
    const std::string& name = config.name;
    const std::string out = (fs::path(dir) / "runs" / name).string();
    CompareRow row;
    row.name = name;
    row.method = config.method;
    row.simplify_detail = config.simplify_detail;
    try {
      row.stats = RunOrReuse(j, out, show_progress);
    } catch (const InputError& e) {
      // A configuration this printer cannot take (e.g. an auto window finer than DPP level 9):
      // named on the page, the rest of the report goes on.
      report.refused.emplace_back(name, e.what());
      continue;
    }
    measure_row(row, out);
    rows.push_back(row);
  }
  {
    CompareRow row;
    row.name = "direct";
    row.method = reference_job.method;
    row.stats = ref_stats;
    measure_row(row, ref_dir);
    rows.push_back(row);
  }
  for (CompareRow& a : rows) {
    a.pareto = true;
    for (const CompareRow& b : rows) {
      if (&a != &b && b.samples <= a.samples && b.floor_gap_db <= a.floor_gap_db &&
          (b.samples < a.samples || b.floor_gap_db < a.floor_gap_db)) {
        a.pareto = false;
      }
    }
  }
  report.cheapest_near_floor = CheapestWithin(rows, kNearFloorDb);
  report.cheapest_close_to_floor = CheapestWithin(rows, kCloseToFloorDb);
  const std::vector<glm::dvec3>& eyes = report.eyes;
  // Charts and tables.
  // A chart of one measure against one cost, per family, with the front of that measure and cost.
  enum class Measure { kViewPsnr, kOverFloor, kHogelPsnr };
  auto chart = [&](const std::string& name, const std::string& title, const std::string& x_label,
                   auto cost, bool log_x, Measure what) {
    const char* y_label = what == Measure::kHogelPsnr ? "hogel-image PSNR against direct (dB)"
                          : what == Measure::kOverFloor
                              ? "cost over the printer floor (dB), min-max over eyes"
                              : "view PSNR against ground truth (dB), min-max over eyes";
    Chart c{name, title, x_label, y_label};
    c.log_x = log_x;
    auto value = [&](const CompareRow& r) {
      return what == Measure::kHogelPsnr   ? r.hogel_psnr_db
             : what == Measure::kOverFloor ? r.over_floor_db.mean
                                           : r.psnr.mean;
    };
    // Higher is better, except for the cost over the floor.
    auto better = [&](double a, double b) { return what == Measure::kOverFloor ? a < b : a > b; };
    const bool bars = what != Measure::kHogelPsnr;
    double lo = 0, hi = 0;
    for (const CompareRow& r : rows) {
      lo = lo == 0 ? cost(r) : std::min(lo, cost(r));
      hi = std::max(hi, cost(r));
    }
    // Each family's plain configurations, those on a simplified mesh and the adaptive ones.
    enum class Variant { kPlain, kSimplified, kAdaptive };
    auto variant_of = [](const CompareRow& r) {
      return r.simplify_detail             ? Variant::kSimplified
             : r.method.adaptive.Enabled() ? Variant::kAdaptive
                                           : Variant::kPlain;
    };
    for (MethodKind family : {MethodKind::kDirect, MethodKind::kTwoPlane, MethodKind::kDpp}) {
      for (Planes planes : {Planes::kPerHogel, Planes::kOrthogonal}) {
        for (Variant variant : {Variant::kPlain, Variant::kSimplified, Variant::kAdaptive}) {
          Series s{NameOf(family) + (planes == Planes::kOrthogonal ? " orthogonal planes" : "") +
                       (variant == Variant::kSimplified ? ", mesh simplified"
                        : variant == Variant::kAdaptive ? " adaptive"
                                                        : ""),
                   {},
                   {},
                   bars ? "pt 7 ps 1.3" : "points pt 7 ps 1.3"};
          for (const CompareRow& r : rows) {
            if (r.method.name != family || r.method.planes != planes || variant_of(r) != variant) {
              continue;
            }
            s.x.push_back(cost(r));
            s.y.push_back(value(r));
            if (bars) {
              const Spread& spread = what == Measure::kOverFloor ? r.over_floor_db : r.psnr;
              s.low.push_back(spread.min);
              s.high.push_back(spread.max);
            }
          }
          if (!s.x.empty()) c.series.push_back(s);
        }
      }
    }
    if (what == Measure::kHogelPsnr) return RenderChart(dir, c);
    // The front of this chart: no other configuration is cheaper and at least as good.
    std::vector<const CompareRow*> front_rows;
    for (const CompareRow& r : rows) {
      bool dominated = false;
      for (const CompareRow& o : rows) {
        dominated |= &o != &r && cost(o) <= cost(r) && !better(value(r), value(o)) &&
                     (cost(o) < cost(r) || better(value(o), value(r)));
      }
      if (!dominated) front_rows.push_back(&r);
    }
    std::sort(front_rows.begin(), front_rows.end(),
              [&](auto* x, auto* y) { return cost(*x) < cost(*y); });
    Series front{"Pareto front", {}, {}, "lines lw 2 dt 2"};
    for (const CompareRow* r : front_rows) {
      front.x.push_back(cost(*r));
      front.y.push_back(value(*r));
    }
    c.series.push_back(front);
    const double floor_y = what == Measure::kOverFloor ? 0.0 : report.floor_psnr.mean;
    const double near_y = what == Measure::kOverFloor ? kNearFloorDb : floor_y - kNearFloorDb;
    c.series.push_back(
        {"printer floor", {lo, hi}, {floor_y, floor_y}, "lines lw 2 lc rgb '#444444'"});
    c.series.push_back({"within " + Fmt(kNearFloorDb, 1) + " dB of the floor",
                        {lo, hi},
                        {near_y, near_y},
                        "lines lw 1 dt 3 lc rgb '#444444'"});
    return RenderChart(dir, c);
  };
  std::vector<std::vector<std::string>> table{
      {"configuration", "samples", "wall s", "bytes on disk", "bytes uncompressed",
       "view PSNR dB mean [min, max]", "view SSIM mean [min, max]", "PSNR against floor dB",
       "over floor dB", "hogel PSNR dB", "Pareto"}};
  nlohmann::json configurations = nlohmann::json::array();
  for (const CompareRow& r : rows) {
    table.push_back({r.name, std::to_string(r.samples), Fmt(r.stats.total_wall_s, 2),
                     std::to_string(r.stats.bytes_on_disk),
                     std::to_string(r.stats.bytes_uncompressed), Interval(r.psnr, 2),
                     Interval(r.ssim, 4), Interval(r.psnr_vs_floor, 2),
                     Interval(r.over_floor_db, 2), Fmt(r.hogel_psnr_db, 2), r.pareto ? "yes" : ""});
    configurations.push_back(
        {{"name", r.name},
         {"method", NameOf(r.method.name)},
         {"planes", NameOf(r.method.planes)},
         {"simplify_detail",
          r.simplify_detail ? nlohmann::json(*r.simplify_detail) : nlohmann::json()},
         {"adaptive_tolerance", r.method.adaptive.Enabled()
                                    ? nlohmann::json(r.method.adaptive.tolerance)
                                    : nlohmann::json()},
         {"triangles", r.stats.triangles},
         {"samples", r.samples},
         {"samples_traced", r.stats.samples_traced},
         {"total_wall_s", r.stats.total_wall_s},
         {"bytes_on_disk", r.stats.bytes_on_disk},
         {"bytes_uncompressed", r.stats.bytes_uncompressed},
         {"job_hash", r.stats.job_hash},
         {"view_psnr_db", r.psnr.mean},
         {"view_psnr_min_db", r.psnr.min},
         {"view_psnr_max_db", r.psnr.max},
         {"view_ssim", r.ssim.mean},
         {"view_ssim_min", r.ssim.min},
         {"view_ssim_max", r.ssim.max},
         {"eye_psnr_db", r.eye_psnr_db},
         {"eye_ssim", r.eye_ssim},
         {"over_floor_db", r.floor_gap_db},
         {"over_floor_max_db", r.over_floor_db.max},
         {"psnr_vs_floor_db", r.psnr_vs_floor.mean},
         {"hogel_psnr_db", r.hogel_psnr_db},
         {"pareto", r.pareto},
         {"stats", (fs::path("runs") / r.name / kStatsName).string()}});
  }
  nlohmann::json eye_list = nlohmann::json::array();
  for (const glm::dvec3& e : eyes) eye_list.push_back({e.x, e.y, e.z});
  const nlohmann::json j = {
      {"subsamples", report.subsamples},
      {"eyes_mm", eye_list},
      {"floor",
       {{"eye_psnr_db", report.floor_psnr_db},
        {"eye_ssim", report.floor_ssim},
        {"psnr_db", report.floor_psnr.mean},
        {"supersample", report.floor_supersample},
        {"converged", report.floor_converged}}},
      {"near_floor_db", kNearFloorDb},
      {"close_to_floor_db", kCloseToFloorDb},
      {"cheapest_close_to_floor",
       report.cheapest_close_to_floor >= 0
           ? nlohmann::json(rows[size_t(report.cheapest_close_to_floor)].name)
           : nlohmann::json(nullptr)},
      {"cheapest_near_floor", report.cheapest_near_floor >= 0
                                  ? nlohmann::json(rows[size_t(report.cheapest_near_floor)].name)
                                  : nlohmann::json(nullptr)},
      {"configurations", configurations},
      {"refused", report.refused}};
  WriteCsv((fs::path(dir) / "compare.csv").string(), table);
  WriteFileAtomically((fs::path(dir) / "compare.json").string(), j.dump(1) + "\n");
  // Which differences the eyes agree on: neighbours in closeness to the floor, paired eye by eye.
  std::vector<const CompareRow*> by_gap;
  for (const CompareRow& r : rows) by_gap.push_back(&r);
  std::stable_sort(by_gap.begin(), by_gap.end(),
                   [](auto* x, auto* y) { return x->floor_gap_db < y->floor_gap_db; });
  std::vector<std::vector<std::string>> pairs{
      {"closer to the floor", "farther", "cost over floor difference dB mean [min, max] over eyes",
       "view PSNR difference dB mean [min, max]", "larger than the spread"}};
  for (size_t i = 0; i + 1 < by_gap.size(); ++i) {
    const PairedDifference d =
        ComparePaired(by_gap[i + 1]->eye_over_floor_db, by_gap[i]->eye_over_floor_db);
    const PairedDifference v = ComparePaired(by_gap[i]->eye_psnr_db, by_gap[i + 1]->eye_psnr_db);
    pairs.push_back({by_gap[i]->name, by_gap[i + 1]->name, Interval(d.db, 2), Interval(v.db, 2),
                     d.beyond_spread ? "yes" : "no"});
  }
  WriteCsv((fs::path(dir) / "differences.csv").string(), pairs);
  std::string refused_text;
  for (const auto& [name, why] : report.refused) {
    refused_text += "<p>Not run: <b>" + HtmlEscape(name) + "</b>: " + HtmlEscape(why) + "</p>";
  }
  std::string floor_text =
      "<p>The printer floor — the same views of an ideal print of this printer (every printed "
      "pixel "
      "the mean radiance over its pencil, " +
      std::to_string(report.floor_supersample) + " x " + std::to_string(report.floor_supersample) +
      " lines, " +
      (report.floor_converged
           ? "where doubling the lines changed the views by less than 0.1 dB"
           : "not converged at the cap of " + std::to_string(kMaxFloorSupersample) + " x " +
                 std::to_string(kMaxFloorSupersample)) +
      ") — scores " + Interval(report.floor_psnr, 2) +
      " dB against ground truth: what the printer's "
      "hogel pitch and window cannot show. \"PSNR against floor\" compares a configuration's views "
      "with the floor's: its fidelity to the ideal print. \"Over floor\" is 10 log10(1 + "
      "MSE(views, "
      "floor) / MSE(floor, truth)) per eye: the PSNR a configuration would lose against ground "
      "truth if its departures from the ideal print added to the floor's own error. (Subtracting "
      "PSNRs instead would reward blur, which can soften the steps between hogels that dominate "
      "the floor's error and so score above the floor.) ";
  if (report.cheapest_near_floor >= 0) {
    const CompareRow& c = rows[size_t(report.cheapest_near_floor)];
    floor_text += "The cheapest configuration within " + Fmt(kNearFloorDb, 1) +
                  " dB of the floor is <b>" + HtmlEscape(c.name) + "</b> (" +
                  std::to_string(c.samples) + " samples, " + Fmt(c.floor_gap_db, 2) +
                  " dB over the floor).</p>";
  } else {
    floor_text += "No configuration comes within " + Fmt(kNearFloorDb, 1) + " dB of the floor.</p>";
  }
  if (report.cheapest_close_to_floor >= 0) {
    const CompareRow& c = rows[size_t(report.cheapest_close_to_floor)];
    floor_text += "<p>Within " + Fmt(kCloseToFloorDb, 1) + " dB, the cheapest is <b>" +
                  HtmlEscape(c.name) + "</b> (" + std::to_string(c.samples) + " samples, " +
                  Fmt(c.floor_gap_db, 2) + " dB over the floor).</p>";
  }
  // The seed's chapter-6 comparison: 2PP at W/4 against DPP at the level matched to it.
  const CompareRow *a = nullptr, *b = nullptr;
  for (const CompareRow& r : rows) {
    if (r.simplify_detail) continue;
    const MethodOptions& m = r.method;
    const int quarter = std::max(1, job.printer.slm_width_px / 4);
    if (m.name == MethodKind::kTwoPlane && m.planes == Planes::kPerHogel &&
        m.filter == Filter::kLanczos3 && m.window_x == quarter) {
      a = &r;
    }
    if (m.name == MethodKind::kDpp && m.planes == Planes::kPerHogel &&
        m.kernel == DppKernel::kLinear && m.frequency < 0 && !m.auto_resolution &&
        !m.adaptive.Enabled() && m.match_2pp_x == quarter) {
      b = &r;
    }
  }
  std::string ch6;
  if (a && b) {
    std::vector<std::vector<std::string>> t{{"", "2PP", "DPP", "DPP / 2PP"}};
    auto ratio = [](double x, double y) { return y > 0 ? Fmt(x / y, 3) : "-"; };
    t.push_back({"samples per hogel", std::to_string(a->stats.samples_per_hogel),
                 std::to_string(b->stats.samples_per_hogel),
                 ratio(double(b->stats.samples_per_hogel), double(a->stats.samples_per_hogel))});
    t.push_back({"storage uncompressed (bytes)", std::to_string(a->stats.bytes_uncompressed),
                 std::to_string(b->stats.bytes_uncompressed),
                 ratio(double(b->stats.bytes_uncompressed), double(a->stats.bytes_uncompressed))});
    t.push_back({"storage on disk (bytes)", std::to_string(a->stats.bytes_on_disk),
                 std::to_string(b->stats.bytes_on_disk),
                 ratio(double(b->stats.bytes_on_disk), double(a->stats.bytes_on_disk))});
    t.push_back({"generation time (s)", Fmt(a->stats.total_wall_s, 2),
                 Fmt(b->stats.total_wall_s, 2),
                 ratio(b->stats.total_wall_s, a->stats.total_wall_s)});
    t.push_back({"trace time (thread s)", Fmt(a->stats.trace_thread_s, 2),
                 Fmt(b->stats.trace_thread_s, 2),
                 ratio(b->stats.trace_thread_s, a->stats.trace_thread_s)});
    t.push_back({"view PSNR (dB)", Fmt(a->view_psnr_db, 2), Fmt(b->view_psnr_db, 2), ""});
    ch6 = "<p>" + a->name + " against " + b->name +
          ". The printed hogel images have the printer's "
          "size whatever the method, so storage of the printed files differs only by compression; "
          "the samples per hogel are what a kept light field would store.</p>" +
          HtmlTable(t);
  }
  WriteReportPage(
      (fs::path(dir) / "index.html").string(), "hogel report: compare",
      {{"Accuracy against cost",
        "<p>Each configuration of the job and the direct reference (every printer pixel traced), "
        "seen as a viewer sees it: views with " +
            std::to_string(report.subsamples) + " x " + std::to_string(report.subsamples) +
            " pixels per hogel (the eye resolves inside each hogel's "
            "aperture) from " +
            std::to_string(eyes.size()) +
            " eye positions — on axis, the four edges "
            "and the four corners of the viewing zone — against ground truth traced from the scene "
            "along the same lines. Points are the mean over the eyes, bars the smallest and "
            "largest. "
            "Hogel PSNR is the mean over " +
            std::to_string(probes.size()) +
            " hogel images against the "
            "direct run's (sRGB). Cost from each run's stats.json. The Pareto front of each chart "
            "joins "
            "the configurations that no other beats in both its cost and its measure; the table's "
            "Pareto column is the front of samples against the cost over the floor.</p>" +
            floor_text + refused_text +
            chart(
                "over_floor_vs_samples", "Cost over the printer floor against samples traced",
                "samples (lines or lattice samples)",
                [](const CompareRow& r) { return double(r.samples); }, true, Measure::kOverFloor) +
            chart(
                "over_floor_vs_time", "Cost over the printer floor against generation time",
                "wall time (s)", [](const CompareRow& r) { return r.stats.total_wall_s; }, false,
                Measure::kOverFloor) +
            chart(
                "psnr_vs_samples", "View accuracy against samples traced",
                "samples (lines or lattice samples)",
                [](const CompareRow& r) { return double(r.samples); }, true, Measure::kViewPsnr) +
            chart(
                "psnr_vs_time", "View accuracy against generation time", "wall time (s)",
                [](const CompareRow& r) { return r.stats.total_wall_s; }, false,
                Measure::kViewPsnr) +
            chart(
                "psnr_vs_bytes", "View accuracy against bytes on disk", "bytes on disk",
                [](const CompareRow& r) { return double(r.stats.bytes_on_disk); }, true,
                Measure::kViewPsnr) +
            chart(
                "hogel_psnr_vs_samples", "Hogel-image accuracy against samples traced",
                "samples (lines or lattice samples)",
                [](const CompareRow& r) { return double(r.samples); }, true, Measure::kHogelPsnr) +
            HtmlTable(table)},
       {"Which differences are larger than the spread",
        "<p>Configurations in order of their cost over the floor, each against the next: the "
        "difference eye by eye, and whether every eye agrees on its sign (then it is larger than "
        "the spread over the viewing zone; otherwise the eyes do not tell the two apart). The view "
        "PSNR difference against ground truth is shown beside it.</p>" +
            HtmlTable(pairs)},
       {"Seed chapter 6: 2PP against DPP", ch6}});
  return report;
}

}  // namespace hogel
