// Benchmark: `window = "auto"` against the fixed 320 x 256 window and against `direct` on the
// three report scenes (the duck, the demo, the deep scene) at the seed printer, interleaved in one
// process (this shared 2-vCPU machine's speed drifts between runs: A B C D A B C D ...).
//
//   hogel_bench_auto [--hogels N] [--rounds R] [--subsamples K]
//
// Per scene and configuration: samples per hogel (lines set up, edge lines included), render wall
// time (median and range over the rounds) and both as ratios to the fixed window, and the view
// error in the sub-hogel viewer model from the comparison's 9 eyes: PSNR against ground truth and
// the cost over the printer floor (reports/compare.h), mean and range over the eyes.
// Configurations: direct, 2pp 320 x 256 Lanczos-3, 2pp auto (default detail, Lanczos-3), 2pp auto
// at half the default detail with the depth filter. Defaults: 8 x 8 hogels (the centre of each
// job's grid is not needed: the scenes are fitted to the plate), 3 rounds, K = 8.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "common/parallel.h"
#include "common/progress.h"
#include "formats/stats_file.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "jobs/scene_setup.h"
#include "pipeline/auto_resolution.h"
#include "pipeline/ray_scene.h"
#include "preview/hologram.h"
#include "preview/views.h"
#include "reports/compare.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

struct Config {
  std::string name;
  MethodOptions method;
};

std::vector<Config> Configs() {
  std::vector<Config> c;
  MethodOptions direct;
  direct.name = MethodKind::kDirect;
  c.push_back({"direct", direct});
  MethodOptions fixed;
  fixed.name = MethodKind::kTwoPlane;
  fixed.window_x = 320;
  fixed.window_y = 256;
  fixed.filter = Filter::kLanczos3;
  c.push_back({"2pp 320x256 lanczos3", fixed});
  MethodOptions automatic = fixed;
  automatic.auto_resolution = true;
  automatic.detail = kDefaultDetail;
  c.push_back({"2pp auto lanczos3", automatic});
  MethodOptions depth = automatic;
  depth.detail = 0.5 * kDefaultDetail;
  depth.filter = Filter::kDepth;
  c.push_back({"2pp auto/2 depth", depth});
  return c;
}

struct Runs {
  std::vector<double> render_s;
  RunStats stats;
};

using bench::Median;

Spread Over(const std::vector<double>& v) {
  return Spread::Of(v);
}

void Scene(const std::string& name, int hogels, int rounds, int subsamples,
           const std::string& tmp) {
  Job job = LoadJob(std::string(HOGEL_SOURCE_DIR) + "/jobs/" + name + ".toml");
  job.hogels_x = std::min(job.hogels_x, hogels);
  job.hogels_y = std::min(job.hogels_y, hogels);
  const std::vector<Config> configs = Configs();
  std::vector<Runs> runs(configs.size());
  RunOptions o;
  o.show_progress = o.log = false;
  for (int round = 0; round < rounds; ++round) {
    for (size_t i = 0; i < configs.size(); ++i) {
      Job j = job;
      j.method = configs[i].method;
      j.output.dir = tmp + "/" + name + "/" + std::to_string(i);
      Progress progress;
      runs[i].stats = RunJob(j, o, &progress);
      runs[i].render_s.push_back(runs[i].stats.render_wall_s);
    }
  }
  // Views in the sub-hogel model, against ground truth and against the printer floor.
  const PrintedHologram reference = PrintedHologram::Open(tmp + "/" + name + "/0");
  const std::vector<glm::dvec3> eyes = ProbeEyes(reference.Grid(), reference.CanonicalWindow());
  ViewOptions vo;
  vo.subsamples = subsamples;
  const RayScene scene(BuildScene(job));
  const std::vector<ImageF> truths =
      GroundTruthViews(scene, reference.Grid(), reference.CanonicalWindow(), eyes, vo);
  const PrinterFloor floor =
      ComputePrinterFloor(scene, reference.Grid(), reference.CanonicalWindow(), eyes, vo, truths,
                          reference.QuantizationLevels());
  std::vector<double> floor_psnr;
  for (size_t e = 0; e < eyes.size(); ++e)
    floor_psnr.push_back(SrgbPsnr(floor.views[e], truths[e]));
  std::printf(
      "\n%s: %d x %d hogels of 1280 x 1024, %d rounds, %zu eyes, %d x %d view pixels per hogel\n",
      name.c_str(), job.hogels_x, job.hogels_y, rounds, eyes.size(), subsamples, subsamples);
  std::printf("  printer floor (supersample %d): %.2f dB against ground truth\n", floor.supersample,
              Over(floor_psnr).mean);
  std::printf("  %-22s %12s %7s %18s %7s %20s %22s\n", "configuration", "samples/hogel", "x fixed",
              "render s [range]", "x fixed", "PSNR dB [eyes]", "over floor dB [eyes]");
  const double fixed_samples = double(runs[1].stats.samples_traced + runs[1].stats.lines_culled);
  const double fixed_time = Median(runs[1].render_s);
  for (size_t i = 0; i < configs.size(); ++i) {
    const RunStats& s = runs[i].stats;
    const double samples = double(s.samples_traced + s.lines_culled);
    const PrintedHologram h = PrintedHologram::Open(tmp + "/" + name + "/" + std::to_string(i));
    const std::vector<ImageF> views = SynthesizeViews(h, eyes, vo, nullptr);
    std::vector<double> psnr, over;
    for (size_t e = 0; e < eyes.size(); ++e) {
      psnr.push_back(SrgbPsnr(views[e], truths[e]));
      over.push_back(CostOverFloorFromPsnr(SrgbPsnr(views[e], floor.views[e]), floor_psnr[e]));
    }
    const Spread p = Over(psnr), f = Over(over);
    const auto [lo, hi] = std::minmax_element(runs[i].render_s.begin(), runs[i].render_s.end());
    char window[64] = "";
    if (s.window_h > 1) std::snprintf(window, sizeof window, " (%dx%d)", s.window_w, s.window_h);
    std::printf(
        "  %-22s %12.4g %7.3f %7.2f [%.2f, %.2f] %7.3f %6.2f [%.2f, %.2f] %7.3f [%.3f, %.3f]%s\n",
        configs[i].name.c_str(), samples / double(s.hogels), samples / fixed_samples,
        Median(runs[i].render_s), *lo, *hi, Median(runs[i].render_s) / fixed_time, p.mean, p.min,
        p.max, f.mean, f.min, f.max, window);
  }
}

int Main(int argc, char** argv) {
  int hogels = 8, rounds = 3, subsamples = kDefaultSubsamples;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--hogels")
      hogels = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--rounds")
      rounds = std::max(1, std::atoi(argv[i + 1]));
    else if (a == "--subsamples")
      subsamples = std::clamp(std::atoi(argv[i + 1]), 1, kMaxSubsamples);
    else {
      std::fprintf(stderr, "usage: hogel_bench_auto [--hogels N] [--rounds R] [--subsamples K]\n");
      return 2;
    }
  }
  const std::string tmp = (fs::temp_directory_path() / "hogel-bench-auto").string();
  std::printf(
      "hogel_bench_auto: %d threads; ratios are to the fixed 320 x 256 window in the same run\n",
      ThreadsInUse());
  for (const char* scene : {"duck", "demo", "deep"}) Scene(scene, hogels, rounds, subsamples, tmp);
  fs::remove_all(tmp);
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  return hogel::bench::Main("hogel_bench_auto", hogel::Main, argc, argv);
}
