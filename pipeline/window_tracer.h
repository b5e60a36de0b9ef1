// Renders the planar window of one hogel: for every pixel of a W x H window (printers/geometry.h),
// the radiance along the line through the hogel centre in that pixel's direction, optionally
// averaged over n x n directions spread uniformly (in window coordinates) across the pixel's
// pencil. Lines are traced in 4 x 4 pixel blocks, one Embree packet per block and sub-sample, so
// neighbouring lanes are coherent. The block order is fixed, so results do not depend on the thread
// count.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "common/image.h"
#include "pipeline/ray_scene.h"
#include "printers/geometry.h"

namespace hogel {

struct TraceCounters {
  int64_t traced = 0;  // lines handed to Embree
  int64_t culled = 0;  // lines that miss the scene bounds, never traced
  int64_t hits = 0;    // of the traced, those that met a surface (the costly ones)
  void Add(const TraceCounters& o) {
    traced += o.traced;
    culled += o.culled;
    hits += o.hits;
  }
};

// Traces up to 16 lines through hogel centre `p`: lane k (k < lanes) has emitted direction
// dirs[k] and adds weight x radiance to the 3 floats at outs[k]; with `depth_outs`, the float at
// depth_outs[k] becomes the smaller of itself and the lane's depth (pipeline/ray_scene.h: the
// nearest surface of a pixel's sub-samples). Lines that miss the scene bounds get the background
// without being traced. The one packet loop of all methods.
void TracePacket(const RayScene& scene, const glm::dvec3& p, const LaneDirs& dirs, int lanes,
                 float weight, float* const* outs, TraceCounters* counters,
                 float* const* depth_outs = nullptr);
// The same with the directions in double (converted to float per packet).
void TracePacket(const RayScene& scene, const glm::dvec3& p, const glm::dvec3* dirs, int lanes,
                 float weight, float* const* outs, TraceCounters* counters,
                 float* const* depth_outs = nullptr);
// The same for parallel lines (orthographic images): lane k passes through points[k], all with
// emitted direction d, and writes (not adds) its radiance to outs[k].
void TraceParallelLines(const RayScene& scene, const glm::dvec3* points, const glm::dvec3& d,
                        int lanes, float* const* outs, TraceCounters* counters);

// General lanes: lane k is the line through points[k] with emitted direction dirs[k]; adds
// weight x radiance to outs[k].
void TraceLines(const RayScene& scene, const glm::dvec3* points, const glm::dvec3* dirs, int lanes,
                float weight, float* const* outs, TraceCounters* counters,
                float* const* depth_outs = nullptr);

// The directions of the n x n sub-samples spread uniformly, in window coordinates, across each
// pixel's pencil (n = 1: the pixel centre), as every tracer traces them: window coordinates in
// double, the unit vector in float. The one supersampling rule of every tracer; the sizes and
// offsets are computed once, so that the window tracer's packet loop is a few multiply-adds and a
// square root per line.
class PencilGrid {
 public:
  PencilGrid(const Window& window, int n)
      : tan_x_(-window.tan_half_x), tan_y_(window.tan_half_y), size_(window.PixelSizeTan()) {
    if (n < 1 || n > kMaxSub) throw std::logic_error("PencilGrid: more sub-samples than it holds");
    for (int s = 0; s < n; ++s) offset_[s] = (s + 0.5) / n - 0.5;
  }
  // Window coordinates of sub-sample sx of column x and sy of row y: PixelToTan at the pixel
  // centre plus the sub-sample's offset.
  float TanX(int x, int sx) const { return float(tan_x_ + ((x + offset_[sx]) + 0.5) * size_.x); }
  float TanY(int y, int sy) const { return float(tan_y_ - ((y + offset_[sy]) + 0.5) * size_.y); }
  // The unit direction of window coordinates (tx, ty).
  static glm::vec3 Unit(float tx, float ty) {
    const float inv = 1.0f / std::sqrt(tx * tx + ty * ty + 1.0f);
    return {tx * inv, ty * inv, inv};
  }
  // Sub-sample (sx, sy) of pixel (x, y).
  glm::vec3 Direction(int x, int y, int sx, int sy) const { return Unit(TanX(x, sx), TanY(y, sy)); }
  // Sub-samples per axis: jobs allow 16 (jobs/job.cpp), as does the preview's printer floor.
  static constexpr int kMaxSub = 16;

 private:
  double tan_x_, tan_y_;
  glm::dvec2 size_;
  double offset_[kMaxSub] = {};
};

// One sub-sample's direction (PencilGrid, for callers that need a single one).
inline glm::vec3 PencilDirection(const Window& window, int x, int y, int sx, int sy, int n) {
  return PencilGrid(window, n).Direction(x, y, sx, sy);
}

class WindowTracer {
 public:
  // Above this many lines per hogel, Render computes each packet's directions as it goes
  // instead of reading them from a table made once (12 bytes a line: 48 MB).
  static constexpr int64_t kMaxTableLines = int64_t(1) << 22;
  // `supersample` >= 1 directions per pixel axis. `max_table_lines` 0: no table, for a tracer
  // used only through RenderPixels, and for tests that compare the two ways of getting the
  // directions (they give the same floats).
  WindowTracer(const RayScene& scene, const Window& window, int supersample,
               int64_t max_table_lines = kMaxTableLines);

  // Renders the window seen from hogel centre `p` (mm) into `out` (resized to W x H x 3), and
  // with `depth` each pixel's depth (W x H x 1: the nearest of its sub-samples').
  // Thread-safe: no shared mutable state.
  void Render(const glm::dvec3& p, ImageF* out, TraceCounters* counters,
              ImageF* depth = nullptr) const;

  // Traces only the listed pixels (row-major indices into the window) and overwrites them in
  // `out` (W x H x 3) and, with `depth`, in `depth` (W x H x 1); other pixels are left alone. The
  // listed pixels get exactly what Render gives them.
  void RenderPixels(const glm::dvec3& p, const std::vector<uint32_t>& pixels, ImageF* out,
                    TraceCounters* counters, ImageF* depth = nullptr) const;

  const Window& GetWindow() const { return window_; }
  int Supersample() const { return supersample_; }
  int64_t LinesPerHogel() const {
    return int64_t(window_.width) * window_.height * supersample_ * supersample_;
  }

 private:
  const RayScene& scene_;
  Window window_;
  int supersample_;
  // Lanes of the block at (bx, by): their pixels' columns and rows; returns how many are real.
  int BlockLanes(int bx, int by, int lane_x[16], int lane_y[16]) const;
  // The lanes' directions for sub-sample (sx, sy).
  void BlockDirs(const int lane_x[16], const int lane_y[16], int sx, int sy, LaneDirs* dirs) const;

  // PencilGrid's window coordinates of every column (tan_x_) and row (tan_y_), sub-sample by
  // sub-sample (W and H per sub-sample), computed once.
  std::vector<float> tan_x_, tan_y_;
  // Every packet's directions in Render's order (block by block, sub-sample by sub-sample), when
  // they fit kMaxTableLines; empty otherwise. The same for every hogel.
  std::vector<LaneDirs> dir_table_;
};

}  // namespace hogel
