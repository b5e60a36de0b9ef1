// The viewer model, hogel by hogel: what the views of a printed hologram show through one hogel,
// what ground truth and the printer floor show there, and how far a print is from the floor. The
// preview (preview/views.h) assembles whole views from these blocks; the method planner
// (jobs/method_planner.h) measures candidates on a sample of hogels with the same blocks, so both
// judge a print by the same rule.
//
// A view has K x K pixels per hogel. View pixel (u, v) looks at the plate point x(u, v) =
// (((u + 1/2) / K - nx/2) pitch, (ny/2 - (v + 1/2) / K) pitch, 0), spread uniformly over the square
// aperture of hogel (u / K, v / K). From an eye point q that point shows its hogel's printed image
// in the direction d = normalize(q - x), read bilinearly at d's window coordinates; outside the
// printer window the hogel is dark. A pupil averages a fixed set of eye points. A hogel's block
// holds, per eye, its K x K view pixels (3 linear floats each), row by row.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "common/image.h"
#include "pipeline/ray_scene.h"
#include "printers/geometry.h"

namespace hogel {

// The plate point view pixel (u, v) looks at, for K view pixels per hogel.
glm::dvec3 ViewPoint(const HogelGrid& grid, int u, int v, int k);

// The eyes every comparison views from: on axis, the four edges and the four corners of the
// viewing zone, at 70% of the window's half-extent, 4 plate widths (at least 300 mm) away.
std::vector<glm::dvec3> ProbeEyes(const HogelGrid& grid, const Window& window);

// The geometry of the views: grid, printer window, K, and per eye its pupil points.
struct ViewerModel {
  HogelGrid grid;
  Window window;
  int k = 1;
  std::vector<std::vector<glm::dvec3>> pupils;  // per eye; one point for a pinhole eye
  size_t BlockFloats() const { return pupils.size() * size_t(k) * size_t(k) * 3; }
};

// Where direction d falls in the window, in pixel coordinates; false outside the window.
bool WindowPixel(const Window& w, const glm::dvec3& d, glm::dvec2* px);

// The four pixels bilinear interpolation at `px` reads, and their weights (edges clamped).
struct BilinearTaps {
  int x0, y0, x1, y1;
  float fx, fy;
};
BilinearTaps Taps(int width, int height, glm::dvec2 px);
// Channel i of the bilinear mix of the taps' four pixels a (x0, y0), b (x1, y0), c (x0, y1),
// d (x1, y1).
inline float BilinearMix(const BilinearTaps& t, const float* a, const float* b, const float* c,
                         const float* d, int i) {
  return (1 - t.fy) * ((1 - t.fx) * a[i] + t.fx * b[i]) + t.fy * ((1 - t.fx) * c[i] + t.fx * d[i]);
}

// Calls see(eye, u, v, window pixel) for every line of hogel (col, row) the views see inside the
// window: every eye, view pixel (u, v) of the hogel (the views' own coordinates), and pupil point,
// in that order.
template <typename See>
void ForEachLineOfHogel(const ViewerModel& m, const Window& w, int col, int row, See see) {
  const int k = m.k;
  for (size_t e = 0; e < m.pupils.size(); ++e)
    for (int v = row * k; v < (row + 1) * k; ++v)
      for (int u = col * k; u < (col + 1) * k; ++u) {
        const glm::dvec3 x = ViewPoint(m.grid, u, v, k);
        for (const glm::dvec3& q : m.pupils[e]) {
          glm::dvec2 px;
          if (WindowPixel(w, glm::normalize(q - x), &px)) see(e, u, v, px);
        }
      }
}

// Hogel (col, row)'s block (BlockFloats() floats, zeroed here) from its printed image over the
// window `w` (the printer's, or a coarser one over the same angles): pixel(x, y, out) writes the 3
// linear floats of pixel (x, y). The mean over the pupil of the bilinear reads of every line.
template <typename Pixel>
void ViewBlock(const ViewerModel& m, const Window& w, int col, int row, Pixel pixel, float* block) {
  const int k = m.k;
  std::fill(block, block + m.BlockFloats(), 0.0f);
  ForEachLineOfHogel(m, w, col, row, [&](size_t e, int u, int v, glm::dvec2 px) {
    const BilinearTaps t = Taps(w.width, w.height, px);
    float a[3], b[3], c[3], d[3];
    pixel(t.x0, t.y0, a);
    pixel(t.x1, t.y0, b);
    pixel(t.x0, t.y1, c);
    pixel(t.x1, t.y1, d);
    float* out = block + ((e * k + size_t(v - row * k)) * k + size_t(u - col * k)) * 3;
    for (int i = 0; i < 3; ++i) out[i] += BilinearMix(t, a, b, c, d, i);
  });
  for (size_t e = 0; e < m.pupils.size(); ++e) {
    const float n = float(m.pupils[e].size());
    float* eye = block + e * size_t(k) * k * 3;
    for (size_t i = 0; i < size_t(k) * k * 3; ++i) eye[i] /= n;
  }
}

// Hogel (col, row)'s block of the ideal print: every printed pixel the views read is the mean of
// supersample^2 lines over its pencil from the hogel centre (pipeline/window_tracer.h), quantised
// like the files (`levels`, common/srgb.h). Only those pixels are traced; `lines` adds them.
void FloorBlock(const RayScene& scene, const ViewerModel& m, int col, int row, int supersample,
                int levels, float* block, int64_t* lines);

// Hogel (col, row)'s block traced from the scene along the views' own lines (through x toward q),
// dark outside the window.
void TruthBlock(const RayScene& scene, const ViewerModel& m, int col, int row, float* block);

// Hogel (col, row)'s block from a rendered printer image (linear, the printer's W x H), quantised
// like the files first.
void PrintedBlock(const ViewerModel& m, const ImageF& image, int levels, int col, int row,
                  float* block);

// Sum of squared differences of two blocks' values, compared as sRGB (as view PSNR is).
double SrgbSquaredError(const float* a, const float* b, size_t n);

// A print's cost over the printer floor, in dB: 10 log10(1 + MSE(print, floor) / MSE(floor,
// truth)), the PSNR it would lose against ground truth if its departures from the ideal print
// added to the floor's own error.
double CostOverFloorDb(double mse_print_floor, double mse_floor_truth);

// PSNR of `n` values whose squared sRGB error sums to `se`, peak 1; 99 dB when identical (and at
// most that).
double PsnrOfSquaredError(double se, size_t n);

// The printer floor's supersampling rule: doubling from 1 until the mean view PSNR against ground
// truth changes by less than kFloorConvergedDb, at most kMaxFloorSupersample. `measure(s)`
// computes the floor at supersampling s (the caller keeps the last) and returns that mean PSNR.
inline constexpr int kMaxFloorSupersample = 16;
inline constexpr double kFloorConvergedDb = 0.1;
struct FloorConvergence {
  int supersample = 1;     // the converged supersampling: the finer of the last two tried
  double change_db = 0;    // |mean PSNR(2s) - mean PSNR(s)| at the last doubling
  bool converged = false;  // change_db < kFloorConvergedDb before kMaxFloorSupersample
};
template <typename Measure>
FloorConvergence ConvergeFloor(Measure measure) {
  FloorConvergence f;
  double psnr = measure(1);
  for (int s = 2; s <= kMaxFloorSupersample; s *= 2) {
    const double finer = measure(s);
    f.supersample = s;
    f.change_db = std::abs(finer - psnr);
    psnr = finer;
    if (f.change_db < kFloorConvergedDb) {
      f.converged = true;
      break;
    }
  }
  return f;
}

}  // namespace hogel
