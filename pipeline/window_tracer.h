// Renders the planar window of one hogel: for every pixel of a W x H window (printers/geometry.h),
// the radiance along the line through the hogel centre in that pixel's direction, optionally
// averaged over n x n directions spread uniformly (in window coordinates) across the pixel's pencil.
// Lines are traced in 4 x 4 pixel blocks, one Embree packet per block and sub-sample, so neighbouring
// lanes are coherent. The block order is fixed, so results do not depend on the thread count.
#pragma once

#include <cstdint>
#include <vector>

#include "common/image.h"
#include "pipeline/ray_scene.h"
#include "printers/geometry.h"

namespace hogel {

struct TraceCounters {
  int64_t traced = 0;  // lines handed to Embree
  int64_t culled = 0;  // lines that miss the scene bounds, never traced
};

// Traces up to 16 lines through hogel centre `p`: lane k (k < lanes) has emitted direction
// dirs[k] and adds weight x radiance to the 3 floats at outs[k]; with `depth_outs`, the float at
// depth_outs[k] becomes the smaller of itself and the lane's depth (pipeline/ray_scene.h: the
// nearest surface of a pixel's sub-samples). Lines that miss the scene bounds get the background
// without being traced. The one packet loop of all methods.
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

// The direction of sub-sample (sx, sy) of n x n spread uniformly, in window coordinates, across
// pixel (x, y)'s pencil (n = 1: the pixel centre). The one supersampling rule of every tracer.
glm::dvec3 PencilDirection(const Window& window, int x, int y, int sx, int sy, int n);

class WindowTracer {
 public:
  // `supersample` >= 1 directions per pixel axis.
  WindowTracer(const RayScene& scene, const Window& window, int supersample);

  // Renders the window seen from hogel centre `p` (mm) into `out` (resized to W x H x 3), and
  // with `depth` each pixel's depth (W x H x 1: the nearest of its sub-samples').
  // Thread-safe: no shared mutable state.
  void Render(const glm::dvec3& p, ImageF* out, TraceCounters* counters, ImageF* depth = nullptr) const;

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
};

}  // namespace hogel
