// Benchmark: adaptive DPP against uniform DPP at the same finest level, the render stage only
// (trace + gather, no files), interleaved in one process on the seed printer.
//
//   hogel_bench_adaptive [MESH] [--hogels N] [--level L] [--tolerance T]... [--rounds R]
//                        [--supersample S]
//
// For each tolerance: samples per hogel (set up, and traced after culling), trace thread time and
// render wall, as ratios adaptive / uniform (median and range over the rounds). View accuracy is
// bench/adaptive_vs_uniform.sh's part (it needs files to preview).
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "common/progress.h"
#include "jobs/job.h"
#include "jobs/scene_setup.h"
#include "pipeline/method.h"
#include "pipeline/render.h"

namespace hogel {
namespace {

using bench::Median;

class NullSink : public HogelSink {
 public:
  void Consume(HogelIndex, const ImageF&, const ImageF*) override {}
};

struct Round {
  double trace_s = 0, wall_s = 0;
  int64_t set_up = 0, traced = 0;
};

Round RenderOnce(const MethodOptions& m, const RayScene& scene, const Window& printer,
                 const HogelGrid& grid) {
  std::unique_ptr<Method> method = Method::Create(m, scene, printer);
  const std::vector<HogelIndex> hogels = HogelRect{0, 0, grid.nx, grid.ny}.Hogels();
  NullSink sink;
  Progress progress;
  const RenderTotals t = RenderHogels(*method, grid, hogels, &sink, &progress);
  return {t.trace_seconds, t.wall_seconds, t.lines_traced + t.lines_culled, t.lines_traced};
}

std::string Range(const std::vector<double>& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3f [%.3f, %.3f]", Median(v),
                *std::min_element(v.begin(), v.end()), *std::max_element(v.begin(), v.end()));
  return buf;
}

int Run(int argc, char** argv) {
  std::string mesh = "/usr/share/assimp/models/Collada/duck.dae";
  int n = 8, level = 7, rounds = 3, supersample = 1;
  std::vector<double> tolerances;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return std::string(argv[++i]);
    };
    if (a == "--hogels")
      n = std::stoi(next());
    else if (a == "--level")
      level = std::stoi(next());
    else if (a == "--rounds")
      rounds = std::stoi(next());
    else if (a == "--supersample")
      supersample = std::stoi(next());
    else if (a == "--tolerance")
      tolerances.push_back(std::stod(next()));
    else if (!a.empty() && a[0] != '-')
      mesh = a;
    else
      throw std::invalid_argument(
          "usage: hogel_bench_adaptive [MESH] [--hogels N] [--level L] [--tolerance T]... "
          "[--rounds R] [--supersample S]");
  }
  if (tolerances.empty()) tolerances = {0.01, 0.04};
  const std::string text =
      "[scene]\nmesh = \"" + mesh +
      "\"\nfit = { center_mm = [0.0, 0.0, -14.0], radius_mm = 12.0 }\n"
      "[hologram]\nhogels = [" +
      std::to_string(n) + ", " + std::to_string(n) +
      "]\nprinter = \"seed-2mm\"\n[method]\nname = \"dpp\"\nlevel = " + std::to_string(level) +
      "\nsupersample = " + std::to_string(supersample) +
      "\n[output]\ndir = \"/tmp/hogel-bench-adaptive\"\n";
  const Job job = ParseJob(text, "bench.toml", ".");
  const RayScene scene(BuildScene(job));
  const PrinterProfile& p = job.printer;
  const Window printer = PrinterWindow(p);
  const HogelGrid grid{n, n, p.hogel_pitch_mm};
  std::vector<MethodOptions> configs{job.method};
  for (double t : tolerances) {
    MethodOptions m = job.method;
    m.adaptive.max_level = level;
    m.adaptive.min_level = m.adaptive.CoarseLevel();
    m.adaptive.tolerance = t;
    configs.push_back(m);
  }
  std::printf(
      "%s, %dx%d hogels on the seed printer, DPP level %d (linear, supersampling %d), render stage "
      "only\n",
      mesh.c_str(), n, n, level, supersample);
  std::vector<std::vector<Round>> results(configs.size());
  for (int r = 0; r < rounds; ++r)
    for (size_t c = 0; c < configs.size(); ++c)
      results[c].push_back(RenderOnce(configs[c], scene, printer, grid));
  const double hogels = double(n) * n;
  const Round& u = results[0].back();
  std::printf(
      "uniform         %.0f samples per hogel, %.0f traced after culling; trace %.3f s, wall %.3f "
      "s\n",
      double(u.set_up) / hogels, double(u.traced) / hogels, u.trace_s, u.wall_s);
  for (size_t c = 1; c < configs.size(); ++c) {
    std::vector<double> samples, traced, trace, wall;
    for (int r = 0; r < rounds; ++r) {
      const Round &a = results[c][size_t(r)], &b = results[0][size_t(r)];
      samples.push_back(double(a.set_up) / double(b.set_up));
      traced.push_back(double(a.traced) / double(b.traced));
      trace.push_back(a.trace_s / b.trace_s);
      wall.push_back(a.wall_s / b.wall_s);
    }
    const Round& a = results[c].back();
    std::printf(
        "tolerance %-5g %.0f samples per hogel (%.0f traced); adaptive/uniform: samples %s, traced "
        "%s, "
        "trace time %s, render wall %s\n",
        configs[c].adaptive.tolerance, double(a.set_up) / hogels, double(a.traced) / hogels,
        Range(samples).c_str(), Range(traced).c_str(), Range(trace).c_str(), Range(wall).c_str());
  }
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  return hogel::bench::Main("hogel_bench_adaptive", hogel::Run, argc, argv);
}
