#include "pipeline/window_tracer.h"

#include <algorithm>

namespace hogel {

WindowTracer::WindowTracer(const RayScene& scene, const Window& window, int supersample,
                           int64_t max_table_lines)
    : scene_(scene), window_(window), supersample_(std::max(1, supersample)) {
  const int w = window_.width, h = window_.height, n = supersample_;
  const PencilGrid pencils(window_, n);
  tan_x_.resize(size_t(n) * w);
  tan_y_.resize(size_t(n) * h);
  for (int s = 0; s < n; ++s) {
    for (int x = 0; x < w; ++x) tan_x_[size_t(s) * w + x] = pencils.TanX(x, s);
    for (int y = 0; y < h; ++y) tan_y_[size_t(s) * h + y] = pencils.TanY(y, s);
  }
  const int64_t blocks = int64_t((w + 3) / 4) * ((h + 3) / 4);
  if (blocks * 16 * n * n > max_table_lines) return;
  dir_table_.resize(size_t(blocks) * n * n);
  size_t i = 0;
  int lane_x[16], lane_y[16];
  for (int by = 0; by < h; by += 4) {
    for (int bx = 0; bx < w; bx += 4) {
      BlockLanes(bx, by, lane_x, lane_y);
      for (int sy = 0; sy < n; ++sy)
        for (int sx = 0; sx < n; ++sx) BlockDirs(lane_x, lane_y, sx, sy, &dir_table_[i++]);
    }
  }
}

int WindowTracer::BlockLanes(int bx, int by, int lane_x[16], int lane_y[16]) const {
  // A whole 4 x 4 block: lane k is pixel (bx + k % 4, by + k / 4). A block at the right or bottom
  // edge has fewer pixels, numbered row by row; its other lanes repeat (bx, by) and nobody reads
  // them.
  int lanes = 0;
  for (int k = 0; k < 16; ++k) {
    const int x = bx + (k & 3), y = by + (k >> 2);
    if (x >= window_.width || y >= window_.height) continue;
    lane_x[lanes] = x;
    lane_y[lanes++] = y;
  }
  for (int k = lanes; k < 16; ++k) lane_x[k] = bx, lane_y[k] = by;
  return lanes;
}

void WindowTracer::BlockDirs(const int lane_x[16], const int lane_y[16], int sx, int sy,
                             LaneDirs* dirs) const {
  const float* tx_row = &tan_x_[size_t(sx) * window_.width];
  const float* ty_row = &tan_y_[size_t(sy) * window_.height];
  alignas(64) float tx[16], ty[16];
  for (int k = 0; k < 16; ++k) {
    tx[k] = tx_row[lane_x[k]];
    ty[k] = ty_row[lane_y[k]];
  }
  for (int k = 0; k < 16; ++k) dirs->Set(k, PencilGrid::Unit(tx[k], ty[k]));
}

namespace {

// Traces the set-up packet (`any` of its first `lanes` lanes valid) into radiance[16] and, with
// `depth`, depth[16]; a packet with no valid lane is background without calling Embree.
void TraceOrCull(const RayScene& scene, const LinePacket& packet, int any, int lanes,
                 TraceCounters* counters, glm::vec3 radiance[16], float* depth) {
  counters->culled += lanes - any;
  if (any > 0) {
    counters->hits += scene.Trace16(packet, radiance, depth);
    counters->traced += any;
  } else {
    std::fill_n(radiance, 16, scene.Background());
    if (depth) std::fill_n(depth, 16, kBackgroundDepth);
  }
}

// The packet loop: the packet is set up; lanes [0, lanes) add (or write) their radiance.
void TraceLanes(const RayScene& scene, LinePacket& packet, int any, int lanes, float weight,
                float* const* outs, bool add, TraceCounters* counters, float* const* depth_outs) {
  glm::vec3 radiance[16];
  alignas(64) float depth[16];
  TraceOrCull(scene, packet, any, lanes, counters, radiance, depth_outs ? depth : nullptr);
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
                 float weight, float* const* outs, TraceCounters* counters,
                 float* const* depth_outs) {
  LinePacket packet;
  const int any = scene.SetLines(p, dirs, lanes, &packet);
  TraceLanes(scene, packet, any, lanes, weight, outs, true, counters, depth_outs);
}

void TracePacket(const RayScene& scene, const glm::dvec3& p, const glm::dvec3* dirs, int lanes,
                 float weight, float* const* outs, TraceCounters* counters,
                 float* const* depth_outs) {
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
                float weight, float* const* outs, TraceCounters* counters,
                float* const* depth_outs) {
  LinePacket packet;
  const int any = scene.SetLines(points, ToLaneDirs(dirs, lanes), lanes, &packet);
  TraceLanes(scene, packet, any, lanes, weight, outs, true, counters, depth_outs);
}

void WindowTracer::Render(const glm::dvec3& p, ImageF* out, TraceCounters* counters,
                          ImageF* depth) const {
  const int w = window_.width, h = window_.height, n = supersample_;
  out->Reshape(w, h, 3);  // the first sub-sample writes every pixel
  if (depth) {
    depth->Reshape(w, h, 1);
    std::fill(depth->pixels.begin(), depth->pixels.end(), kBackgroundDepth);
  }
  const float weight = 1.0f / float(n * n);
  const LaneDirs* table = dir_table_.empty() ? nullptr : dir_table_.data();
  LaneDirs computed;
  LinePacket packet;
  glm::vec3 radiance[16];
  alignas(64) float lane_depth[16];
  float* outs[16];
  float* depth_outs[16];
  int lane_x[16], lane_y[16];
  for (int by = 0; by < h; by += 4) {
    for (int bx = 0; bx < w; bx += 4) {
      const int lanes = BlockLanes(bx, by, lane_x, lane_y);
      const bool whole = lanes == 16;
      if (!whole) {
        for (int k = 0; k < lanes; ++k) {
          outs[k] = out->Pixel(lane_x[k], lane_y[k]);
          if (depth) depth_outs[k] = depth->Pixel(lane_x[k], lane_y[k]);
        }
      }
      for (int sy = 0; sy < n; ++sy) {
        for (int sx = 0; sx < n; ++sx) {
          const LaneDirs* dirs = table ? table++ : &computed;
          if (!table) BlockDirs(lane_x, lane_y, sx, sy, &computed);
          const bool first = sy == 0 && sx == 0;
          const int any = scene_.SetLines(p, *dirs, lanes, &packet);
          if (!whole) {
            TraceLanes(scene_, packet, any, lanes, weight, outs, !first, counters,
                       depth ? depth_outs : nullptr);
            continue;
          }
          TraceOrCull(scene_, packet, any, 16, counters, radiance, depth ? lane_depth : nullptr);
          // The same sums as TraceLanes (0 + weight x radiance first), written row by row.
          for (int r = 0; r < 4; ++r) {
            float* o = out->Pixel(bx, by + r);
            for (int c = 0; c < 4; ++c) {
              const glm::vec3& v = radiance[4 * r + c];
              for (int i = 0; i < 3; ++i)
                o[3 * c + i] = (first ? 0.0f : o[3 * c + i]) + weight * v[i];
            }
            if (depth) {
              float* d = depth->Pixel(bx, by + r);
              for (int c = 0; c < 4; ++c) d[c] = std::min(d[c], lane_depth[4 * r + c]);
            }
          }
        }
      }
    }
  }
}

void WindowTracer::RenderPixels(const glm::dvec3& p, const std::vector<uint32_t>& pixels,
                                ImageF* out, TraceCounters* counters, ImageF* depth) const {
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
          const int x = int(pixels[base + k] % uint32_t(w)),
                    y = int(pixels[base + k] / uint32_t(w));
          dirs.Set(k, pencils.Direction(x, y, sx, sy));
        }
        TracePacket(scene_, p, dirs, lanes, weight, outs, counters, depth ? depth_outs : nullptr);
      }
    }
  }
}

}  // namespace hogel
