#include "pipeline/window_tracer.h"

#include <algorithm>

namespace hogel {

WindowTracer::WindowTracer(const RayScene& scene, const Window& window, int supersample)
    : scene_(scene), window_(window), supersample_(std::max(1, supersample)) {}

void WindowTracer::Render(const glm::dvec3& p, ImageF* out, TraceCounters* counters) const {
  const int w = window_.width, h = window_.height, n = supersample_;
  out->Resize(w, h, 3);
  const float weight = 1.0f / float(n * n);
  LinePacket packet;
  glm::vec3 radiance[16];
  for (int by = 0; by < h; by += 4) {
    for (int bx = 0; bx < w; bx += 4) {
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          // Sub-sample offset inside the pixel, in pixel units, centred on the pixel centre.
          const double ox = (sx + 0.5) / n - 0.5, oy = (sy + 0.5) / n - 0.5;
          int any = 0;
          for (int k = 0; k < 16; ++k) {
            int x = bx + (k & 3), y = by + (k >> 2);
            if (x >= w || y >= h) {
              packet.valid[k] = 0;
              continue;
            }
            glm::dvec3 d = Window::Direction(window_.PixelToTan(x + ox, y + oy));
            if (scene_.SetLine(p, d, k, &packet)) {
              ++any;
            } else {
              ++counters->culled;
            }
          }
          if (any > 0) {
            scene_.Trace16(packet, radiance);
            counters->traced += any;
          } else {
            std::fill_n(radiance, 16, scene_.Background());
          }
          for (int k = 0; k < 16; ++k) {
            int x = bx + (k & 3), y = by + (k >> 2);
            if (x >= w || y >= h) continue;
            float* px = out->Pixel(x, y);
            px[0] += weight * radiance[k].r;
            px[1] += weight * radiance[k].g;
            px[2] += weight * radiance[k].b;
          }
        }
      }
    }
  }
}

}  // namespace hogel
