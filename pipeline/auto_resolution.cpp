#include "pipeline/auto_resolution.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pipeline/dpp_table.h"
#include "pipeline/window_tracer.h"

namespace hogel {
namespace {

constexpr int kPrepassColumns = 64;
constexpr int kPrepassHogelsPerAxis = 5;

std::string Printf(const char* format, double a, double b = 0, double c = 0, double d = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

}  // namespace

void WindowForDepth(double depth_mm, const AutoResolutionInput& in, AutoResolution* r) {
  r->depth_mm = depth_mm;
  const int min_x = std::max(2, in.min_window_x), min_y = std::max(2, in.min_window_y);
  const Window& p = in.printer;
  int wx = min_x, wy = min_y;
  r->spacing_rad = std::numeric_limits<double>::infinity();
  if (depth_mm > 0) {
    r->spacing_rad = in.grid.pitch_mm / (in.detail * depth_mm);
    // Depths are floats (about 1e-7 of the scene's size): an excess of 0.01% (2 tan / dt =
    // 20.002) does not add a pixel.
    const double fx = 2 * p.tan_half_x / r->spacing_rad, fy = 2 * p.tan_half_y / r->spacing_rad;
    wx = int(std::min(1e9, std::ceil(fx * (1 - 1e-4))));
    wy = int(std::min(1e9, std::ceil(fy * (1 - 1e-4))));
  }
  r->clamped_to_min = wx < min_x || wy < min_y;
  r->clamped_to_printer = wx > p.width || wy > p.height;
  r->window_x = std::clamp(wx, std::min(min_x, p.width), p.width);
  r->window_y = std::clamp(wy, std::min(min_y, p.height), p.height);
  r->dpp_frequency = MatchFrequency(p.WithPixels(r->window_x, r->window_y));
}

AutoResolution ChooseResolution(const RayScene& scene, const AutoResolutionInput& in) {
  AutoResolution r;
  const Bounds& box = scene.Box();
  if (!box.Empty()) {
    r.box_z_min = box.lo.z;
    r.box_z_max = box.hi.z;
  }
  // The pre-pass: a coarse window from hogels spread over the grid.
  const Window& p = in.printer;
  Window coarse = p;
  coarse.width = kPrepassColumns;
  coarse.height = std::max(1, int(std::lround(kPrepassColumns * p.tan_half_y / p.tan_half_x)));
  r.prepass_window_x = coarse.width;
  r.prepass_window_y = coarse.height;
  const WindowTracer tracer(scene, coarse, 1);
  const int cols = std::min(kPrepassHogelsPerAxis, in.grid.nx),
            rows = std::min(kPrepassHogelsPerAxis, in.grid.ny);
  ImageF color, depth;
  TraceCounters counters;
  double lo = 0, hi = 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      const int col = int((i + 0.5) * in.grid.nx / cols), row = int((j + 0.5) * in.grid.ny / rows);
      tracer.Render(in.grid.Center(col, row), &color, &counters, &depth);
      ++r.prepass_hogels;
      for (int y = 0; y < coarse.height; ++y)
        for (int x = 0; x < coarse.width; ++x) {
          const float s = depth.Pixel(x, y)[0];
          if (!std::isfinite(s)) continue;
          const double z = -double(s) * PencilDirection(coarse, x, y, 0, 0, 1).z;
          lo = r.prepass_hits == 0 ? z : std::min(lo, z);
          hi = r.prepass_hits == 0 ? z : std::max(hi, z);
          ++r.prepass_hits;
        }
    }
  r.prepass_lines = counters.traced + counters.culled;
  r.seen_z_min = lo;
  r.seen_z_max = hi;
  const double depth_mm = r.prepass_hits > 0 ? std::max(std::abs(lo), std::abs(hi))
                          : box.Empty()      ? 0.0
                                             : std::max(std::abs(box.lo.z), std::abs(box.hi.z));
  WindowForDepth(depth_mm, in, &r);
  return r;
}

std::vector<std::string> AutoResolution::Explain(const AutoResolutionInput& in) const {
  std::vector<std::string> lines;
  lines.push_back(
      Printf("depth: the scene's box spans z = %.2f .. %.2f mm; ", box_z_min, box_z_max) +
      (prepass_hits > 0
           ? Printf("a pre-pass of %.0f hogels x %.0f lines met surfaces at z = %.2f .. %.2f mm",
                    prepass_hogels, double(prepass_window_x) * prepass_window_y, seen_z_min,
                    seen_z_max)
           : Printf("a pre-pass of %.0f hogels x %.0f lines met nothing: the box decides",
                    prepass_hogels, double(prepass_window_x) * prepass_window_y)) +
      Printf("; |z|max = %.2f mm", depth_mm));
  if (std::isfinite(spacing_rad)) {
    lines.push_back(
        Printf("spacing: pitch / (detail x |z|max) = %.3f / (%.2f x %.2f) = %.5f rad",
               in.grid.pitch_mm, in.detail, depth_mm, spacing_rad) +
        Printf(" (%.4f deg): it misplaces a point by at most |z|max x spacing / 2 = %.3f mm, "
               "1/detail of the %.3f mm the hogel grid already does",
               spacing_rad * 180 / M_PI, depth_mm * spacing_rad / 2, in.grid.pitch_mm / 2));
  } else {
    lines.push_back("spacing: everything lies on the plate, so no angular spacing misplaces it");
  }
  lines.push_back(
      Printf("window: %.0f x %.0f", window_x, window_y) +
      (clamped_to_printer ? " (the printer's own: it cannot show finer)"
       : clamped_to_min   ? " (the minimum window)"
                          : "") +
      Printf(", %.4f of the printer's %.0f x %.0f pixels",
             double(window_x) * window_y / (double(in.printer.width) * in.printer.height),
             in.printer.width, in.printer.height));
  if (dpp_frequency > 0) {
    lines.push_back(Printf("dpp frequency: %.0f, the seed's match to that window", dpp_frequency));
  } else {
    lines.push_back(Printf("dpp frequency: none up to %.0f is as fine as that window",
                           DirectionSet::kMaxFrequency));
  }
  return lines;
}

}  // namespace hogel
