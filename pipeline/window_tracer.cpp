#include "pipeline/window_tracer.h"

#include <algorithm>

namespace hogel {

WindowTracer::WindowTracer(const RayScene& scene, const Window& window, int supersample)
    : scene_(scene), window_(window), supersample_(std::max(1, supersample)) {}

namespace {

// The packet loop: the packet is set up; lanes [0, lanes) add (or write) their radiance.
void TraceLanes(const RayScene& scene, LinePacket& packet, int any, int lanes, float weight,
                float* const* outs, bool add, TraceCounters* counters, float* const* depth_outs) {
  glm::vec3 radiance[16];
  alignas(64) float depth[16];
  counters->culled += lanes - any;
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

LaneDirs ToLaneDirs(const glm::dvec3* dirs, int lanes) {
  LaneDirs d;
  for (int k = 0; k < 16; ++k) d.Set(k, k < lanes ? dirs[k] : glm::dvec3(0, 0, 1));
  return d;
}

}  // namespace

void TracePacket(const RayScene& scene, const glm::dvec3& p, const LaneDirs& dirs, int lanes,
                 float weight, float* const* outs, TraceCounters* counters, float* const* depth_outs) {
  LinePacket packet;
  const int any = scene.SetLines(p, dirs, lanes, &packet);
  TraceLanes(scene, packet, any, lanes, weight, outs, true, counters, depth_outs);
}

void TracePacket(const RayScene& scene, const glm::dvec3& p, const glm::dvec3* dirs, int lanes,
                 float weight, float* const* outs, TraceCounters* counters, float* const* depth_outs) {
  TracePacket(scene, p, ToLaneDirs(dirs, lanes), lanes, weight, outs, counters, depth_outs);
}

void TraceParallelLines(const RayScene& scene, const glm::dvec3* points, const glm::dvec3& d,
                        int lanes, float* const* outs, TraceCounters* counters) {
  LaneDirs dirs = {};
  for (int k = 0; k < 16; ++k) dirs.Set(k, d);
  LinePacket packet;
  const int any = scene.SetLines(points, dirs, lanes, &packet);
  TraceLanes(scene, packet, any, lanes, 1.0f, outs, false, counters, nullptr);
}

void TraceLines(const RayScene& scene, const glm::dvec3* points, const glm::dvec3* dirs, int lanes,
                float weight, float* const* outs, TraceCounters* counters, float* const* depth_outs) {
  LinePacket packet;
  const int any = scene.SetLines(points, ToLaneDirs(dirs, lanes), lanes, &packet);
  TraceLanes(scene, packet, any, lanes, weight, outs, true, counters, depth_outs);
}

void WindowTracer::Render(const glm::dvec3& p, ImageF* out, TraceCounters* counters, ImageF* depth) const {
  const int w = window_.width, h = window_.height, n = supersample_;
  out->Resize(w, h, 3);
  if (depth) {
    depth->Resize(w, h, 1);
    std::fill(depth->pixels.begin(), depth->pixels.end(), kBackgroundDepth);
  }
  const float weight = 1.0f / float(n * n);
  const PencilGrid pencils(window_, n);
  LaneDirs dirs = {};
  float* outs[16];
  float* depth_outs[16];
  int lane_x[16], lane_y[16];
  for (int by = 0; by < h; by += 4) {
    for (int bx = 0; bx < w; bx += 4) {
      // The block's pixels, row by row (a block at the right or bottom edge has fewer).
      int lanes = 0;
      for (int k = 0; k < 16; ++k) {
        const int x = bx + (k & 3), y = by + (k >> 2);
        if (x >= w || y >= h) continue;
        lane_x[lanes] = x;
        lane_y[lanes] = y;
        if (depth) depth_outs[lanes] = depth->Pixel(x, y);
        outs[lanes++] = out->Pixel(x, y);
      }
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          alignas(64) float tx[16], ty[16];
          for (int k = 0; k < 16; ++k) {
            tx[k] = pencils.TanX(k < lanes ? lane_x[k] : bx, sx);
            ty[k] = pencils.TanY(k < lanes ? lane_y[k] : by, sy);
          }
          for (int k = 0; k < 16; ++k) dirs.Set(k, PencilGrid::Unit(tx[k], ty[k]));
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
  const PencilGrid pencils(window_, n);
  LaneDirs dirs = {};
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
          dirs.Set(k, pencils.Direction(x, y, sx, sy));
        }
        TracePacket(scene_, p, dirs, lanes, weight, outs, counters, depth ? depth_outs : nullptr);
      }
    }
  }
}

}  // namespace hogel
