#include "pipeline/viewer_model.h"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "common/srgb.h"
#include "pipeline/window_tracer.h"

namespace hogel {

glm::dvec3 ViewPoint(const HogelGrid& g, int u, int v, int k) {
  return {((u + 0.5) / k - g.nx / 2.0) * g.pitch_mm, (g.ny / 2.0 - (v + 0.5) / k) * g.pitch_mm,
          0.0};
}

std::vector<glm::dvec3> ProbeEyes(const HogelGrid& g, const Window& w) {
  const double d = std::max(300.0, 4 * std::max(g.nx, g.ny) * g.pitch_mm);
  std::vector<glm::dvec3> eyes;
  for (int fy : {0, 1, -1})
    for (int fx : {0, 1, -1}) {
      eyes.push_back(d * Window::Direction({0.7 * fx * w.tan_half_x, 0.7 * fy * w.tan_half_y}));
    }
  return eyes;
}

bool WindowPixel(const Window& w, const glm::dvec3& d, glm::dvec2* px) {
  if (!(d.z > 0)) return false;
  *px = w.TanToPixel(Window::ToTan(d));
  return px->x >= -0.5 && px->x <= w.width - 0.5 && px->y >= -0.5 && px->y <= w.height - 0.5;
}

BilinearTaps Taps(int width, int height, glm::dvec2 px) {
  const double x = std::clamp(px.x, 0.0, double(width - 1));
  const double y = std::clamp(px.y, 0.0, double(height - 1));
  BilinearTaps t;
  t.x0 = std::min(int(x), width - 2 < 0 ? 0 : width - 2);
  t.y0 = std::min(int(y), height - 2 < 0 ? 0 : height - 2);
  t.x1 = std::min(t.x0 + 1, width - 1);
  t.y1 = std::min(t.y0 + 1, height - 1);
  t.fx = float(x - t.x0);
  t.fy = float(y - t.y0);
  return t;
}

void FloorBlock(const RayScene& scene, const ViewerModel& m, int col, int row, int supersample,
                int levels, float* block, int64_t* lines) {
  const Window& w = m.window;
  const int n = std::max(1, supersample);
  std::vector<int64_t> needed;  // printed pixels y * W + x the views read
  ForEachLineOfHogel(m, w, col, row, [&](size_t, int, int, glm::dvec2 px) {
    const BilinearTaps t = Taps(w.width, w.height, px);
    for (int y : {t.y0, t.y1})
      for (int x : {t.x0, t.x1}) needed.push_back(int64_t(y) * w.width + x);
  });
  std::sort(needed.begin(), needed.end());
  needed.erase(std::unique(needed.begin(), needed.end()), needed.end());
  std::vector<float> printed(needed.size() * 3, 0.0f);  // their ideal values
  // Each pixel's pencil, sub-sample by sub-sample, 16 pixels per packet.
  TraceCounters counters;
  const glm::dvec3 p = m.grid.Center(col, row);
  const float weight = 1.0f / float(n * n);
  for (size_t j0 = 0; j0 < needed.size(); j0 += 16) {
    const int lanes = int(std::min<size_t>(16, needed.size() - j0));
    float* outs[16];
    for (int l = 0; l < lanes; ++l) outs[l] = &printed[(j0 + l) * 3];
    for (int sy = 0; sy < n; ++sy)
      for (int sx = 0; sx < n; ++sx) {
        glm::dvec3 dirs[16];
        for (int l = 0; l < lanes; ++l) {
          const int64_t at = needed[j0 + l];
          dirs[l] = PencilDirection(w, int(at % w.width), int(at / w.width), sx, sy, n);
        }
        TracePacket(scene, p, dirs, lanes, weight, outs, &counters);
      }
  }
  for (float& v : printed) v = QuantizeLikeFiles(v, levels);
  auto pixel = [&](int x, int y, float* out) {
    const int64_t at = int64_t(y) * w.width + x;
    const size_t slot = size_t(std::lower_bound(needed.begin(), needed.end(), at) - needed.begin());
    std::copy_n(&printed[slot * 3], 3, out);
  };
  ViewBlock(m, w, col, row, pixel, block);
  if (lines) *lines += counters.traced + counters.culled;
}

void TruthBlock(const RayScene& scene, const ViewerModel& m, int col, int row, float* block) {
  const int k = m.k;
  std::fill(block, block + m.BlockFloats(), 0.0f);
  // Every line of the block, eye by eye, pupil point by pupil point, row by row, 16 a packet: a
  // view pixel adds its pupil points in their order, whatever the packets.
  TraceCounters counters;
  glm::dvec3 points[16], dirs[16];
  float* outs[16];
  int lanes = 0;
  float weight = 0;  // a packet's lanes share one: an eye's 1 / pupil points
  auto flush = [&] {
    if (lanes > 0) TraceLines(scene, points, dirs, lanes, weight, outs, &counters);
    lanes = 0;
  };
  for (size_t e = 0; e < m.pupils.size(); ++e) {
    const float w = 1.0f / float(m.pupils[e].size());
    if (w != weight) flush();
    weight = w;
    for (const glm::dvec3& q : m.pupils[e])
      for (int v = 0; v < k; ++v)
        for (int u = 0; u < k; ++u) {
          const glm::dvec3 x = ViewPoint(m.grid, col * k + u, row * k + v, k);
          const glm::dvec3 d = glm::normalize(q - x);
          glm::dvec2 px;
          if (!WindowPixel(m.window, d, &px)) continue;  // the printer cannot emit it: dark
          points[lanes] = x;
          dirs[lanes] = d;
          outs[lanes++] = block + ((e * k + size_t(v)) * k + size_t(u)) * 3;
          if (lanes == 16) flush();
        }
  }
  flush();
}

void PrintedBlock(const ViewerModel& m, const ImageF& image, int levels, int col, int row,
                  float* block) {
  auto pixel = [&](int x, int y, float* out) {
    const float* p = image.Pixel(x, y);
    for (int c = 0; c < 3; ++c) out[c] = QuantizeLikeFiles(p[c], levels);
  };
  ViewBlock(m, m.window, col, row, pixel, block);
}

double SrgbSquaredError(const float* a, const float* b, size_t n) {
  double se = 0;
  for (size_t i = 0; i < n; ++i) {
    const double d = double(LinearToSrgb(a[i])) - LinearToSrgb(b[i]);
    se += d * d;
  }
  return se;
}

double PsnrOfSquaredError(double se, size_t n) {
  return se > 0 ? std::min(99.0, 10 * std::log10(double(n) / se)) : 99.0;
}

double CostOverFloorDb(double mse_print_floor, double mse_floor_truth) {
  if (!(mse_print_floor > 0)) return 0;
  if (!(mse_floor_truth > 0)) return 99;  // the floor is exact: any departure is all the error
  return 10 * std::log10(1 + mse_print_floor / mse_floor_truth);
}

}  // namespace hogel
