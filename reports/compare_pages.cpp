// The compare report's outputs from its measured rows: the charts (one measure against one cost,
// per family, with that chart's Pareto front, the floor and the near-floor line), the table, the
// JSON, the paired differences, the floor's explanation, the seed's chapter-6 table and the page.
#include <algorithm>
#include <filesystem>
#include <functional>

#include <nlohmann/json.hpp>

#include "common/text.h"
#include "formats/output_dir.h"
#include "preview/views.h"
#include "reports/charts.h"
#include "reports/compare_pages.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string Interval(const Spread& s, int digits) {
  return Fmt(s.mean, digits) + " [" + Fmt(s.min, digits) + ", " + Fmt(s.max, digits) + "]";
}

enum class Measure { kViewPsnr, kOverFloor, kHogelPsnr };

// One chart: `measure` against `cost` over the rows.
struct ChartSpec {
  std::string name, title, x_label;
  std::function<double(const CompareRow&)> cost;
  bool log_x = false;
  Measure measure = Measure::kViewPsnr;

  double Value(const CompareRow& r) const {
    return measure == Measure::kHogelPsnr   ? r.hogel_psnr_db
           : measure == Measure::kOverFloor ? r.over_floor_db.mean
                                            : r.psnr.mean;
  }
  // Higher is better, except for the cost over the floor.
  bool Better(double a, double b) const { return measure == Measure::kOverFloor ? a < b : a > b; }
  bool Bars() const { return measure != Measure::kHogelPsnr; }
};

// Each family's plain configurations, those on a simplified mesh and the adaptive ones: a series
// each, per method and planes.
void AddFamilySeries(const ChartSpec& spec, const std::vector<CompareRow>& rows, Chart* c) {
  enum class Variant { kPlain, kSimplified, kAdaptive, kPlanned };
  auto variant_of = [](const CompareRow& r) {
    return r.method.planner.enabled      ? Variant::kPlanned
           : r.simplify_detail           ? Variant::kSimplified
           : r.method.adaptive.Enabled() ? Variant::kAdaptive
                                         : Variant::kPlain;
  };
  for (MethodKind family : {MethodKind::kDirect, MethodKind::kTwoPlane, MethodKind::kDpp}) {
    for (Planes planes : {Planes::kPerHogel, Planes::kOrthogonal}) {
      for (Variant variant :
           {Variant::kPlain, Variant::kSimplified, Variant::kAdaptive, Variant::kPlanned}) {
        // The planner's row holds a placeholder method until its run has chosen: one series.
        Series s{variant == Variant::kPlanned
                     ? std::string("name = auto (the planner's choice)")
                     : NameOf(family) +
                           (planes == Planes::kOrthogonal ? " orthogonal planes" : "") +
                           (variant == Variant::kSimplified ? ", mesh simplified"
                            : variant == Variant::kAdaptive ? " adaptive"
                                                            : ""),
                 {},
                 {},
                 spec.Bars() ? "pt 7 ps 1.3" : "points pt 7 ps 1.3"};
        for (const CompareRow& r : rows) {
          if (r.method.name != family || r.method.planes != planes || variant_of(r) != variant) {
            continue;
          }
          s.x.push_back(spec.cost(r));
          s.y.push_back(spec.Value(r));
          if (spec.Bars()) {
            const Spread& spread = spec.measure == Measure::kOverFloor ? r.over_floor_db : r.psnr;
            s.low.push_back(spread.min);
            s.high.push_back(spread.max);
          }
        }
        if (!s.x.empty()) c->series.push_back(s);
      }
    }
  }
}

// The front of this chart: no other configuration is cheaper and at least as good.
Series FrontSeries(const ChartSpec& spec, const std::vector<CompareRow>& rows) {
  std::vector<const CompareRow*> front_rows;
  for (const CompareRow& r : rows) {
    bool dominated = false;
    for (const CompareRow& o : rows) {
      dominated |= &o != &r && spec.cost(o) <= spec.cost(r) &&
                   !spec.Better(spec.Value(r), spec.Value(o)) &&
                   (spec.cost(o) < spec.cost(r) || spec.Better(spec.Value(o), spec.Value(r)));
    }
    if (!dominated) front_rows.push_back(&r);
  }
  std::sort(front_rows.begin(), front_rows.end(),
            [&](auto* x, auto* y) { return spec.cost(*x) < spec.cost(*y); });
  Series front{"Pareto front", {}, {}, "lines lw 2 dt 2"};
  for (const CompareRow* r : front_rows) {
    front.x.push_back(spec.cost(*r));
    front.y.push_back(spec.Value(*r));
  }
  return front;
}

std::string CompareChart(const std::string& dir, const CompareReport& report,
                         const ChartSpec& spec) {
  const char* y_label = spec.measure == Measure::kHogelPsnr ? "hogel-image PSNR against direct (dB)"
                        : spec.measure == Measure::kOverFloor
                            ? "cost over the printer floor (dB), min-max over eyes"
                            : "view PSNR against ground truth (dB), min-max over eyes";
  Chart c{spec.name, spec.title, spec.x_label, y_label};
  c.log_x = spec.log_x;
  double lo = 0, hi = 0;
  for (const CompareRow& r : report.rows) {
    lo = lo == 0 ? spec.cost(r) : std::min(lo, spec.cost(r));
    hi = std::max(hi, spec.cost(r));
  }
  AddFamilySeries(spec, report.rows, &c);
  if (spec.measure == Measure::kHogelPsnr) return RenderChart(dir, c);
  c.series.push_back(FrontSeries(spec, report.rows));
  const double floor_y = spec.measure == Measure::kOverFloor ? 0.0 : report.floor_psnr.mean;
  const double near_y = spec.measure == Measure::kOverFloor ? kNearFloorDb : floor_y - kNearFloorDb;
  c.series.push_back(
      {"printer floor", {lo, hi}, {floor_y, floor_y}, "lines lw 2 lc rgb '#444444'"});
  c.series.push_back({"within " + Fmt(kNearFloorDb, 1) + " dB of the floor",
                      {lo, hi},
                      {near_y, near_y},
                      "lines lw 1 dt 3 lc rgb '#444444'"});
  return RenderChart(dir, c);
}

std::string Charts(const std::string& dir, const CompareReport& report) {
  auto samples = [](const CompareRow& r) { return double(r.samples); };
  auto wall = [](const CompareRow& r) { return r.stats.total_wall_s; };
  auto bytes = [](const CompareRow& r) { return double(r.stats.bytes_on_disk); };
  const std::string kSamples = "samples (lines or lattice samples)";
  const std::vector<ChartSpec> specs = {
      {"over_floor_vs_samples", "Cost over the printer floor against samples traced", kSamples,
       samples, true, Measure::kOverFloor},
      {"over_floor_vs_time", "Cost over the printer floor against generation time", "wall time (s)",
       wall, false, Measure::kOverFloor},
      {"psnr_vs_samples", "View accuracy against samples traced", kSamples, samples, true,
       Measure::kViewPsnr},
      {"psnr_vs_time", "View accuracy against generation time", "wall time (s)", wall, false,
       Measure::kViewPsnr},
      {"psnr_vs_bytes", "View accuracy against bytes on disk", "bytes on disk", bytes, true,
       Measure::kViewPsnr},
      {"hogel_psnr_vs_samples", "Hogel-image accuracy against samples traced", kSamples, samples,
       true, Measure::kHogelPsnr}};
  std::string out;
  for (const ChartSpec& spec : specs) out += CompareChart(dir, report, spec);
  return out;
}

std::vector<std::vector<std::string>> Table(const std::vector<CompareRow>& rows) {
  std::vector<std::vector<std::string>> table{
      {"configuration", "samples", "wall s", "bytes on disk", "bytes uncompressed",
       "view PSNR dB mean [min, max]", "view SSIM mean [min, max]", "PSNR against floor dB",
       "over floor dB", "hogel PSNR dB", "Pareto"}};
  for (const CompareRow& r : rows) {
    table.push_back({r.name, std::to_string(r.samples), Fmt(r.stats.total_wall_s, 2),
                     std::to_string(r.stats.bytes_on_disk),
                     std::to_string(r.stats.bytes_uncompressed), Interval(r.psnr, 2),
                     Interval(r.ssim, 4), Interval(r.psnr_vs_floor, 2),
                     Interval(r.over_floor_db, 2), Fmt(r.hogel_psnr_db, 2), r.pareto ? "yes" : ""});
  }
  return table;
}

nlohmann::json RowJson(const CompareRow& r) {
  return {{"name", r.name},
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
          {"stats", (fs::path("runs") / r.name / kStatsName).string()}};
}

nlohmann::json ReportJson(const CompareReport& report) {
  nlohmann::json configurations = nlohmann::json::array();
  for (const CompareRow& r : report.rows) configurations.push_back(RowJson(r));
  nlohmann::json eye_list = nlohmann::json::array();
  for (const glm::dvec3& e : report.eyes) eye_list.push_back({e.x, e.y, e.z});
  auto name_of = [&](int index) {
    return index >= 0 ? nlohmann::json(report.rows[size_t(index)].name) : nlohmann::json(nullptr);
  };
  return {{"subsamples", report.subsamples},
          {"eyes_mm", eye_list},
          {"floor",
           {{"eye_psnr_db", report.floor_psnr_db},
            {"eye_ssim", report.floor_ssim},
            {"psnr_db", report.floor_psnr.mean},
            {"supersample", report.floor_supersample},
            {"converged", report.floor_converged}}},
          {"near_floor_db", kNearFloorDb},
          {"close_to_floor_db", kCloseToFloorDb},
          {"cheapest_close_to_floor", name_of(report.cheapest_close_to_floor)},
          {"cheapest_near_floor", name_of(report.cheapest_near_floor)},
          {"configurations", configurations},
          {"refused", report.refused}};
}

// Which differences the eyes agree on: neighbours in closeness to the floor, paired eye by eye.
std::vector<std::vector<std::string>> Differences(const std::vector<CompareRow>& rows) {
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
  return pairs;
}

std::string Cheapest(const CompareReport& report, int index, double db, const char* opening,
                     const char* closing) {
  const CompareRow& c = report.rows[size_t(index)];
  return opening + Fmt(db, 1) + closing + HtmlEscape(c.name) + "</b> (" +
         std::to_string(c.samples) + " samples, " + Fmt(c.floor_gap_db, 2) +
         " dB over the floor).</p>";
}

// What the printer floor is, and the cheapest configurations near it.
std::string FloorText(const CompareReport& report) {
  std::string text =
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
    text += Cheapest(report, report.cheapest_near_floor, kNearFloorDb,
                     "The cheapest configuration within ", " dB of the floor is <b>");
  } else {
    text += "No configuration comes within " + Fmt(kNearFloorDb, 1) + " dB of the floor.</p>";
  }
  if (report.cheapest_close_to_floor >= 0) {
    text += Cheapest(report, report.cheapest_close_to_floor, kCloseToFloorDb, "<p>Within ",
                     " dB, the cheapest is <b>");
  }
  for (const auto& [name, why] : report.refused) {
    text += "<p>Not run: <b>" + HtmlEscape(name) + "</b>: " + HtmlEscape(why) + "</p>";
  }
  return text;
}

// The seed's chapter-6 comparison: 2PP at W/4 against DPP at the level matched to it.
std::string Chapter6(const Job& job, const std::vector<CompareRow>& rows) {
  const CompareRow *a = nullptr, *b = nullptr;
  const int quarter = std::max(1, job.printer.slm_width_px / 4);
  for (const CompareRow& r : rows) {
    if (r.simplify_detail) continue;
    const MethodOptions& m = r.method;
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
  if (!a || !b) return "";
  std::vector<std::vector<std::string>> t{{"", "2PP", "DPP", "DPP / 2PP"}};
  auto ratio = [](double x, double y) { return y > 0 ? Fmt(x / y, 3) : "-"; };
  auto add = [&](const std::string& what, double x, double y, const std::string& sx,
                 const std::string& sy) {
    t.push_back({what, sx, sy, ratio(y, x)});
  };
  const RunStats &sa = a->stats, &sb = b->stats;
  add("samples per hogel", double(sa.samples_per_hogel), double(sb.samples_per_hogel),
      std::to_string(sa.samples_per_hogel), std::to_string(sb.samples_per_hogel));
  add("storage uncompressed (bytes)", double(sa.bytes_uncompressed), double(sb.bytes_uncompressed),
      std::to_string(sa.bytes_uncompressed), std::to_string(sb.bytes_uncompressed));
  add("storage on disk (bytes)", double(sa.bytes_on_disk), double(sb.bytes_on_disk),
      std::to_string(sa.bytes_on_disk), std::to_string(sb.bytes_on_disk));
  add("generation time (s)", sa.total_wall_s, sb.total_wall_s, Fmt(sa.total_wall_s, 2),
      Fmt(sb.total_wall_s, 2));
  add("trace time (thread s)", sa.trace_thread_s, sb.trace_thread_s, Fmt(sa.trace_thread_s, 2),
      Fmt(sb.trace_thread_s, 2));
  t.push_back({"view PSNR (dB)", Fmt(a->view_psnr_db, 2), Fmt(b->view_psnr_db, 2), ""});
  return "<p>" + a->name + " against " + b->name +
         ". The printed hogel images have the printer's "
         "size whatever the method, so storage of the printed files differs only by compression; "
         "the samples per hogel are what a kept light field would store.</p>" +
         HtmlTable(t);
}

std::string AccuracyIntro(const CompareReport& report, size_t probes) {
  return "<p>Each configuration of the job and the direct reference (every printer pixel traced), "
         "seen as a viewer sees it: views with " +
         std::to_string(report.subsamples) + " x " + std::to_string(report.subsamples) +
         " pixels per hogel (the eye resolves inside each hogel's "
         "aperture) from " +
         std::to_string(report.eyes.size()) +
         " eye positions — on axis, the four edges "
         "and the four corners of the viewing zone — against ground truth traced from the scene "
         "along the same lines. Points are the mean over the eyes, bars the smallest and "
         "largest. "
         "Hogel PSNR is the mean over " +
         std::to_string(probes) +
         " hogel images against the "
         "direct run's (sRGB). Cost from each run's stats.json. The Pareto front of each chart "
         "joins "
         "the configurations that no other beats in both its cost and its measure; the table's "
         "Pareto column is the front of samples against the cost over the floor.</p>";
}

}  // namespace

void WriteCompareOutputs(const Job& job, const CompareReport& report, size_t probes,
                         const std::string& dir) {
  const std::vector<std::vector<std::string>> table = Table(report.rows);
  WriteCsv((fs::path(dir) / "compare.csv").string(), table);
  WriteFileAtomically((fs::path(dir) / "compare.json").string(), ReportJson(report).dump(1) + "\n");
  const std::vector<std::vector<std::string>> pairs = Differences(report.rows);
  WriteCsv((fs::path(dir) / "differences.csv").string(), pairs);
  const std::string floor_text = FloorText(report);
  const std::string ch6 = Chapter6(job, report.rows);
  WriteReportPage(
      (fs::path(dir) / "index.html").string(), "hogel report: compare",
      {{"Accuracy against cost",
        AccuracyIntro(report, probes) + floor_text + Charts(dir, report) + HtmlTable(table)},
       {"Which differences are larger than the spread",
        "<p>Configurations in order of their cost over the floor, each against the next: the "
        "difference eye by eye, and whether every eye agrees on its sign (then it is larger than "
        "the spread over the viewing zone; otherwise the eyes do not tell the two apart). The view "
        "PSNR difference against ground truth is shown beside it.</p>" +
            HtmlTable(pairs)},
       {"Seed chapter 6: 2PP against DPP", ch6}});
}

}  // namespace hogel
