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

// The probe printer: square pixels unless asked otherwise, 1 mm hogels, PNG files.
PrinterProfile Probe(double fov_x, double fov_y, int w, int h) {
  PrinterProfile p;
  p.name = "probe";
  p.hogel_pitch_mm = 1.0;
  p.max_hogels_x = p.max_hogels_y = 64;
  p.slm_width_px = w;
  p.slm_height_px = h;
  p.fov_x_deg = fov_x;
  p.fov_y_deg = fov_y;
  p.file_pattern = "{row:02}/{col:02}.{ext}";
  p.file_format = FileFormat::kPng;
  p.compression = Compression::kDeflate;
  return p;
}

MethodOptions Dpp(int frequency = -1, int match = 64) {
  MethodOptions m;
  m.name = MethodKind::kDpp;
  m.frequency = frequency;
  m.match_2pp_x = m.match_2pp_y = match;
  return m;
}

MethodOptions TwoPlane(int n) {
  MethodOptions m;
  m.name = MethodKind::kTwoPlane;
  m.window_x = m.window_y = n;
  return m;
}

// A 4 x 4-hogel job of `printer` over a sphere of 3 mm at `center` (5 mm behind the plate).
Job ProbeJob(const MethodOptions& method, const PrinterProfile& printer, const std::string& out,
             const glm::dvec3& center = {0.0, 0.0, -5.0}) {
  Job job = JobFor(printer, out);
  job.hogels_x = job.hogels_y = 4;
  ObjectSpec sphere;
  sphere.center_mm = center;
  sphere.radius_mm = 3.0;
  job.scene.objects = {sphere};
  job.method = method;
  return job;
}

// Checks, plans and (when `run`) renders a job; the outcome or the refusal.
StabilityRow Try(const std::string& group, const std::string& config, const Job& job, bool run,
                 JobPlan* plan_out = nullptr, RunStats* stats_out = nullptr) {
  StabilityRow row{group, config};
  try {
    if (const std::vector<std::string> problems = JobProblems(job); !problems.empty()) {
      row.refused = true;
      for (const std::string& p : problems) row.outcome += (row.outcome.empty() ? "" : "; ") + p;
      return row;
    }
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

// Fields of view towards 180 degrees: the 2PP grid that keeps the centre pixel's solid angle of
// a 64 x 64 window at 90 degrees grows like tan^2; DPP stays finite.
void FovRows(const std::string& scratch, std::vector<StabilityRow>* rows) {
  const double omega = MaxPixelSolidAngle(Window::FromFov(90, 90, 64, 64));
  for (double fov : {30.0, 60.0, 90.0, 120.0, 150.0, 170.0, 178.0, 179.9, 180.0}) {
    StabilityRow r = Try("fov", "square window " + Fmt(fov, 1) + " deg, DPP matched to 64x64",
                         ProbeJob(Dpp(), Probe(fov, fov, 64, 64), scratch), false);
    if (!r.refused) {
      const double t = std::tan(0.5 * fov * M_PI / 180);
      r.x = fov;
      r.y2pp = 4 * t * t / omega;  // 2PP samples for the same largest sample as at 90 degrees
      r.ydpp = ExactWindowSolidAngle(fov, fov) / omega;
      r.outcome +=
          "; at equal largest sample: 2PP N^2 = " + Fmt(r.y2pp, 0) + ", DPP D = " + Fmt(r.ydpp, 0);
    }
    rows->push_back(r);
  }
}

// DPP levels (frequencies 2^L), very low to the highest, and beyond; frequencies that are not
// levels (the smallest odd ones, the seed printer's match, the largest, and beyond); 2PP windows
// from tiny to the printer's, and beyond.
void ResolutionRows(const std::string& scratch, std::vector<StabilityRow>* rows) {
  const PrinterProfile square = Probe(90, 90, 64, 64);
  for (int level : {0, 1, 3, 6, 9, 10}) {
    rows->push_back(Try("level", "DPP level " + std::to_string(level),
                        ProbeJob(Dpp(1 << level), square, scratch), level <= 6));
  }
  for (int n : {3, 5, 91, 511, 513}) {
    rows->push_back(Try("level", "DPP frequency " + std::to_string(n),
                        ProbeJob(Dpp(n), square, scratch), n <= 91));
  }
  for (int n : {1, 2, 8, 64, 65}) {
    rows->push_back(Try("resolution", "2PP window " + std::to_string(n) + "x" + std::to_string(n),
                        ProbeJob(TwoPlane(n), square, scratch), n <= 64));
  }
}

// Scenes far from the plate and beside it: culling keeps the cost where the scene is.
void SceneRows(const std::string& scratch, std::vector<StabilityRow>* rows) {
  for (const auto& [name, center] : std::vector<std::pair<std::string, glm::dvec3>>{
           {"sphere 5 mm behind", {0.0, 0.0, -5.0}},
           {"sphere 1 m behind", {0.0, 0.0, -1000.0}},
           {"sphere 1 m in front", {0.0, 0.0, 1000.0}},
           {"sphere beside the plate (grazing)", {200.0, 0.0, 1.0}}}) {
    rows->push_back(
        Try("scene", name, ProbeJob(TwoPlane(64), Probe(90, 90, 64, 64), scratch, center), true));
  }
}

// Directions exactly on vertices and edges of the tessellation, and a hair from the poles: the
// kernels still give one containing triangle and weights that are a partition of unity. At level
// 7 (frequency 128, midpoints only) and at the odd frequency 75 (the equal-arc grid).
void EdgeRows(std::vector<StabilityRow>* rows) {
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
      rows->push_back(r);
    }
  }
}

// Configurations that cannot work: refused up front.
void RefusalRows(const std::string& scratch, std::vector<StabilityRow>* rows) {
  const PrinterProfile square = Probe(90, 90, 64, 64);
  rows->push_back(Try("refusal", "DPP matched to a 16384x16384 window",
                      ProbeJob(Dpp(-1, 16384), Probe(90, 90, 16384, 16384), scratch), false));
  MethodOptions cone = Dpp(16);
  cone.selection = DppSelection::kCone;
  cone.cone_half_angle_deg = 20.0;
  rows->push_back(
      Try("refusal", "cone narrower than the window", ProbeJob(cone, square, scratch), true));
  MethodOptions budget = Dpp(512);
  budget.selection = DppSelection::kCone;
  budget.planes = Planes::kOrthogonal;
  budget.memory_budget_mb = 1;
  rows->push_back(Try("refusal", "orthogonal planes, budget below one hogel",
                      ProbeJob(budget, square, scratch), true));
  rows->push_back(Try("refusal", "field of view 200 deg",
                      ProbeJob(TwoPlane(64), Probe(200, 90, 64, 64), scratch), false));
  PrinterProfile flat = square;
  flat.hogel_pitch_mm = 0.0;
  rows->push_back(Try("refusal", "pitch 0", ProbeJob(TwoPlane(64), flat, scratch), false));
}

void WriteStabilityOutputs(const std::string& dir, const std::vector<StabilityRow>& rows) {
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
}

}  // namespace

std::vector<StabilityRow> RunStabilityReport(const std::string& dir) {
  fs::create_directories(dir);
  const std::string scratch = (fs::path(dir) / "scratch").string();
  std::vector<StabilityRow> rows;
  FovRows(scratch, &rows);
  ResolutionRows(scratch, &rows);
  SceneRows(scratch, &rows);
  EdgeRows(&rows);
  RefusalRows(scratch, &rows);
  WriteStabilityOutputs(dir, rows);
  fs::remove_all(scratch);
  return rows;
}

}  // namespace hogel
