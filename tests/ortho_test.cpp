// Direction-orthogonal planes: exactness where lattice lines coincide with hogel lines, the
// positional saving against seed Table 6.2, and independence from the tiling.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <mutex>

#include <glm/geometric.hpp>

#include "common/progress.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/method.h"
#include "pipeline/ortho.h"
#include "pipeline/window_tracer.h"
#include "scene/procedural.h"
#include "tests/render_util.h"

namespace hogel {
namespace {

using test::Demo;

bool NearInteger(double x) {
  return std::abs(x - std::round(x)) < 1e-9;
}

TEST(Ortho, CoincidentLinesEqualPerHogelRendering) {
  RayScene scene(Demo());
  const HogelGrid grid{6, 5, 2.0};
  // An odd window: its centre pixel looks along +z, where the lattice is the hogel grid.
  const Window window = Window::FromFov(110, 98, 33, 25);
  const std::vector<glm::dvec3> dirs = WindowDirections(window);
  std::vector<float> ortho;
  TraceCounters counters;
  const HogelRect rect{0, 0, grid.nx, grid.ny};
  TraceOrthoTile(scene, grid, rect, dirs, OrthoOptions{}, &ortho, &counters);
  WindowTracer tracer(scene, window, 1);
  int coincident = 0;
  for (int row = 0; row < grid.ny; ++row)
    for (int col = 0; col < grid.nx; ++col) {
      ImageF image;
      TraceCounters c;
      tracer.Render(grid.Center(col, row), &image, &c);
      for (size_t k = 0; k < dirs.size(); ++k) {
        glm::dvec2 ab = OrthoLattice(dirs[k], grid, grid.pitch_mm).HogelCoords(col, row);
        if (!NearInteger(ab.x) || !NearInteger(ab.y)) continue;
        const float* a = &ortho[((size_t(row) * grid.nx + col) * dirs.size() + k) * 3];
        const float* b = &image.pixels[k * 3];
        for (int ch = 0; ch < 3; ++ch)
          ASSERT_NEAR(a[ch], b[ch], 1e-4) << col << "," << row << " k " << k;
        ++coincident;
      }
    }
  // Every hogel along +z, hogel (0, 0) along every direction, and a few more.
  EXPECT_GE(coincident, grid.nx * grid.ny + int(dirs.size()) - 1);
}

TEST(Ortho, SavingMatchesSeedTable62) {
  // The seed printer, 110 x 98 degrees (1280 x 1024 square pixels): Table 6.2 says 28%.
  const Window printer = Window::FromFov(110, 98, 1280, 1024);
  EXPECT_NEAR(PredictedPositionalSaving(WindowDirections(printer)), 0.28, 0.005);
  const HogelGrid grid{300, 300, 2.0};
  const HogelRect rect{0, 0, 300, 300};
  const std::vector<glm::dvec3> two_plane =
      WindowDirections(Window{printer.tan_half_x, printer.tan_half_y, 320, 256});
  const int64_t per_hogel = int64_t(two_plane.size()) * rect.Count();
  const double saving_2pp = 1.0 - double(CountOrthoSamples(two_plane, grid, rect, {})) / per_hogel;
  EXPECT_NEAR(saving_2pp, 0.28, 0.01);
  // The DPP set is more uniform, with fewer glancing samples: its saving is smaller.
  const DirectionSet set = DirectionSet::AtLevel(6);
  DppTable table = BuildDppTable(set, Window{printer.tan_half_x, printer.tan_half_y, 320, 256},
                                 DppKernel::kLinear, DppSelection::kWindow, 0);
  std::vector<glm::dvec3> dpp;
  for (int64_t t : table.triangles) dpp.push_back(set.Sample(t));
  const double saving_dpp =
      1.0 - double(CountOrthoSamples(dpp, grid, rect, {})) / (double(dpp.size()) * rect.Count());
  EXPECT_LT(saving_dpp, saving_2pp - 0.02);
  EXPECT_GT(saving_dpp, 0.1);
  EXPECT_NEAR(saving_dpp, PredictedPositionalSaving(dpp), 0.01);
}

class CollectSink : public HogelSink {
 public:
  void Consume(HogelIndex h, const ImageF& image, const ImageF*) override {
    std::lock_guard<std::mutex> lock(mutex_);
    images[{h.col, h.row}] = image.pixels;
  }
  std::map<std::pair<int, int>, std::vector<float>> images;

 private:
  std::mutex mutex_;
};

std::map<std::pair<int, int>, std::vector<float>> RenderOrtho(const RayScene& scene,
                                                              const MethodOptions& m,
                                                              int64_t budget, int64_t* tiles) {
  const Window printer = Window::FromFov(90, 73.74, 64, 48);
  std::unique_ptr<Method> method = Method::Create(m, scene, printer);
  const HogelGrid grid{9, 7, 1.5};
  const HogelRect rect{0, 0, 9, 7};
  const std::vector<HogelIndex> hogels = rect.Hogels();
  OrthoOptions o;
  o.memory_budget_bytes = budget;
  CollectSink sink;
  Progress progress;
  OrthoTotals t = RenderHogelsOrthogonal(*method, scene, grid, rect, hogels, o, &sink, &progress);
  *tiles = t.tiles;
  EXPECT_LE(t.tile_buffer_bytes, budget);
  EXPECT_EQ(t.render.hogels, 63);
  return sink.images;
}

TEST(Ortho, OutputDoesNotDependOnTheTiling) {
  RayScene scene(Demo());
  MethodOptions two;
  two.name = MethodKind::kTwoPlane;
  two.window_x = 32;
  two.window_y = 24;
  MethodOptions dpp;
  dpp.name = MethodKind::kDpp;
  dpp.frequency = 16;
  for (const MethodOptions& m : {two, dpp}) {
    int64_t one_tile = 0, many_tiles = 0;
    auto whole = RenderOrtho(scene, m, int64_t(1) << 30, &one_tile);
    auto tiled = RenderOrtho(scene, m, 5 * 32 * 24 * 12, &many_tiles);  // 5 hogels per tile
    EXPECT_EQ(one_tile, 1);
    EXPECT_GE(many_tiles, 13);
    EXPECT_EQ(whole, tiled) << Name(m.name);
  }
  int64_t tiles = 0;
  EXPECT_THROW(RenderOrtho(scene, two, 1000, &tiles), std::invalid_argument);
}

}  // namespace
}  // namespace hogel
