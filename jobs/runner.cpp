#include "jobs/runner.h"

#include <sys/statvfs.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>

#include "common/error.h"
#include "common/hash.h"
#include "common/parallel.h"
#include "common/stats.h"
#include "formats/atomic_file.h"
#include "formats/hogel_writer.h"
#include "formats/image_files.h"
#include "formats/manifest.h"
#include "jobs/lightfield_keeper.h"
#include "jobs/scene_setup.h"
#include "pipeline/direction_set.h"
#include "pipeline/dpp_table.h"
#include "pipeline/ortho.h"
#include "pipeline/render.h"

namespace hogel {
namespace {

namespace fs = std::filesystem;

void Log(const RunOptions& o, const std::string& line) {
  if (o.log) std::fprintf(stderr, "hogel: %s\n", line.c_str());
}

std::string Fixed(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

int64_t PhysicalMemoryBytes() {
  return int64_t(sysconf(_SC_PHYS_PAGES)) * int64_t(sysconf(_SC_PAGE_SIZE));
}

// Creates the folder and proves it writable; a fresh run also removes the previous run's
// manifest, stats and journal so that nothing stale looks finished.
void PrepareOutputDir(const std::string& dir, bool resume) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw RuntimeError(dir + ": cannot create the output folder: " +
                       (ec ? ec.message() : "a file of that name exists"));
  }
  std::string probe = (fs::path(dir) / ".hogel-write-test").string();
  FILE* f = std::fopen(probe.c_str(), "w");
  if (!f || std::fclose(f) != 0) {
    throw RuntimeError(dir + ": the output folder is not writable");
  }
  std::remove(probe.c_str());
  // Temporary files of an interrupted write are never complete.
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (it->is_regular_file(ec) && name.size() > std::strlen(kTempSuffix) &&
        name.compare(name.size() - std::strlen(kTempSuffix), std::string::npos, kTempSuffix) == 0) {
      fs::remove(it->path(), ec);
    }
  }
  if (resume) return;
  // A fresh run: the files of the previous run (whatever job it was) go, with its manifest, stats
  // and journal, so that nothing stale is taken for this run's output. Other files are left alone.
  const fs::path d(dir);
  std::vector<ManifestEntry> old;
  try {
    old = ReadManifestEntries((d / kManifestName).string(), kAnyJob);
    for (ManifestEntry& e : ReadJournal((d / kJournalName).string(), kAnyJob)) old.push_back(e);
  } catch (const RuntimeError&) {
    // An unreadable old manifest: remove it below and leave its files.
  }
  for (const ManifestEntry& e : old) {
    const fs::path rel(e.path);
    if (rel.is_relative() && e.path.find("..") == std::string::npos) fs::remove(d / rel, ec);
  }
  for (const char* name : {kManifestName, kStatsName, kJournalName}) fs::remove(d / name, ec);
  fs::remove_all(d / kLightFieldDir, ec);
}

// Refuses jobs whose working set cannot fit in memory, or whose uncompressed output cannot fit on
// the disk, before anything is rendered.
void CheckResources(const Job& job, const JobPlan& plan) {
  int64_t memory = PhysicalMemoryBytes();
  if (plan.working_memory_bytes > memory * 8 / 10) {
    throw RuntimeError("the job needs about " + FormatBytes(double(plan.working_memory_bytes)) +
                       " of working memory, more than 80% of this machine's " +
                       FormatBytes(double(memory)) +
                       "; use fewer threads, a per_hogel layout, or a smaller printer window");
  }
  struct statvfs fs_info {};
  if (statvfs(job.output.dir.c_str(), &fs_info) == 0 && job.output.compression == "none") {
    int64_t free_bytes = int64_t(fs_info.f_bavail) * int64_t(fs_info.f_frsize);
    if (plan.bytes_uncompressed > free_bytes) {
      throw RuntimeError(job.output.dir + ": the output needs " +
                         FormatBytes(double(plan.bytes_uncompressed)) + " but only " +
                         FormatBytes(double(free_bytes)) + " are free");
    }
  }
}

OutputSpec MakeOutputSpec(const Job& job, const HogelRect& rect) {
  OutputSpec spec;
  spec.dir = job.output.dir;
  spec.layout = job.printer.layout;
  spec.pattern = job.printer.file_pattern;
  spec.format = job.output.format;
  spec.compression = job.output.compression;
  spec.encode.orientation = job.printer.orientation;
  spec.encode.gray = job.printer.pixel_format == "gray";
  spec.encode.bit_depth = job.output.bit_depth;
  spec.encode.half_float = job.output.format == "exr";
  spec.grid_nx = job.hogels_x;
  spec.rect = rect;
  return spec;
}

// Journal and manifest entries whose files are still intact (size and checksum).
std::vector<ManifestEntry> VerifiedEntries(const Job& job, const std::string& hash) {
  fs::path dir(job.output.dir);
  std::vector<ManifestEntry> all = ReadManifestEntries((dir / kManifestName).string(), hash);
  for (ManifestEntry& e : ReadJournal((dir / kJournalName).string(), hash)) all.push_back(e);
  std::vector<ManifestEntry> kept;
  std::set<std::string> seen;
  for (const ManifestEntry& e : all) {
    fs::path p = dir / e.path;
    std::error_code ec;
    if (seen.count(e.path) || !fs::is_regular_file(p, ec)) continue;
    if (int64_t(fs::file_size(p, ec)) != e.bytes || HashHex(HashFile(p.string())) != e.xxh3) {
      continue;
    }
    seen.insert(e.path);
    kept.push_back(e);
  }
  return kept;
}

nlohmann::json ManifestInfo(const Job& job, const std::string& hash, const HogelRect& rect) {
  const PrinterProfile& p = job.printer;
  Window w = Window::FromFov(p.fov_x_deg, p.fov_y_deg, p.slm_width_px, p.slm_height_px);
  bool swap = p.orientation.rotate_deg == 90 || p.orientation.rotate_deg == 270;
  nlohmann::json j;
  j["job_hash"] = hash;
  j["hogel_version"] = HOGEL_VERSION;
  j["printer"] = p.name;
  j["method"] = job.method.name;
  j["geometry"] = {
      {"frame", "millimetres; plate z = 0 centred on the origin; viewer at +z; x right, y up"},
      {"hogel_pitch_mm", p.hogel_pitch_mm},
      {"hogel_grid", {job.hogels_x, job.hogels_y}},
      {"hogels_in_this_output", {{"cols", {rect.col0, rect.col1}}, {"rows", {rect.row0, rect.row1}}}},
      {"hogel_center_mm", "x = (col + 0.5 - nx/2) * pitch, y = (ny/2 - row - 0.5) * pitch, z = 0"},
      {"window",
       {{"fov_deg", {p.fov_x_deg, p.fov_y_deg}},
        {"tan_half_fov", {w.tan_half_x, w.tan_half_y}},
        {"canonical_size_px", {w.width, w.height}},
        {"pixel_direction",
         "canonical pixel (c, r) holds the light leaving the hogel along direction "
         "normalize(tx, ty, 1) with tx = -tan_half_x + (c + 0.5) * 2 tan_half_x / W, "
         "ty = tan_half_y - (r + 0.5) * 2 tan_half_y / H"}}},
      {"orientation",
       {{"flip_x", p.orientation.flip_x},
        {"flip_y", p.orientation.flip_y},
        {"rotate_deg_clockwise", p.orientation.rotate_deg},
        {"order", "canonical image mirrored (flip_x, flip_y), then rotated clockwise"}}},
      {"file_size_px", {swap ? w.height : w.width, swap ? w.width : w.height}}};
  if (job.method.name == "dpp" && job.method.keep_lightfield) {
    j["lightfield"] = {{"directions", kDirectionTableName},
                       {"samples", std::string(kLightFieldDir) + "/{row:04}/{col:04}.hls"},
                       {"format", "hogel light field, version 1 (formats/lightfield.h)"}};
  }
  j["pixels"] = {{"format", job.output.format},
                 {"channels", p.pixel_format},
                 {"bit_depth", job.output.bit_depth},
                 {"encoding", job.output.format == "exr" ? "linear, half float" : "sRGB"},
                 {"compression", job.output.compression},
                 {"layout", p.layout}};
  return j;
}

std::string Summary(const RunStats& s, const std::string& dir) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "done: %lld hogels (%lld resumed) in %s -> %s\n"
                "  traced %.3g lines (%lld per hogel), culled %.3g; %lld files, %s on disk "
                "(%s uncompressed)\n"
                "  scene %s s, BVH %s s, render %s s; peak memory %s, %d threads",
                (long long)s.hogels, (long long)s.hogels_resumed,
                FormatDuration(s.total_wall_s).c_str(), dir.c_str(), double(s.samples_traced),
                (long long)s.samples_per_hogel, double(s.lines_culled), (long long)s.files,
                FormatBytes(double(s.bytes_on_disk)).c_str(),
                FormatBytes(double(s.bytes_uncompressed)).c_str(), Fixed(s.scene_load_s).c_str(),
                Fixed(s.bvh_build_s).c_str(), Fixed(s.render_wall_s).c_str(),
                FormatBytes(double(s.peak_rss_bytes)).c_str(), s.threads);
  return buf;
}

}  // namespace

HogelRect ResolveRect(const Job& job, const std::optional<HogelRect>& hogels) {
  HogelRect full{0, 0, job.hogels_x, job.hogels_y};
  if (!hogels) return full;
  const HogelRect& r = *hogels;
  if (r.col0 < 0 || r.row0 < 0 || r.col1 > job.hogels_x || r.row1 > job.hogels_y ||
      r.col0 >= r.col1 || r.row0 >= r.row1) {
    throw InputError("--hogels", "is " + std::to_string(r.col0) + "," + std::to_string(r.row0) +
                                     "," + std::to_string(r.col1) + "," + std::to_string(r.row1) +
                                     "; expected COL0,ROW0,COL1,ROW1 with 0 <= COL0 < COL1 <= " +
                                     std::to_string(job.hogels_x) + " and 0 <= ROW0 < ROW1 <= " +
                                     std::to_string(job.hogels_y));
  }
  return r;
}

RunStats RunJob(const Job& job, const RunOptions& o, Progress* progress) {
  Stopwatch total;
  ThreadLimit limit(o.threads);
  const HogelRect rect = ResolveRect(job, o.hogels);
  const std::string hash = JobHash(job);
  const fs::path dir(job.output.dir);
  const JobPlan plan = PlanJob(job, rect);
  PrepareOutputDir(job.output.dir, o.resume);
  CheckResources(job, plan);
  WriteFileAtomically((dir / "job.resolved.toml").string(), JobToToml(job));

  RunStats stats;
  stats.job_hash = hash;
  stats.method = job.method.name;
  stats.printer = job.printer.name;
  stats.grid_nx = job.hogels_x;
  stats.grid_ny = job.hogels_y;
  stats.threads = ThreadsInUse();

  Stopwatch load;
  SceneDesc desc = BuildScene(job);
  stats.scene_load_s = load.Seconds();
  stats.triangles = TriangleCount(desc);
  stats.spheres = int64_t(desc.spheres.size());
  Log(o, "scene: " + std::to_string(stats.triangles) + " triangles, " +
             std::to_string(stats.spheres) + " spheres, loaded in " + Fixed(stats.scene_load_s) +
             " s");
  RayScene scene(std::move(desc));
  stats.bvh_build_s = scene.BuildSeconds();
  Log(o, "BVH built in " + Fixed(stats.bvh_build_s) + " s");

  const PrinterProfile& p = job.printer;
  Window printer = Window::FromFov(p.fov_x_deg, p.fov_y_deg, p.slm_width_px, p.slm_height_px);
  std::unique_ptr<LightFieldKeeper> keeper;
  if (job.method.name == "dpp" && job.method.keep_lightfield) {
    keeper = std::make_unique<LightFieldKeeper>(job.output.dir);
  }
  std::unique_ptr<Method> method;
  try {
    method = Method::Create(job.method, scene, printer, keeper.get());
  } catch (const std::invalid_argument& e) {
    throw InputError("[method]", e.what());
  }
  const MethodReport report = method->Report();
  stats.window_w = report.traced_w;
  stats.window_h = report.traced_h;
  stats.supersample = job.method.supersample;
  stats.samples_per_hogel = report.lines_per_hogel;
  stats.table_bytes = int64_t(report.table_bytes);
  stats.table_build_s = report.table_seconds;
  stats.dpp_level = report.dpp_level;
  stats.directions = report.directions;
  stats.directions_inside_window = report.directions_inside_window;
  stats.directions_margin = report.directions_margin;
  stats.cone_half_angle_deg = report.cone_half_angle_deg;
  if (report.dpp_level >= 0) {
    Log(o, "DPP level " + std::to_string(report.dpp_level) + ": " +
               std::to_string(report.directions) + " directions (" +
               std::to_string(report.directions_inside_window) + " inside the window, " +
               std::to_string(report.directions_margin) + " margin), table " +
               FormatBytes(double(report.table_bytes)) + " in " + Fixed(report.table_seconds) +
               " s");
  }

  // Resume: keep the files that are intact, render the rest.
  std::vector<ManifestEntry> kept = o.resume ? VerifiedEntries(job, hash) : std::vector<ManifestEntry>{};
  std::set<std::pair<int, int>> done;
  for (const ManifestEntry& e : kept) {
    for (int c = e.col0; c < e.col1; ++c) done.insert({c, e.row});
  }
  std::vector<HogelIndex> todo;
  for (int r = rect.row0; r < rect.row1; ++r) {
    for (int c = rect.col0; c < rect.col1; ++c) {
      if (!done.count({c, r})) todo.push_back({c, r});
    }
  }
  stats.hogels_resumed = rect.Count() - int64_t(todo.size());
  if (o.resume) Log(o, "resume: " + std::to_string(stats.hogels_resumed) + " hogels already complete");

  const std::string journal_path = (dir / kJournalName).string();
  auto journal = std::make_unique<Journal>(journal_path, hash, /*append=*/false);
  for (const ManifestEntry& e : kept) journal->Append(e);
  HogelFileWriter writer(MakeOutputSpec(job, rect), journal.get());
  Log(o, "rendering " + std::to_string(todo.size()) + " hogels with " + job.method.name + ", " +
             std::to_string(stats.samples_per_hogel) + " lines each, " +
             std::to_string(stats.threads) + " threads");
  progress->SetTotal(int64_t(todo.size()));
  RenderTotals t;
  const HogelGrid grid{job.hogels_x, job.hogels_y, p.hogel_pitch_mm};
  stats.planes = job.method.planes;
  {
    std::optional<ProgressDisplay> display;
    if (o.show_progress) display.emplace(*progress, "hogels", ProgressDisplay::StderrIsTerminal());
    if (job.method.planes == "orthogonal") {
      OrthoOptions ortho;
      ortho.spacing_factor = job.method.ortho_spacing;
      ortho.nearest = job.method.ortho_reconstruction == "nearest";
      ortho.memory_budget_bytes = job.method.memory_budget_mb << 20;
      OrthoTotals ot;
      try {
        ot = RenderHogelsOrthogonal(*method, scene, grid, rect, todo, ortho, &writer, progress);
      } catch (const std::invalid_argument& e) {
        throw InputError("[method]", e.what());
      }
      t = ot.render;
      stats.ortho_lattice_samples = ot.lattice_samples;
      stats.ortho_per_hogel_samples = ot.per_hogel_samples;
      stats.positional_saving =
          ot.per_hogel_samples > 0 ? 1.0 - double(ot.lattice_samples) / double(ot.per_hogel_samples) : 0;
      stats.positional_saving_predicted = PredictedPositionalSaving(WindowDirections(printer));
      stats.ortho_tiles = ot.tiles;
      stats.ortho_tile_w = ot.tile_w;
      stats.ortho_tile_h = ot.tile_h;
      stats.ortho_tile_buffer_bytes = ot.tile_buffer_bytes;
    } else {
      t = RenderHogels(*method, grid, todo, &writer, progress);
    }
  }
  if (job.method.planes == "orthogonal") {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "orthogonal planes: %lld lattice samples against %lld per hogel: saving %.1f%% "
                  "(Table 6.2 predicts %.1f%%), %lld tiles of %dx%d hogels",
                  (long long)stats.ortho_lattice_samples, (long long)stats.ortho_per_hogel_samples,
                  100 * stats.positional_saving, 100 * stats.positional_saving_predicted,
                  (long long)stats.ortho_tiles, stats.ortho_tile_w, stats.ortho_tile_h);
    Log(o, buf);
  }
  if (progress->Cancelled()) {
    throw RuntimeError("interrupted after " + std::to_string(t.hogels) + " of " +
                       std::to_string(todo.size()) +
                       " hogels; the finished files are kept: run again with --resume to "
                       "continue");
  }
  journal.reset();
  WriteManifest((dir / kManifestName).string(), ManifestInfo(job, hash, rect),
                ReadJournal(journal_path, hash));
  fs::remove(journal_path);

  stats.hogels = t.hogels;
  stats.samples_traced = t.lines_traced;
  stats.lines_culled = t.lines_culled;
  stats.printer_pixels = t.printer_pixels;
  stats.files = writer.FilesWritten();
  stats.bytes_on_disk = writer.BytesOnDisk();
  stats.bytes_uncompressed = writer.BytesUncompressed();
  stats.render_wall_s = t.wall_seconds;
  stats.trace_thread_s = t.trace_seconds;
  stats.resample_thread_s = t.resample_seconds;
  stats.encode_write_thread_s = t.sink_seconds;
  stats.lightfield_bytes = keeper ? keeper->Bytes() : 0;
  stats.peak_rss_bytes = PeakRssBytes();
  stats.total_wall_s = total.Seconds();
  WriteStats((dir / kStatsName).string(), stats);
  Log(o, Summary(stats, job.output.dir));
  return stats;
}

}  // namespace hogel
