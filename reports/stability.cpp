#include "reports/stability.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glm/geometric.hpp>
#include <nlohmann/json.hpp>

#include "common/error.h"
#include "common/progress.h"
#include "formats/output_dir.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "reports/charts.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

std::string Printer(double fov_x, double fov_y, int w, int h) {
  return "[printer]\nname = \"probe\"\nhogel_pitch_mm = 1.0\nmax_hogels = [64, 64]\n"
         "slm_resolution_px = [" +
         std::to_string(w) + ", " + std::to_string(h) +
         "]\n"
         "fov_deg = [" +
         Fmt(fov_x, 4) + ", " + Fmt(fov_y, 4) +
         "]\n"
         "files = { pattern = \"{row:02}/{col:02}.{ext}\", format = \"png\", compression = "
         "\"deflate\" }\n";
}

std::string JobText(const std::string& scene, const std::string& method, const std::string& printer,
                    const std::string& out, int hogels = 4) {
  return "[scene]\n" + scene + "\n[hologram]\nhogels = [" + std::to_string(hogels) + ", " +
         std::to_string(hogels) + "]\n[method]\n" + method + "\n[output]\ndir = \"" + out + "\"\n" +
         printer;
}

const char* kSphere =
    "[[scene.objects]]\ntype = \"sphere\"\ncenter_mm = [0.0, 0.0, -5.0]\nradius_mm = 3.0\n";

// Reads, plans and (when `run`) renders a job; the outcome or the refusal.
StabilityRow Try(const std::string& group, const std::string& config, const std::string& text,
                 bool run, JobPlan* plan_out = nullptr, RunStats* stats_out = nullptr) {
  StabilityRow row{group, config};
  try {
    Job job = ParseJob(text, "stability.toml", fs::temp_directory_path().string());
    JobPlan plan = PlanJob(job, std::nullopt, /*detailed=*/true);
    if (plan_out) *plan_out = plan;
    char buf[256];
    std::snprintf(buf, sizeof buf, "%lld samples per hogel", (long long)plan.samples_per_hogel);
    row.outcome = buf;
    if (plan.dpp) {
      std::snprintf(buf, sizeof buf, "; DPP frequency %d, D = %lld, D/N^2 = %.3f",
                    plan.dpp->frequency, (long long)plan.dpp->directions, plan.dpp->ratio);
      row.outcome += buf;
    }
    if (run) {
      RunOptions o;
      o.show_progress = o.log = false;
      Progress progress;
      RunStats s = RunJob(job, o, &progress);
      if (stats_out) *stats_out = s;
      std::snprintf(buf, sizeof buf, "; ran: %lld traced, %lld culled (%.1f%% culled)",
                    (long long)s.samples_traced, (long long)s.lines_culled,
                    100.0 * double(s.lines_culled) /
                        double(std::max<int64_t>(1, s.samples_traced + s.lines_culled)));
      row.outcome += buf;
      fs::remove_all(job.output.dir);
    }
  } catch (const std::exception& e) {
    row.refused = true;
    row.outcome = e.what();
  }
  return row;
}

}  // namespace

std::vector<StabilityRow> RunStabilityReport(const std::string& dir) {
  fs::create_directories(dir);
  const std::string scratch = (fs::path(dir) / "scratch").string();
  std::vector<StabilityRow> rows;
  const std::string dpp = "name = \"dpp\"\nmatch_2pp = [64, 64]\n";
  const std::string two = "name = \"2pp\"\nwindow = [64, 64]\n";
  // Fields of view towards 180 degrees: the 2PP grid that keeps the centre pixel's solid angle
  // of a 64 x 64 window at 90 degrees grows like tan^2; DPP stays finite.
  const double omega = MaxPixelSolidAngle(Window::FromFov(90, 90, 64, 64));
  for (double fov : {30.0, 60.0, 90.0, 120.0, 150.0, 170.0, 178.0, 179.9, 180.0}) {
    StabilityRow r = Try("fov", "square window " + Fmt(fov, 1) + " deg, DPP matched to 64x64",
                         JobText(kSphere, dpp, Printer(fov, fov, 64, 64), scratch), false);
    if (!r.refused) {
      const double t = std::tan(0.5 * fov * M_PI / 180);
      r.x = fov;
      r.y2pp = 4 * t * t / omega;  // 2PP samples for the same largest sample as at 90 degrees
      r.ydpp = ExactWindowSolidAngle(fov, fov) / omega;
      r.outcome +=
          "; at equal largest sample: 2PP N^2 = " + Fmt(r.y2pp, 0) + ", DPP D = " + Fmt(r.ydpp, 0);
    }
    rows.push_back(r);
  }
  // DPP levels (frequencies 2^L), very low to the highest, and beyond.
  for (int level : {0, 1, 3, 6, 9, 10}) {
    rows.push_back(Try("level", "DPP level " + std::to_string(level),
                       JobText(kSphere, "name = \"dpp\"\nlevel = " + std::to_string(level) + "\n",
                               Printer(90, 90, 64, 64), scratch),
                       level <= 6));
  }
  // DPP frequencies that are not levels: the smallest odd ones, the seed printer's match, the
  // largest, and beyond (planned only above 91).
  for (int n : {3, 5, 91, 511, 513}) {
    rows.push_back(Try("level", "DPP frequency " + std::to_string(n),
                       JobText(kSphere, "name = \"dpp\"\nfrequency = " + std::to_string(n) + "\n",
                               Printer(90, 90, 64, 64), scratch),
                       n <= 91));
  }
  // 2PP resolutions from tiny to the printer's, and beyond.
  for (int n : {1, 2, 8, 64, 65}) {
    rows.push_back(Try(
        "resolution", "2PP window " + std::to_string(n) + "x" + std::to_string(n),
        JobText(kSphere,
                "name = \"2pp\"\nwindow = [" + std::to_string(n) + ", " + std::to_string(n) + "]\n",
                Printer(90, 90, 64, 64), scratch),
        n <= 64));
  }
  // Scenes far from the plate and beside it: culling keeps the cost where the scene is.
  for (const auto& [name, center] : std::vector<std::pair<std::string, std::string>>{
           {"sphere 5 mm behind", "[0.0, 0.0, -5.0]"},
           {"sphere 1 m behind", "[0.0, 0.0, -1000.0]"},
           {"sphere 1 m in front", "[0.0, 0.0, 1000.0]"},
           {"sphere beside the plate (grazing)", "[200.0, 0.0, 1.0]"}}) {
    std::string scene =
        "[[scene.objects]]\ntype = \"sphere\"\ncenter_mm = " + center + "\nradius_mm = 3.0\n";
    rows.push_back(Try("scene", name, JobText(scene, two, Printer(90, 90, 64, 64), scratch), true));
  }
  // Directions exactly on vertices and edges of the tessellation, and a hair from the poles: the
  // kernels still give one containing triangle and weights that are a partition of unity.
  // At level 7 (frequency 128, midpoints only) and at the odd frequency 75 (the equal-arc grid).
  for (int frequency : {128, 75}) {
    const DirectionSet set = DirectionSet::AtFrequency(frequency);
    const auto& v = DirectionSet::BaseVertices();
    std::vector<std::pair<std::string, std::vector<glm::dvec3>>> probes(3);
    probes[0].first = "directions on the 12 base vertices";
    probes[0].second.assign(v.begin(), v.end());
    probes[1].first = "directions on the midpoints of the 30 base edges (each from both faces)";
    for (const auto& f : DirectionSet::BaseFaces())
      for (int e = 0; e < 3; ++e)
        probes[1].second.push_back(glm::normalize(v[f[e]] + v[f[(e + 1) % 3]]));
    probes[2].first = "directions 1e-12 rad from the poles";
    for (int k = 0; k < 8; ++k)
      for (double y : {1.0, -1.0})
        probes[2].second.push_back(
            glm::normalize(glm::dvec3(1e-12 * std::cos(k), y, 1e-12 * std::sin(k))));
    for (const auto& [name, dirs] : probes) {
      StabilityRow r{"edges and poles",
                     name + " (frequency " + std::to_string(frequency) + ", linear kernel)"};
      double worst = 0;
      bool finite = true;
      for (const glm::dvec3& d : dirs) {
        double sum = 0;
        for (auto [t, w] : DppWeightsAt(set, d, DppKernel::kLinear)) {
          finite = finite && std::isfinite(w) && w >= 0;
          sum += w;
        }
        worst = std::max(worst, std::abs(sum - 1));
      }
      r.refused = !finite;
      char sum_text[64];
      std::snprintf(sum_text, sizeof sum_text, "%.1e", worst);
      r.outcome = std::to_string(dirs.size()) + " directions: weights " +
                  (finite ? "finite and non-negative" : "NOT finite") + ", sums within " +
                  sum_text + " of 1";
      rows.push_back(r);
    }
  }
  // Configurations that cannot work: refused up front.
  rows.push_back(Try("refusal", "DPP matched to a 16384x16384 window",
                     JobText(kSphere, "name = \"dpp\"\nmatch_2pp = [16384, 16384]\n",
                             Printer(90, 90, 16384, 16384), scratch),
                     false));
  rows.push_back(
      Try("refusal", "cone narrower than the window",
          JobText(kSphere,
                  "name = \"dpp\"\nlevel = 4\nselection = \"cone\"\ncone_half_angle_deg = 20.0\n",
                  Printer(90, 90, 64, 64), scratch),
          true));
  rows.push_back(Try("refusal", "orthogonal planes, budget below one hogel",
                     JobText(kSphere,
                             "name = \"dpp\"\nlevel = 9\nselection = \"cone\"\nplanes = "
                             "\"orthogonal\"\nmemory_budget_mb = 1\n",
                             Printer(90, 90, 64, 64), scratch),
                     true));
  rows.push_back(Try("refusal", "field of view 200 deg",
                     JobText(kSphere, two, Printer(200, 90, 64, 64), scratch), false));
  rows.push_back(Try("refusal", "pitch 0",
                     JobText(kSphere, two,
                             std::string(Printer(90, 90, 64, 64))
                                 .replace(Printer(90, 90, 64, 64).find("hogel_pitch_mm = 1.0"), 20,
                                          "hogel_pitch_mm = 0.0"),
                             scratch),
                     false));
  // Charts and page.
  Chart chart{"fov_counts", "Samples for the same largest sample solid angle",
              "field of view (deg)", "samples per hogel"};
  chart.log_y = true;
  Series s2{"2PP N^2"}, sd{"DPP D (exact window solid angle)"};
  for (const StabilityRow& r : rows)
    if (r.group == "fov" && !r.refused) {
      s2.x.push_back(r.x);
      s2.y.push_back(r.y2pp);
      sd.x.push_back(r.x);
      sd.y.push_back(r.ydpp);
    }
  chart.series = {s2, sd};
  std::vector<std::vector<std::string>> table{{"group", "configuration", "result", "outcome"}};
  nlohmann::json j = nlohmann::json::array();
  for (const StabilityRow& r : rows) {
    table.push_back({r.group, r.config, r.refused ? "refused" : "ok", r.outcome});
    j.push_back(
        {{"group", r.group}, {"config", r.config}, {"refused", r.refused}, {"outcome", r.outcome}});
  }
  WriteCsv((fs::path(dir) / "stability.csv").string(), table);
  WriteFileAtomically((fs::path(dir) / "stability.json").string(), j.dump(1) + "\n");
  WriteReportPage((fs::path(dir) / "index.html").string(), "hogel report: stability",
                  {{"Towards 180 degrees",
                    "<p>At a fixed largest sample solid angle (a 64 x 64 2PP window's centre pixel "
                    "at 90 degrees) the 2PP grid grows like tan^2(fov/2) and diverges at 180; the "
                    "isotropic DPP count stays below the hemisphere's 2 pi / omega.</p>" +
                        RenderChart(dir, chart)},
                   {"Every configuration", HtmlTable(table)}});
  fs::remove_all(scratch);
  return rows;
}

}  // namespace hogel
