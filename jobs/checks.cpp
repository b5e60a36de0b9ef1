// What `run` checks before it writes (and `check` and `plan` with it): the rectangle, this
// machine's memory and disk, the scene and its textures; and the "auto" resolution both choose.
#include <sys/statvfs.h>
#include <unistd.h>

#include <filesystem>

#include "common/error.h"
#include "common/progress.h"
#include "common/text.h"
#include "jobs/plan.h"
#include "jobs/scene_setup.h"
#include "pipeline/ray_scene.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

int64_t PhysicalMemoryBytes() {
  return int64_t(sysconf(_SC_PHYS_PAGES)) * int64_t(sysconf(_SC_PAGE_SIZE));
}

}  // namespace

int64_t FreeBytesAt(const std::string& dir) {
  // The folder may not exist yet: ask the file system it will be on.
  fs::path existing(dir);
  std::error_code ec;
  while (!existing.empty() && !fs::exists(existing, ec) && existing != existing.parent_path()) {
    existing = existing.parent_path();
  }
  struct statvfs fs_info {};
  if (statvfs(existing.c_str(), &fs_info) != 0) return -1;
  return int64_t(fs_info.f_bavail) * int64_t(fs_info.f_frsize);
}

void CheckResources(const Job& job, const JobPlan& plan) {
  if (std::string problem = ResourceProblem(job, plan); !problem.empty()) {
    throw RuntimeError(problem);
  }
}

std::string ResourceProblem(const Job& job, const JobPlan& plan) {
  const int64_t memory = PhysicalMemoryBytes();
  if (plan.working_memory_bytes > memory * 8 / 10) {
    return "the job needs about " + FormatBytes(double(plan.working_memory_bytes)) +
           " of working memory, more than 80% of this machine's " + FormatBytes(double(memory)) +
           "; use fewer threads, a per_hogel layout, or a smaller printer window";
  }
  const int64_t free_bytes = FreeBytesAt(job.output.dir);
  if (free_bytes >= 0 && job.output.compression == Compression::kNone) {
    if (plan.bytes_uncompressed > free_bytes) {
      return job.output.dir + ": the output needs " + FormatBytes(double(plan.bytes_uncompressed)) +
             " but only " + FormatBytes(double(free_bytes)) + " are free";
    }
  }
  return "";
}

JobCheck CheckJob(const Job& job) {
  CheckResources(job, PlanJob(job, std::nullopt));
  const SceneDesc scene = BuildScene(job);
  JobCheck c;
  c.triangles = TriangleCount(scene);
  c.spheres = int64_t(scene.spheres.size());
  for (const TextureSource& t : scene.texture_sources)
    c.textures.push_back(t.found ? t.path : t.reference);
  c.warnings = scene.warnings;
  c.job_hash = JobHash(job, scene.texture_sources);
  return c;
}

HogelRect ResolveRect(const Job& job, const std::optional<HogelRect>& hogels) {
  HogelRect full{0, 0, job.hogels_x, job.hogels_y};
  if (!hogels) return full;
  const HogelRect& r = *hogels;
  if (r.col0 < 0 || r.row0 < 0 || r.col1 > job.hogels_x || r.row1 > job.hogels_y ||
      r.col0 >= r.col1 || r.row0 >= r.row1) {
    throw InputError("--hogels", "is " + std::to_string(r.col0) + "," + std::to_string(r.row0) +
                                     "," + std::to_string(r.col1) + "," + std::to_string(r.row1) +
                                     "; expected COL0,ROW0,COL1,ROW1 with 0 <= COL0 < COL1 <= " +
                                     std::to_string(job.hogels_x) +
                                     " and 0 <= ROW0 < ROW1 <= " + std::to_string(job.hogels_y));
  }
  return r;
}

AutoResolutionInput AutoInputOf(const Job& job) {
  const PrinterProfile& p = job.printer;
  AutoResolutionInput in;
  in.grid = HogelGrid{job.hogels_x, job.hogels_y, p.hogel_pitch_mm};
  in.printer = PrinterWindow(p);
  in.detail = job.method.detail;
  in.min_window_x = job.method.min_window_x;
  in.min_window_y = job.method.min_window_y;
  return in;
}

std::optional<AutoResolution> ResolveAutoResolution(const RayScene& scene, Job* job) {
  MethodOptions& m = job->method;
  if (!m.auto_resolution) return std::nullopt;
  AutoResolution r = ChooseResolution(scene, AutoInputOf(*job));
  if (m.name == MethodKind::kTwoPlane) {
    m.window_x = r.window_x;
    m.window_y = r.window_y;
  } else if (m.name == MethodKind::kDpp) {
    m.frequency = -1;
    m.match_2pp_x = r.window_x;
    m.match_2pp_y = r.window_y;
  }
  return r;
}

}  // namespace hogel
