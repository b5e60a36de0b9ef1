// Benchmark: direction-orthogonal planes against per-hogel planes, for 2PP and DPP on the seed
// printer (110 x 98 degrees, 1280 x 1024), in one process: samples traced, trace time, render
// time, and accuracy against the `direct` reference on a spread of hogels.
//
//   hogel_bench_ortho [MESH] [--hogels N]
#include <cmath>
#include <cstdio>
#include <map>
#include <mutex>
#include <string>

#include <glm/geometric.hpp>

#include "common/parallel.h"
#include "common/progress.h"
#include "common/stats.h"
#include "formats/encode.h"
#include "formats/texture.h"
#include "scene/mesh_import.h"
#include "pipeline/method.h"
#include "pipeline/ortho.h"
#include "pipeline/render.h"
#include "preview/views.h"

namespace hogel {
namespace {

// Keeps the images of a few hogels, discards the rest (the bench measures rendering, not I/O).
class KeepSome : public HogelSink {
 public:
  explicit KeepSome(std::vector<HogelIndex> keep) : keep_(std::move(keep)) {}
  void Consume(HogelIndex h, const ImageF& image, const ImageF*) override {
    for (HogelIndex k : keep_) {
      if (k == h) {
        std::lock_guard<std::mutex> lock(mutex_);
        images[{h.col, h.row}] = image;
      }
    }
  }
  std::map<std::pair<int, int>, ImageF> images;

 private:
  std::vector<HogelIndex> keep_;
  std::mutex mutex_;
};

struct Result {
  int64_t samples = 0;
  double trace_s = 0, wall_s = 0, psnr = 0;
};

Result Run(const RayScene& scene, const MethodOptions& m, const HogelGrid& grid,
           const std::vector<HogelIndex>& probes,
           const std::map<std::pair<int, int>, ImageF>& reference) {
  const Window printer = Window::FromFov(110, 98, 1280, 1024);
  std::unique_ptr<Method> method = Method::Create(m, scene, printer);
  std::vector<HogelIndex> all;
  for (int r = 0; r < grid.ny; ++r)
    for (int c = 0; c < grid.nx; ++c) all.push_back({c, r});
  KeepSome sink(probes);
  Progress progress;
  Result res;
  if (m.planes == Planes::kOrthogonal) {
    OrthoOptions o;
    OrthoTotals t = RenderHogelsOrthogonal(*method, scene, grid, {0, 0, grid.nx, grid.ny}, all, o,
                                           &sink, &progress);
    res.samples = t.lattice_samples;
    res.trace_s = t.render.trace_seconds;
    res.wall_s = t.render.wall_seconds;
  } else {
    RenderTotals t = RenderHogels(*method, grid, all, &sink, &progress);
    res.samples = t.lines_traced + t.lines_culled;
    res.trace_s = t.trace_seconds;
    res.wall_s = t.wall_seconds;
  }
  for (const auto& [index, image] : reference) res.psnr += SrgbPsnr(sink.images.at(index), image);
  res.psnr /= double(reference.size());
  return res;
}

int Main(int argc, char** argv) {
  std::string mesh = "/usr/share/assimp/models/Collada/duck.dae";
  int n = 24;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--hogels" && i + 1 < argc)
      n = std::stoi(argv[++i]);
    else
      mesh = a;
  }
  SceneDesc desc = ImportMesh(mesh, DecodeTexture);
  TransformScene(FitTransform(SceneBounds(desc), {0, 0, -14}, 12.0), &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.85f});
  desc.background = glm::vec3(0.02f);
  RayScene scene(desc);
  const HogelGrid grid{n, n, 2.0};
  std::vector<HogelIndex> probes;
  for (int r = 1; r < n; r += n / 4)
    for (int c = 1; c < n; c += n / 4) probes.push_back({c, r});
  // The reference: every printer pixel traced, 2 x 2 supersampled, on the probe hogels.
  MethodOptions direct;
  direct.name = MethodKind::kDirect;
  direct.supersample = 2;
  std::unique_ptr<Method> reference_method =
      Method::Create(direct, scene, Window::FromFov(110, 98, 1280, 1024));
  KeepSome reference(probes);
  Progress progress;
  RenderHogels(*reference_method, grid, probes, &reference, &progress);

  std::printf(
      "%s, %dx%d hogels (2 mm), seed printer 1280x1024 over 110x98 deg, %d threads;\n"
      "PSNR (sRGB) against direct 2x2 on %zu hogels\n\n",
      mesh.c_str(), n, n, ThreadsInUse(), probes.size());
  std::printf("%-22s %14s %10s %10s %9s\n", "configuration", "samples", "trace s", "render s",
              "PSNR dB");
  MethodOptions two;
  two.name = MethodKind::kTwoPlane;
  MethodOptions dpp;
  dpp.name = MethodKind::kDpp;
  for (MethodOptions m : {two, dpp}) {
    Result per_hogel, ortho;
    for (Planes planes : {Planes::kPerHogel, Planes::kOrthogonal}) {
      m.planes = planes;
      Result r = Run(scene, m, grid, probes, reference.images);
      (planes == Planes::kOrthogonal ? ortho : per_hogel) = r;
      std::printf("%-22s %14lld %10.2f %10.2f %9.2f\n",
                  (NameOf(m.name) + " " + NameOf(planes)).c_str(), (long long)r.samples, r.trace_s,
                  r.wall_s, r.psnr);
    }
    std::printf("  %s orthogonal / per_hogel: samples %.3f (saving %.1f%%), trace time %.2f\n",
                Name(m.name).data(), double(ortho.samples) / per_hogel.samples,
                100 * (1 - double(ortho.samples) / per_hogel.samples),
                ortho.trace_s / per_hogel.trace_s);
  }
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  return hogel::Main(argc, argv);
}
