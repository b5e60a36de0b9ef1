#include "jobs/run_stats.h"

#include <algorithm>
#include <cstdio>

#include "common/text.h"
#include "pipeline/direction_set.h"

namespace hogel {
namespace {

std::string Fixed(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string AdaptiveLine(const RunStats& s) {
  int64_t traced = 0;
  for (int64_t n : s.adaptive_samples_by_level) traced += n;
  std::string out = "\n  adaptive: " + std::to_string(s.adaptive_samples_min) + ".." +
                    std::to_string(s.adaptive_samples_max) + " samples per hogel, mean " +
                    Fixed(double(traced) / double(std::max<int64_t>(1, s.hogels)), 0) +
                    " (uniform: " + std::to_string(s.directions) + "); by level";
  for (size_t l = 0; l < s.adaptive_samples_by_level.size(); ++l) {
    if (s.adaptive_samples_by_level[l] == 0) continue;
    const double share =
        double(s.adaptive_samples_by_level[l]) / double(std::max<int64_t>(1, traced));
    out += " " + std::to_string(l) + ": " + Fixed(100.0 * share, 0) + "%";
  }
  return out;
}

}  // namespace

void RecordScene(const SceneDesc& scene, RunStats* s) {
  s->warnings = scene.warnings;
  s->triangles = TriangleCount(scene);
  s->spheres = int64_t(scene.spheres.size());
  const SimplifySummary& simplify = scene.simplify;
  if (simplify.meshes_simplified == 0) return;
  s->triangles_before_simplify = simplify.triangles_before;
  s->simplify_bound_min_mm = simplify.bound_min_mm;
  s->simplify_bound_max_mm = simplify.bound_max_mm;
  s->simplify_error_mm = simplify.error_max_mm;
  s->simplify_s = simplify.seconds;
}

void RecordMethod(const MethodReport& r, const MethodOptions& options, RunStats* s) {
  s->planes = options.planes;
  s->supersample = options.supersample;
  s->window_w = r.traced_w;
  s->window_h = r.traced_h;
  s->samples_per_hogel = r.lines_per_hogel;
  s->table_bytes = int64_t(r.table_bytes);
  s->table_build_s = r.table_seconds;
  s->table_source = r.table_source;
  s->dpp_frequency = r.dpp_frequency;
  s->dpp_level = DirectionSet::LevelOf(r.dpp_frequency);
  s->directions = r.directions;
  s->directions_inside_window = r.directions_inside_window;
  s->directions_margin = r.directions_margin;
  s->cone_half_angle_deg = r.cone_half_angle_deg;
}

void RecordRender(const OrthoTotals& o, size_t adaptive_levels, RunStats* s) {
  const RenderTotals& t = o.render;
  s->hogels = t.hogels;
  s->samples_traced = t.lines_traced;
  s->lines_culled = t.lines_culled;
  s->lines_hit = t.lines_hit;
  s->printer_pixels = t.printer_pixels;
  s->edge_pixels = t.edge_pixels;
  s->render_wall_s = t.wall_seconds;
  s->trace_thread_s = t.trace_seconds;
  s->resample_thread_s = t.resample_seconds;
  s->encode_write_thread_s = t.sink_seconds;
  s->ortho_lattice_samples = o.lattice_samples;
  s->ortho_per_hogel_samples = o.per_hogel_samples;
  s->ortho_tiles = o.tiles;
  s->ortho_tile_w = o.tile_w;
  s->ortho_tile_h = o.tile_h;
  s->ortho_tile_buffer_bytes = o.tile_buffer_bytes;
  const AdaptiveCounts& a = t.adaptive;
  s->adaptive_samples_by_level.clear();
  if (adaptive_levels == 0 || a.hogels == 0) return;
  s->adaptive_samples_min = a.traced_min;
  s->adaptive_samples_max = a.traced_max;
  s->adaptive_leaves = a.leaves;
  s->adaptive_samples_by_level.assign(
      a.traced_by_level.begin(),
      a.traced_by_level.begin() + std::min(adaptive_levels, a.traced_by_level.size()));
}

void RecordOutput(const WriterTotals& w, RunStats* s) {
  s->files = w.files;
  s->bytes_on_disk = w.bytes_on_disk;
  s->bytes_uncompressed = w.bytes_uncompressed;
  s->depth_files = w.depth_files;
  s->depth_bytes = w.depth_bytes;
  s->pyramid_files = w.pyramid_files;
  s->pyramid_bytes = w.pyramid_bytes;
  s->pyramid_thread_s = w.pyramid_seconds;
}

void RecordPlanner(const PlannerResult& r, RunStats* s) {
  const PlannerMeasure& chosen = r.tried[size_t(r.chosen)];
  s->planner_target_db = r.target_db;
  s->planner_choice = chosen.candidate.name;
  s->planner_cost_db = chosen.cost_db;
  s->planner_prepass_s = r.prepass_s;
  s->planner_prepass_lines = r.prepass_lines;
  s->planner_sample.clear();
  for (const SampledHogel& h : r.sample) {
    s->planner_sample.push_back(std::to_string(h.hogel.col) + "," + std::to_string(h.hogel.row) +
                                " " + std::string(NameOf(h.why)));
  }
  s->planner = r.Explain();
}

std::string RunSummary(const RunStats& s, const std::string& dir) {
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
  if (!s.adaptive_samples_by_level.empty()) out += AdaptiveLine(s);
  if (s.edge_pixels > 0) {
    out += "\n  depth edges: " + std::to_string(s.edge_pixels) +
           " printer pixels traced on their own lines (" +
           Fixed(double(s.edge_pixels) / double(std::max<int64_t>(1, s.hogels)), 0) + " per hogel)";
  }
  return out;
}

}  // namespace hogel
