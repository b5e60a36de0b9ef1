#include "pipeline/window_tracer.h"

#include <algorithm>

namespace hogel {

WindowTracer::WindowTracer(const RayScene& scene, const Window& window, int supersample)
    : scene_(scene), window_(window), supersample_(std::max(1, supersample)) {}

namespace {

// The packet loop: lane k is the line through point(k) with emitted direction dir(k).
template <typename Point, typename Dir>
void TraceLanes(const RayScene& scene, Point point, Dir dir, int lanes, float weight,
                float* const* outs, bool add, TraceCounters* counters, float* const* depth_outs) {
  LinePacket packet;
  glm::vec3 radiance[16];
  alignas(64) float depth[16];
  int any = 0;
  for (int k = 0; k < 16; ++k) {
    if (k >= lanes) {
      packet.valid[k] = 0;
    } else if (scene.SetLine(point(k), dir(k), k, &packet)) {
      ++any;
    } else {
      ++counters->culled;
    }
  }
  if (any > 0) {
    scene.Trace16(packet, radiance, depth_outs ? depth : nullptr);
    counters->traced += any;
  } else {
    std::fill_n(radiance, 16, scene.Background());
    std::fill_n(depth, 16, kBackgroundDepth);
  }
  if (depth_outs) {
    for (int k = 0; k < lanes; ++k) *depth_outs[k] = std::min(*depth_outs[k], depth[k]);
  }
  for (int k = 0; k < lanes; ++k) {
    if (!add) outs[k][0] = outs[k][1] = outs[k][2] = 0.0f;
    outs[k][0] += weight * radiance[k].r;
    outs[k][1] += weight * radiance[k].g;
    outs[k][2] += weight * radiance[k].b;
  }
}

}  // namespace

void TracePacket(const RayScene& scene, const glm::dvec3& p, const glm::dvec3* dirs, int lanes,
                 float weight, float* const* outs, TraceCounters* counters, float* const* depth_outs) {
  TraceLanes(scene, [&](int) -> const glm::dvec3& { return p; },
             [&](int k) -> const glm::dvec3& { return dirs[k]; }, lanes, weight, outs, true,
             counters, depth_outs);
}

void TraceParallelLines(const RayScene& scene, const glm::dvec3* points, const glm::dvec3& d,
                        int lanes, float* const* outs, TraceCounters* counters) {
  TraceLanes(scene, [&](int k) -> const glm::dvec3& { return points[k]; },
             [&](int) -> const glm::dvec3& { return d; }, lanes, 1.0f, outs, false, counters, nullptr);
}

void TraceLines(const RayScene& scene, const glm::dvec3* points, const glm::dvec3* dirs, int lanes,
                float weight, float* const* outs, TraceCounters* counters, float* const* depth_outs) {
  TraceLanes(scene, [&](int k) -> const glm::dvec3& { return points[k]; },
             [&](int k) -> const glm::dvec3& { return dirs[k]; }, lanes, weight, outs, true,
             counters, depth_outs);
}

glm::dvec3 PencilDirection(const Window& window, int x, int y, int sx, int sy, int n) {
  // Sub-sample offset inside the pixel, in pixel units, centred on the pixel centre.
  const double ox = (sx + 0.5) / n - 0.5, oy = (sy + 0.5) / n - 0.5;
  return Window::Direction(window.PixelToTan(x + ox, y + oy));
}

void WindowTracer::Render(const glm::dvec3& p, ImageF* out, TraceCounters* counters, ImageF* depth) const {
  const int w = window_.width, h = window_.height, n = supersample_;
  out->Resize(w, h, 3);
  if (depth) {
    depth->Resize(w, h, 1);
    std::fill(depth->pixels.begin(), depth->pixels.end(), kBackgroundDepth);
  }
  const float weight = 1.0f / float(n * n);
  glm::dvec3 dirs[16];
  float* outs[16];
  float* depth_outs[16];
  for (int by = 0; by < h; by += 4) {
    for (int bx = 0; bx < w; bx += 4) {
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          int lanes = 0;
          for (int k = 0; k < 16; ++k) {
            int x = bx + (k & 3), y = by + (k >> 2);
            if (x >= w || y >= h) continue;
            dirs[lanes] = PencilDirection(window_, x, y, sx, sy, n);
            if (depth) depth_outs[lanes] = depth->Pixel(x, y);
            outs[lanes++] = out->Pixel(x, y);
          }
          TracePacket(scene_, p, dirs, lanes, weight, outs, counters, depth ? depth_outs : nullptr);
        }
      }
    }
  }
}

void WindowTracer::RenderPixels(const glm::dvec3& p, const std::vector<uint32_t>& pixels, ImageF* out,
                                TraceCounters* counters, ImageF* depth) const {
  const int w = window_.width, n = supersample_;
  const float weight = 1.0f / float(n * n);
  glm::dvec3 dirs[16];
  float* outs[16];
  float* depth_outs[16];
  for (size_t base = 0; base < pixels.size(); base += 16) {
    const int lanes = int(std::min<size_t>(16, pixels.size() - base));
    for (int k = 0; k < lanes; ++k) {
      const int x = int(pixels[base + k] % uint32_t(w)), y = int(pixels[base + k] / uint32_t(w));
      outs[k] = out->Pixel(x, y);
      outs[k][0] = outs[k][1] = outs[k][2] = 0.0f;
      if (depth) *(depth_outs[k] = depth->Pixel(x, y)) = kBackgroundDepth;
    }
    for (int sy = 0; sy < n; ++sy) {
      for (int sx = 0; sx < n; ++sx) {
        for (int k = 0; k < lanes; ++k) {
          const int x = int(pixels[base + k] % uint32_t(w)), y = int(pixels[base + k] / uint32_t(w));
          dirs[k] = PencilDirection(window_, x, y, sx, sy, n);
        }
        TracePacket(scene_, p, dirs, lanes, weight, outs, counters, depth ? depth_outs : nullptr);
      }
    }
  }
}

}  // namespace hogel
