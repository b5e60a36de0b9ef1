#include "reports/sample_counts.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "formats/output_dir.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/method.h"
#include "pipeline/ortho.h"
#include "reports/charts.h"

namespace hogel {

std::vector<Table61Row> Table61(int grid) {
  std::vector<Table61Row> rows;
  for (int fov = 10; fov <= 170; fov += 10) {
    Table61Row r;
    r.fov_deg = fov;
    const double a = 0.5 * fov * M_PI / 180;
    r.n2_omega = 4 * std::tan(a) * std::tan(a);
    r.d_omega_seed = SeedWindowSolidAngle(fov, fov);
    r.d_omega_exact = ExactWindowSolidAngle(fov, fov);
    r.ratio_seed = r.d_omega_seed / r.n2_omega;
    r.ratio_exact = r.d_omega_exact / r.n2_omega;
    const Window w = Window::FromFov(fov, fov, grid, grid);
    r.frequency = MatchFrequency(w);
    r.level = MatchLevel(w);
    r.n2 = int64_t(grid) * grid;
    if (r.frequency > 0) {
      const DirectionSet set = DirectionSet::AtFrequency(r.frequency);
      r.d_window =
          BuildDppTable(set, w, DppKernel::kConstant, DppSelection::kWindow, 0).Directions();
      r.d_cone = BuildDppTable(set, w, DppKernel::kConstant, DppSelection::kCone, 0).Directions();
      r.ratio_window = double(r.d_window) / double(r.n2);
      r.ratio_cone = double(r.d_cone) / double(r.n2);
    }
    if (r.level >= 0) {
      r.d_window_level = BuildDppTable(DirectionSet::AtLevel(r.level), w, DppKernel::kConstant,
                                       DppSelection::kWindow, 0)
                             .Directions();
      r.ratio_window_level = double(r.d_window_level) / double(r.n2);
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<Table62Row> Table62(int width, int height, int dpp_frequency) {
  const DirectionSet set = DirectionSet::AtFrequency(dpp_frequency);
  std::vector<Table62Row> rows;
  for (int fov = 20; fov <= 170; fov += 10) {
    Table62Row r;
    r.fov_x_deg = fov;
    const double tx = std::tan(0.5 * fov * M_PI / 180), ty = tx * height / width;
    r.fov_y_deg = 2 * std::atan(ty) * 180 / M_PI;
    r.saving_2pp = PredictedPositionalSaving(WindowDirections(Window{tx, ty, width, height}));
    std::vector<glm::dvec3> inside;
    for (int64_t t = 0; t < set.Size(); ++t) {
      const glm::dvec3& d = set.Sample(t);
      if (d.z > 0 && std::abs(d.x / d.z) <= tx && std::abs(d.y / d.z) <= ty) inside.push_back(d);
    }
    r.saving_dpp = PredictedPositionalSaving(inside);
    rows.push_back(r);
  }
  return rows;
}

namespace {

using Section = std::pair<std::string, std::string>;

Section Table61Section(const std::string& dir, int grid, nlohmann::json* json) {
  namespace fs = std::filesystem;
  const std::vector<Table61Row> t61 = Table61(grid);
  std::vector<std::vector<std::string>> rows61{
      {"fov deg", "N^2 w", "D w (seed)", "D w (exact)", "D/N^2 seed", "D/N^2 exact", "frequency",
       "N^2", "D window", "D cone", "D/N^2 window", "D/N^2 cone", "level", "D/N^2 window, level"}};
  nlohmann::json& j61 = (*json)["table61"] = nlohmann::json::array();
  Chart ratio{"table61_ratio", "DPP samples per 2PP sample (seed Table 6.1)", "field of view (deg)",
              "D / N^2"};
  Series seed{"seed: 2 fov sin(fov/2)"}, exact{"exact window solid angle"},
      window{"measured: window selection", {}, {}, "points pt 7"},
      cone{"measured: cone selection", {}, {}, "points pt 9"},
      by_level{"measured: window selection, levels only (seed)", {}, {}, "points pt 5"};
  Chart counts{"table61_counts", "Samples times the largest sample solid angle",
               "field of view (deg)", "samples x omega_max (sr)"};
  counts.log_y = true;
  Series n2{"2PP: N^2 w = 4 tan^2(fov/2)"}, dseed{"DPP: D w, seed"}, dexact{"DPP: D w, exact"};
  for (const Table61Row& r : t61) {
    rows61.push_back({Fmt(r.fov_deg, 0), Fmt(r.n2_omega, 3), Fmt(r.d_omega_seed, 3),
                      Fmt(r.d_omega_exact, 3), Fmt(r.ratio_seed, 3), Fmt(r.ratio_exact, 3),
                      std::to_string(r.frequency), std::to_string(r.n2), std::to_string(r.d_window),
                      std::to_string(r.d_cone), Fmt(r.ratio_window, 3), Fmt(r.ratio_cone, 3),
                      std::to_string(r.level), Fmt(r.ratio_window_level, 3)});
    j61.push_back({{"fov_deg", r.fov_deg},
                   {"n2_omega", r.n2_omega},
                   {"d_omega_seed", r.d_omega_seed},
                   {"d_omega_exact", r.d_omega_exact},
                   {"ratio_seed", r.ratio_seed},
                   {"ratio_exact", r.ratio_exact},
                   {"frequency", r.frequency},
                   {"n2", r.n2},
                   {"d_window", r.d_window},
                   {"d_cone", r.d_cone},
                   {"ratio_window", r.ratio_window},
                   {"ratio_cone", r.ratio_cone},
                   {"level", r.level},
                   {"d_window_level", r.d_window_level},
                   {"ratio_window_level", r.ratio_window_level}});
    for (Series* s : {&seed, &exact}) s->x.push_back(r.fov_deg);
    seed.y.push_back(r.ratio_seed);
    exact.y.push_back(r.ratio_exact);
    if (r.frequency > 0) {
      window.x.push_back(r.fov_deg);
      window.y.push_back(r.ratio_window);
      cone.x.push_back(r.fov_deg);
      cone.y.push_back(r.ratio_cone);
    }
    if (r.level >= 0) {
      by_level.x.push_back(r.fov_deg);
      by_level.y.push_back(r.ratio_window_level);
    }
    for (Series* s : {&n2, &dseed, &dexact}) s->x.push_back(r.fov_deg);
    n2.y.push_back(r.n2_omega);
    dseed.y.push_back(r.d_omega_seed);
    dexact.y.push_back(r.d_omega_exact);
  }
  ratio.series = {seed, exact, window, cone, by_level};
  counts.series = {n2, dseed, dexact};
  WriteCsv((fs::path(dir) / "table61.csv").string(), rows61);
  return {"Table 6.1: directional samples against field of view",
          "<p>Square windows. N^2 is the 2PP sample count and D the DPP count for the same largest "
          "sample solid angle w. Analytic: the seed's 2 fov sin(fov/2) and the exact planar-window "
          "solid angle 4 asin(sin^2(fov/2)). Measured: a " +
              std::to_string(grid) + " x " + std::to_string(grid) +
              " 2PP grid and printer window, the geodesic frequency the seed's rule "
              "picks (the smallest whose largest sample is no larger than the centre pixel), and "
              "the "
              "samples its window (constant kernel) and cone selections keep. The last columns "
              "restrict "
              "the rule to the seed's levels (frequency 2^L): their factor-4 steps make that ratio "
              "jump.</p>" +
              HtmlTable(rows61) + RenderChart(dir, ratio) + RenderChart(dir, counts)};
}

Section Table62Section(const std::string& dir, nlohmann::json* json) {
  namespace fs = std::filesystem;
  const std::vector<Table62Row> t62 = Table62(1280, 1024, 128);
  std::vector<std::vector<std::string>> rows62{
      {"fov x deg", "fov y deg", "2PP saving %", "DPP saving %"}};
  nlohmann::json& j62 = (*json)["table62"] = nlohmann::json::array();
  Chart savings{"table62_savings",
                "Positional saving with direction-orthogonal planes (seed Table 6.2)",
                "horizontal field of view (deg)", "saving (%)"};
  Series s2{"2PP 1280x1024"}, sd{"DPP frequency 128 (level 7), inside the window"};
  for (const Table62Row& r : t62) {
    rows62.push_back({Fmt(r.fov_x_deg, 0), Fmt(r.fov_y_deg, 1), Fmt(100 * r.saving_2pp, 0),
                      Fmt(100 * r.saving_dpp, 0)});
    j62.push_back({{"fov_x_deg", r.fov_x_deg},
                   {"fov_y_deg", r.fov_y_deg},
                   {"saving_2pp", r.saving_2pp},
                   {"saving_dpp", r.saving_dpp}});
    s2.x.push_back(r.fov_x_deg);
    s2.y.push_back(100 * r.saving_2pp);
    sd.x.push_back(r.fov_x_deg);
    sd.y.push_back(100 * r.saving_dpp);
  }
  savings.series = {s2, sd};
  WriteCsv((fs::path(dir) / "table62.csv").string(), rows62);
  return {"Table 6.2: positional savings of direction-orthogonal planes",
          "<p>1 - mean cos(theta) over the directions: a 1280 x 1024 2PP window (square pixels, so "
          "the "
          "vertical fov follows the horizontal one), and the DPP frequency-128 (level-7) samples "
          "inside "
          "the same window.</p>" +
              HtmlTable(rows62) + RenderChart(dir, savings)};
}

// DPP at the frequency the seed's rule picks against 2PP at a quarter of the printer's
// resolution.
Section PrinterSection(const PrinterProfile& p, nlohmann::json* json) {
  const Window w = PrinterWindow(p);
  const Window match =
      w.WithPixels(std::max(1, p.slm_width_px / 4), std::max(1, p.slm_height_px / 4));
  const int frequency = MatchFrequency(match);
  std::vector<std::vector<std::string>> rows{{"printer", "window", "2PP N^2", "frequency",
                                              "D window", "D/N^2", "seed prediction",
                                              "exact prediction", "2PP saving %"}};
  std::string d = "-", ratio_text = "-";
  if (frequency > 0) {
    DppTable t = BuildDppTable(DirectionSet::AtFrequency(frequency), w, DppKernel::kLinear,
                               DppSelection::kWindow, 0);
    d = std::to_string(t.Directions());
    ratio_text = Fmt(double(t.Directions()) / (double(match.width) * match.height), 3);
    (*json)["printer"] = {{"name", p.name},
                          {"frequency", frequency},
                          {"d_window", t.Directions()},
                          {"n2", int64_t(match.width) * match.height}};
  }
  rows.push_back({p.name, Fmt(p.fov_x_deg, 1) + " x " + Fmt(p.fov_y_deg, 1) + " deg",
                  std::to_string(match.width) + " x " + std::to_string(match.height),
                  std::to_string(frequency), d, ratio_text,
                  Fmt(PredictedDppRatio(SeedWindowSolidAngle(p.fov_x_deg, p.fov_y_deg), p.fov_x_deg,
                                        p.fov_y_deg),
                      3),
                  Fmt(PredictedDppRatio(ExactWindowSolidAngle(p.fov_x_deg, p.fov_y_deg),
                                        p.fov_x_deg, p.fov_y_deg),
                      3),
                  Fmt(100 * PredictedPositionalSaving(WindowDirections(w)), 1)});
  return {"Printer " + p.name,
          "<p>DPP at the frequency the seed's rule picks against 2PP at a quarter of the "
          "printer's resolution, linear kernel, window selection.</p>" +
              HtmlTable(rows)};
}

}  // namespace

void WriteSampleCountsReport(const std::string& dir, const std::optional<PrinterProfile>& printer) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const int grid = 64;
  nlohmann::json all = nlohmann::json::object();
  std::vector<Section> sections;
  sections.push_back(Table61Section(dir, grid, &all));
  sections.push_back(Table62Section(dir, &all));
  all["table61_grid_px"] = grid;
  if (printer) sections.push_back(PrinterSection(*printer, &all));
  WriteFileAtomically((fs::path(dir) / "sample_counts.json").string(), all.dump(1) + "\n");
  WriteReportPage((fs::path(dir) / "index.html").string(), "hogel report: sample counts", sections);
}

}  // namespace hogel
