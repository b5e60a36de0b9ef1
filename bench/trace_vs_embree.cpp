// Benchmark: hogel's trace stage against a plain Embree loop tracing the same rays, and end-to-end
// hogels/s, in one process, interleaved A B A B so that machine noise hits both alike (this machine's
// speed drifts between runs). Prints ratios, never asserts on time.
//
//   hogel_bench_trace [MESH] [--hogels N] [--rounds R]
//
// Defaults: the seed printer (110 x 98 degrees), a 320 x 256 2PP window, 16 x 16 hogels, the
// 121k-triangle glTF engine from assimp-testmodels fitted behind the plate.
#include <embree3/rtcore.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "common/parallel.h"
#include "common/progress.h"
#include "common/stats.h"
#include "formats/texture.h"
#include "jobs/job.h"
#include "jobs/runner.h"
#include "pipeline/mesh_import.h"
#include "pipeline/ray_scene.h"
#include "pipeline/window_tracer.h"
#include "printers/geometry.h"

namespace hogel {
namespace {

// The plain loop: the same triangles in a bare Embree scene (same build quality), the same lines
// (origin where the line enters the bounding sphere, direction -d), rtcIntersect16 on 4 x 4
// pixel blocks with the coherent flag, nothing else.
class RawEmbree {
 public:
  explicit RawEmbree(const SceneDesc& scene) {
    device_ = rtcNewDevice(nullptr);
    scene_ = rtcNewScene(device_);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
    for (const Mesh& m : scene.meshes) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
      auto* i = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.indices.size() / 3));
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
  int64_t TraceHogel(const RayScene& bounds, const Window& w, const glm::dvec3& p) const {
    int64_t hits = 0;
    LinePacket packet;
    alignas(64) RTCRayHit16 rh;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    for (int by = 0; by < w.height; by += 4)
      for (int bx = 0; bx < w.width; bx += 4) {
        for (int k = 0; k < 16; ++k) {
          bounds.SetLine(p, Window::Direction(w.PixelToTan(bx + (k & 3), by + (k >> 2))), k, &packet);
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

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int Main(int argc, char** argv) {
  std::string mesh = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  int hogels = 16, rounds = 3;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a == "--hogels" && i + 1 < argc) hogels = std::stoi(argv[++i]);
    else if (a == "--rounds" && i + 1 < argc) rounds = std::stoi(argv[++i]);
    else mesh = a;
  }
  SceneDesc desc = ImportMesh(mesh, DecodeTexture);
  TransformScene(FitTransform(SceneBounds(desc), {0, 0, -14}, 12.0), &desc);
  desc.lights.push_back({glm::normalize(glm::vec3(-0.5f, 0.7f, 1.0f)), glm::vec3(1.0f), 0.85f});
  RawEmbree raw(desc);
  RayScene ours(desc);
  const Window window = Window::FromFov(110, 98, 320, 256);
  const HogelGrid grid{hogels, hogels, 2.0};
  const int64_t rays = int64_t(hogels) * hogels * window.width * window.height;
  WindowTracer tracer(ours, window, 1);
  std::vector<ImageF> images(MaxWorkerSlots()), depths(MaxWorkerSlots());
  std::vector<double> ours_rate, raw_rate, depth_rate;
  for (int round = 0; round < rounds; ++round) {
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
      for (size_t i = b0; i < e; ++i) hits += raw.TraceHogel(ours, window, grid.Center(int(i % hogels), int(i / hogels)));
    });
    raw_rate.push_back(rays / b.Seconds());
    // The same trace stage recording each sample's depth (pipeline/ray_scene.h).
    Stopwatch c;
    ParallelFor(size_t(hogels) * hogels, 1, [&](size_t b0, size_t e, int slot) {
      for (size_t i = b0; i < e; ++i) {
        TraceCounters counters;
        tracer.Render(grid.Center(int(i % hogels), int(i / hogels)), &images[slot], &counters, &depths[slot]);
      }
    });
    depth_rate.push_back(rays / c.Seconds());
  }
  std::printf("mesh            %s (%lld triangles)\n", mesh.c_str(), (long long)TriangleCount(desc));
  std::printf("rays            %lld per round (%dx%d hogels x 320x256), %d rounds, %d threads\n",
              (long long)rays, hogels, hogels, rounds, ThreadsInUse());
  std::printf("trace stage     %.1f Mrays/s (hogel: lines, packets, shading, accumulation)\n", Median(ours_rate) / 1e6);
  std::printf("plain Embree    %.1f Mrays/s (same rays, rtcIntersect16 coherent, no shading)\n", Median(raw_rate) / 1e6);
  std::printf("ratio           %.2f (goal >= 0.8)\n", Median(ours_rate) / Median(raw_rate));
  std::printf("with depth      %.1f Mrays/s: recording depth costs a ratio of %.3f (1 = nothing)\n",
              Median(depth_rate) / 1e6, Median(depth_rate) / Median(ours_rate));

  // End to end: the whole job (load, BVH, trace, resample, encode, LZW TIFF write, manifest).
  namespace fs = std::filesystem;
  fs::path out = fs::temp_directory_path() / "hogel-bench-out";
  std::string job_text = "[scene]\nmesh = \"" + mesh + "\"\nfit = { center_mm = [0.0, 0.0, -14.0], radius_mm = 12.0 }\n"
                         "[hologram]\nhogels = [" + std::to_string(hogels) + ", " + std::to_string(hogels) +
                         "]\nprinter = \"seed-2mm\"\n[method]\nname = \"2pp\"\nwindow = [320, 256]\n"
                         "filter = \"lanczos3\"\n[output]\ndir = \"" + out.string() + "\"\n";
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
  return 0;
}

}  // namespace
}  // namespace hogel

int main(int argc, char** argv) { return hogel::Main(argc, argv); }
