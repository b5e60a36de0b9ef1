#include "reports/compare.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "common/progress.h"
#include "formats/output_dir.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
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

std::vector<glm::dvec3> ProbeEyes(const PrintedHologram& h) {
  const Window& w = h.CanonicalWindow();
  const double d = std::max(300.0, 4 * std::max(h.Grid().nx, h.Grid().ny) * h.Grid().pitch_mm);
  std::vector<glm::dvec3> eyes;
  for (glm::dvec2 f : {glm::dvec2(0, 0), glm::dvec2(0.6, 0), glm::dvec2(-0.6, 0), glm::dvec2(0, 0.6),
                       glm::dvec2(0, -0.6)}) {
    eyes.push_back(d * Window::Direction({f.x * w.tan_half_x, f.y * w.tan_half_y}));
  }
  return eyes;
}

}  // namespace

std::vector<std::pair<std::string, MethodOptions>> CompareConfigurations(const Job& job) {
  const int w = job.printer.slm_width_px, h = job.printer.slm_height_px;
  std::vector<std::pair<std::string, MethodOptions>> out;
  auto two = [&](int div, Filter filter, Planes planes) {
    MethodOptions m;
    m.name = MethodKind::kTwoPlane;
    m.window_x = std::max(1, w / div);
    m.window_y = std::max(1, h / div);
    m.filter = filter;
    m.planes = planes;
    out.emplace_back("2pp-" + std::to_string(m.window_x) + "x" + std::to_string(m.window_y) + "-" +
                         NameOf(filter) + (planes == Planes::kOrthogonal ? "-ortho" : ""), m);
  };
  auto dpp = [&](int div, DppKernel kernel, Planes planes) {
    MethodOptions m;
    m.name = MethodKind::kDpp;
    m.match_2pp_x = std::max(1, w / div);
    m.match_2pp_y = std::max(1, h / div);
    m.kernel = kernel;
    m.planes = planes;
    out.emplace_back("dpp-match" + std::to_string(m.match_2pp_x) + "x" + std::to_string(m.match_2pp_y) +
                         "-" + NameOf(kernel) + (planes == Planes::kOrthogonal ? "-ortho" : ""), m);
  };
  for (int div : {8, 4, 2}) two(div, Filter::kLanczos3, Planes::kPerHogel);
  two(4, Filter::kBilinear, Planes::kPerHogel);
  two(4, Filter::kNearest, Planes::kPerHogel);
  for (int div : {8, 4, 2}) dpp(div, DppKernel::kLinear, Planes::kPerHogel);
  dpp(4, DppKernel::kConstant, Planes::kPerHogel);
  two(4, Filter::kLanczos3, Planes::kOrthogonal);
  dpp(4, DppKernel::kLinear, Planes::kOrthogonal);
  return out;
}

std::vector<CompareRow> RunCompareReport(const Job& job, const std::string& dir, bool show_progress) {
  fs::create_directories(dir);
  Job reference_job = job;
  reference_job.method = MethodOptions{};
  reference_job.method.name = MethodKind::kDirect;
  const std::string ref_dir = (fs::path(dir) / "runs" / "direct").string();
  RunOrReuse(reference_job, ref_dir, show_progress);
  PrintedHologram reference = PrintedHologram::Open(ref_dir);
  const std::vector<HogelIndex> probes = ProbeHogels(job.hogels_x, job.hogels_y);
  const std::vector<glm::dvec3> eyes = ProbeEyes(reference);
  const std::vector<ImageF> ref_views = SynthesizeViews(reference, eyes, {}, nullptr);
  std::vector<ImageF> ref_hogels;  // decoded once, compared with every configuration
  for (HogelIndex p : probes) ref_hogels.push_back(reference.DecodeHogel(p));
  std::vector<CompareRow> rows;
  for (const auto& [name, method] : CompareConfigurations(job)) {
    Job j = job;
    j.method = method;
    const std::string out = (fs::path(dir) / "runs" / name).string();
    CompareRow row;
    row.name = name;
    row.method = method;
    row.stats = RunOrReuse(j, out, show_progress);
    row.samples = method.planes == Planes::kOrthogonal ? row.stats.ortho_lattice_samples
                                                : row.stats.samples_traced + row.stats.lines_culled;
    PrintedHologram h = PrintedHologram::Open(out);
    std::vector<ImageF> views = SynthesizeViews(h, eyes, {}, nullptr);
    for (size_t e = 0; e < eyes.size(); ++e) row.view_psnr_db += SrgbPsnr(views[e], ref_views[e]);
    row.view_psnr_db /= double(eyes.size());
    for (size_t i = 0; i < probes.size(); ++i) {
      row.hogel_psnr_db += SrgbPsnr(h.DecodeHogel(probes[i]), ref_hogels[i]);
    }
    row.hogel_psnr_db /= double(probes.size());
    rows.push_back(row);
  }
  for (CompareRow& a : rows) {
    a.pareto = true;
    for (const CompareRow& b : rows) {
      if (&a != &b && b.samples <= a.samples && b.view_psnr_db >= a.view_psnr_db &&
          (b.samples < a.samples || b.view_psnr_db > a.view_psnr_db)) {
        a.pareto = false;
      }
    }
  }
  // Charts and tables.
  auto chart = [&](const std::string& name, const std::string& title, const std::string& x_label,
                   auto cost, bool log_x, bool hogel_psnr = false) {
    Chart c{name, title, x_label,
            hogel_psnr ? "hogel-image PSNR against direct (dB)" : "view PSNR against direct (dB)"};
    auto psnr = [&](const CompareRow& r) { return hogel_psnr ? r.hogel_psnr_db : r.view_psnr_db; };
    c.log_x = log_x;
    for (MethodKind family : {MethodKind::kTwoPlane, MethodKind::kDpp}) {
      for (Planes planes : {Planes::kPerHogel, Planes::kOrthogonal}) {
        Series s{NameOf(family) + (planes == Planes::kOrthogonal ? " orthogonal planes" : ""), {}, {},
                 "points pt 7 ps 1.3"};
        for (const CompareRow& r : rows) {
          if (r.method.name == family && r.method.planes == planes) {
            s.x.push_back(cost(r));
            s.y.push_back(psnr(r));
          }
        }
        if (!s.x.empty()) c.series.push_back(s);
      }
    }
    Series front{"Pareto front", {}, {}, "lines lw 2 dt 2"};
    std::vector<const CompareRow*> f;
    for (const CompareRow& r : rows)
      if (r.pareto) f.push_back(&r);
    std::sort(f.begin(), f.end(), [](auto* a, auto* b) { return a->samples < b->samples; });
    for (const CompareRow* r : f) {
      front.x.push_back(cost(*r));
      front.y.push_back(r->view_psnr_db);
    }
    if (name == "psnr_vs_samples") c.series.push_back(front);
    return RenderChart(dir, c);
  };
  std::vector<std::vector<std::string>> table{{"configuration", "samples", "wall s", "bytes on disk",
                                               "bytes uncompressed", "view PSNR dB", "hogel PSNR dB",
                                               "Pareto"}};
  nlohmann::json j = nlohmann::json::array();
  for (const CompareRow& r : rows) {
    table.push_back({r.name, std::to_string(r.samples), Fmt(r.stats.total_wall_s, 2),
                     std::to_string(r.stats.bytes_on_disk), std::to_string(r.stats.bytes_uncompressed),
                     Fmt(r.view_psnr_db, 2), Fmt(r.hogel_psnr_db, 2), r.pareto ? "yes" : ""});
    j.push_back({{"name", r.name}, {"method", NameOf(r.method.name)}, {"planes", NameOf(r.method.planes)},
                 {"samples", r.samples}, {"samples_traced", r.stats.samples_traced},
                 {"total_wall_s", r.stats.total_wall_s}, {"bytes_on_disk", r.stats.bytes_on_disk},
                 {"bytes_uncompressed", r.stats.bytes_uncompressed}, {"job_hash", r.stats.job_hash},
                 {"view_psnr_db", r.view_psnr_db}, {"hogel_psnr_db", r.hogel_psnr_db},
                 {"pareto", r.pareto}, {"stats", (fs::path("runs") / r.name / kStatsName).string()}});
  }
  WriteCsv((fs::path(dir) / "compare.csv").string(), table);
  WriteFileAtomically((fs::path(dir) / "compare.json").string(), j.dump(1) + "\n");
  // The seed's chapter-6 comparison: 2PP at W/4 against DPP at the level matched to it.
  const CompareRow *a = nullptr, *b = nullptr;
  for (const CompareRow& r : rows) {
    const MethodOptions& m = r.method;
    const int quarter = std::max(1, job.printer.slm_width_px / 4);
    if (m.name == MethodKind::kTwoPlane && m.planes == Planes::kPerHogel &&
        m.filter == Filter::kLanczos3 && m.window_x == quarter) {
      a = &r;
    }
    if (m.name == MethodKind::kDpp && m.planes == Planes::kPerHogel && m.kernel == DppKernel::kLinear &&
        m.match_2pp_x == quarter) {
      b = &r;
    }
  }
  std::string ch6;
  if (a && b) {
    std::vector<std::vector<std::string>> t{{"", "2PP", "DPP", "DPP / 2PP"}};
    auto ratio = [](double x, double y) { return y > 0 ? Fmt(x / y, 3) : "-"; };
    t.push_back({"samples per hogel", std::to_string(a->stats.samples_per_hogel), std::to_string(b->stats.samples_per_hogel),
                 ratio(double(b->stats.samples_per_hogel), double(a->stats.samples_per_hogel))});
    t.push_back({"storage uncompressed (bytes)", std::to_string(a->stats.bytes_uncompressed),
                 std::to_string(b->stats.bytes_uncompressed),
                 ratio(double(b->stats.bytes_uncompressed), double(a->stats.bytes_uncompressed))});
    t.push_back({"storage on disk (bytes)", std::to_string(a->stats.bytes_on_disk), std::to_string(b->stats.bytes_on_disk),
                 ratio(double(b->stats.bytes_on_disk), double(a->stats.bytes_on_disk))});
    t.push_back({"generation time (s)", Fmt(a->stats.total_wall_s, 2), Fmt(b->stats.total_wall_s, 2),
                 ratio(b->stats.total_wall_s, a->stats.total_wall_s)});
    t.push_back({"trace time (thread s)", Fmt(a->stats.trace_thread_s, 2), Fmt(b->stats.trace_thread_s, 2),
                 ratio(b->stats.trace_thread_s, a->stats.trace_thread_s)});
    t.push_back({"view PSNR (dB)", Fmt(a->view_psnr_db, 2), Fmt(b->view_psnr_db, 2), ""});
    ch6 = "<p>" + a->name + " against " + b->name + ". The printed hogel images have the printer's "
          "size whatever the method, so storage of the printed files differs only by compression; "
          "the samples per hogel are what a kept light field would store.</p>" + HtmlTable(t);
  }
  WriteReportPage(
      (fs::path(dir) / "index.html").string(), "hogel report: compare",
      {{"Accuracy against cost",
        "<p>Each configuration of the job, against the direct reference (every printer pixel "
        "traced): view PSNR is the mean over " + std::to_string(eyes.size()) + " eye positions of "
        "the preview's views, hogel PSNR the mean over " + std::to_string(probes.size()) +
        " hogel images (sRGB). Cost from each run's stats.json. The Pareto front joins the "
        "configurations that no other beats in both samples and view PSNR.</p>" +
            chart("psnr_vs_samples", "Accuracy against samples traced", "samples (lines or lattice samples)",
                  [](const CompareRow& r) { return double(r.samples); }, true) +
            chart("psnr_vs_time", "Accuracy against generation time", "wall time (s)",
                  [](const CompareRow& r) { return r.stats.total_wall_s; }, false) +
            chart("psnr_vs_bytes", "Accuracy against bytes on disk", "bytes on disk",
                  [](const CompareRow& r) { return double(r.stats.bytes_on_disk); }, true) +
            chart("hogel_psnr_vs_samples", "Hogel-image accuracy against samples traced",
                  "samples (lines or lattice samples)",
                  [](const CompareRow& r) { return double(r.samples); }, true, true) +
            HtmlTable(table)},
       {"Seed chapter 6: 2PP against DPP", ch6}});
  return rows;
}

}  // namespace hogel
