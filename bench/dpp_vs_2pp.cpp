// Benchmark: DPP against 2PP in one process, interleaved (this shared 2-vCPU machine's speed drifts
// between runs).
//
//   hogel_bench_dpp [MESH] [--hogels N]
//
//  1. Direction-set build time per frequency (512: 5.2 M triangles) and how even the sets are.
//  2. The seed printer's resampling: DPP gather (constant, linear) and 2PP Lanczos-3, in printer
//     pixels/s, against a plain memcpy of the same output bytes.
//  3. DPP at the seed's rule against 2PP 320 x 256 on the same job: traced samples, trace time,
//     render and whole-run time, next to D/N^2 and the Table 6.1 prediction; once as is (the
//     output stage dominates) and once with 3 x 3 supersampling for both (the trace dominates).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "bench/bench_util.h"
#include "common/parallel.h"
#include "common/progress.h"
#include "common/stats.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/resample.h"
#include "printers/geometry.h"

namespace hogel {
namespace {

using bench::Median;

template <typename F>
double PixelsPerSecond(F&& f, int repeats, double pixels) {
  Stopwatch w;
  for (int i = 0; i < repeats; ++i) f();
  return pixels * repeats / w.Seconds();
}

void ResamplingThroughput() {
  const Window seed = Window::FromFov(110, 98, 1280, 1024);
  const size_t pixels = size_t(seed.width) * seed.height;
  const int frequency = MatchFrequency(seed.WithPixels(320, 256));
  const DirectionSet set = DirectionSet::AtFrequency(frequency);
  std::printf("\nresampling to the seed printer (1280x1024 px, one thread)\n");
  std::vector<float> src(pixels * 3, 0.5f), dst(pixels * 3), scratch;
  struct Case {
    std::string name;
    std::function<void()> run;
  };
  std::vector<DppTable> tables;
  for (DppKernel k : {DppKernel::kConstant, DppKernel::kLinear}) {
    tables.push_back(BuildDppTable(set, seed, k, DppSelection::kWindow, 0));
    std::printf("  dpp %-9s table: frequency %d, D = %lld, %.1f MB, built in %.2f s\n",
                Name(k).data(), frequency, (long long)tables.back().Directions(),
                tables.back().Bytes() / 1e6, tables.back().build_seconds);
  }
  std::vector<float> samples(
      size_t(tables[0].Directions()) * 3 + 3 * size_t(tables[1].Directions()), 0.25f);
  Resampler lanczos(320, 256, 1280, 1024, Filter::kLanczos3);
  ImageF window(320, 256, 3), out;
  std::vector<Case> cases = {
      {"memcpy of the output", [&] { std::memcpy(dst.data(), src.data(), pixels * 12); }},
      {"dpp constant gather",
       [&] { tables[0].Gather(samples.data(), &scratch, dst.data(), pixels); }},
      {"dpp linear gather",
       [&] { tables[1].Gather(samples.data(), &scratch, dst.data(), pixels); }},
      {"2pp lanczos3 resample", [&] { lanczos.Apply(window, &out, &scratch); }},
  };
  std::vector<std::vector<double>> rates(cases.size());
  for (int round = 0; round < 5; ++round)
    for (size_t c = 0; c < cases.size(); ++c)
      rates[c].push_back(PixelsPerSecond(cases[c].run, 5, double(pixels)));
  const double memcpy_rate = Median(rates[0]);
  for (size_t c = 0; c < cases.size(); ++c) {
    std::printf("  %-24s %8.1f Mpx/s  (%.2f x memcpy)\n", cases[c].name.c_str(),
                Median(rates[c]) / 1e6, Median(rates[c]) / memcpy_rate);
  }
}

void DirectionSetBuild() {
  std::printf("direction sets (all threads)\n");
  // Levels (powers of two: midpoint subdivision only) and odd frequencies (the equal-arc grid).
  for (int n : {32, 33, 64, 65, 101, 128, 129, 256, 257, 512, 511}) {
    Stopwatch w;
    const DirectionSet set = DirectionSet::AtFrequency(n);
    const double seconds = w.Seconds(), mean = 4 * M_PI / double(set.Size());
    std::printf(
        "  frequency %3d: %8lld triangles in %.3f s, largest/mean solid angle %.4f, "
        "largest/smallest %.4f\n",
        n, (long long)set.Size(), seconds, set.MaxSolidAngle() / mean,
        set.MaxSolidAngle() / set.MinSolidAngle());
  }
}

RunStats RunMethod(const std::string& mesh, int hogels, const std::string& method_keys) {
  namespace fs = std::filesystem;
  fs::path out = fs::temp_directory_path() / "hogel-bench-dpp";
  std::string text = "[scene]\nmesh = \"" + mesh +
                     "\"\nfit = { center_mm = [0.0, 0.0, -14.0], radius_mm = 12.0 }\n"
                     "[hologram]\nhogels = [" +
                     std::to_string(hogels) + ", " + std::to_string(hogels) +
                     "]\nprinter = \"seed-2mm\"\n[method]\n" + method_keys + "[output]\ndir = \"" +
                     out.string() + "\"\n";
  Job job = ParseJob(text, "bench.toml", ".");
  RunOptions o;
  o.show_progress = o.log = false;
  Progress progress;
  RunStats s = RunJob(job, o, &progress);
  fs::remove_all(out);
  return s;
}

// `extra`: method keys both runs get (e.g. supersampling, which makes the job trace-bound).
void DppAgainst2pp(const std::string& mesh, int hogels, const std::string& label,
                   const std::string& extra) {
  std::printf("\nDPP at the seed's rule vs 2PP 320x256, seed printer, %dx%d hogels, %s, %s\n",
              hogels, hogels, label.c_str(), mesh.c_str());
  const std::string two = "name = \"2pp\"\nwindow = [320, 256]\nfilter = \"lanczos3\"\n" + extra;
  const std::string dpp = "name = \"dpp\"\nmatch_2pp = [320, 256]\nkernel = \"linear\"\n" + extra;
  std::vector<double> trace_ratio, render_ratio, total_ratio;
  RunStats a, b;
  for (int round = 0; round < 3; ++round) {
    a = RunMethod(mesh, hogels, two);
    b = RunMethod(mesh, hogels, dpp);
    trace_ratio.push_back(b.trace_thread_s / a.trace_thread_s);
    render_ratio.push_back(b.render_wall_s / a.render_wall_s);
    total_ratio.push_back(b.total_wall_s / a.total_wall_s);
  }
  const double ratio = double(b.directions) / (320.0 * 256.0);
  std::printf(
      "  2pp: %lld lines/hogel, trace %.2f s, resample %.2f s, encode+write %.2f s (thread s), "
      "render %.2f s, total %.2f s (wall)\n",
      (long long)a.samples_per_hogel, a.trace_thread_s, a.resample_thread_s,
      a.encode_write_thread_s, a.render_wall_s, a.total_wall_s);
  std::printf(
      "  dpp: frequency %d, D = %lld, %lld lines/hogel, trace %.2f s, gather %.2f s, "
      "encode+write %.2f s (thread s), render %.2f s, total %.2f s (wall), table %.2f s\n",
      b.dpp_frequency, (long long)b.directions, (long long)b.samples_per_hogel, b.trace_thread_s,
      b.resample_thread_s, b.encode_write_thread_s, b.render_wall_s, b.total_wall_s,
      b.table_build_s);
  std::printf(
      "  D/N^2 = %.3f (Table 6.1 predicts %.3f for a continuous frequency); dpp/2pp: trace "
      "%.2f [%.2f, %.2f], render wall %.2f [%.2f, %.2f], total wall %.2f [%.2f, %.2f] "
      "(the table build is in the total, once per run)\n",
      ratio, PredictedDppRatio(SeedWindowSolidAngle(110, 98), 110, 98), Median(trace_ratio),
      *std::min_element(trace_ratio.begin(), trace_ratio.end()),
      *std::max_element(trace_ratio.begin(), trace_ratio.end()), Median(render_ratio),
      *std::min_element(render_ratio.begin(), render_ratio.end()),
      *std::max_element(render_ratio.begin(), render_ratio.end()), Median(total_ratio),
      *std::min_element(total_ratio.begin(), total_ratio.end()),
      *std::max_element(total_ratio.begin(), total_ratio.end()));
}

int Main(int argc, char** argv) {
  std::string mesh =
      "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  int hogels = 8;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--hogels" && i + 1 < argc)
      hogels = std::stoi(argv[++i]);
    else
      mesh = a;
  }
  std::printf("threads: %d\n", ThreadsInUse());
  DirectionSetBuild();
  {
    ThreadLimit one(1);
    ResamplingThroughput();
  }
  DppAgainst2pp(mesh, hogels, "output-bound (one line per sample)", "");
  DppAgainst2pp(mesh, hogels, "trace-bound (supersample = 3: 9 lines per sample)",
                "supersample = 3\n");
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  return hogel::Main(argc, argv);
}
