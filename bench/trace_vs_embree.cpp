// Benchmark: hogel's trace stage against an independent raw Embree loop tracing the same lines
// (its own rays, no code shared with the pipeline), and end-to-end hogels/s, in one process,
// interleaved A B A B so that machine noise hits both alike (this machine's speed drifts between
// runs). Prints medians, ranges and ratios, never asserts on time.
//
//   hogel_bench_trace [MESH] [--hogels N] [--rounds R]
//
// Defaults: the seed printer (110 x 98 degrees), a 320 x 256 2PP window, 16 x 16 hogels, the
// 121k-triangle glTF engine from assimp-testmodels fitted behind the plate.
#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "bench/bench_util.h"
#include "common/parallel.h"
#include "common/progress.h"
#include "common/stats.h"
#include "formats/texture.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "scene/mesh_import.h"
#include "pipeline/ray_scene.h"
#include "pipeline/window_tracer.h"
#include "printers/geometry.h"

namespace hogel {
namespace {

// The self-comparison (labelled so in the output): the same triangles in a bare Embree scene
// (same build quality), the lines set up by hogel's own PencilDirection and RayScene::SetLines,
// rtcIntersect16 on every 4 x 4 block (culled packets included) with the coherent flag. It shares
// hogel's line set-up, so it is not a floor; the independent loop below is.
class RawEmbree {
 public:
  explicit RawEmbree(const SceneDesc& scene) {
    device_ = rtcNewDevice(nullptr);
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    for (const Mesh& m : scene.meshes) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
      auto* i = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.indices.size() / 3));
      std::memcpy(v, m.positions.data(), m.positions.size() * 12);
      std::memcpy(i, m.indices.data(), m.indices.size() * 4);
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene_, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene_);
  }
  ~RawEmbree() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  // Traces one hogel's window; returns the number of hits (so the work is not optimised away).
  RTCScene Scene() const { return scene_; }
  int64_t TraceHogel(const RayScene& bounds, const Window& w, const glm::dvec3& p) const {
    int64_t hits = 0;
    LinePacket packet;
    alignas(64) RTCRayHit16 rh;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int by = 0; by < w.height; by += 4)
      for (int bx = 0; bx < w.width; bx += 4) {
        LaneDirs dirs;
        for (int k = 0; k < 16; ++k)
          dirs.Set(k, PencilDirection(w, bx + (k & 3), by + (k >> 2), 0, 0, 1));
        bounds.SetLines(p, dirs, 16, &packet);
        for (int k = 0; k < 16; ++k) {
          rh.ray.org_x[k] = packet.ox[k];
          rh.ray.org_y[k] = packet.oy[k];
          rh.ray.org_z[k] = packet.oz[k];
          rh.ray.dir_x[k] = -packet.dx[k];
          rh.ray.dir_y[k] = -packet.dy[k];
          rh.ray.dir_z[k] = -packet.dz[k];
          rh.ray.tnear[k] = 0;
          rh.ray.tfar[k] = packet.valid[k] ? packet.t_far[k] : -1.0f;
          rh.ray.mask[k] = ~0u;
          rh.ray.flags[k] = 0;
          rh.ray.time[k] = 0;
          rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        rtcIntersect16(packet.valid, scene_, &ctx, &rh);
        for (int k = 0; k < 16; ++k) hits += rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
      }
    return hits;
  }

 private:
  RTCDevice device_;
  RTCScene scene_;
};

// The independent yardstick: shares no code with hogel's trace. Its own bounding sphere (from the
// vertices, with the same rule: box centre, half-diagonal x (1 + 1e-4) + 1e-3 mm), its own float
// rays with unnormalised emitted directions (tx, ty, 1), entering at the sphere on the viewer's
// side, traced toward -d; lines that miss the sphere are not traced and a packet with none left is
// skipped (the same culling rule hogel applies). No shading.
class IndependentLoop {
 public:
  IndependentLoop(const RawEmbree& embree, const SceneDesc& scene) : embree_(embree) {
    glm::vec3 lo(1e30f), hi(-1e30f);
    for (const Mesh& m : scene.meshes)
      for (const glm::vec3& v : m.positions) {
        lo = glm::min(lo, v);
        hi = glm::max(hi, v);
      }
    centre_ = 0.5f * (lo + hi);
    radius_ = 0.5f * glm::length(hi - lo) * (1.0f + 1e-4f) + 1e-3f;
  }
  int64_t TraceHogel(float tan_x, float tan_y, int w, int h, const glm::vec3& p) const {
    int64_t hits = 0;
    alignas(64) int valid[16];
    alignas(64) RTCRayHit16 rh;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    const float step_x = 2 * tan_x / float(w), step_y = 2 * tan_y / float(h);
    const glm::vec3 pc = p - centre_;
    const float cc = glm::dot(pc, pc) - radius_ * radius_;
    for (int by = 0; by < h; by += 4)
      for (int bx = 0; bx < w; bx += 4) {
        int any = 0;
        for (int k = 0; k < 16; ++k) {
          const int c = bx + (k & 3), r = by + (k >> 2);
          const glm::vec3 d(-tan_x + (float(c) + 0.5f) * step_x, tan_y - (float(r) + 0.5f) * step_y,
                            1.0f);
          const float a = glm::dot(d, d), b = glm::dot(d, pc), disc = b * b - a * cc;
          valid[k] = c < w && r < h && disc > 0 ? -1 : 0;
          if (!valid[k]) {
            // Inactive lanes still need a well-formed interval: Embree's AVX2 hybrid path (16 rays
            // as two packets of 8) asserts tnear >= 0 on lanes its own test finds live.
            rh.ray.tnear[k] = 0;
            rh.ray.tfar[k] = -1;
            continue;
          }
          ++any;
          const float root = std::sqrt(disc), enter = (-b + root) / a;
          rh.ray.org_x[k] = p.x + enter * d.x;
          rh.ray.org_y[k] = p.y + enter * d.y;
          rh.ray.org_z[k] = p.z + enter * d.z;
          rh.ray.dir_x[k] = -d.x;
          rh.ray.dir_y[k] = -d.y;
          rh.ray.dir_z[k] = -d.z;
          rh.ray.tnear[k] = 0;
          rh.ray.tfar[k] = 2 * root / a;
          rh.ray.mask[k] = ~0u;
          rh.ray.flags[k] = 0;
          rh.ray.time[k] = 0;
          rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
        }
        if (!any) continue;
        rtcIntersect16(valid, embree_.Scene(), &ctx, &rh);
        for (int k = 0; k < 16; ++k)
          hits += valid[k] && rh.hit.geomID[k] != RTC_INVALID_GEOMETRY_ID;
      }
    return hits;
  }

 private:
  const RawEmbree& embree_;
  glm::vec3 centre_;
  float radius_;
};

using bench::Median;

// Per round, interleaved: rays per second of each loop, and the hits of the last round.
struct Rates {
  std::vector<double> ours, raw, depth, independent;
  int64_t independent_hits = 0, self_hits = 0;
};

Rates MeasureRounds(const SceneDesc& desc, const RawEmbree& raw, const RayScene& ours,
                    const Window& window, const HogelGrid& grid, int hogels, int rounds) {
  const int64_t rays = int64_t(hogels) * hogels * window.width * window.height;
  WindowTracer tracer(ours, window, 1);
  Rates r;
  std::vector<double>& ours_rate = r.ours;
  std::vector<double>& raw_rate = r.raw;
  std::vector<double>& depth_rate = r.depth;
  std::vector<double>& independent_rate = r.independent;
  int64_t& last_independent_hits = r.independent_hits;
  int64_t& last_self_hits = r.self_hits;
  std::vector<ImageF> images(MaxWorkerSlots()), depths(MaxWorkerSlots());
  const IndependentLoop independent(raw, desc);
  for (int round = 0; round < rounds; ++round) {
    Stopwatch i0;
    std::atomic<int64_t> independent_hits{0};
    ParallelFor(size_t(hogels) * hogels, 1, [&](size_t b0, size_t e, int) {
      for (size_t i = b0; i < e; ++i) {
        independent_hits += independent.TraceHogel(
            float(window.tan_half_x), float(window.tan_half_y), window.width, window.height,
            glm::vec3(grid.Center(int(i % hogels), int(i / hogels))));
      }
    });
    independent_rate.push_back(rays / i0.Seconds());
    last_independent_hits = independent_hits;
    Stopwatch a;
    ParallelFor(size_t(hogels) * hogels, 1, [&](size_t b, size_t e, int slot) {
      for (size_t i = b; i < e; ++i) {
        TraceCounters c;
        tracer.Render(grid.Center(int(i % hogels), int(i / hogels)), &images[slot], &c);
      }
    });
    ours_rate.push_back(rays / a.Seconds());
    Stopwatch b;
    std::atomic<int64_t> hits{0};
    ParallelFor(size_t(hogels) * hogels, 1, [&](size_t b0, size_t e, int) {
      for (size_t i = b0; i < e; ++i)
        hits += raw.TraceHogel(ours, window, grid.Center(int(i % hogels), int(i / hogels)));
    });
    raw_rate.push_back(rays / b.Seconds());
    last_self_hits = hits;
    // The same trace stage recording each sample's depth (pipeline/ray_scene.h).
    Stopwatch c;
    ParallelFor(size_t(hogels) * hogels, 1, [&](size_t b0, size_t e, int slot) {
      for (size_t i = b0; i < e; ++i) {
        TraceCounters counters;
        tracer.Render(grid.Center(int(i % hogels), int(i / hogels)), &images[slot], &counters,
                      &depths[slot]);
      }
    });
    depth_rate.push_back(rays / c.Seconds());
  }
  return r;
}

void PrintRates(const Rates& r, const std::string& mesh, const SceneDesc& desc, int hogels,
                int rounds) {
  const std::vector<double>& ours_rate = r.ours;
  const std::vector<double>& raw_rate = r.raw;
  const std::vector<double>& depth_rate = r.depth;
  const std::vector<double>& independent_rate = r.independent;
  const int64_t last_independent_hits = r.independent_hits, last_self_hits = r.self_hits;
  const int64_t rays = int64_t(hogels) * hogels * 320 * 256;
  std::printf("mesh            %s (%lld triangles)\n", mesh.c_str(),
              (long long)TriangleCount(desc));
  std::printf("rays            %lld per round (%dx%d hogels x 320x256), %d rounds, %d threads\n",
              (long long)rays, hogels, hogels, rounds, ThreadsInUse());
  auto range = [](const std::vector<double>& v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "[%.1f, %.1f]", *std::min_element(v.begin(), v.end()) / 1e6,
                  *std::max_element(v.begin(), v.end()) / 1e6);
    return std::string(buf);
  };
  std::printf("trace stage     %.1f Mrays/s %s (hogel: lines, packets, shading, accumulation)\n",
              Median(ours_rate) / 1e6, range(ours_rate).c_str());
  std::printf(
      "raw Embree      %.1f Mrays/s %s (independent: own float rays, same culling, no shading)\n",
      Median(independent_rate) / 1e6, range(independent_rate).c_str());
  std::printf("ratio           %.2f: trace stage / independent raw loop (goal >= 0.9)\n",
              Median(ours_rate) / Median(independent_rate));
  std::printf("same lines      %lld hits (independent) against %lld (hogel's line set-up)\n",
              (long long)last_independent_hits, (long long)last_self_hits);
  std::printf(
      "self-comparison %.1f Mrays/s %s: a loop on hogel's own line set-up, culled packets "
      "traced too (not a floor): ratio %.2f\n",
      Median(raw_rate) / 1e6, range(raw_rate).c_str(), Median(ours_rate) / Median(raw_rate));
  std::printf("with depth      %.1f Mrays/s: recording depth costs a ratio of %.3f (1 = nothing)\n",
              Median(depth_rate) / 1e6, Median(depth_rate) / Median(ours_rate));
}

// End to end: the whole job (load, BVH, trace, resample, encode, LZW TIFF write, manifest).
void EndToEnd(const std::string& mesh, int hogels) {
  // End to end: the whole job (load, BVH, trace, resample, encode, LZW TIFF write, manifest).
  namespace fs = std::filesystem;
  fs::path out = fs::temp_directory_path() / "hogel-bench-out";
  std::string job_text =
      "[scene]\nmesh = \"" + mesh +
      "\"\nfit = { center_mm = [0.0, 0.0, -14.0], radius_mm = 12.0 }\n"
      "[hologram]\nhogels = [" +
      std::to_string(hogels) + ", " + std::to_string(hogels) +
      "]\nprinter = \"seed-2mm\"\n[method]\nname = \"2pp\"\nwindow = [320, 256]\n"
      "filter = \"lanczos3\"\n[output]\ndir = \"" +
      out.string() + "\"\n";
  Job job = ParseJob(job_text, "bench.toml", ".");
  RunOptions o;
  o.show_progress = o.log = false;
  Progress progress;
  RunStats s = RunJob(job, o, &progress);
  double thread_total = s.trace_thread_s + s.resample_thread_s + s.encode_write_thread_s;
  std::printf("end to end      %.1f hogels/s (%lld hogels of 1280x1024, LZW TIFF, %.1f s)\n",
              s.hogels / s.total_wall_s, (long long)s.hogels, s.total_wall_s);
  std::printf("  thread time   trace %.0f%%, resample %.0f%%, encode+write %.0f%%\n",
              100 * s.trace_thread_s / thread_total, 100 * s.resample_thread_s / thread_total,
              100 * s.encode_write_thread_s / thread_total);
  fs::remove_all(out);
}

int Main(int argc, char** argv) {
  std::string mesh =
      "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  int hogels = 16, rounds = 3;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--hogels" && i + 1 < argc)
      hogels = std::stoi(argv[++i]);
    else if (a == "--rounds" && i + 1 < argc)
      rounds = std::stoi(argv[++i]);
    else
      mesh = a;
  }
  SceneDesc desc = ImportMesh(mesh, DecodeTexture);
  TransformScene(FitTransform(SceneBounds(desc), {0, 0, -14}, 12.0), &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.85f});
  RawEmbree raw(desc);
  RayScene ours(desc);
  const Window window = Window::FromFov(110, 98, 320, 256);
  const HogelGrid grid{hogels, hogels, 2.0};
  const Rates r = MeasureRounds(desc, raw, ours, window, grid, hogels, rounds);
  PrintRates(r, mesh, desc, hogels, rounds);
  EndToEnd(mesh, hogels);
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) {
  return hogel::Main(argc, argv);
}
