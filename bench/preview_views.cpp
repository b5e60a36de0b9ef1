// Benchmark: preview views per second for a 150 x 150-hogel hologram at the seed printer's
// 1280 x 1024, with and without pupil sampling. The hologram is rendered once into a cache folder
// (2PP 320 x 256 on the duck, LZW TIFF; ~2 GB) and reused. First, a pinhole view against a decode
// floor (a plain libtiff loop reading, hashing and decoding every file), interleaved. Then the
// same view from each preview-pyramid level against the files, interleaved: time, the PSNR
// between the two views, and the time a 300 x 300-hogel hologram would take at that rate.
//
//   hogel_bench_preview [--hogels N] [--cache DIR]
#include <tiffio.h>
#include <xxhash.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "common/parallel.h"
#include "common/progress.h"
#include "common/stats.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "preview/hologram.h"
#include "preview/views.h"

namespace hogel {
namespace {

// The n x n duck hologram the bench previews, rendered into `cache` once.
void RenderOnce(int n, const std::string& cache) {
  if (std::filesystem::exists(cache + "/manifest.json")) return;
  {
    std::printf("rendering the %dx%d hologram into %s (once)...\n", n, n, cache.c_str());
    std::string text =
        "[scene]\nmesh = \"/usr/share/assimp/models/Collada/duck.dae\"\n"
        "fit = { center_mm = [0.0, 0.0, -20.0], radius_mm = " +
        std::to_string(0.4 * n) +
        " }\n"
        "[hologram]\nhogels = [" +
        std::to_string(n) + ", " + std::to_string(n) +
        "]\nprinter = \"seed-2mm\"\n[method]\nname = \"2pp\"\nwindow = [320, 256]\n"
        "[output]\ndir = \"" +
        cache + "\"\n";
    Job job = ParseJob(text, "bench.toml", ".");
    RunOptions o;
    o.log = false;
    Progress progress;
    RunStats s = RunJob(job, o, &progress);
    std::printf("rendered in %.0f s, %.2f GB on disk\n", s.total_wall_s, s.bytes_on_disk / 1e9);
  }
}

// The decode floor, interleaved with one pinhole view: every hogel file read, hashed (XXH3, as
// the preview verifies each file) and decoded by a plain libtiff loop into a buffer each thread
// keeps, on as many threads; nothing of hogel's but the list of files.
void DecodeFloor(const PrintedHologram& h, int n) {
  std::vector<std::string> paths;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) paths.push_back(h.FileOf({c, r}).first);
  std::vector<double> floor_s, view_s;
  for (int round = 0; round < 3; ++round) {
    Stopwatch f;
    std::atomic<size_t> next{0};
    auto worker = [&] {
      std::vector<char> bytes;
      std::vector<uint8_t> pixels;
      for (size_t i; (i = next++) < paths.size();) {
        FILE* file = std::fopen(paths[i].c_str(), "rb");
        if (!file) {
          std::fprintf(stderr, "hogel_bench_preview: cannot open %s\n", paths[i].c_str());
          std::abort();
        }
        std::fseek(file, 0, SEEK_END);
        bytes.resize(size_t(std::ftell(file)));
        std::fseek(file, 0, SEEK_SET);
        if (std::fread(bytes.data(), 1, bytes.size(), file) != bytes.size()) std::abort();
        std::fclose(file);
        volatile uint64_t sum = XXH3_64bits(bytes.data(), bytes.size());
        (void)sum;
        TIFF* tif = TIFFOpen(paths[i].c_str(), "r");
        pixels.resize(size_t(TIFFStripSize(tif)));
        for (tstrip_t s = 0; s < TIFFNumberOfStrips(tif); ++s) {
          TIFFReadEncodedStrip(tif, s, pixels.data(), tmsize_t(pixels.size()));
        }
        TIFFClose(tif);
      }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < ThreadsInUse(); ++t) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
    floor_s.push_back(f.Seconds());
    Stopwatch v;
    SynthesizeViews(h, {{0, 0, 1500}}, {0, 1}, nullptr);
    view_s.push_back(v.Seconds());
  }
  std::sort(floor_s.begin(), floor_s.end());
  std::sort(view_s.begin(), view_s.end());
  std::printf(
      "  decode floor (libtiff, read + XXH3 + decode every file) %.1f s, 1 pinhole view %.1f s: "
      "ratio %.2f (medians of 3, interleaved; goal >= 0.9)\n",
      floor_s[1], view_s[1], floor_s[1] / view_s[1]);
}

// The preview pyramid's levels against the files: the same pinhole view, interleaved.
void PyramidLevels(const PrintedHologram& h, int n) {
  for (int f : h.PyramidLevels()) {
    ViewOptions exact{0, 1};
    ViewOptions level = exact;
    level.pyramid_factor = f;
    std::vector<double> exact_s, level_s;
    std::vector<ImageF> a, b;
    for (int round = 0; round < 3; ++round) {
      Stopwatch e;
      a = SynthesizeViews(h, {{0, 0, 1500}}, exact, nullptr);
      exact_s.push_back(e.Seconds());
      Stopwatch l;
      std::vector<std::string> fallbacks;
      b = SynthesizeViews(h, {{0, 0, 1500}}, level, nullptr, &fallbacks);
      level_s.push_back(l.Seconds());
      if (!fallbacks.empty())
        std::printf("  (%zu hogels read from their files: %s)\n", fallbacks.size(),
                    fallbacks[0].c_str());
    }
    std::sort(exact_s.begin(), exact_s.end());
    std::sort(level_s.begin(), level_s.end());
    std::printf(
        "  pyramid 1/%-2d 1 pinhole view %.2f s against the files' %.2f s (%.1fx faster), view "
        "PSNR against the files' %.2f dB; 300x300 hogels at this rate: %.1f s\n",
        f, level_s[1], exact_s[1], exact_s[1] / level_s[1], SrgbPsnr(b[0], a[0]),
        level_s[1] * 90000.0 / (double(n) * n));
  }
}

void ViewCases(const PrintedHologram& h) {
  std::vector<glm::dvec3> sweep;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) sweep.push_back({(c - 3) * 150.0, (r - 2) * 150.0, 1500.0});
  struct Case {
    const char* name;
    std::vector<glm::dvec3> eyes;
    ViewOptions options;
  };
  for (const Case& c : {Case{"1 view, pinhole", {{0, 0, 1500}}, {0, 1}},
                        Case{"1 view, 4 mm pupil x 16", {{0, 0, 1500}}, {4, 16}},
                        Case{"35 views, pinhole", sweep, {0, 1}},
                        Case{"35 views, 4 mm pupil x 16", sweep, {4, 16}}}) {
    Stopwatch w;
    SynthesizeViews(h, c.eyes, c.options, nullptr);
    double s = w.Seconds();
    std::printf("  %-26s %7.1f s  %.3f views/s\n", c.name, s, c.eyes.size() / s);
  }
}

int Main(int argc, char** argv) {
  int n = 150;
  std::string cache = (std::filesystem::temp_directory_path() / "hogel-bench-preview").string();
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--hogels" && i + 1 < argc)
      n = std::stoi(argv[++i]);
    else if (a == "--cache" && i + 1 < argc)
      cache = argv[++i];
  }
  cache += "-" + std::to_string(n) + "-pyramid";  // (earlier caches have no preview pyramid)
  RenderOnce(n, cache);
  PrintedHologram h = PrintedHologram::Open(cache);
  std::printf(
      "%dx%d hogels of 1280x1024, %d threads; every view reads every hogel once per batch\n", n, n,
      ThreadsInUse());
  DecodeFloor(h, n);
  PyramidLevels(h, n);
  ViewCases(h);
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  return hogel::Main(argc, argv);
}
