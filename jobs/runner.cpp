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
#include "formats/encode.h"
#include "formats/hogel_writer.h"
#include "formats/image_files.h"
#include "formats/manifest.h"
#include "formats/output_dir.h"
#include "formats/pyramid.h"
#include "jobs/cluster.h"
#include "jobs/lightfield_keeper.h"
#include "jobs/output_folder.h"
#include "jobs/scene_setup.h"
#include "jobs/shards.h"
#include "jobs/table_cache.h"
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

void CheckResources(const Job& job, const JobPlan& plan) {
  if (std::string problem = ResourceProblem(job, plan); !problem.empty())
    throw RuntimeError(problem);
}

// The largest distance from the plate of anything in the box (0 for an empty scene).
double SceneDepthMm(const Bounds& box) {
  return box.Empty() ? 0.0 : std::max(std::abs(box.lo.z), std::abs(box.hi.z));
}

// `scene_depth_mm`: the largest |z| of the scene's box (the preview's rule for pyramid levels).
nlohmann::json ManifestInfo(const Job& job, const std::string& hash,
                            const std::vector<std::string>& warnings, double depth_scale_mm,
                            double scene_depth_mm) {
  const PrinterProfile& p = job.printer;
  Window w = Window::FromFov(p.fov_x_deg, p.fov_y_deg, p.slm_width_px, p.slm_height_px);
  bool swap = p.orientation.rotate_deg == 90 || p.orientation.rotate_deg == 270;
  nlohmann::json j;
  j["job_hash"] = hash;
  j["hogel_version"] = HOGEL_VERSION;
  j["warnings"] = warnings;
  j["printer"] = p.name;
  j["method"] = NameOf(job.method.name);
  j["geometry"] = {
      {"frame", "millimetres; plate z = 0 centred on the origin; viewer at +z; x right, y up"},
      {"hogel_pitch_mm", p.hogel_pitch_mm},
      {"hogel_grid", {job.hogels_x, job.hogels_y}},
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
  if (job.method.name == MethodKind::kDpp && job.method.keep_lightfield) {
    j["lightfield"] = {{"directions", kDirectionTableName},
                       {"samples", std::string(kLightFieldDir) + "/{row:04}/{col:04}.hls"},
                       {"format", "hogel light field, version 1 (formats/lightfield.h)"}};
  }
  if (job.output.depth) {
    const bool exr = job.output.depth_format == FileFormat::kExr;
    nlohmann::json depth = {
        {"files", std::string(kDepthDir) + "/ + the printer's file pattern"},
        {"format", NameOf(job.output.depth_format)},
        {"meaning",
         "per canonical pixel, oriented like the colour files: the distance in mm "
         "along the pixel's line from its hogel's centre on the plate to the surface "
         "it meets, positive behind the plate (z = -depth * direction.z); direct: the "
         "nearest of the pixel's sub-samples; 2pp and dpp: the traced sample nearest "
         "to the pixel's direction, or the pixel's own line where the depth filter "
         "traced it"}};
    if (exr) {
      depth["channel"] = "Z";
      depth["encoding"] = "32-bit float, mm; +inf where the line meets nothing";
    } else {
      depth["encoding"] =
          "16-bit unsigned: mm = (value - zero_code) * scale_mm; 0 where the line "
          "meets nothing";
      depth["zero_code"] = kDepthZeroCode;
      depth["scale_mm"] = depth_scale_mm;
    }
    j["depth"] = depth;
  }
  if (const std::vector<int> factors = PyramidFactorsOf(job); !factors.empty()) {
    j["pyramid"] = {{"factors", factors},
                    {"files", std::string(kPyramidDir) + "/{factor}/{row:04}/{col:04}.tif"},
                    {"meaning",
                     "the canonical image (unoriented) reduced by the factor per axis, "
                     "each pixel the mean of a factor x factor block in linear light; "
                     "8-bit sRGB RGB, LZW TIFF; derived data for previews"},
                    {"scene_depth_mm", scene_depth_mm}};
  }
  j["pixels"] = {
      {"format", NameOf(job.output.format)},
      {"channels", NameOf(p.pixel_format)},
      {"bit_depth", job.output.bit_depth},
      {"encoding", job.output.format == FileFormat::kExr ? "linear, half float" : "sRGB"},
      {"compression", NameOf(job.output.compression)},
      {"layout", NameOf(p.layout)}};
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
  std::string out = buf;
  if (s.depth_files > 0) {
    out += "\n  depth: " + std::to_string(s.depth_files) + " files, " +
           FormatBytes(double(s.depth_bytes)) + " on disk";
  }
  if (s.pyramid_files > 0) {
    out += "\n  preview pyramid: " + std::to_string(s.pyramid_files) + " files, " +
           FormatBytes(double(s.pyramid_bytes)) + " on disk, " + Fixed(s.pyramid_thread_s) +
           " s thread time";
  }
  if (!s.adaptive_samples_by_level.empty()) {
    int64_t traced = 0;
    for (int64_t n : s.adaptive_samples_by_level) traced += n;
    out += "\n  adaptive: " + std::to_string(s.adaptive_samples_min) + ".." +
           std::to_string(s.adaptive_samples_max) + " samples per hogel, mean " +
           Fixed(double(traced) / double(std::max<int64_t>(1, s.hogels)), 0) +
           " (uniform: " + std::to_string(s.directions) + "); by level";
    for (size_t l = 0; l < s.adaptive_samples_by_level.size(); ++l) {
      if (s.adaptive_samples_by_level[l] == 0) continue;
      out += " " + std::to_string(l) + ": " +
             Fixed(100.0 * double(s.adaptive_samples_by_level[l]) /
                       double(std::max<int64_t>(1, traced)),
                   0) +
             "%";
    }
  }
  if (s.edge_pixels > 0) {
    out += "\n  depth edges: " + std::to_string(s.edge_pixels) +
           " printer pixels traced on their own lines (" +
           Fixed(double(s.edge_pixels) / double(std::max<int64_t>(1, s.hogels)), 0) + " per hogel)";
  }
  return out;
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
  in.printer = Window::FromFov(p.fov_x_deg, p.fov_y_deg, p.slm_width_px, p.slm_height_px);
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

RunStats RunJob(const Job& job, const RunOptions& o, Progress* progress) {
  Stopwatch total;
  ThreadLimit limit(o.threads);
  // 1. Everything that can refuse the job — the rectangle, the mesh and its textures (hashed and
  // loaded), memory and disk, the method's tables — is checked before the output folder is
  // touched, so a refused run leaves it exactly as it was.
  const HogelRect rect = ResolveRect(job, o.hogels);
  const JobPlan plan = PlanJob(job, rect);
  CheckResources(job, plan);

  RunStats stats;
  stats.method = NameOf(job.method.name);
  stats.printer = job.printer.name;
  stats.grid_nx = job.hogels_x;
  stats.grid_ny = job.hogels_y;
  stats.threads = ThreadsInUse();

  Stopwatch load;
  SceneDesc desc = BuildScene(job);
  stats.scene_load_s = load.Seconds();
  const std::string hash = JobHash(job, desc.texture_sources);
  stats.job_hash = hash;
  stats.warnings = desc.warnings;
  for (const std::string& w : desc.warnings) Log(o, "warning: " + w);
  stats.triangles = TriangleCount(desc);
  stats.spheres = int64_t(desc.spheres.size());
  Log(o, "scene: " + std::to_string(stats.triangles) + " triangles, " +
             std::to_string(stats.spheres) + " spheres, loaded in " + Fixed(stats.scene_load_s) +
             " s");
  if (desc.simplify.meshes_simplified > 0) {
    const SimplifySummary& s = desc.simplify;
    stats.triangles_before_simplify = s.triangles_before;
    stats.simplify_bound_min_mm = s.bound_min_mm;
    stats.simplify_bound_max_mm = s.bound_max_mm;
    stats.simplify_error_mm = s.error_max_mm;
    stats.simplify_s = s.seconds;
    Log(o, "simplified " + std::to_string(s.meshes_simplified) +
               " meshes: " + FormatSimplify(s, stats.triangles));
  }
  RayScene scene(std::move(desc));
  stats.bvh_build_s = scene.BuildSeconds();
  Log(o, "BVH built in " + Fixed(stats.bvh_build_s) + " s");
  // "auto": the resolution from the scene's depth; the job as written (with "auto") keeps its
  // hash and resolved file, the method gets the chosen window or level, checked again.
  Job resolved = job;
  if (const std::optional<AutoResolution> chosen = ResolveAutoResolution(scene, &resolved)) {
    stats.auto_depth_mm = chosen->depth_mm;
    stats.resolution = chosen->Explain(AutoInputOf(job));
    for (const std::string& line : stats.resolution) Log(o, "auto " + line);
    CheckResources(resolved, PlanJob(resolved, rect));  // the window is within the printer's
  }

  const PrinterProfile& p = job.printer;
  Window printer = Window::FromFov(p.fov_x_deg, p.fov_y_deg, p.slm_width_px, p.slm_height_px);
  std::unique_ptr<LightFieldKeeper> keeper;
  if (job.method.name == MethodKind::kDpp && job.method.keep_lightfield) {
    keeper = std::make_unique<LightFieldKeeper>();
  }
  // Tables kept by an earlier run into this folder are read now (nothing is written before the
  // folder is locked); a table built now is kept there once it is.
  FolderTableCache cache(job.output.dir);
  std::unique_ptr<Method> method;
  try {
    method = Method::Create(resolved.method, scene, printer, keeper.get(), &cache);
  } catch (const std::invalid_argument& e) {
    throw InputError(job.file.path, std::string("[method]: ") + e.what());
  }
  const MethodReport report = method->Report();
  stats.window_w = report.traced_w;
  stats.window_h = report.traced_h;
  stats.supersample = job.method.supersample;
  stats.samples_per_hogel = report.lines_per_hogel;
  stats.table_bytes = int64_t(report.table_bytes);
  stats.table_build_s = report.table_seconds;
  stats.table_source = NameOf(report.table_source);
  stats.dpp_frequency = report.dpp_frequency;
  stats.dpp_level = DirectionSet::LevelOf(report.dpp_frequency);
  stats.directions = report.directions;
  stats.directions_inside_window = report.directions_inside_window;
  stats.directions_margin = report.directions_margin;
  stats.cone_half_angle_deg = report.cone_half_angle_deg;
  if (report.dpp_frequency > 0) {
    Log(o, "DPP frequency " + std::to_string(report.dpp_frequency) + ": " +
               std::to_string(report.directions) + " directions (" +
               std::to_string(report.directions_inside_window) + " inside the window, " +
               std::to_string(report.directions_margin) + " margin), table " +
               FormatBytes(double(report.table_bytes)) +
               (report.table_source == TableSource::kCache ? " read from " + cache.Read().front()
                                                           : std::string(" built")) +
               " in " + Fixed(report.table_seconds) + " s");
  }

  OrthoOptions ortho;
  if (job.method.planes == Planes::kOrthogonal) {
    ortho.spacing_factor = job.method.ortho_spacing;
    ortho.nearest = job.method.ortho_reconstruction == OrthoReconstruction::kNearest;
    ortho.memory_budget_bytes = job.method.memory_budget_mb << 20;
    try {
      OrthoTileHogels(method->SampleDirections().size(), ortho);
    } catch (const std::invalid_argument& e) {
      throw InputError(job.file.path, std::string("[method]: ") + e.what());
    }
  }

  // 2. The output folder: locked for this run, the previous run's files removed (a fresh run) or
  // verified and kept (--resume). Nothing is followed through a link. A shard (--hogels, --shard)
  // shares the folder with other shards: it locks only its own rectangle and touches nothing
  // outside it (jobs/shards.h).
  if (o.before_writing) o.before_writing();
  const bool shard = o.hogels.has_value();
  // An MPI run: rank 0 prepares the folder as a single run would; the others wait for it, then
  // write only the hogel files of the rows they are given (jobs/cluster.h).
  const bool follower = o.cluster && !o.cluster->Coordinator();
  if (o.cluster && shard)
    throw InputError(
        "--shard", "an MPI run renders the whole job; shard a job or run it with mpirun, not both");
  if (follower) o.cluster->WaitForStart();
  const std::string shard_name = ShardName::Of(rect, job.hogels_x);
  const bool per_row = job.printer.layout == Layout::kPerRow;
  const GridBounds bounds{job.hogels_x, job.hogels_y};
  const OutputDir dir = OutputDir::Open(job.output.dir, /*create=*/!follower);
  std::optional<FolderLock> lock;  // rank 0's holds the folder for every rank
  if (!follower) {
    lock.emplace(dir, ".hogel.lock", shard ? LockMode::kShared : LockMode::kExclusive);
    CheckReservedNames(dir);
  }
  std::optional<OutputDir> shards_dir;
  std::optional<FolderLock> shard_lock;
  if (shard) {
    shards_dir = dir.Subfolder(kShardsDir, /*create=*/true);
    shard_lock.emplace(*shards_dir, ShardLock(shard_name));
    CheckNoOverlappingShardRuns(*shards_dir, shard_name, rect, job, per_row);
  }
  if (!follower) {
    BriefWriteLock shared_files(dir);
    cache.Store(dir);
  }
  for (const std::string& w : cache.Warnings()) Log(o, "warning: " + w);
  OutputSpec spec = MakeOutputSpec(job, rect, hash);
  if (spec.depth.enabled)
    spec.depth.scale_mm = DepthScaleMm(MaxLineDepth(
        scene.Box(), HogelGrid{job.hogels_x, job.hogels_y, job.printer.hogel_pitch_mm}));
  std::vector<ManifestEntry> kept;
  if (follower) {
    // rank 0 has removed or kept the previous run's files
  } else if (o.resume) {
    kept = ResumableEntries(dir, job, spec, hash);
    // A shard keeps (and lists again) only the files of its own rectangle.
    std::erase_if(kept, [&](const ManifestEntry& e) {
      return e.row < rect.row0 || e.row >= rect.row1 || e.col0 < rect.col0 || e.col1 > rect.col1;
    });
  } else if (shard) {
    RemoveShardRect(dir, rect, shard_name, bounds);
    RemoveListsOfAnotherJob(dir, hash, bounds);
  } else {
    RemovePreviousRun(dir);
  }
  const std::string shard_files = std::string(kShardsDir) + "/";
  if (!follower) {
    dir.WriteAtomically(shard ? shard_files + ShardJob(shard_name) : std::string(kResolvedJobName),
                        JobToToml(job));
  }
  std::set<std::pair<int, int>> done;
  for (const ManifestEntry& e : kept) {
    if (e.kind != FileKind::kHogelImage) continue;
    for (int c = e.col0; c < e.col1; ++c) done.insert({c, e.row});
  }
  std::vector<HogelIndex> todo;
  for (int r = rect.row0; r < rect.row1; ++r) {
    for (int c = rect.col0; c < rect.col1; ++c) {
      if (!done.count({c, r})) todo.push_back({c, r});
    }
  }
  stats.hogels_resumed = rect.Count() - int64_t(todo.size());
  if (o.resume && !follower)
    Log(o, "resume: " + std::to_string(stats.hogels_resumed) + " hogels already complete");

  // What the manifest will say beside the files; a shard's journal carries it for `hogel merge`.
  const nlohmann::json info =
      ManifestInfo(job, hash, stats.warnings, spec.depth.scale_mm, SceneDepthMm(scene.Box()));
  const std::string journal_name =
      shard ? shard_files + ShardJournal(shard_name) : std::string(kJournalName);
  std::unique_ptr<Journal> journal;
  EntryList reported;  // an MPI rank's finished files, until its next request carries them
  if (!follower) {
    journal = std::make_unique<Journal>(dir, journal_name, hash, shard ? info : nlohmann::json());
    for (const ManifestEntry& e : kept) journal->Append(e);
  }
  EntryLog* log = follower ? static_cast<EntryLog*>(&reported) : journal.get();
  if (keeper) keeper->Start(dir, log, /*write_table=*/!follower);
  HogelFileWriter writer(spec, dir, log);
  Log(o, "rendering " + std::to_string(todo.size()) + " hogels with " + NameOf(job.method.name) +
             ", " + std::to_string(stats.samples_per_hogel) + " lines each, " +
             std::to_string(stats.threads) + " threads" +
             (o.cluster ? " on each of " + std::to_string(o.cluster->Size()) + " MPI ranks"
                        : std::string()));
  progress->SetTotal(int64_t(todo.size()));
  RenderTotals t;
  const HogelGrid grid{job.hogels_x, job.hogels_y, p.hogel_pitch_mm};
  stats.planes = NameOf(job.method.planes);
  // Renders `hogels` of `area`, adding to t and to the orthogonal-plane counts.
  auto render = [&](const std::vector<HogelIndex>& hogels, const HogelRect& area) {
    RenderTotals b;
    if (job.method.planes == Planes::kOrthogonal) {
      OrthoTotals ot =
          RenderHogelsOrthogonal(*method, scene, grid, area, hogels, ortho, &writer, progress);
      b = ot.render;
      stats.ortho_lattice_samples += ot.lattice_samples;
      stats.ortho_per_hogel_samples += ot.per_hogel_samples;
      stats.ortho_tiles += ot.tiles;
      stats.ortho_tile_w = std::max(stats.ortho_tile_w, ot.tile_w);
      stats.ortho_tile_h = std::max(stats.ortho_tile_h, ot.tile_h);
      stats.ortho_tile_buffer_bytes = std::max(stats.ortho_tile_buffer_bytes, ot.tile_buffer_bytes);
    } else {
      b = RenderHogels(*method, grid, hogels, &writer, progress, job.output.depth);
    }
    t += b;
    return b.hogels;
  };
  {
    std::optional<ProgressDisplay> display;
    if (o.show_progress) display.emplace(*progress, "hogels", ProgressDisplay::StderrIsTerminal());
    if (!o.cluster) {
      render(todo, rect);
    } else {
      // A row at a time, to whichever rank asks (rank 0 renders too).
      if (!follower) {
        std::vector<std::vector<HogelIndex>> rows;
        for (const HogelIndex& h : todo) {
          if (rows.empty() || rows.back().front().row != h.row) rows.emplace_back();
          rows.back().push_back(h);
        }
        o.cluster->Start(std::move(rows), journal.get(), progress);
      }
      int64_t finished = 0;
      while (std::optional<std::vector<HogelIndex>> row =
                 o.cluster->Next(reported.Take(), finished)) {
        if (progress->Cancelled() || row->empty()) break;
        finished = render(*row, HogelRect{0, row->front().row, job.hogels_x, row->front().row + 1});
      }
    }
  }
  if (job.method.planes == Planes::kOrthogonal) {
    stats.positional_saving =
        MeasuredPositionalSaving(stats.ortho_lattice_samples, stats.ortho_per_hogel_samples);
    stats.positional_saving_predicted = PredictedPositionalSaving(WindowDirections(printer));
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
  // The cache's warnings go to stats.json only: the manifest describes the output, which the cache
  // never changes.
  stats.warnings.insert(stats.warnings.end(), cache.Warnings().begin(), cache.Warnings().end());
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
  stats.depth_files = writer.DepthFilesWritten();
  stats.depth_bytes = writer.DepthBytesOnDisk();
  stats.pyramid_files = writer.PyramidFilesWritten();
  stats.pyramid_bytes = writer.PyramidBytesOnDisk();
  stats.pyramid_thread_s = writer.PyramidSeconds();
  stats.edge_pixels = t.edge_pixels;
  if (job.method.adaptive.Enabled())
    SetAdaptiveStats(t.adaptive, size_t(job.method.adaptive.max_level) + 1, &stats);
  stats.peak_rss_bytes = PeakRssBytes();
  stats.total_wall_s = total.Seconds();
  if (follower) {  // rank 0 writes the manifest and the stats of all ranks
    o.cluster->Finish(stats);
    return stats;
  }
  std::vector<RunStats> ranks{stats};
  if (o.cluster) {
    for (RunStats& r : o.cluster->Finish(stats)) ranks.push_back(std::move(r));
  }

  // 3. The manifest lists exactly what the journal recorded (read back from disk), then the
  // journal goes. A shard keeps its journal (hogel merge writes the manifest from the shards').
  journal.reset();
  if (!shard) {
    std::optional<std::string> journal_text = dir.Read(kJournalName, MaxManifestBytes(bounds));
    if (!journal_text) throw RuntimeError(dir.Display(kJournalName) + ": the journal disappeared");
    dir.WriteAtomically(
        kManifestName,
        ManifestText(info, ParseJournal(*journal_text, dir.Display(kJournalName), hash, bounds)));
    dir.RemoveFile(kJournalName);
    RemoveShardLists(dir);  // a resumed whole run took in what they listed
  }

  // An MPI run's stats are the job's totals (counts and thread times summed, walls the largest),
  // each rank's own below.
  if (o.cluster) stats = SumRunStats(ranks);
  nlohmann::json stats_json = StatsToJson(stats);
  if (o.cluster) {
    stats_json["ranks"] = nlohmann::json::array();
    for (const RunStats& r : ranks) stats_json["ranks"].push_back(StatsToJson(r));
  }
  dir.WriteAtomically(shard ? shard_files + ShardStats(shard_name) : std::string(kStatsName),
                      stats_json.dump(1) + "\n");
  Log(o, Summary(stats, job.output.dir));
  if (shard) {
    Log(o, "shard " + shard_name + " is complete; once every shard is, `hogel merge " +
               job.output.dir + "` writes the manifest");
  }
  return stats;
}

}  // namespace hogel
